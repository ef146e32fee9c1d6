"""Numerics: the methods that turn a model into orbits, and its linear modes (no I/O, no plotting).

================ ============================================================
``integrate``    `flow`: periods of the model, monodromy, crossings, statistics
``newton``       the one damped Newton solver (shooting, continuation, curves)
``shooting``     Poincare-Newton shooting for period-n orbits (`shoot`)
``floquet``      multipliers, stability, critical kind
``continuation`` pseudo-arclength continuation of period-n orbits
``metrics``      impact state, DC1, DC2, DLC, RMS from located crossings
``modes``        undamped natural modes in contact, from the linear field
================ ============================================================
"""
