"""Layout of the flat arrays that cross the compiled-kernel boundary.

Shared by `params` (which packs) and `_kernels` (which reads), so the two
cannot drift apart.
"""

#: Index of each scalar parameter in the flat parameter array.
SCALARS = {
    "z11": 0, "z22": 1, "z13": 2, "z23": 3, "z33": 4,
    "k11": 5, "k22": 6, "k13": 7, "k23": 8,
    "fm": 9, "fb1": 10, "fb2": 11,
    "b1": 12, "b2": 13, "b": 14, "omega": 15,
}
#: Start of the harmonic block: n_k, (alpha_j cos phi_j, alpha_j sin phi_j) * n_k,
#: n_e, (e_j cos psi_j, e_j sin psi_j) * n_e.
HARMONICS = 16

# Entries of the statistics vector accumulated along a trajectory.
ST_TIME = 0          # total time integrated
ST_BACK = 1          # time with x5 < -b (back-side contact)
ST_APART = 2         # time with |x5| < b (teeth apart)
ST_DRIVE = 3         # time with x5 > b (drive-side contact)
ST_INT_X5 = 4        # integral of x5 dt
ST_INT_X5SQ = 5      # integral of x5^2 dt
ST_X5_MIN = 6
ST_X5_MAX = 7
ST_FORCE_MAX = 8     # max |k(tau) f(x5, b)|
ST_FORCE_MIN = 9     # min |k(tau) f(x5, b)| while in contact
ST_X1_MIN = 10
ST_X1_MAX = 11
ST_X3_MIN = 12
ST_X3_MAX = 13
ST_N = 14
#: Running minima (the maxima are the next entry).
ST_MINIMA = (ST_X5_MIN, ST_FORCE_MIN, ST_X1_MIN, ST_X3_MIN)
ST_MAXIMA = (ST_X5_MAX, ST_X1_MAX, ST_X3_MAX)

# Kernel status codes.
OK = 0
MAX_STEPS = 1
STEP_TOO_SMALL = 2
NOT_FINITE = 3
STATUS_MESSAGES = {
    OK: "ok",
    MAX_STEPS: "the maximum number of integration steps was reached; raise max_steps",
    STEP_TOO_SMALL: "the step size fell below the floating-point limit; loosen rtol/atol",
    NOT_FINITE: "the state became NaN or infinite; check the parameters",
}
