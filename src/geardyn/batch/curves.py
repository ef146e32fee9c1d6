"""`compute_curves`: the two-parameter curves of a plane (seeding diagrams and curves on all cores) as a Dataset."""

from __future__ import annotations

import numpy as np

from geardyn.analyses.curves import DEFAULT_PARAMS, CurveOptions, find_curves
from geardyn.numerics.integrate import DEFAULT_TOL, Tolerances
from geardyn.errors import GeardynError
from geardyn.models.params import GearParams
from geardyn.store.curves import curves_dataset


def compute_curves(params: GearParams = DEFAULT_PARAMS, omega=(1.0, 2.0), b=(0.0, 0.5), *,
                   names: tuple[str, str] = ("omega", "b"), seeds: int = 5, max_period: int = 8,
                   options: CurveOptions = CurveOptions(), tol: Tolerances = DEFAULT_TOL,
                   seed_values=None, workers: int = 1, progress: bool | None = None):
    """The bifurcation curves of a plane of two parameters as an xarray Dataset.

    PD, SN, NS and grazing curves of period-n orbits (n up to ``max_period``),
    each continued by pseudo-arclength on an extended system, seeded from
    one-parameter diagrams along each axis; codimension-two points met on the way
    are located (docs/curves.md).

    Parameters
    ----------
    params : GearParams or SdofParams
        Every other parameter.
    omega, b : tuple of float
        The (START, STOP) ranges of the two parameters ``names``.
    names : tuple of str
        The two parameters (default Omega and b).
    seeds : int
        Seeding diagrams along each axis.
    max_period : int
        Largest period of the curves.
    options : CurveOptions
        Step control and tolerances of the curve continuation.
    tol : Tolerances
        Integration tolerances.
    seed_values : optional
        The fixed values of the seeding diagrams (default: spread over the ranges).
    workers : int
        Processes for the seeding diagrams and the curves (1: this process).
    progress : bool or None
        None (the default): a progress bar on a terminal, else a line on stderr every few
        seconds (`geardyn.parallel.executors.Progress`); True: the bar; False: nothing.

    Returns
    -------
    xarray.Dataset
        Dimension ``curve`` (``type``, ``period``, ``surface``, ``end``), ``point``
        along each curve (the two parameters, the section point ``state``) and
        ``codim2``.

    Examples
    --------
    >>> from geardyn import GearParams, compute_curves
    >>> cv = compute_curves(GearParams(), omega=(1.5, 1.56), b=(0.06, 0.12), max_period=1, seeds=1)
    >>> [str(t) for t in cv["type"].values]
    ['PD']
    """
    box = (tuple(map(float, omega)), tuple(map(float, b)))
    for k, (lo, hi) in enumerate(box):
        if not (np.isfinite(lo) and np.isfinite(hi)) or not lo < hi:
            raise GeardynError(f"--{names[k]}: need a range with START < STOP, got {lo}:{hi}")
        params.replace(**{names[k]: lo})
        params.replace(**{names[k]: hi})
    with _Bar(progress) as bar:
        found, notes = find_curves(params, names, box, seeds=seeds, max_period=max_period, options=options,
                                   tol=tol, seed_values=seed_values, workers=workers, progress=bar)
    return curves_dataset([c for c, _ in found], params, names, box, notes)


class _Bar:
    """`find_curves`' progress(done, total) on a `Progress` bar, whose total grows as the
    diagrams find their seeds: "curves: 37/158 tasks" (diagrams and seeds)."""

    def __init__(self, enabled):
        self.enabled, self.bar = enabled, None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.bar is not None:
            self.bar.__exit__(*exc)
        return False

    def __call__(self, done: int, total: int) -> None:
        if self.enabled is False:
            return
        if self.bar is None:
            from geardyn.parallel.executors import Progress
            self.bar = Progress(total=total, unit="task", desc="curves", enabled=self.enabled)
        if total != self.bar.total:
            self.bar.total = total
            if self.bar.bar is not None:
                self.bar.bar.total = total
                self.bar.bar.refresh()
        if done > self.bar.done:
            self.bar.update(done - self.bar.done)
