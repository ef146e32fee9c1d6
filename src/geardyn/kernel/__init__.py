"""The compiled kernel, written once (`template`) and compiled once per model.

`compiled(model)` executes ``template.py`` in a namespace that holds the
model's compiled description and returns that namespace: its
``integrate``, ``regions``, ``linear_field`` and ``active_surfaces`` are
the model's kernels. numba compiles them on first use and caches them (see
`geardyn.kernel._cache`), one cache entry per model; a generic model (its
compiled module has ``sizes`` and ``surface``: the trains) gets one kernel
for all its instances, whatever their size (``kernel_name``).
"""

from __future__ import annotations

import sys
import types
from pathlib import Path

import numpy as np

_TEMPLATE = Path(__file__).with_name("template.py")
_CODE = compile(_TEMPLATE.read_text(encoding="utf-8"), str(_TEMPLATE), "exec")
_INSTANCES: dict[str, types.ModuleType] = {}


def compiled(model) -> types.ModuleType:
    """The generic kernel compiled for ``model`` (a `geardyn.models.Model`)."""
    # models built from a description share the kernel of their size (kernel_name)
    name = f"{__name__}.{getattr(model, 'kernel_name', None) or model.name}"
    kernel = _INSTANCES.get(name)
    if kernel is None:
        kernel = types.ModuleType(name, f"The geardyn kernel compiled for model {model.name!r}.")
        kernel.__file__ = str(_TEMPLATE)
        generic = hasattr(model.compiled, "sizes")
        if generic:     # a model of every size reads its sizes and surfaces from p
            kernel.__dict__.update(GENERIC=True, sizes=model.compiled.sizes, surface=model.compiled.surface)
        else:
            kernel.__dict__.update(
                GENERIC=False, N=model.dimension, Q=len(model.surfaces),
                # int64 arrays, not tuples: an element of a constant tuple at a
                # constant index is a literal, and a literal argument compiles
                # the callee once more
                SURF_COMP=np.array([s.component for s in model.surfaces], dtype=np.int64),
                SURF_RATE=np.array([s.rate for s in model.surfaces], dtype=np.int64),
                SURF_SLOT=np.array([model.slot(s.clearance) for s in model.surfaces], dtype=np.int64))
        kernel.__dict__.update(
            CONTACT=model.contact, OMEGA=model.slot("omega"),
            field=model.compiled.field, add_source=model.compiled.add_source,
            contact_force=model.compiled.contact_force)
        sys.modules[name] = kernel
        exec(_CODE, kernel.__dict__)
        _INSTANCES[name] = kernel
    return kernel
