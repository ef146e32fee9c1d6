"""`compute_map`: the lines of a map as tasks, on all local cores or a Dask cluster, into its store.

Each line is one task (`geardyn.analyses.mapline.map_line`), run by
`geardyn.parallel.lines`; the process that computed a line writes it into
its own chunks of the store (`geardyn.store.mapstore.write_line`), so this
process only hands out the lines and counts them. SIGINT and SIGTERM stop
the workers and leave the store resumable.
"""

from __future__ import annotations

import contextlib
import dataclasses
import multiprocessing
import signal
from pathlib import Path

import numpy as np

from geardyn import models
from geardyn.analyses.mapline import METHODS, SWEEPS, Axis, check_axes, map_line
from geardyn.analyses.sweep import MapOptions
from geardyn.errors import GeardynError
from geardyn.models.params import GearParams
from geardyn.numerics.integrate import warm_up
from geardyn.parallel.executors import Progress
from geardyn.parallel.lines import Interrupted, SignalGuard, connect, line_written, started, writing
from geardyn.store.mapstore import (done_flags, empty_dataset, open_or_create, open_zarr, store_attrs, typed_flags,
                                    write_line)


def compute_map(params: GearParams = GearParams(), omega: Axis | tuple = (1.0, 2.0, 201),
                b: Axis | tuple = (0.0, 0.5, 101), *, method: str = "cpnf", sweep: str = "up",
                options: MapOptions = MapOptions(), store: str | Path | None = None,
                resume: bool = False, overwrite: bool = False, workers: int | None = None,
                scheduler: str | None = None, progress: bool | None = None,
                start_method: str | None = None, figures: dict | None = None, load: bool = True):
    """The (Omega, b) map as an xarray Dataset, written line by line to ``store`` when given.

    Each line (the x axis swept at one y value) starts from the static equilibrium
    and carries its attractor along by the CPNF strategy (continuation, Newton,
    Floquet; plain simulation with ``method="brute"``), so the result is the same
    for any executor and worker count.

    Parameters
    ----------
    params : GearParams or SdofParams
        Every parameter but the two axes.
    omega, b : Axis or tuple
        The x and y axes as (START, STOP, COUNT): by default Omega and b, but an
        `Axis` may name any other scalar parameter (``Axis("fm", 0.1, 0.4, 61)``).
    method : {"cpnf", "brute"}
        The strategy at each point.
    sweep : {"up", "down", "both"}
        Direction along x; "both" keeps both results along a ``sweep`` dimension.
    options : MapOptions
        Periods of the search and window, census size.
    store : str or path-like, optional
        Zarr store written as lines finish (docs/reference/store.md).
    resume : bool
        Finish the missing lines of ``store``, with its settings.
    overwrite : bool
        Replace ``store``; only a geardyn map store is replaced.
    workers : int, optional
        Local processes (default: all cores; 1 runs in this process).
    scheduler : str, optional
        Address of a Dask distributed scheduler, used instead of the local pool.
    progress : bool, optional
        Show a progress bar (default: when attached to a terminal).
    start_method : {"fork", "forkserver", "spawn"}, optional
        How the local workers start; by default fork where it exists and no other
        thread runs in this process, else spawn. A store written or read before
        (an earlier ``compute_map(store=...)``, `load_map`) leaves zarr's I/O
        threads running, so the next call spawns, and spawned workers run the
        main script again: a script that does so needs the
        ``if __name__ == "__main__":`` guard, and without it the call is refused
        (`GeardynError`, before any worker or store exists) rather than failing
        in the workers (docs/reference/api.md, "Scripts and worker processes").

    load : bool
        Return the map as a Dataset (the default). False, with a ``store``: return
        None, the store holds the map, and xarray is never imported (what ``geardyn
        map`` does when it draws no figure).

    Returns
    -------
    xarray.Dataset or None
        Dimensions (sweep, y name, x name); ``label``, ``period``, ``motion``,
        ``impact``, ``dc1``, ``dc2``, ``dlc``, ``rms``, ``status``, ``message``, ...
        with CF attributes.

    Raises
    ------
    GeardynError
        A bad axis, method, sweep or worker count, or a store that is not ours to
        replace.
    Interrupted
        SIGINT or SIGTERM stopped the workers; the store is resumable.

    Examples
    --------
    >>> from geardyn import GearParams, compute_map
    >>> ds = compute_map(GearParams(), omega=(1.3, 1.6, 4), b=(0.1, 0.1, 1), workers=1, progress=False)
    >>> ds["label"].sel(sweep="up").values.tolist()
    [['0/1', '2/2', '1/4', '1/1']]
    """
    omega = omega if isinstance(omega, Axis) else Axis("omega", *omega)
    b = b if isinstance(b, Axis) else Axis("b", *b)
    if method not in METHODS:
        raise GeardynError(f"--method must be one of {', '.join(METHODS)}, got {method!r}")
    if sweep not in SWEEPS:
        raise GeardynError(f"--sweep must be one of {', '.join(SWEEPS)}, got {sweep!r}")
    if workers is not None and workers < 1:
        raise GeardynError(f"--workers must be >= 1, got {workers}")
    if start_method is not None and start_method not in multiprocessing.get_all_start_methods():
        raise GeardynError(f"start_method must be one of {', '.join(multiprocessing.get_all_start_methods())}"
                           f", got {start_method!r}")
    check_axes(omega, b, type(params))
    params.replace(**{b.name: b.start, omega.name: omega.start})   # the grid's corners must be valid
    params.replace(**{b.name: b.stop, omega.name: omega.stop})
    if options.census > 0:      # every refusal before the store is created
        from geardyn.analyses.census_line import check_census
        check_census((params.replace(**{b.name: y, omega.name: x})
                      for y in b.values for x in omega.values), options)
    sweeps = SWEEPS[sweep]
    attrs = store_attrs(params, omega, b, method, sweep, options, figures)
    dims = ("sweep", b.name, omega.name)
    # the cluster first: an unreachable scheduler must not leave an empty store behind
    opened = None      # the store, once it exists: an interrupt says how much of it is saved
    try:
        with contextlib.ExitStack() as stack:
            client = stack.enter_context(connect(scheduler)) if scheduler is not None else None
            guard = stack.enter_context(SignalGuard())
            # Compile (or load) the model's kernel here, once, and import what the workers
            # write with: forked workers inherit both (spawned ones load the kernel from
            # the cache instead of compiling it each). A signal waits for the end of it:
            # numba loads its cache through callbacks from C, where an exception is lost.
            with guard.deferred():
                warm_up(models.of(params), integrator_only=True, census=options.census > 0)
                if store is not None:
                    import zarr  # noqa: F401 - imported before the workers fork
            runner = stack.enter_context(started(workers, client, start_method, len(sweeps) * b.count))
            if store is not None:
                store = Path(store)
                with guard.deferred():   # a store is made or opened whole: zarr's I/O thread is not cut
                    done = open_or_create(store, omega, b, sweeps, attrs, resume, overwrite)
                opened = store
            else:
                done = np.zeros((len(sweeps), b.count), dtype=bool)
            todo = line_order([(k, j) for k in range(len(sweeps)) for j in range(b.count)
                               if not done[k, j]])
            model = models.of(params)
            pdict = {**params.as_dict(), "model": model.name}
            if getattr(model, "built_from", None):    # a train: a Dask worker builds it again
                pdict["built_from"] = model.built_from
            odict, om = dataclasses.asdict(options), omega.values
            where = None if store is None else str(store.absolute())   # the workers write it

            def task(key):
                k, j = key
                return (where, k, j, dims, pdict, float(b.values[j]), om, sweeps[k], method, odict,
                        (b.name, omega.name))

            lines = runner.as_finished(todo, line_task, task)   # the workers start on them now
            # xarray (and what it imports: pandas, pint, Dask) while the workers compute,
            # not after them; not at all when the store is all that is wanted
            ds = empty_dataset(omega, b, sweeps, attrs) if load or store is None else None
            results = _collect(lines, len(todo), f"map {method}", progress)
    except KeyboardInterrupt as exc:
        # here, after the block: the workers are stopped, no line is being written any more
        raise _interrupted(exc, opened) from None
    if store is not None:
        return typed_flags(open_zarr(store).load()) if load else None
    for (k, j), line in results.items():
        for f, v in line.items():
            ds[f].values[k, j] = v
        ds["done"].values[k, j] = True
    return ds


def line_order(todo: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """The lines (sweep k, y index j) in the order they are handed out: the last y value first.

    Lines are independent, so the order changes no result, only how long the
    last worker runs alone: the pool hands out lines as workers free up, and
    the lines expected to take longest should go first. In the maps of this
    project cost grows with the y axis (backlash): in the default plane the b
    = 0 line took 0.65 s, the lines of b = 0.1 to 0.14 (periodic, one impact
    state) 1.5 to 2 s, those beyond b = 0.2 (chaotic tongues, 7 to 11
    non-periodic points each) 2.2 to 4.5 s (one process, 2026-12-17, load
    about 5); in the order of increasing b the chaotic lines came last and
    left one core idle.
    """
    return sorted(todo, key=lambda kj: (-kj[1], kj[0]))


def line_task(store, k, j, dims, *args):
    """Line (k, j) of a map: computed, then written into its own chunks of ``store`` by the
    process that computed it (nothing is returned then), or returned when there is no store."""
    line = map_line(*args)
    if store is None:
        return line
    with writing():      # its chunks, then its flag, whole
        write_line(Path(store), k, j, line, len(args[2]), dims)
    line_written()
    return None


def _collect(lines, total, desc, progress):
    """Follow the lines as they finish (each written by its worker when there is a store);
    the lines computed without a store by (k, j)."""
    results = {}
    # progress=None: a bar on a terminal, else a line every few seconds
    with Progress(total=total, unit="line", desc=desc, enabled=progress) as bar:
        for key, line in lines:
            if line is not None:
                results[key] = line
            bar.update()
    return results


def _interrupted(exc, store) -> Interrupted:
    signum = getattr(exc, "signum", signal.SIGINT)
    where = ""
    if store is not None and Path(store).exists():
        done = done_flags(store)
        saved, total = int(done.sum()), int(done.size)
        where = (f"; all {total} lines are saved in {str(store)!r}" if saved == total else
                 f"; {saved} of {total} lines are saved in {str(store)!r}, finish them with "
                 f"geardyn map --resume --out {store}")
    return Interrupted(f"stopped by {signal.Signals(signum).name}{where}", signum)
