"""Storage: labelled datasets on disk (xarray; Zarr and NetCDF with CF attributes).

================ ============================================================
``schema``       one schema of names, CF long names and units for every dataset
``mapstore``     the map store: create, resume, write a line, load, export to NetCDF
``results``      diagrams as xarray Datasets, NetCDF / CSV
``curves``       two-parameter curves as a Dataset, NetCDF / JSON
``basins``       basin portraits as a Dataset, NetCDF / Zarr
``outputs``      output paths checked before any work (writable, ours to replace)
``runup``        a run-up (DTE, mesh force, order spectrum) as CF NetCDF
``trains``       a train's map store seen through one mesh (``--mesh``)
================ ============================================================
"""
