"""Models: each one a module that describes a piecewise-linear gear model to the generic kernel.

A model module defines ``MODEL``, a `Model`: the state (dimension and
names), the parameter dataclass and its flat-array slots, the switching
surfaces as a table (`Surface`), which surface is the contact that the
metrics follow, its static equilibrium and Liouville rate, and ``compiled``:
the module of its numba functions (``field``, ``add_source``,
``contact_force``; see `geardyn.kernel.template` for their contracts).
Nothing outside ``models/`` knows the state's size or where a parameter
sits in the flat array; the layers above ask `of(params)` or `get(name)`,
and the model answers for the edges too (docs/models.md, "What a model says
about itself"): its parameters and their words (`Model.parameters`), the
census box (`Model.box`), the basin planes (`Model.planes`,
`Model.basin_ranges`), the record of an orbit (`Model.record`) and the
default map axes (`Model.default_axes`). A `Model` checks itself when it
is defined and refuses an inconsistent description in one line.

========= =================================================================
``gear6`` the 6-state gear pair with bearing clearances (`GearParams`)
``sdof``  the single-degree-of-freedom torsional gear pair (`SdofParams`)
``shaft`` the pair behind a flexible input shaft, 4 states (`ShaftParams`)
``train`` a gear train assembled from its description (docs/trains.md);
          one model per train, `register`-ed, its field ``train_field``
========= =================================================================
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from geardyn.errors import GeardynError

#: Model names, as ``--model`` takes them.
NAMES = ("gear6", "sdof", "shaft")

#: What a parameter class must offer (docs/models.md, step 1).
_PARAMS_API = ("to_array", "period", "replace", "as_dict", "from_mapping", "from_toml")
#: What the module of compiled functions must hold (docs/models.md, step 2).
_COMPILED_API = ("field", "add_source", "contact_force")


class ModelError(GeardynError):
    """An inconsistent model description (raised when the `Model` is defined)."""


@dataclass(frozen=True, slots=True)
class Surface:
    """A pair of switching surfaces x_c = +clearance and x_c = -clearance.

    Regions: -1 (x_c < -clearance), 0 (between), +1 (x_c > clearance); with
    zero clearance the surface is x_c = 0 between regions -1 and +1.
    """

    name: str           # short name, e.g. "x5"
    component: int      # the state component x_c
    rate: int           # the state component that is dx_c / dtau
    clearance: str      # the parameter that holds the clearance
    description: str    # e.g. "mesh" or "bearing 1"


@dataclass(frozen=True, slots=True)
class Parameter:
    """One field of a model's parameter class, as the command line and ``geardyn models`` show it."""

    name: str
    default: object          # a float, or a tuple of floats (one per harmonic)
    description: str
    harmonic: bool           # one value per harmonic (a comma list on the command line)


@dataclass(frozen=True, slots=True, eq=False)
class Model:
    """Everything the kernel and the layers above need to know about a model (one per module).

    The fields after ``compiled`` have defaults that suit a model with one
    load and its clearances; a model overrides them where it knows better:

    ``descriptions``: parameter name -> words (``--help``, ``geardyn models``,
    the long names of a store). ``census_box``: params -> (lo, hi), the corners
    of the box the census's Sobol starts fill (default `default_box`).
    ``basin_range``: params, plane -> ((lo, hi), (lo, hi)), the default window
    of a basin portrait (default: the census box on those two components).
    ``section``: the state component a store records at the section points
    and whose extrema it keeps (default the contact coordinate).
    ``meshes``: the names of the meshes whose metrics a map store records one
    by one along a ``mesh`` dimension (a train's; surfaces 0..M-1 are its
    meshes); empty (the default): the contact surface's metrics only.
    """

    name: str
    description: str
    state_names: tuple[str, ...]
    params_class: type
    slots: dict                   # parameter name -> index in the flat array
    surfaces: tuple[Surface, ...]
    contact: int                  # index of the surface whose regions the metrics count
    load: str                     # parameter that normalises the contact force (DLC)
    exact_sensitivity: tuple[str, ...]   # parameters with an exact sensitivity column
    static_equilibrium: Callable  # params -> (dimension,) state at rest under the mean load
    liouville_rate: Callable      # params -> trace of the Jacobian (the same in every region)
    tangent_seed: tuple[float, ...]      # fixed start of the Lyapunov tangent vector
    compiled: object              # module with the numba field, add_source, contact_force
    descriptions: dict = field(default_factory=dict)
    census_box: Callable | None = None
    basin_range: Callable | None = None
    section: int | None = None
    meshes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        problem = _inconsistency(self)
        if problem:
            raise ModelError(f"model {self.name!r}: {problem}")

    # -- the state -----------------------------------------------------------
    @property
    def dimension(self) -> int:
        return len(self.state_names)

    @property
    def contact_component(self) -> int:
        return self.surfaces[self.contact].component

    @property
    def contact_rate(self) -> int:
        return self.surfaces[self.contact].rate

    @property
    def contact_name(self) -> str:
        """The contact coordinate's name: "x5" (gear6), "x" (sdof)."""
        return self.state_names[self.contact_component]

    @property
    def contact_clearance(self) -> str:
        """The parameter that is the contact surface's clearance ("b")."""
        return self.surfaces[self.contact].clearance

    @property
    def section_component(self) -> int:
        """The component recorded at the section points (default: the contact coordinate)."""
        return self.contact_component if self.section is None else self.section

    def state_text(self) -> str:
        """The state as a metavar: "x1,...,x6", "x,v"."""
        n = self.state_names
        return ",".join(n) if len(n) <= 4 else f"{n[0]},...,{n[-1]}"

    def slot(self, name: str) -> int:
        return self.slots[name]

    # -- parameters ----------------------------------------------------------
    def parameters(self) -> tuple[Parameter, ...]:
        """The fields of the parameter class, in their order, with defaults and descriptions."""
        default = self.params_class()
        out = []
        for f in dataclasses.fields(self.params_class):
            if not f.init or f.name.startswith("_"):
                continue
            v = getattr(default, f.name)
            out.append(Parameter(f.name, v, self.descriptions.get(f.name, ""), isinstance(v, tuple)))
        return tuple(out)

    def parameter_names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.parameters())

    def scalar_parameters(self) -> tuple[str, ...]:
        """Parameters that hold one number (those a diagram, map axis or continuation can vary)."""
        return tuple(self.slots)

    @property
    def default_axes(self) -> tuple[str, str]:
        """The axes of a map when none is named: Omega along x, the contact clearance along y."""
        return ("omega", self.contact_clearance)

    # -- what the edges ask ----------------------------------------------------
    def box(self, params) -> tuple[np.ndarray, np.ndarray]:
        """Lower and upper corners of the census box of initial states at ``params``."""
        lo, hi = self.census_box(params) if self.census_box else default_box(self, params)
        lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
        if lo.shape != (self.dimension,) or hi.shape != (self.dimension,) or not np.all(lo < hi):
            raise ModelError(f"model {self.name!r}: census box needs lo < hi in each of "
                             f"{self.dimension} components, got {lo}, {hi}")
        return lo, hi

    @property
    def planes(self) -> tuple[tuple[int, int], ...]:
        """The planes a basin portrait may take: every pair of two different components, the
        contact coordinate and its rate first (the default plane)."""
        first = (self.contact_component, self.contact_rate)
        rest = [(i, j) for i in range(self.dimension) for j in range(self.dimension)
                if i != j and (i, j) != first]
        return (first, *rest)

    def basin_ranges(self, params, plane) -> tuple[tuple[float, float], tuple[float, float]]:
        """The default window of a basin portrait in ``plane`` (two component indices)."""
        if self.basin_range is not None:
            return tuple(tuple(map(float, r)) for r in self.basin_range(params, tuple(plane)))
        lo, hi = self.box(params)
        return tuple((float(lo[i]), float(hi[i])) for i in plane)

    def record(self, strobe) -> np.ndarray:
        """The section coordinate of section points ``strobe`` (..., dimension): what a store keeps."""
        return np.asarray(strobe)[..., self.section_component]

    def describe(self) -> dict:
        """The model as ``geardyn models --json`` prints it."""
        return {
            "name": self.name, "description": self.description, "states": list(self.state_names),
            "contact": self.contact_name, "section": self.state_names[self.section_component],
            "surfaces": [{"name": s.name, "component": self.state_names[s.component],
                          "rate": self.state_names[s.rate], "clearance": s.clearance,
                          "description": s.description} for s in self.surfaces],
            "load": self.load, "default_axes": list(self.default_axes),
            "parameters": [{"name": p.name, "default": list(p.default) if p.harmonic else p.default,
                            "description": p.description, "harmonic": p.harmonic}
                           for p in self.parameters()],
        }

    # -- the kernel ------------------------------------------------------------
    def kernel(self):
        """The generic kernel compiled for this model."""
        from geardyn.kernel import compiled
        return compiled(self)

    def active_surfaces(self, params) -> np.ndarray:
        """Which surfaces are watched at these parameters (the rule is in the kernel)."""
        return self.kernel().active_surfaces(params.to_array())


def default_box(model: Model, params) -> tuple[np.ndarray, np.ndarray]:
    """The census box of a model that does not define its own, sized by its load L and clearances.

    Around the static equilibrium. A surface coordinate x_c with clearance c
    spans [-(c + 4.5 L), c + 7 L] and its rate [-5 L, 5 L] (the 6-state
    model's mesh box, which covers its double-sided impacts of b <= 0.5);
    any other component the equilibrium +- (5 L + |equilibrium|).
    """
    load = abs(float(getattr(params, model.load)))
    eq = np.asarray(model.static_equilibrium(params), dtype=float)
    half = 5.0 * load + np.abs(eq)
    lo, hi = eq - half, eq + half
    for s in model.surfaces:
        c = float(getattr(params, s.clearance))
        lo[s.component], hi[s.component] = -(c + 4.5 * load), c + 7.0 * load
        lo[s.rate], hi[s.rate] = -5.0 * load, 5.0 * load
    return lo, hi


def _inconsistency(m: Model) -> str:
    """What is wrong with the description ``m`` ("" when nothing is)."""
    n = len(m.state_names)
    if not m.name.isidentifier():
        return "the name must be a Python identifier (it is the module's name)"
    if n < 2 or len(set(m.state_names)) != n or not all(isinstance(s, str) and s for s in m.state_names):
        return f"state_names must be at least two different names, got {m.state_names!r}"
    if len(m.tangent_seed) != n or not all(map(math.isfinite, m.tangent_seed)) \
            or not any(m.tangent_seed):
        return (f"tangent_seed needs {n} finite numbers, not all zero (one per state), "
                f"got {len(m.tangent_seed)}: {m.tangent_seed!r}")
    missing = [a for a in _PARAMS_API if not hasattr(m.params_class, a)]
    if missing:
        return f"the parameter class {m.params_class.__name__} lacks {', '.join(missing)}"
    try:
        default = m.params_class()
        array = np.asarray(default.to_array())
    except Exception as exc:     # noqa: BLE001 - any failure is the description's
        return f"the parameter class {m.params_class.__name__}() fails with defaults: {exc}"
    fields = {f.name for f in dataclasses.fields(m.params_class) if f.init}
    if "omega" not in m.slots:
        return "slots must contain 'omega' (the forcing frequency)"
    if len(set(m.slots.values())) != len(m.slots):
        return f"two parameters share a slot: {m.slots!r}"
    for name, idx in m.slots.items():
        if name not in fields:
            return f"slot {name!r} is no field of {m.params_class.__name__}"
        if not isinstance(idx, int) or not 0 <= idx < len(array):
            return f"slot {name!r} = {idx!r} is outside the flat array of {len(array)} numbers"
        if array[idx] != float(getattr(default, name)):
            return (f"slot {name!r} = {idx} holds {float(array[idx])!r} in to_array(), not the default "
                    f"{getattr(default, name)!r}: the slots and to_array() disagree")
    if not m.surfaces:
        return "a model needs at least one switching surface"
    names = [s.name for s in m.surfaces]
    if len(set(names)) != len(names):
        return f"two surfaces share a name: {names!r}"
    for s in m.surfaces:
        if not (0 <= s.component < n and 0 <= s.rate < n) or s.component == s.rate:
            return (f"surface {s.name!r}: component {s.component} and rate {s.rate} must be two "
                    f"different indices of the {n} states")
        if s.clearance not in m.slots:
            return f"surface {s.name!r}: its clearance {s.clearance!r} is not in the slots"
    if not (isinstance(m.contact, int) and 0 <= m.contact < len(m.surfaces)):
        return f"contact = {m.contact!r} is not the index of one of the {len(m.surfaces)} surfaces"
    if m.load not in m.slots:
        return f"load {m.load!r} is not a parameter in the slots"
    bad = [p for p in m.exact_sensitivity if p not in m.slots]
    if bad:
        return f"exact_sensitivity names {', '.join(bad)}, not in the slots"
    missing = [f for f in _COMPILED_API if not hasattr(m.compiled, f)]
    if missing:
        return f"the compiled module lacks {', '.join(missing)}"
    unknown = sorted(set(m.descriptions) - fields)
    if unknown:
        return f"descriptions of {', '.join(unknown)}, which are no parameters"
    if m.section is not None and not (isinstance(m.section, int) and 0 <= m.section < n):
        return f"section = {m.section!r} is not one of the {n} state indices"
    if len(set(m.meshes)) != len(m.meshes) or len(m.meshes) > len(m.surfaces) \
            or not all(isinstance(s, str) and s for s in m.meshes):
        return (f"meshes must be at most {len(m.surfaces)} different names (one per mesh surface), "
                f"got {m.meshes!r}")
    eq = np.asarray(m.static_equilibrium(default), dtype=float)
    if eq.shape != (n,) or not np.all(np.isfinite(eq)):
        return f"static_equilibrium gives {eq.shape} values, expected {n} finite ones"
    if not math.isfinite(float(m.liouville_rate(default))):
        return "liouville_rate is not a finite number at the defaults"
    return ""


#: Models built from a description in this process (a train file), by name: `get` finds
#: them too, and so do worker processes forked from this one.
_BUILT: dict[str, Model] = {}


def register(model: Model) -> None:
    """Make a model built from a description known to `get` (the latest of a name wins)."""
    _BUILT[model.name] = model


def get(name: str, built_from: tuple | None = None) -> Model:
    """The model called ``name`` (one of `NAMES`, or one built and `register`-ed in this process).

    ``built_from``: a model built from a description, as its ``built_from`` says
    (``(module, description)``, picklable): where this process does not know
    ``name`` (a Dask worker, a spawned one), ``module.rebuild(description)``
    builds it again, and it must come out with the same name.
    """
    if name in _BUILT:
        return _BUILT[name]
    if built_from:
        module, description = built_from
        model = importlib.import_module(module).rebuild(description)
        if model.name != name:
            raise GeardynError(f"model {name!r}: its description builds {model.name!r} in this process "
                               "(another geardyn version, or the description changed)")
        return model
    if name not in NAMES:
        raise GeardynError(f"unknown model {name!r} (known: {', '.join(NAMES)})")
    return importlib.import_module(f"geardyn.models.{name}").MODEL


def registry() -> tuple[Model, ...]:
    """Every model of `NAMES`, in that order."""
    return tuple(get(name) for name in NAMES)


_BY_TYPE: dict[type, Model] = {}


def of(params) -> Model:
    """The model whose parameter class ``params`` is an instance of."""
    own = getattr(params, "model_of", None)   # a model built from a description (a train)
    if own is not None:
        return own()
    model = _BY_TYPE.get(type(params))
    if model is None:
        for name in NAMES:
            if isinstance(params, get(name).params_class):
                model = _BY_TYPE[type(params)] = get(name)
                break
        else:
            raise GeardynError(f"no model takes parameters of type {type(params).__name__}")
    return model
