"""Every model of the registry: its self-description, the checks it makes of itself, and every
command of the command line run with it (so a new model is covered without a new test)."""

import dataclasses
import json

import numpy as np
import pytest
import xarray as xr

from geardyn import models
from geardyn.cli import main
from geardyn.models import ModelError, Surface

ALL = [models.get(name) for name in models.NAMES]


def test_each_model_describes_itself_consistently():
    for m in ALL:
        p = m.params_class()
        lo, hi = m.box(p)
        eq = m.static_equilibrium(p)
        assert lo.shape == (m.dimension,) and np.all(lo < eq) and np.all(eq < hi), m.name
        assert m.planes[0] == (m.contact_component, m.contact_rate)
        assert len(m.planes) == m.dimension * (m.dimension - 1)
        (a, b), (c, d) = m.basin_ranges(p, m.planes[0])
        assert a < b and c < d
        assert m.default_axes[0] == "omega" and m.default_axes[1] in m.scalar_parameters()
        assert all(q.description for q in m.parameters()), f"{m.name}: every parameter has words"
        assert m.record(np.arange(m.dimension * 3.0).reshape(3, m.dimension)).shape == (3,)



@pytest.mark.parametrize("m", ALL, ids=lambda m: m.name)
def test_every_parameter_class_packs_checks_and_rebuilds_itself(m, tmp_path):
    """What `geardyn.models.params.ModelParams` gives every model: the flat array (scalars at
    their slots, then the harmonic block), the checks, and the round trips."""
    import pickle

    from geardyn.errors import ParameterError
    from geardyn.models._excitation import pack

    p = m.params_class().replace(omega=1.25, alpha=(0.1, 0.05), phi=(0.0, 1.0))
    a = p.to_array()
    assert not a.flags.writeable and [a[m.slot(n)] for n in m.slots] == [getattr(p, n) for n in m.slots]
    assert a[len(m.slots):].tolist() == pack(p.alpha, p.phi, p.fah, p.psi).tolist()
    assert p.period == 2 * np.pi / 1.25
    assert m.params_class.from_mapping(p.as_dict()) == p and pickle.loads(pickle.dumps(p)) == p
    (tmp_path / "p.toml").write_text("omega = 1.25\nalpha = [0.1, 0.05]\nphi = [0.0, 1.0]\n")
    assert m.params_class.from_toml(tmp_path / "p.toml") == p
    with pytest.raises(ParameterError, match="unknown parameter 'nope'"):
        m.params_class.from_mapping({"nope": 1.0})
    with pytest.raises(ParameterError, match=f"{m.contact_clearance} must be >= 0, got -0.1"):
        p.replace(**{m.contact_clearance: -0.1})
    with pytest.raises(ParameterError, match="omega must be > 0"):
        p.replace(omega=0.0)

def test_the_census_box_is_sized_by_the_models_load_and_clearance():
    for m in ALL:
        p = m.params_class()
        lo, hi = m.box(p)
        b, fm = getattr(p, m.contact_clearance), getattr(p, m.load)
        big = m.box(p.replace(**{m.load: 2 * fm, m.contact_clearance: 2 * b}))
        c = m.contact_component
        assert hi[c] == pytest.approx(b + 7 * fm) and lo[c] == pytest.approx(-(b + 4.5 * fm))
        assert big[1][c] == pytest.approx(2 * hi[c]) and big[0][c] == pytest.approx(2 * lo[c])


def _broken(**changes):
    return dataclasses.replace(models.get("sdof"), **changes)


@pytest.mark.parametrize("changes, fragment", [
    (dict(tangent_seed=(1.0, 0.0, 0.0)), "tangent_seed needs 2"),
    (dict(tangent_seed=(0.0, 0.0)), "not all zero"),
    (dict(state_names=("x", "x")), "state_names"),
    (dict(surfaces=(Surface("x", 0, 2, "b", "mesh"),)), "two different indices of the 2 states"),
    (dict(surfaces=(Surface("x", 0, 0, "b", "mesh"),)), "two different indices"),
    (dict(surfaces=(Surface("x", 0, 1, "b3", "mesh"),)), "clearance 'b3' is not in the slots"),
    (dict(surfaces=()), "at least one switching surface"),
    (dict(contact=1), "contact = 1"),
    (dict(load="alpha"), "load 'alpha'"),
    (dict(slots={"z33": 0, "fm": 1, "b": 2}), "'omega'"),
    (dict(slots={"z33": 0, "fm": 0, "b": 2, "omega": 3}), "share a slot"),
    (dict(slots={"z33": 0, "fm": 1, "b": 2, "omega": 99}), "outside the flat array"),
    (dict(slots={"z33": 0, "fm": 2, "b": 1, "omega": 3}), "the slots and to_array"),
    (dict(slots={"z33": 0, "fm": 1, "b": 2, "omega": 3, "k11": 4}), "no field"),
    (dict(exact_sensitivity=("b", "k11")), "exact_sensitivity"),
    (dict(descriptions={"k11": "x"}), "descriptions of k11"),
    (dict(section=2), "section = 2"),
    (dict(compiled=object()), "lacks field"),
    (dict(params_class=dict), "lacks"),
    (dict(static_equilibrium=lambda p: np.zeros(3)), "static_equilibrium gives"),
])
def test_a_model_refuses_an_inconsistent_description_in_one_line(changes, fragment):
    with pytest.raises(ModelError, match=fragment) as info:
        _broken(**changes)
    assert "\n" not in str(info.value) and str(info.value).startswith("model 'sdof': ")


def test_geardyn_models_lists_every_model_with_states_and_parameters(capsys):
    assert main(["models", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)["models"]
    assert [d["name"] for d in listed] == list(models.NAMES)
    for d, m in zip(listed, ALL):
        assert d["states"] == list(m.state_names) and d["contact"] == m.contact_name
        assert [p["name"] for p in d["parameters"]] == list(m.parameter_names())
    assert main(["models"]) == 0
    text = capsys.readouterr().out
    assert all(f"{m.name}   {m.description}" in text for m in ALL)
    assert "q, w, x, v" in text and "gamma" in text


def test_every_parameter_of_every_model_is_an_option_with_its_words(capsys):
    with pytest.raises(SystemExit):
        main(["point", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for m in ALL:
        for q in m.parameters():   # the words of the first model that has the parameter
            first = next(n for n in ALL if q.name in n.parameter_names())
            words = first.descriptions[q.name]
            assert f"--{q.name} X {' '.join(words.split()[:3])}" in text, (m.name, q.name)


def _window(m, p):
    """A small Omega window near the model's default point and a b axis of two values."""
    om = p.omega
    return f"{om:.4g}:{om + 0.02:.4g}", f"{om:.4g}:{om + 0.02:.4g}:2"


@pytest.mark.parametrize("name", models.NAMES)
def test_every_command_works_with_every_model(name, tmp_path, capsys):
    """point, point --all, basins, diagram (--out .nc and .csv), map, map --census, curves,
    plot, export: tiny grids, few periods; the explorer's click is in test_explore_browser."""
    m = models.get(name)
    p = m.params_class()
    b = m.contact_clearance
    rng, grid = _window(m, p)
    base = ["--model", name]
    assert main(["point", *base, "--json"]) == 0
    rec = json.loads(capsys.readouterr().out)
    assert len(rec["state"]) == m.dimension and rec["status"] == "ok"
    guess = ",".join(repr(v) for v in rec["state"])
    assert main(["point", *base, "--all", "--samples", "2", "--json", "--guess", guess]) == 0
    census = json.loads(capsys.readouterr().out)
    assert census["attractors"] and all(len(a["state"]) == m.dimension for a in census["attractors"])
    assert main(["basins", *base, "--grid", "3x2", "--samples", "2", "--workers", "1",
                 "--out", str(tmp_path / "b.nc"), "--plot", str(tmp_path / "b.png")]) == 0
    ds = xr.open_dataset(tmp_path / "b.nc")
    plane = [m.state_names[k] for k in m.planes[0]]
    assert list(ds["basin"].dims) == plane[::-1] and ds.sizes["component"] == m.dimension
    assert ds.attrs["model"] == name
    ds.close()
    for suffix, brute in ((".nc", "3"), (".csv", "0")):
        out = tmp_path / f"d{suffix}"
        assert main(["diagram", *base, f"--omega={rng}", "--brute", brute, "--max-period", "2",
                     "--out", str(out), "--plot", str(tmp_path / f"d{suffix}.png")]) == 0
        assert out.stat().st_size > 0
    ds = xr.open_dataset(tmp_path / "d.nc")
    assert list(ds["component"].values) == list(m.state_names) and ds.attrs["model"] == name
    ds.close()
    store = tmp_path / "m.zarr"
    assert main(["map", *base, f"--omega={grid}", f"--{b}", f"{getattr(p, b)}:{getattr(p, b) + 0.05}:2",
                 "--census", "2", "--workers", "1", "--max-transient", "60", "--window", "20",
                 "--out", str(store), "--no-plot"]) == 0
    ds = xr.open_zarr(store, consolidated=False)
    assert ds.attrs["model"] == name and ds.sizes["component"] == m.dimension
    assert (ds["n_attractors"].values >= 1).all()
    assert main(["plot", str(store), "--figures", str(tmp_path / "fig")]) == 0
    assert (tmp_path / "fig" / "n_attractors.png").exists()
    assert main(["export", str(store), str(tmp_path / "m.nc")]) == 0
    capsys.readouterr()
    assert main(["curves", *base, f"--omega={rng}", f"--{b}={getattr(p, b)}:{getattr(p, b) + 0.05}",
                 "--seeds", "1", "--max-period", "1", "--workers", "1", "--json"]) == 0
    json.loads(capsys.readouterr().out)
