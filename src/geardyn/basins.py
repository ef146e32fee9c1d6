"""Basin portraits: a 2-D slice of initial states coloured by the attractor each reaches.

The attractors are first found by a `geardyn.census.census` of the point
(seeded with the slice's corners and centre). The slice is then computed row
by row, each row a task on a local process pool. A pixel's trajectory is
integrated ``probe`` periods at a time and stops as soon as

* its last ``confirm`` section points lie within the capture radius of a
  known attractor (proximity mapping, as in the census), or
* its section point comes within one pixel spacing (max-norm, in the two
  sliced components and the others alike) of a section point that an
  earlier trajectory of the same row visited: it is then taken to share
  that trajectory's fate, as in cell-mapping methods. Neighbouring pixels
  are one spacing apart at the start, so where the flow contracts this
  settles a pixel within a few periods; near a basin boundary the
  trajectories separate, no such match is found and the pixel is followed
  until it reaches an attractor, so the boundary is resolved to about a
  pixel.

A pixel not settled after ``settle`` periods is identified by
`find_attractor`; attractors new to the census are collected per row and
merged in row order, so the portrait is the same for any number of
processes (each row depends only on the census and on itself).
"""

from __future__ import annotations

import math
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass

import numpy as np

from geardyn.attractor import static_equilibrium
from geardyn.census import FAILED, CensusOptions, Known, census, classify
from geardyn.errors import GeardynError
from geardyn.integrate import DEFAULT_TOL, flow
from geardyn.params import GearParams

COMPONENTS = ("x1", "x2", "x3", "x4", "x5", "x6")


@dataclass(frozen=True, slots=True)
class BasinSlice:
    """The plane of initial states: components ``plane`` (0-based) over ``ranges`` on a
    ``grid`` (columns, rows); the other components from ``at`` (default: the static
    equilibrium)."""

    plane: tuple[int, int] = (4, 5)
    ranges: tuple[tuple[float, float], tuple[float, float]] = ((-0.5, 1.5), (-1.5, 1.5))
    grid: tuple[int, int] = (201, 201)
    at: tuple[float, ...] | None = None

    def __post_init__(self):
        i, j = self.plane
        if not (0 <= i < 6 and 0 <= j < 6) or i == j:
            raise GeardynError(f"--plane: two different components of x1..x6, got "
                               f"{', '.join(f'x{k + 1}' for k in self.plane)}")
        for name, (lo, hi) in zip(("first", "second"), self.ranges):
            if not (math.isfinite(lo) and math.isfinite(hi)) or not lo < hi:
                raise GeardynError(f"--range: need LO < HI (finite) for the {name} axis, got {lo}:{hi}")
        for n in self.grid:
            if int(n) != n or n < 2:
                raise GeardynError(f"--grid: need at least 2 x 2 points, got {self.grid[0]}x{self.grid[1]}")
        if self.at is not None and (len(self.at) != 6 or not all(map(math.isfinite, self.at))):
            raise GeardynError(f"--at: need 6 finite numbers, got {self.at!r}")

    def axes(self) -> tuple[np.ndarray, np.ndarray]:
        return tuple(np.linspace(lo, hi, int(n)) for (lo, hi), n in zip(self.ranges, self.grid))

    def spacing(self) -> float:
        """The smaller pixel spacing."""
        return min((hi - lo) / (n - 1) for (lo, hi), n in zip(self.ranges, self.grid))

    def base(self, params: GearParams) -> np.ndarray:
        return static_equilibrium(params) if self.at is None else np.array(self.at, dtype=float)

    def states(self, params: GearParams, row: int) -> np.ndarray:
        """Initial states of one row (second component fixed), by increasing first component."""
        u, v = self.axes()
        x = np.tile(self.base(params), (len(u), 1))
        x[:, self.plane[0]] = u
        x[:, self.plane[1]] = v[row]
        return x

    def landmarks(self, params: GearParams) -> np.ndarray:
        """The corners and centre of the slice (seeds of the census)."""
        (a, b), (c, d) = self.ranges
        x = np.tile(self.base(params), (5, 1))
        x[:, self.plane[0]] = [a, b, a, b, (a + b) / 2]
        x[:, self.plane[1]] = [c, c, d, d, (c + d) / 2]
        return x


@dataclass(frozen=True, slots=True)
class Portrait:
    """``labels[row, column]``: index into ``attractors`` (FAILED: not identified)."""

    params: GearParams
    slice: BasinSlice
    labels: np.ndarray
    attractors: list
    census_samples: int

    def fractions(self) -> np.ndarray:
        """Share of the slice's pixels in each basin."""
        return np.array([np.mean(self.labels == i) for i in range(len(self.attractors))])


def _row(params: GearParams, states: np.ndarray, known: Known, options: CensusOptions,
         radius: float):
    """Labels of one row (known indices, or len(known) + k for the k-th new attractor of the
    row) and the new attractors."""
    known = Known.copy_of(known)
    n0 = len(known)
    visited = np.empty((0, 6))
    fate = np.empty(0, dtype=np.int64)
    labels = np.full(len(states), FAILED, dtype=np.int64)
    for i, x0 in enumerate(states):
        y, path, hit = x0, [], FAILED
        try:
            for _ in range(0, options.settle, options.probe):
                fl = flow(params, y, options.probe, tol=DEFAULT_TOL).raise_on_failure()
                y = fl.end
                path.append(fl.strobe[1:])
                hit = known.match(fl.strobe[-options.confirm:])
                if hit == FAILED and len(visited):
                    near = np.abs(visited - y).max(axis=1)
                    k = int(np.argmin(near))
                    hit = int(fate[k]) if near[k] <= radius else FAILED
                if hit != FAILED:
                    break
        except GeardynError:
            path = []
        if hit == FAILED and path:
            hit, new, _ = classify(params, y, known, options)
            if new is not None:
                hit = known.add(new)
        labels[i] = hit
        if hit != FAILED and path:
            visited = np.vstack([visited, *path])
            fate = np.concatenate([fate, np.full(len(visited) - len(fate), hit)])
    return labels, known.attractors[n0:]


def _row_task(params: dict, sl: BasinSlice, row: int, known: Known, options: CensusOptions,
              radius: float):
    p = GearParams.from_mapping(params)
    return _row(p, sl.states(p, row), known, options, radius)


def basin_portrait(params: GearParams, sl: BasinSlice = BasinSlice(),
                   options: CensusOptions = CensusOptions(), workers: int | None = None) -> Portrait:
    """The basin portrait of ``sl`` at ``params`` (``workers`` processes, default all cores)."""
    if workers is not None and workers < 1:
        raise GeardynError(f"--workers must be >= 1, got {workers}")
    c = census(params, sl.landmarks(params), options)
    known = Known(options.capture_tol)
    for att in c.attractors:
        known.add(att)
    radius = sl.spacing()
    rows = range(int(sl.grid[1]))
    args = (params.as_dict(), sl)
    n = workers or os.cpu_count() or 1
    if n == 1:
        results = [_row_task(*args, j, known, options, radius) for j in rows]
    else:
        with ProcessPoolExecutor(max_workers=n) as pool:
            results = list(pool.map(_row_task, *zip(*[(*args, j, known, options, radius)
                                                      for j in rows])))
    labels = np.empty((len(rows), int(sl.grid[0])), dtype=np.int64)
    n0 = len(known)
    for j, (row, new) in enumerate(results):   # merge the rows' new attractors in row order
        index = [known.same(a) for a in new]
        index = [i if i != FAILED else known.add(a) for i, a in zip(index, new)]
        labels[j] = [lab if lab < n0 else index[lab - n0] for lab in row]
    return Portrait(params, sl, labels, known.attractors, options.samples)
