"""Basin portraits: a 2-D slice of initial states coloured by the attractor each reaches.

The attractors are first found by a `geardyn.analyses.census.census` of the point
(seeded with the slice's corners and centre). The slice is then computed row
by row, each row a task on a local process pool. A pixel's trajectory is
integrated ``probe`` periods at a time and stops as soon as its last
``confirm`` section points lie within the capture radius of a known
attractor (proximity mapping, as in the census); one not captured after
``settle`` periods is identified by `find_attractor`. Attractors new to the
census are collected per row and merged in row order, so the portrait is
the same for any number of processes (each row depends only on the census
and on itself).

Two settings make a 201 x 201 portrait affordable: the capture radius is
1e-2 (relative to 1 + |x|) rather than the census's 1e-3, and the pixels are
integrated with rtol 1e-8 until captured (the attractors themselves are
always identified with the default tolerances). On the two-attractor point
b = 0.2, Omega = 1.36 a 61 x 61 portrait made so has every pixel as with
capture 1e-3 and the default tolerances, in 40 % of the time; the tests
compare the basin fractions with a full identification of every pixel.
Reaching a stable orbit by a trajectory is used, not a cell-to-cell
shortcut: such shortcuts (a pixel takes the fate of a trajectory it passes
near) propagate errors along the rows of this model's thin basins.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

from geardyn.analyses.attractor import static_equilibrium
from geardyn.analyses.census import FAILED, SETTLE_TOL, CensusOptions, Known, census, classify
from geardyn.parallel.executors import process_pool
from geardyn.errors import GeardynError
from geardyn.numerics.integrate import Tolerances
from geardyn import models

#: Census options of a portrait: the wider capture radius of the module docstring, and an orbit
#: captures a pixel as a cloud does (the last 3 points of a 5-period chunk within the radius:
#: the rule the portraits were checked with; a census's orbits also ask a start to follow
#: and contract onto them, which took 1.6x the CPU time here).
BASIN_OPTIONS = CensusOptions(capture_tol=1e-2, follow=False)


@dataclass(frozen=True, slots=True)
class BasinSlice:
    """A plane of initial states for `basin_portrait`.

    Parameters
    ----------
    plane : tuple of int
        The two state components varied (0-based; default x5, x6).
    ranges : tuple of (float, float)
        Their ranges (LO < HI).
    grid : tuple of int
        Points along them (columns, rows), at least 2 x 2.
    at : tuple of float, optional
        The other components (default: the static equilibrium).

    Raises
    ------
    GeardynError
        Two equal components, an empty range, a grid below 2 x 2.
    """

    plane: tuple[int, int] | None = None
    ranges: tuple[tuple[float, float], tuple[float, float]] | None = None
    grid: tuple[int, int] = (201, 201)
    at: tuple[float, ...] | None = None

    def __post_init__(self):
        if self.plane is not None and (len(self.plane) != 2 or self.plane[0] == self.plane[1]
                                       or min(self.plane) < 0):
            raise GeardynError(f"--plane: two different state components, got {self.plane!r}")
        for name, (lo, hi) in zip(("first", "second"), self.ranges or ()):
            if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
                raise GeardynError(f"--range: need LO < HI (finite) for the {name} axis, got {lo}:{hi}")
        for n in self.grid:
            if int(n) != n or n < 2:
                raise GeardynError(f"--grid: need at least 2 x 2 points, got {self.grid[0]}x{self.grid[1]}")
        if self.at is not None and not all(map(math.isfinite, self.at)):
            raise GeardynError(f"--at: need finite numbers, got {self.at!r}")

    def resolved(self, params) -> BasinSlice:
        """The slice with the model's default plane and window filled in, checked against it."""
        model = models.of(params)
        plane = tuple(self.plane) if self.plane is not None else model.planes[0]
        names = model.state_names
        if plane not in model.planes:
            raise GeardynError(f"--plane: two different components of {','.join(names)} "
                               f"(model {model.name}), got {plane!r}")
        if self.at is not None and len(self.at) != model.dimension:
            raise GeardynError(f"--at: need {model.dimension} finite numbers ({','.join(names)}), "
                               f"got {self.at!r}")
        ranges = self.ranges if self.ranges is not None else model.basin_ranges(params, plane)
        return BasinSlice(plane, tuple(tuple(r) for r in ranges), self.grid, self.at)

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        """The grid values along the two components of the plane."""
        return tuple(np.linspace(lo, hi, int(n)) for (lo, hi), n in zip(self.ranges, self.grid))

    def base(self, params) -> np.ndarray:
        """The state whose other components the slice keeps (``at``, or the static equilibrium)."""
        return static_equilibrium(params) if self.at is None else np.array(self.at, dtype=float)

    def states(self, params, row: int) -> np.ndarray:
        """Initial states of one row (second component fixed), by increasing first component."""
        u, v = self.axes()
        x = np.tile(self.base(params), (len(u), 1))
        x[:, self.plane[0]] = u
        x[:, self.plane[1]] = v[row]
        return x

    def landmarks(self, params) -> np.ndarray:
        """The corners and centre of the slice (seeds of the census)."""
        (a, b), (c, d) = self.ranges
        x = np.tile(self.base(params), (5, 1))
        x[:, self.plane[0]] = [a, b, a, b, (a + b) / 2]
        x[:, self.plane[1]] = [c, c, d, d, (c + d) / 2]
        return x


@dataclass(frozen=True, slots=True)
class Portrait:
    """``labels[row, column]``: index into ``attractors`` (FAILED: not identified)."""

    params: object           # the model's parameters
    slice: BasinSlice
    labels: np.ndarray
    attractors: list
    census_samples: int

    def fractions(self) -> np.ndarray:
        """Share of the slice's pixels in each basin."""
        return np.array([np.mean(self.labels == i) for i in range(len(self.attractors))])


def _row(params, states: np.ndarray, known: Known, options: CensusOptions,
         tol: Tolerances):
    """Labels of one row, and the new attractors.

    A label is a known index, or len(known) + k for the k-th new attractor of the row.
    """
    known = Known.copy_of(known)
    n0 = len(known)
    labels = np.full(len(states), FAILED, dtype=np.int64)
    for i, x0 in enumerate(states):
        hit, new, _ = classify(params, x0, known, options, settle_tol=tol)
        if new is not None:
            hit = known.add(new)
        labels[i] = hit
    return labels, known.attractors[n0:]


def _row_task(model: str, params: dict, sl: BasinSlice, row: int, known: Known,
              options: CensusOptions, tol: Tolerances):
    p = models.get(model).params_class.from_mapping(params)
    return _row(p, sl.states(p, row), known, options, tol)


def basin_portrait(params, sl: BasinSlice = BasinSlice(),
                   options: CensusOptions = BASIN_OPTIONS, workers: int | None = None,
                   tol: Tolerances = SETTLE_TOL) -> Portrait:
    """The basin portrait of a 2-D slice of initial states.

    The attractors are first found by a census seeded with the slice's corners and
    centre; each pixel is then integrated until it is captured by one of them (a new
    one is identified and added). Rows are tasks on ``workers`` processes; the result
    does not depend on their number.

    Parameters
    ----------
    params : GearParams
        The model at the point.
    sl : BasinSlice
        The plane, its ranges and grid, and the other components.
    options : CensusOptions
        Capture radius and search (the default radius is 1e-2).
    workers : int, optional
        Local processes (default: all cores; 1 runs in this process).
    tol : Tolerances
        Tolerances of the pixels' integration until capture.

    Returns
    -------
    Portrait
        ``labels[row, column]``, the index into ``attractors`` (-1: not
        identified), and ``fractions()``.

    Examples
    --------
    >>> from geardyn import BasinSlice, GearParams, basin_portrait
    >>> pt = basin_portrait(GearParams(b=0.2, omega=1.36), BasinSlice(grid=(11, 11)), workers=1)
    >>> [a.label for a in pt.attractors], pt.fractions().round(2)
    (['1/2', '2/2'], array([0.68, 0.32]))
    """
    if workers is not None and workers < 1:
        raise GeardynError(f"--workers must be >= 1, got {workers}")
    sl = sl.resolved(params)
    c = census(params, sl.landmarks(params), options)
    known = Known(options.capture_tol)
    for att in c.attractors:
        known.add(att)
    rows = range(int(sl.grid[1]))
    args = (models.of(params).name, params.as_dict(), sl)
    n = workers or os.cpu_count() or 1
    if n == 1:
        results = [_row_task(*args, j, known, options, tol) for j in rows]
    else:
        with process_pool(n) as pool:
            results = list(pool.map(_row_task, *zip(*[(*args, j, known, options, tol)
                                                      for j in rows])))
    labels = np.empty((len(rows), int(sl.grid[0])), dtype=np.int64)
    n0 = len(known)
    for j, (row, new) in enumerate(results):   # merge the rows' new attractors in row order
        index = [known.same(a, params) for a in new]
        index = [i if i != FAILED else known.add(a) for i, a in zip(index, new)]
        labels[j] = [lab if lab < n0 else index[lab - n0] for lab in row]
    return Portrait(params, sl, labels, known.attractors, options.samples)


def slice_from_text(model, plane: str | None, ranges: str | None, grid: str,
                    at: str | None) -> BasinSlice:
    """The BasinSlice of the command line for ``model`` (a `geardyn.models.Model`).

    ``x5,x6``, ``LO:HI,LO:HI``, ``NXxNY``, one number per state; None plane or ranges:
    the model's default.
    """
    names = model.state_names
    index = None
    if plane is not None:
        parts = [s.strip() for s in plane.split(",")]
        if len(parts) != 2 or any(n not in names for n in parts) or parts[0] == parts[1]:
            first = ",".join(names[k] for k in model.planes[0])
            raise GeardynError(f"--plane: expected two different of {','.join(names)} like {first} "
                               f"(model {model.name}), got {plane!r}")
        index = tuple(names.index(n) for n in parts)
    rng = None
    if ranges is not None:
        try:
            rng = tuple(tuple(float(v) for v in part.split(":")) for part in ranges.split(","))
            if len(rng) != 2 or any(len(r) != 2 for r in rng):
                raise ValueError
        except ValueError:
            raise GeardynError(f"--range: expected LO:HI,LO:HI, got {ranges!r}") from None
    try:
        counts = tuple(int(v) for v in grid.lower().split("x"))
        if len(counts) != 2:
            raise ValueError
    except ValueError:
        raise GeardynError(f"--grid: expected NXxNY like 201x201, got {grid!r}") from None
    state = None
    if at is not None:
        try:
            state = tuple(float(v) for v in at.split(","))
        except ValueError:
            state = ()
        if len(state) != model.dimension:
            raise GeardynError(f"--at: expected {model.dimension} comma-separated numbers "
                               f"({','.join(names)}), got {at!r}")
    return BasinSlice(index, rng, counts, state)
