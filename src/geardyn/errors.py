"""Exceptions for user mistakes; the CLI turns these into one-line messages."""


class GeardynError(Exception):
    """A mistake in what the user asked for (bad parameter, range, file or option).

    The command line prints its message as one line, ``geardyn: error: ...``, and
    exits with status 2.
    """


class ParameterError(GeardynError, ValueError):
    """A model parameter outside its domain; the message names it and its value."""


class ConvergenceError(GeardynError, RuntimeError):
    """An interactive computation did not converge; the message says what to change."""


class StoreMismatch(GeardynError):
    """An existing store (``--resume``) was begun with other settings or another pair than the
    command's; a caller that owns the store (``geardyn report``'s work folder) may recompute it."""
