"""A train's map store seen through one of its meshes (docs/trains.md, "Maps of a train").

A train's store keeps every mesh's metrics along its ``mesh`` dimension
(``mesh_label``, ``mesh_impact``, ``mesh_dc1``, ... of `geardyn.store.schema`) beside the
stage-1 variables every map has. `mesh_view` gives the store as if the chosen
mesh were the contact: its label, impact, DC1, DC2, DLC (its K_v) and extrema
in place of stage 1's, and in a census map its worst cases and each
attractor's impact, DC1, DC2 and K_v (``mesh_worst_*``, ``mesh_att_*``) in
place of the census's stage-1 ones (the number of attractors and their basins
are the train's), so that the map figures and the explorer draw it
unchanged. `choose_mesh` turns a ``--mesh`` value (a name, or 1..M) into the
mesh's name, refusing anything else naming the store's meshes.
"""

from __future__ import annotations

from geardyn.errors import GeardynError

#: The per-mesh variable shown in place of each map variable.
VIEW = {"label": "mesh_label", "impact": "mesh_impact", "dc1": "mesh_dc1", "dc2": "mesh_dc2",
        "dlc": "mesh_dlc", "contact_min": "mesh_min", "contact_max": "mesh_max",
        # a census map's (map --census K): the worst case over the attractors, and each attractor's
        "worst_impact": "mesh_worst_impact", "worst_dc1": "mesh_worst_dc1", "worst_dlc": "mesh_worst_dlc",
        "att_impact": "mesh_att_impact", "att_dc1": "mesh_att_dc1", "att_dc2": "mesh_att_dc2",
        "att_dlc": "mesh_att_dlc",
        # the same numbers under the names a --gear census store gives them: a mesh's DLC is its
        # K_v, and its peak force is in newtons (the explorer's attractor table reads these)
        "att_kv": "mesh_att_dlc", "att_peak_force": "mesh_att_peak_force"}


def meshes(ds) -> tuple[str, ...]:
    """The names of a train store's meshes (empty for a store without a mesh dimension)."""
    return tuple(str(m) for m in ds["mesh"].values) if "mesh" in ds.dims else ()


def choose_mesh(ds, mesh: str) -> str:
    """The name of the mesh ``mesh`` (its name, or its number 1..M in the train file's order)."""
    names = meshes(ds)
    if not names:
        raise GeardynError(f"--mesh {mesh}: the store has no meshes (a train's map store has; this is a "
                           f"map of model {ds.attrs.get('model', 'gear6')!r})")
    if mesh in names:
        return mesh
    if mesh.isdigit() and 1 <= int(mesh) <= len(names):
        return names[int(mesh) - 1]
    raise GeardynError(f"--mesh {mesh}: expected one of {', '.join(names)} or 1..{len(names)}")


def mesh_view(ds, mesh: str):
    """``ds`` with mesh ``mesh``'s metrics as its label, impact, dc1, dc2, dlc, contact_min and
    contact_max, and its census variables as worst_* and att_* (`VIEW`; ``rms``, of stage 1 only,
    left out); ``attrs["mesh"]`` names the mesh."""
    name = choose_mesh(ds, mesh)
    view = ds.drop_vars([v for v in ("rms", "contact_mean") if v in ds])
    for var, per_mesh in VIEW.items():
        if per_mesh in ds:
            attrs = dict(ds[per_mesh].attrs)
            attrs["long_name"] = f"{attrs.get('long_name', per_mesh)} ({name})"
            view[var] = ds[per_mesh].sel(mesh=name, drop=True).assign_attrs(attrs)
    view.attrs = {**ds.attrs, "mesh": name}
    return view
