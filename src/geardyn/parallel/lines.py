"""Tasks run on a local process pool, on Dask distributed, or in this process, as they finish;
SIGINT and SIGTERM turned into one clean stop (`Interrupted`) with the workers ended.

Nothing here knows what a task computes: the caller hands in the tasks and a
function that takes each result (a map writes its line to the store there).
"""

from __future__ import annotations

import contextlib
import os
import queue
import signal
import threading
import time
from concurrent.futures import ProcessPoolExecutor

from geardyn.errors import GeardynError
from geardyn.parallel.executors import process_pool

class Interrupted(GeardynError):
    """The run was stopped by a signal; the store holds every line finished so far."""

    def __init__(self, message: str, signum: int = signal.SIGINT):
        super().__init__(message)
        self.exit_status = 128 + int(signum)   # the shell's convention for a signalled process


class _Stop(KeyboardInterrupt):
    """SIGTERM (or SIGINT) turned into an exception in the main thread."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


class SignalGuard:
    """SIGINT and SIGTERM raise `_Stop` in the main thread while active, except inside
    ``deferred()``, where they wait until the block ends.

    A signal is also remembered: Python runs the handler wherever the main thread is, and
    when that is a weakref callback or a ``__del__`` (the import system has such callbacks)
    the exception it raises is printed and dropped. `check` raises it again.
    """

    def __init__(self):
        self._previous, self._pending, self._deferring = {}, None, False

    def __enter__(self):
        global _guard
        if NOTED:      # a Ctrl-C before the guard whose KeyboardInterrupt was lost: stop now
            raise _Stop(NOTED[-1])
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._previous[sig] = signal.signal(sig, self._handle)
            self._outer, _guard = _guard, self
        return self

    def __exit__(self, *exc):
        global _guard
        for sig, handler in self._previous.items():
            signal.signal(sig, handler)
        if self._previous:
            _guard = self._outer
        return False

    def _handle(self, signum, frame):
        self._pending = signum
        if not self._deferring:
            raise _Stop(signum)

    def check(self):
        """Raise the stop a signal asked for, if its own exception was lost."""
        if self._pending is not None and not self._deferring:
            raise _Stop(self._pending)

    @contextlib.contextmanager
    def deferred(self):
        self._deferring = True
        try:
            yield
        finally:
            self._deferring = False
        if self._pending is not None:
            raise _Stop(self._pending)


def test_kill_hook():
    """GEARDYN_TEST_SIGNAL_AFTER="N:SIGNAL" (tests only): the run's main process gets SIGNAL as
    soon as one process (it, or a worker of its local pool) has written N lines, so
    kill-and-resume tests stop at a known line, not a time."""
    text = os.environ.get("GEARDYN_TEST_SIGNAL_AFTER")
    if not text:
        return None
    n, name = text.split(":")
    return int(n), signal.Signals[name]


_written = 0


def line_written() -> None:
    """Count a line this process wrote (for `test_kill_hook`)."""
    global _written
    _written += 1
    hook = test_kill_hook()
    if hook is not None and _written == hook[0]:
        if not _in_worker:
            os.kill(os.getpid(), hook[1])
            return
        parent = os.getppid()
        os.kill(parent, hook[1])
        while os.getppid() == parent:   # and writes nothing more: the main process stops it
            time.sleep(0.1)
        os._exit(1)                     # (or is gone without stopping it: a SIGKILL)


@contextlib.contextmanager
def connect(scheduler: str):
    from distributed import Client
    try:
        client = Client(scheduler, timeout="3s")
    except (OSError, TimeoutError, ValueError) as exc:
        raise GeardynError(f"--scheduler: cannot reach {scheduler!r} ({exc})") from None
    try:
        yield client
    finally:
        client.close()


_STOPS = (signal.SIGINT, signal.SIGTERM)
#: SIGINTs the command line's handler saw before a `SignalGuard` took over (geardyn.cli.main
#: fills and clears it): its KeyboardInterrupt can be lost in an import's weakref callback,
#: and a map must not then run to its end.
NOTED: list = []
_in_worker = False     # this process is a worker of a local pool (set by worker_init)
_guard = None          # the SignalGuard active in this process, if any


def worker_init():
    """Ctrl-C reaches the whole process group: the parent handles it and stops the workers,
    which must not print tracebacks of their own, so a worker ignores SIGINT; SIGTERM (how
    the parent stops a worker) simply ends it (a forked worker inherits the parent's
    handlers).

    A worker starts with both signals blocked (`_signals_blocked` in the parent while
    it starts them): a Ctrl-C while a spawned worker still imports numba is dropped
    here, not raised as a KeyboardInterrupt with a traceback in the middle of it.
    """
    global _in_worker, _guard
    _in_worker, _guard = True, None
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOPS)


@contextlib.contextmanager
def writing():
    """A block that a stop does not cut short (a line's chunks, then its flag): in a worker a
    SIGTERM waits for its end; in this process, SIGINT and SIGTERM of the active
    `SignalGuard` do. Elsewhere (a Dask worker's thread) it changes nothing."""
    if _guard is not None:
        with _guard.deferred():
            yield
        return
    if not _in_worker or threading.current_thread() is not threading.main_thread():
        yield
        return
    pending = []
    previous = signal.signal(signal.SIGTERM, lambda signum, frame: pending.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
        if pending:
            os._exit(128 + signal.SIGTERM)


@contextlib.contextmanager
def _signals_blocked():
    """SIGINT and SIGTERM held back while workers start: they inherit the mask and unblock
    in `worker_init`; this process gets a held signal when the block ends."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)   # restored as it was, whatever unblocked them
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, previous)


class Runner:
    """Tasks run as they finish, on Dask, a local process pool or in this process."""

    def __init__(self, pool=None, client=None):
        self.pool, self.client = pool, client

    @property
    def in_process(self) -> bool:
        return self.pool is None and self.client is None

    def as_finished(self, todo, fn, args_of):
        """An iterator of (key, fn(*args_of(key))) for every key of ``todo`` as the tasks
        finish."""
        if self.client is not None:
            from distributed import as_completed as dask_completed
            futures = {self.client.submit(fn, *args_of(key), pure=False): key for key in todo}
            self._dask_futures = list(futures)
            return ((futures[f], f.result()) for f in dask_completed(futures))
        if self.pool is None:
            return ((key, fn(*args_of(key))) for key in todo)
        finished = queue.SimpleQueue()
        futures = {}
        for key in todo:
            future = self.pool.submit(fn, *args_of(key))
            futures[future] = key
            future.add_done_callback(finished.put)
        return _polled(futures, finished)


def _polled(futures, finished):
    """(key, result) of each future as it finishes (``finished`` receives each from its
    done-callback); a signal whose exception was lost (`SignalGuard.check`) stops the wait
    within a fraction of a second.

    The wait is a C-level queue's, not `concurrent.futures.wait`: a stop raised inside
    that one while it takes the futures' locks one by one can leave a lock held, and the
    pool's manager thread then blocks on it for ever (so does the pool's shutdown).
    """
    for _ in range(len(futures)):
        future = next_finished(finished, _guard)
        yield futures[future], future.result()


def next_finished(finished, guard=None):
    """The next future from ``finished`` (a queue its done-callbacks put into), checking
    ``guard`` (`SignalGuard.check`) every quarter of a second meanwhile."""
    while True:
        try:
            return finished.get(timeout=0.25)
        except queue.Empty:
            if guard is not None:
                guard.check()


@contextlib.contextmanager
def started(workers, client, start_method, most: int):
    """A `Runner` with its workers started: Dask (``client``), a local pool of ``workers``
    processes (at most ``most``, the number of tasks there can be), or this process (one
    worker or one task).

    The local workers are started here, before the caller opens any file: forked
    (the default where it exists) while this process still runs one thread, so
    they inherit the compiled kernels and every imported module, not a Zarr I/O
    thread. They are stopped (terminated when the run is interrupted) when the
    block ends.
    """
    if client is not None:
        runner = Runner(client=client)
        try:
            yield runner
        finally:
            client.cancel(getattr(runner, "_dask_futures", []))
        return
    n = min(workers or os.cpu_count() or 1, most)
    if n <= 1:
        yield Runner()
        return
    with _signals_blocked():
        pool = process_pool(n, start_method, initializer=worker_init)
        # The pool's first lock may start multiprocessing's resource tracker (spawn), which
        # unblocks SIGINT and SIGTERM in this process when it has started it: block them
        # again, or the workers started next would inherit an open mask.
        signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
        for _ in range(n):     # every worker starts now (a forked pool starts all at the first)
            pool.submit(os.getpid)
    try:
        yield Runner(pool=pool)
    except BaseException:
        terminate(pool)
        raise
    finally:
        # whole, or the pool's queues and their semaphores are left behind (the resource
        # tracker's "leaked semaphore" warning at exit); a signal waits for its end
        with _guard.deferred() if _guard is not None else contextlib.nullcontext():
            pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def as_finished(todo, fn, args_of, workers, client, start_method):
    """An iterator of (key, fn(*args_of(key))) for every key of ``todo`` as the tasks finish: on
    Dask (``client``), a local process pool, or in this process (one worker or one task).

    Every local worker is started before the iterator is handed out, and stopped
    (terminated when the run is interrupted) when the block ends.
    """
    with started(workers, client, start_method, len(todo)) as runner:
        yield runner.as_finished(todo, fn, args_of)


def terminate(pool: ProcessPoolExecutor) -> None:
    """End the pool's workers now (a running line is lost; it is computed again on resume).

    SIGTERM first, so that a worker writing a line finishes it (`writing`); a worker
    still starting holds SIGTERM blocked until `worker_init` (a spawned one may need
    seconds to import numba), so whoever has not ended after a grace period gets
    SIGKILL: no worker outlives the run. A killed line has no done flag yet, and a
    resume computes it again.
    """
    stop = getattr(pool, "terminate_workers", None)   # Python >= 3.14
    if stop is not None:
        stop()
    procs = list((getattr(pool, "_processes", None) or {}).values())   # noqa: SLF001 - no public API before 3.14
    for proc in procs:
        proc.terminate()
    deadline = time.monotonic() + 2.0
    for proc in procs:
        proc.join(max(deadline - time.monotonic(), 0.0))
    for proc in procs:
        if proc.is_alive():
            proc.kill()
            proc.join(5)

