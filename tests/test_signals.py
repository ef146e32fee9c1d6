"""The stop signals of a run (parallel/lines.py): a stop is never lost, and a pool started by
spawn hands its workers a blocked SIGINT whatever multiprocessing did meanwhile."""

import signal
import subprocess
import sys

import pytest

from geardyn.parallel import lines
from geardyn.parallel.lines import SignalGuard, _Stop


def test_a_stop_whose_exception_was_dropped_is_raised_again():
    """Python runs a signal handler wherever the main thread is; in a weakref callback or a
    __del__ its exception is printed and dropped. The guard remembers the signal."""
    with SignalGuard() as guard:
        guard.check()                        # no signal: nothing happens
        try:
            guard._handle(signal.SIGINT, None)   # noqa: SLF001 - what the signal would do
        except _Stop:
            pass                             # ... and where the exception was dropped
        with pytest.raises(_Stop) as stop:
            guard.check()
    assert stop.value.signum == signal.SIGINT


def test_a_ctrl_c_lost_before_the_guard_stops_the_run_when_it_begins(monkeypatch):
    """The command line notes every SIGINT (geardyn.cli.main); one whose KeyboardInterrupt an
    import's callback dropped must not let a map run to its end."""
    monkeypatch.setattr(lines, "NOTED", [signal.SIGINT])
    with pytest.raises(_Stop):
        with SignalGuard():
            pass
    monkeypatch.setattr(lines, "NOTED", [])
    with SignalGuard():
        pass


def test_the_pool_hands_out_every_result_as_it_finishes():
    with lines.started(2, None, "fork", 5) as runner:
        got = dict(runner.as_finished(range(5), pow, lambda k: (k, 2)))
    assert got == {k: k * k for k in range(5)}


def test_a_signal_inside_deferred_waits_for_its_end():
    with SignalGuard() as guard:
        with pytest.raises(_Stop):
            with guard.deferred():
                guard._handle(signal.SIGTERM, None)   # noqa: SLF001
                guard.check()                        # inside: still waiting
                reached = True
    assert reached


def test_spawned_workers_start_with_the_stop_signals_blocked():
    """multiprocessing's resource tracker, started by the pool's first lock, unblocks SIGINT
    and SIGTERM in the parent: the workers are started after they are blocked again. A
    fresh interpreter, so that the tracker is started inside `started` as in a real run."""
    code = """
import signal
from unittest import mock
import multiprocessing.popen_spawn_posix as p
from geardyn.parallel import lines
masks = []
launch = p.Popen._launch
def spy(self, obj):
    masks.append(signal.pthread_sigmask(signal.SIG_BLOCK, []))
    return launch(self, obj)
with mock.patch.object(p.Popen, "_launch", spy):
    with lines.started(2, None, "spawn", 2) as runner:
        pass
assert len(masks) == 2, masks
assert all({signal.SIGINT, signal.SIGTERM} <= m for m in masks), masks
assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, [])   # and open again after
print("ok")
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr
