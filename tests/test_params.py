import dataclasses
import math

import numpy as np
import pytest

from geardyn import models
from geardyn.errors import ParameterError
from geardyn.models.params import GearParams


def test_defaults_are_model_md_section_2():
    p = GearParams()
    assert (p.z11, p.z22, p.z13, p.z23, p.z33) == (0.02, 0.02, 0.0125, 0.0125, 0.05)
    assert (p.k11, p.k22, p.k13, p.k23) == (1.25, 1.25, 0.25, 0.25)
    assert (p.fm, p.fb1, p.fb2, p.b1, p.b2) == (0.2, 0.1, 0.1, 0.0, 0.0)
    assert p.alpha == (0.2,) and p.phi == (0.0,)
    assert p.fah == (0.05,) and p.psi == (math.pi,)
    assert p.trace == pytest.approx(-0.23, abs=1e-15)
    assert p.period == pytest.approx(2 * math.pi / 1.5275)


@pytest.mark.parametrize("name,value,fragment", [
    ("b", -0.1, "b must be >= 0, got -0.1"),
    ("b1", -1e-3, "b1 must be >= 0"),
    ("z33", -0.05, "z33 must be >= 0"),
    ("omega", 0.0, "omega must be > 0, got 0.0"),
    ("omega", -1.0, "omega must be > 0"),
    ("fm", math.nan, "fm must be finite, got nan"),
    ("k11", math.inf, "k11 must be finite, got inf"),
    ("alpha", (1.2,), "alpha: sum of |alpha_j| must be < 1"),
    ("fah", (0.05, 0.01), "fah and psi need one entry per harmonic"),
    ("omega", "fast", "omega must be a number, got 'fast'"),
    ("psi", (math.nan,), "psi must be finite"),
])
def test_bad_values_are_refused_with_name_and_value(name, value, fragment):
    with pytest.raises(ParameterError) as exc:
        GearParams().replace(**{name: value})
    assert fragment in str(exc.value)
    assert "\n" not in str(exc.value)


def test_harmonics_and_flat_array():
    p = GearParams(alpha=(0.2, 0.05), phi=(0.0, 0.3), fah="0.05,0.01", psi=[math.pi, 0.0])
    assert p.fah == (0.05, 0.01)
    a = p.to_array()
    assert a[16] == 2
    np.testing.assert_allclose(a[17:21], [0.2, 0.0, 0.05 * np.cos(0.3), 0.05 * np.sin(0.3)])
    assert a[21] == 2
    np.testing.assert_allclose(a[22:26], [-0.05, 0.05 * np.sin(math.pi), 0.01, 0.0])
    assert not a.flags.writeable


def test_frozen_and_hashable():
    p = GearParams()
    with pytest.raises(AttributeError):
        p.b = 0.2
    assert p == GearParams() and hash(p) == hash(GearParams())


def test_toml(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("b = 0.2\nomega = 1.4\nalpha = [0.1, 0.02]\nphi = [0.0, 0.0]\n")
    p = GearParams.from_toml(f)
    assert (p.b, p.omega, p.alpha) == (0.2, 1.4, (0.1, 0.02))
    f.write_text("[params]\nbacklash = 0.2\n")
    with pytest.raises(ParameterError, match="unknown parameter 'backlash'"):
        GearParams.from_toml(f)
    f.write_text("b = [oops\n")
    with pytest.raises(ParameterError, match="not valid TOML"):
        GearParams.from_toml(f)
    with pytest.raises(ParameterError, match="no such file"):
        GearParams.from_toml(tmp_path / "missing.toml")


@pytest.mark.parametrize("text,fragment", [
    ("b = 0.2\n[params]\nomega = 1.4\n", "'b' outside the [params] table would not be read"),
    ("[params]\nomega = 1.4\n[gear]\nteeth = 23\n", "'gear' outside the [params] table"),
    ("omega = 1.4\n[gear]\nteeth = 23\n", "table 'gear' is not read"),
    ("[params]\nomega = 1.4\n[params.extra]\nb = 0.1\n", "table 'extra' is not read"),
    ("params = 3\n", "'params' must be a table [params], got 3"),
    ("omgea = 1.4\n", "unknown parameter 'omgea'"),
])
def test_toml_keys_that_are_not_read_are_errors(tmp_path, text, fragment):
    f = tmp_path / "p.toml"
    f.write_text(text)
    with pytest.raises(ParameterError) as exc:
        GearParams.from_toml(f)
    assert fragment in str(exc.value) and str(f) in str(exc.value) and "\n" not in str(exc.value)


def test_toml_params_table_and_base(tmp_path):
    f = tmp_path / "p.toml"
    f.write_text("[params]\nfm = 0.3\nfah = [0.05, 0.01]\npsi = [3.0, 0.0]\n")
    p = GearParams.from_toml(f, base=GearParams(b=0.25))
    assert (p.fm, p.fah, p.psi, p.b) == (0.3, (0.05, 0.01), (3.0, 0.0), 0.25)
    with pytest.raises(ParameterError, match="cannot read it"):
        GearParams.from_toml(tmp_path)                   # a directory


def test_every_parameter_is_described_in_words():
    from geardyn.models.params import DESCRIPTIONS
    fields = [f.name for f in dataclasses.fields(GearParams) if f.name != "_array"]
    assert list(DESCRIPTIONS) == fields and all(len(v.split()) >= 3 for v in DESCRIPTIONS.values())


def test_numerics_import_without_presentation_libraries():
    # STYLE.md: the numerics (and the map engine) import without matplotlib,
    # xarray or dask; those load only when a figure or a store is made.
    import subprocess
    import sys
    code = ("import sys, geardyn, geardyn.analyses.diagram, geardyn.analyses.sweep, geardyn.batch.maps,"
            " geardyn.numerics.continuation;"
            "bad = [m for m in ('matplotlib', 'xarray', 'dask', 'distributed', 'zarr') if m in sys.modules];"
            "print(bad); sys.exit(1 if bad else 0)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


@pytest.mark.parametrize("model", [m.name for m in models.registry()])
def test_with_scalars_is_replace(model):
    """A map line's fast parameter sets equal `replace`'s, field for field and array bit for bit,
    and refuse what `replace` refuses, with the same message."""
    base = models.get(model).params_class()
    make = getattr(base, "with_scalars", base.replace)
    for changes in ({"omega": 1.3}, {"omega": 1, "b": 0.25} if hasattr(base, "b") else {"omega": 2}):
        fast, slow = make(**changes), base.replace(**changes)
        assert fast == slow and type(fast) is type(slow)
        assert np.array_equal(fast.to_array(), slow.to_array()) and not fast.to_array().flags.writeable
        assert all(type(getattr(fast, f.name)) is type(getattr(slow, f.name))
                   for f in dataclasses.fields(slow))
    for bad in ({"omega": 0.0}, {"omega": math.nan}, {"omega": "fast"}, {"omega": True}):
        with pytest.raises(ParameterError) as slow_exc:
            base.replace(**bad)
        with pytest.raises(ParameterError) as fast_exc:
            make(**bad)
        assert str(fast_exc.value) == str(slow_exc.value)
    if hasattr(base, "b"):
        with pytest.raises(ParameterError, match="b must be >= 0, got -0.1"):
            make(b=-0.1)
