"""The report's verdict sentences: one separating speed is "at", not "between X and X"; the
speeds where the sweeps differ are listed, and differ by label (or by K_v of periodic orbits of
one period), not by the K_v of two chaotic motions of one label."""

from geardyn.physical.verdict import different_motions, verdict_sentences


def _kv(labels_up, labels_down, kv_up, kv_down, rpm):
    return {"speed_rpm": rpm, "label_up": labels_up, "label_down": labels_down, "kv_up": kv_up,
            "kv_down": kv_down, "kv_iso": [1.5] * len(rpm), "backlash_um": 40.0, "n_e1_rpm": 4193.0}


MARGINS = {"rated": {"speed_rpm": 6000.0, "backlash_um": 40.0,
                     "attractor": {"motion": "P1", "label": "0/1", "impact": 0, "kv": 1.1, "mesh_force_max_n": 5e3}},
           "boundaries": [], "attractors": []}


def test_one_separating_speed_is_at_that_speed():
    kv = _kv(["0/1", "1/1", "0/1"], ["0/1", "1/1", "0/1"], [1.1, 2.0, 1.2], [1.1, 2.0, 1.2], [5400.0, 6000.0, 6600.0])
    text = " ".join(verdict_sentences(kv, MARGINS))
    assert "the teeth separate at 6,000 rpm (on the grid" in text
    assert "between 6,000 rpm and 6,000 rpm" not in text


def test_different_motions_by_label_not_by_a_chaotic_kv():
    rpm = [6000.0, 7800.0, 9000.0, 10200.0, 11400.0]
    up = ["0/1", "1/2", "1/1", "1/1", "1/CH"]
    down = ["1/1", "1/2", "1/1", "1/1", "1/CH"]
    kv_up = [1.1, 2.0, 2.5, 2.5, 6.067]
    kv_down = [2.2, 2.0, 3.0, 2.51, 5.913]     # 9000: two P1 orbits of one label, 20 % apart
    assert different_motions(_kv(up, down, kv_up, kv_down, rpm)) == ([6000.0, 9000.0], [11400.0])
    text = " ".join(verdict_sentences(_kv(up, down, kv_up, kv_down, rpm), MARGINS))
    assert "different motions at 2 of the 5 speeds, 6,000 and 9,000 rpm (" in text
    assert "At 11,400 rpm both sweeps end on a motion of the same label that is not periodic" in text
    assert "(6,000 rpm to 11,400 rpm)" not in text
