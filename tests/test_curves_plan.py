"""The curves of a plane on several workers keep the curves of one (analyses/curves/plan.py), and a
curves run stops cleanly on Ctrl-C.

The plan is checked against the one-process algorithm on made-up planes (seeds with kinds,
curves that cover some later seeds of their kind, seeds that do not correct), with tasks
finishing in random orders on 1 to 4 workers: the same curves in the same order and the same
notes every time. The real curves on two workers are compared with one worker in
tests/test_curves.py.
"""

import os
import random
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from test_map_command import _group_alive

from geardyn.analyses.curves.plan import CURVE, DIAGRAM, Plan
from geardyn.analyses.curves.seeding import Seed

KEYS = [("PD", 1, None), ("SN", 1, None), ("PD", 2, None), ("grazing", 1, "x5min-b")]


def _world(rng: random.Random, diagrams: int):
    """Seeds per diagram, and for each seed the curve it would give: the set of seeds it covers
    (itself and some later seeds of its kind), or None (the seed does not correct)."""
    lines, order = [], []
    for d in range(diagrams):
        line = []
        for _ in range(rng.randint(0, 7)):
            kind, period, test = rng.choice(KEYS)
            sid = len(order)
            line.append(Seed(kind, period, test, np.array([float(sid)]), f"diagram {d}"))
            order.append(line[-1])
        lines.append(line)
    covers = {}
    for k, s in enumerate(order):
        same = [j for j in range(k + 1, len(order)) if (order[j].kind, order[j].period) == (s.kind, s.period)]
        covers[k] = None if rng.random() < 0.1 else {k, *rng.sample(same, min(len(same), rng.randint(0, 3)))}
    return lines, covers


def _sid(seed) -> int:
    return int(seed.z[0])


def _serial(lines, covers):
    """The one-process algorithm of find_curves: seeds in order, a seed on a kept curve skipped."""
    kept, notes = [], []
    for line in lines:
        for s in line:
            if any(_sid(s) in c for c in kept if c is not None and c.key == (s.kind, s.period, s.test)):
                continue
            if covers[_sid(s)] is None:
                notes.append(f"{s.kind} P{s.period} seed at {s.origin} did not correct")
            else:
                kept.append(_Curve(covers[_sid(s)], (s.kind, s.period, s.test)))
    return kept, notes


class _Curve(frozenset):
    def __new__(cls, members, key):
        out = super().__new__(cls, members)
        out.key = key
        return out


def _on_curve(item, curve, problem):
    s = item.seed
    return curve.key == (s.kind, s.period, s.test) and _sid(s) in curve


def _parallel(lines, covers, workers, rng):
    """The plan driven as the pool drives it, with tasks finishing in a random order."""
    plan = Plan(len(lines), lambda seed: None, _on_curve)
    running, computed = [], []
    plan.advance()
    while not plan.finished:
        while len(running) < workers and (task := plan.next_task()) is not None:
            plan.started(task)
            running.append(task)
        assert running, "nothing runs and nothing can start"
        kind, what = running.pop(rng.randrange(len(running)))
        if kind == DIAGRAM:
            plan.diagram_done(what, lines[what], None)
        else:
            computed.append(_sid(what.seed))
            c = covers[_sid(what.seed)]
            key = (what.seed.kind, what.seed.period, what.seed.test)
            plan.curve_done(what, (None if c is None else _Curve(c, key), None))
        plan.advance()
        done, known = plan.counts()
        assert 0 <= done <= known
    assert plan.counts()[0] == plan.counts()[1]
    return [c for c, _ in plan.kept], plan.all_notes(), computed


@pytest.mark.parametrize("world", range(40))
def test_the_plan_keeps_the_curves_of_one_process_in_any_finishing_order(world):
    rng = random.Random(world)
    lines, covers = _world(rng, rng.randint(1, 6))
    kept, notes = _serial(lines, covers)
    for workers in (1, 2, 3, 4):
        got, got_notes, computed = _parallel(lines, covers, workers, random.Random(1000 * world + workers))
        assert [(sorted(c), c.key) for c in got] == [(sorted(c), c.key) for c in kept], workers
        assert got_notes == notes, workers
        if workers == 1:      # nothing computed ahead of its turn: exactly the serial work
            assert len(computed) == len(kept) + len(notes)


def test_a_task_that_failed_raises_at_its_turn_only():
    """A curve computed ahead whose seed turns out to be on an earlier curve was never needed:
    its error is dropped with it; the error of a seed whose turn comes is raised."""
    a = Seed("PD", 1, None, np.array([0.0]), "diagram 0")
    b = Seed("PD", 1, None, np.array([1.0]), "diagram 0")
    plan = Plan(1, lambda seed: None, _on_curve)
    plan.diagram_done(0, [a, b], None)
    first, second = plan.lines[0]
    for item in (first, second):
        plan.started((CURVE, item))
    plan.curve_done(second, RuntimeError("never needed"), failed=True)
    plan.curve_done(first, (_Curve({0, 1}, ("PD", 1, None)), None))
    plan.advance()
    assert plan.finished and len(plan.kept) == 1
    plan = Plan(1, lambda seed: None, _on_curve)
    plan.diagram_done(0, [a], None)
    plan.started((CURVE, plan.lines[0][0]))
    plan.curve_done(plan.lines[0][0], RuntimeError("needed"), failed=True)
    with pytest.raises(RuntimeError, match="needed"):
        plan.advance()


def test_ctrl_c_stops_a_curves_run_on_two_workers_cleanly(tmp_path):
    """SIGINT to the process group while the diagrams and curves run: one line, exit 130, no
    traceback from this process or a worker, no worker left."""
    env = {**os.environ, "GEARDYN_PROGRESS_EVERY": "0"}      # a progress line at every task
    with (tmp_path / "err").open("w") as err:
        proc = subprocess.Popen([sys.executable, "-m", "geardyn.cli", "curves", "--omega", "1.3:1.6", "--b",
                                 "0:0.3", "--max-period", "4", "--seeds", "3", "--workers", "2"],
                                start_new_session=True, stdout=subprocess.DEVNULL, stderr=err, env=env)
        deadline = time.monotonic() + 120
        while "curves: " not in (tmp_path / "err").read_text() and time.monotonic() < deadline:
            time.sleep(0.05)                 # until the first task is done: the workers run
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=120)
        left = _group_alive(proc.pid, within=10.0)
        if left:
            os.killpg(proc.pid, signal.SIGKILL)
    text = (tmp_path / "err").read_text()
    assert "Traceback" not in text and "KeyboardInterrupt" not in text, text
    last = text.strip().splitlines()[-1]
    assert proc.returncode == 130, (proc.returncode, text)
    assert last.startswith("geardyn: stopped by SIGINT"), text
    assert not left, "processes left after SIGINT"
