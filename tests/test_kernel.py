"""Pieces of the compiled kernel: the forcing phase by angle addition, the cache locator."""

import math
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from numba.core import caching
from numba.core.errors import NumbaWarning

from geardyn.kernel import _cache
from geardyn.kernel.dop853 import error_norm, phase, shifted_phase


def test_series_of_cos_and_sin_is_libm_to_two_ulp():
    """At a = 0 shifted_phase is the series of cos x, sin x alone (|x| <= 1)."""
    x = np.linspace(-1.0, 1.0, 20001)
    got = np.array([shifted_phase(1.0, 0.0, v) for v in x])
    assert np.max(np.abs(got[:, 0] - np.cos(x))) <= 2.3e-16
    assert np.max(np.abs(got[:, 1] - np.sin(x))) <= 2.3e-16


def test_shifted_phase_is_libm_to_a_few_ulp():
    """cos/sin(a + x) from cos a, sin a by the series of x (|x| <= 1) or libm beyond."""
    rng = np.random.default_rng(7)
    worst = 0.0
    for a, x in zip(rng.uniform(-7.0, 7.0, 4000), np.concatenate(
            [rng.uniform(-1.0, 1.0, 3000), rng.uniform(-6.0, 6.0, 1000)])):
        c, s = shifted_phase(*phase(a), x)
        worst = max(worst, abs(c - math.cos(a + x)), abs(s - math.sin(a + x)))
    # a + x itself is rounded (up to 7 + 6 -> 1e-15 absolute): compare at that level
    assert worst < 4e-15


def test_error_norm_skips_only_zero_weights():
    """The norm over the 8 weighted stages equals scipy's formula over all 13."""
    from scipy.integrate._ivp import dop853_coefficients as dop
    rng = np.random.default_rng(3)
    K = rng.normal(size=(16, 12))
    y, ynew = rng.normal(size=12), rng.normal(size=12)
    h, rtol, atol = 0.2, 1e-9, 1e-10
    sc = atol + rtol * np.maximum(abs(y), abs(ynew))
    e5 = np.sum((dop.E5 @ K[:13] / sc) ** 2)
    e3 = np.sum((dop.E3 @ K[:13] / sc) ** 2)
    ref = h * e5 / math.sqrt((e5 + 0.01 * e3) * 12)
    assert error_norm(K, h, y, ynew, 12, rtol, atol) == pytest.approx(ref, rel=1e-13)


def test_locator_supports_numbas_not_cachable_warning():
    """numba warns about an uncachable kernel at the locator's _py_file (it was missing)."""
    if _cache.CACHE_DIR is None:
        pytest.skip("no cache directory: the locator is not installed")
    impl = caching.CompileResultCacheImpl(error_norm.py_func)
    assert isinstance(impl._locator, _cache._Locator)
    uncachable = SimpleNamespace(lifted=(), library=SimpleNamespace(has_dynamic_globals=True),
                                 fndesc=SimpleNamespace(qualname="error_norm"))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert impl.check_cachable(uncachable) is False
    assert any(issubclass(w.category, NumbaWarning) and "Cannot cache" in str(w.message)
               for w in caught)


def test_the_kernels_tables_are_scipys_read_without_scipy_integrate(monkeypatch):
    """The tableau read from scipy's file is the imported module's, array for array; the kernel
    loads without importing scipy.integrate (a second of imports); where scipy's file is not
    found, the ordinary import gives the same tables."""
    import subprocess
    import sys

    from scipy.integrate._ivp import dop853_coefficients as dop

    from geardyn.kernel import dop853

    names = ("N_STAGES", "A", "B", "C", "E3", "E5", "D", "INTERPOLATOR_POWER")
    read = dop853.scipy_tables()
    assert read is not dop and all(np.array_equal(getattr(read, n), getattr(dop, n)) for n in names)
    monkeypatch.setattr(dop853.importlib.util, "find_spec", lambda name: None)
    assert dop853.scipy_tables() is dop
    code = ("import sys; from geardyn import models; models.get('gear6').kernel();"
            "sys.exit('scipy.integrate' in sys.modules)")
    assert subprocess.run([sys.executable, "-c", code], timeout=600).returncode == 0
