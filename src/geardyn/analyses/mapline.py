"""One line of a map, and the map's grid: what a worker computes, with nothing of files or pools.

A map is cut into lines (the x parameter swept at a fixed y, in the sweep
direction); `map_line` computes one with `geardyn.analyses.sweep` (and the
census of `geardyn.analyses.census_line`), from plain picklable arguments,
so that a worker process or a Dask worker can run it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from geardyn import models
from geardyn.analyses.sweep import MapOptions, brute_line, cpnf_line
from geardyn.errors import GeardynError
from geardyn.models.params import HARMONIC_FIELDS, GearParams


METHODS = {"cpnf": cpnf_line, "brute": brute_line}


SWEEPS = {"up": ("up",), "down": ("down",), "both": ("up", "down")}


@dataclass(frozen=True, slots=True)
class Axis:
    """One grid axis of a map, START:STOP:COUNT.

    Parameters
    ----------
    name : str
        The scalar parameter it varies.
    start, stop : float
        Its range (START < STOP; START = STOP with COUNT = 1 makes a one-line map).
    count : int
        Points, >= 2 (or 1 for a single value).

    Examples
    --------
    >>> from geardyn import Axis
    >>> ax = Axis("fm", 0.1, 0.4, 61)
    >>> ax.values[:3], ax.text()
    (array([0.1  , 0.105, 0.11 ]), '0.1:0.4:61')
    """

    name: str
    start: float
    stop: float
    count: int

    def __post_init__(self):
        single = self.count == 1 and self.start == self.stop
        if not (np.isfinite(self.start) and np.isfinite(self.stop)) or not (self.start < self.stop or single):
            raise GeardynError(f"--{self.name}: need START < STOP, got {self.start}:{self.stop}")
        if int(self.count) != self.count or self.count < (1 if single else 2):
            raise GeardynError(f"--{self.name}: COUNT must be a whole number >= 2, got {self.count}")

    @property
    def values(self) -> np.ndarray:
        """The COUNT grid values from START to STOP."""
        return np.linspace(self.start, self.stop, int(self.count))

    def text(self) -> str:
        """START:STOP:COUNT, exact (the store keeps it, and --resume rebuilds the grid from it)."""
        return f"{_exact(self.start)}:{_exact(self.stop)}:{self.count}"

    @classmethod
    def parse(cls, name: str, text: str) -> Axis:
        """The axis ``name`` from its START:STOP:COUNT text; a malformed one is refused naming it."""
        try:
            start, stop, count = text.split(":")
            return cls(name, float(start), float(stop), int(count))
        except ValueError:
            raise GeardynError(f"--{name}: expected START:STOP:COUNT, got {text!r}") from None


def _exact(x: float) -> str:
    short = f"{x:g}"
    return short if float(short) == x else repr(x)



def map_line(params: dict, b: float, omegas: np.ndarray, direction: str, method: str,
               options: dict, names: tuple[str, str] = ("b", "omega")):
    """One line (picklable, for worker processes and Dask): ``names`` = (y axis, x axis)."""
    model = models.get(params.get("model", "gear6"), params.get("built_from"))   # a train: rebuilt
    base = model.params_class.from_mapping(
        {k: v for k, v in params.items() if k not in (*names, "model", "built_from")})
    order = omegas if direction == "up" else omegas[::-1]
    make = getattr(base, "with_scalars", base.replace)    # a train's class has only replace
    line = [make(**{names[0]: float(b), names[1]: float(w)}) for w in order]
    opts = MapOptions(**options)
    out = METHODS[method](line, opts)
    censuses = []         # a train's census of each point, to measure its attractors per mesh
    if opts.census:
        from geardyn.analyses.census_line import census_line
        keep = (lambda i, c: censuses.append(c)) if model.meshes else None
        out.update(census_line(line, opts, opts.census, opts.max_attractors, sweep=out, on_point=keep))
    if model.meshes:      # a train: every mesh's metrics too (a mesh dimension in the store)
        from geardyn.analyses.train import mesh_census, mesh_line
        out.update(mesh_line(line, out, opts))
        if opts.census:
            out.update(mesh_census(censuses, out, opts))
    if direction == "down":
        out = {k: v[::-1] for k, v in out.items()}
    return out



def check_axes(x: Axis, y: Axis, params_class=GearParams) -> None:
    """Both axes are distinct scalar parameters of the model's parameter class."""
    scalars = [f.name for f in dataclasses.fields(params_class)
               if f.name != "_array" and f.name not in HARMONIC_FIELDS]
    for axis in (x, y):
        if axis.name not in scalars:
            raise GeardynError(f"map axis {axis.name!r}: not a scalar parameter (one of {', '.join(scalars)})")
    if x.name == y.name:
        raise GeardynError(f"map axes: x and y are both {x.name!r}; give two different parameters")

