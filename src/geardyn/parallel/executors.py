"""Local process pools and progress bars, shared by maps, basins and curves.

The start method is chosen explicitly, never left to the platform's default
(Python 3.14 moved Linux to forkserver): fork where it exists and this process
runs no other thread, so that scripts calling geardyn need no ``__main__``
guard; otherwise spawn, which works everywhere (forking a threaded process can
deadlock the child). geardyn's progress bars start no monitor thread, so one
bar does not turn the next pool into a spawned one.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor


def ProgressBar(*args, **kwargs):  # noqa: N802 - used like the class it makes
    """A tqdm bar without tqdm's monitor thread (it only tunes refresh rates)."""
    from tqdm import tqdm

    class Bar(tqdm):
        monitor_interval = 0

    return Bar(*args, **kwargs)


class Progress:
    """Progress of ``total`` tasks: a tqdm bar on a terminal; without one (a log, a pipe, ``make
    demo > log``) a line on stderr every ``every`` seconds, with the tasks done and the
    time left: ``map cpnf: 37/101 lines, 0:12 elapsed, about 0:21 left``.

    ``enabled``: None (the default) shows the bar on a terminal and the lines
    elsewhere, True the bar even without a terminal, False nothing. ``every``:
    seconds between lines (default: the environment's ``GEARDYN_PROGRESS_EVERY``,
    else 5).
    """

    def __init__(self, total: int, unit: str, desc: str, enabled: bool | None = None,
                 every: float | None = None, stream=None):
        self.total, self.unit, self.desc = total, unit, desc
        self.every = _every() if every is None else every
        self.stream = sys.stderr if stream is None else stream
        terminal = getattr(self.stream, "isatty", lambda: False)()
        self.bar = None
        self.lines = enabled is None and not terminal and total > 0
        if enabled or (enabled is None and terminal):
            self.bar = ProgressBar(total=total, unit=unit, desc=desc, file=self.stream)
        self.done, self.t0 = 0, time.monotonic()
        self.last = self.t0

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.close()
        return False

    def update(self, n: int = 1) -> None:
        self.done += n
        if self.bar is not None:
            self.bar.update(n)
        if not self.lines:
            return
        now = time.monotonic()
        if now - self.last >= self.every or (self.done == self.total and self.last > self.t0):
            self.last = now
            print(self.line(now - self.t0), file=self.stream, flush=True)

    def line(self, elapsed: float) -> str:
        """The progress line after ``elapsed`` seconds."""
        text = f"{self.desc}: {self.done}/{self.total} {self.unit}s, {_clock(elapsed)} elapsed"
        if 0 < self.done < self.total:
            text += f", about {_clock(elapsed * (self.total - self.done) / self.done)} left"
        return text


def _every() -> float:
    text = os.environ.get("GEARDYN_PROGRESS_EVERY", "5")
    try:
        every = float(text)
    except ValueError:
        every = -1.0
    if not every >= 0:
        from geardyn.errors import GeardynError
        raise GeardynError(f"GEARDYN_PROGRESS_EVERY must be a number of seconds >= 0, got {text!r}")
    return every


def _clock(seconds: float) -> str:
    minutes, sec = divmod(int(round(seconds)), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours}:{minutes:02d}:{sec:02d}" if hours else f"{minutes}:{sec:02d}"


def start_method(requested: str | None = None) -> str:
    """``requested``, else fork where it exists and no other thread runs, else spawn."""
    if requested is not None:
        return requested
    if "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1:
        return "fork"
    return "spawn"


def process_pool(workers: int, requested: str | None = None, initializer=None) -> ProcessPoolExecutor:
    """A pool of ``workers`` processes started by `start_method` (refused where spawned workers would
    run the caller's unguarded script again: `geardyn.parallel.mainguard`)."""
    from geardyn.parallel.mainguard import check_guard

    method = start_method(requested)
    check_guard(method, requested)
    context = multiprocessing.get_context(method)
    return ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=initializer)
