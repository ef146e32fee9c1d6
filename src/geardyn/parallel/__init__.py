"""Parallel execution: local process pools and Dask distributed (nothing here knows of gears).

================ ============================================================
``executors``    local process pools (start method chosen, not defaulted), progress bars
``lines``        tasks as they finish, on a pool, Dask or in-process; clean stops on signals
``mainguard``    refuses spawned workers that would re-run a script without its __main__ guard
================ ============================================================
"""
