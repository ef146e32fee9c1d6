import math
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from geardyn.models.params import GearParams

# docs/model.md section 5: the period-1 orbit at b = 0.1, Omega = 1.5275.
VALIDATION_STATE = np.array([-0.07315399, -0.06968287, 0.07315399, 0.06968287,
                             0.49336368, -0.26802584])
VALIDATION_MULTIPLIERS = np.array([-1.00150, -0.10498 + 0.91502j, -0.10498 - 0.91502j,
                                   -0.82072, 0.52598 + 0.52933j, 0.52598 - 0.52933j])


@pytest.fixture
def params():
    return GearParams()


def model_matrices(p: GearParams):
    """A, c and the error-excitation direction d of docs/model.md's equations with b = 0, alpha = 0.

    Written out from the printed equations, independently of the kernel.
    """
    A = np.zeros((6, 6))
    A[0, 1] = A[2, 3] = A[4, 5] = 1.0
    r2 = np.array([-p.k11, -2 * p.z11, 0, 0, -p.k13, -2 * p.z13])
    r4 = np.array([0, 0, -p.k22, -2 * p.z22, p.k23, 2 * p.z23])
    A[1], A[3] = r2, r4
    A[5] = r2 - r4 - np.array([0, 0, 0, 0, 1.0, 2 * p.z33])
    c = np.array([0, -p.fb1, 0, p.fb2, 0, p.fm - p.fb1 - p.fb2])
    d = np.array([0, 0, 0, 0, 0, 1.0])
    return A, c, d


def impact_oscillator_crossings(b: float, A: float, period: float) -> list[float]:
    """Crossing times of x'' = -f(x, b) from x = b + A at rest, solved by hand, up to ``period``.

    x - b = A cos t in contact; free flight at speed A across the gap 2b; a
    half oscillation of duration pi in back contact; flight back; ...
    """
    flight = 2 * b / A
    times = [math.pi / 2]
    while times[-1] < period:
        times.append(times[-1] + (flight if len(times) % 2 else math.pi))
    return times[:-1]


def assert_crossings_agree(located, crossings, omega_box, tol=1e-6):
    """Both ways, within tol: every bifurcation ``located`` by continuation on a line is a curve's
    crossing of that line, and every crossing inside the box is a located bifurcation; each a list
    of (kind, period, Omega)."""
    for kind, n, w in located:
        near = [abs(w - x) for k, m, x in crossings if k == kind and m == n]
        assert near and min(near) < tol, (kind, n, w, near)
    for kind, n, x in crossings:
        if omega_box[0] + tol < x < omega_box[1] - tol:
            near = [abs(w - x) for k, m, w in located if k == kind and m == n]
            assert near and min(near) < tol, (kind, n, x, near)


# -- headless Chromium (tests/test_explore_browser.py, test_verdict_report.py, test_trains_browser.py)

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync"]
INSTALL = ("the browser test needs Chromium and Playwright: apt-get install chromium chromium-driver "
           "(Debian/Ubuntu; or set GEARDYN_CHROMIUM to a Chromium binary) and pip install playwright")


def chromium_path() -> str | None:
    """Debian's Chromium (or GEARDYN_CHROMIUM), if there is one."""
    path = os.environ.get("GEARDYN_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    return path if path and Path(path).exists() else None


@pytest.fixture(scope="module")
def browser():
    """Headless Chromium driven by Playwright, one per test module; on CI (CI=true) a missing
    browser fails the test, elsewhere it skips and says how to install one."""
    path = chromium_path()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        path = None
    if path is None:
        if os.environ.get("CI") == "true":
            pytest.fail(f"no browser on CI: {INSTALL}")
        pytest.skip(INSTALL)
    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=path, args=CHROMIUM_FLAGS)
        yield b
        b.close()
