"""What crosses the compiled-kernel boundary, whatever the model: settings, outputs, statistics.

The statistics vector of a trajectory (``stats``): times in the regions of
the model's contact surface, integrals of its coordinate, extrema of the
contact force, and the extrema of every switching coordinate.
"""

from collections import namedtuple

ST_TIME = 0          # total time integrated
ST_BACK = 1          # time in region -1 of the contact surface (back-side contact)
ST_APART = 2         # time in region 0 (teeth apart)
ST_DRIVE = 3         # time in region +1 (drive-side contact)
ST_INT = 4           # integral of the contact coordinate dt
ST_INT_SQ = 5        # integral of its square dt
ST_FORCE_MAX = 6     # max |contact force|
ST_FORCE_MIN = 7     # min |contact force| while in contact
ST_EXTREMA = 8       # min, max of switching coordinate q at ST_EXTREMA + 2q, + 2q + 1


def stats_size(surfaces: int) -> int:
    return ST_EXTREMA + 2 * surfaces


def merge_stats(a, b):
    """The statistics of two consecutive pieces of a trajectory, from those of each."""
    out = a + b                                   # times and integrals add up
    for slots, pick in ((slice(ST_FORCE_MAX, ST_FORCE_MAX + 1), max),
                        (slice(ST_FORCE_MIN, ST_FORCE_MIN + 1), min),
                        (slice(ST_EXTREMA, None, 2), min), (slice(ST_EXTREMA + 1, None, 2), max)):
        out[slots] = [pick(u, v) for u, v in zip(a[slots], b[slots])]
    return out


def extremum_slot(q: int, which: str) -> int:
    """Slot of the "min" or "max" of switching coordinate q."""
    return ST_EXTREMA + 2 * q + (which == "max")


# Kernel status codes (their meaning for the user: geardyn.status).
OK = 0
MAX_STEPS = 1
STEP_TOO_SMALL = 2
NOT_FINITE = 3

#: Integration settings (crossing the boundary as one float64 array, in this
#: order). dpar >= 0: the last variational column is the sensitivity to p[dpar]; dpar_before
#: >= 0 too: the column before it is the sensitivity to p[dpar_before] (two in one flow).
#: watch >= 0: a slot of the statistics (an extremum, ST_EXTREMA + ...) whose derivative along
#: every variational column is wanted (`Outputs.stat_row`).
Settings = namedtuple("Settings", "rtol atol h_max max_steps err_all want_stats dpar dpar_before watch")
#: The arrays the kernel writes (see `geardyn.numerics.integrate` for their shapes).
Outputs = namedtuple("Outputs", "strobe V_end growth stats y_out ev_t ev_info ev_x stat_row")

# Shooting outcomes (`geardyn.kernel.template.shoot`; their Status: geardyn.numerics.shooting).
SH_OK = 0                # converged
SH_NOT_CONVERGED = 1     # no convergence in max_iter steps
SH_LINE_SEARCH = 2       # no halving of the step lowered the residual
SH_FAILED = 3            # a step that is not a number (a singular Jacobian)
SH_START = 4             # P^n cannot be evaluated at the guess (the flow's status says why)
