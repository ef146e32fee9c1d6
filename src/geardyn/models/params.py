"""Model parameters: the shared base of every model's parameter class, and the 6-state model's.

`ModelParams` is what the parameter classes of ``gear6``, ``sdof`` and ``shaft``
share: the checks of `check_fields`, the flat float64 array the compiled kernels
read (the scalars at their slots, then the harmonic block of
`geardyn.models._excitation`), ``period``, ``replace``, ``as_dict`` and the
construction from a mapping or a TOML file. `GearParams` (docs/model.md
section 2) is frozen and checks itself; change it with `dataclasses.replace`
or `GearParams.replace` (layout of its array in `geardyn.models._gear6_layout`).
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import ClassVar

import numpy as np

from geardyn.models import _gear6_layout as L
from geardyn.errors import ParameterError

#: Fields that hold one value per harmonic (comma lists on the command line).
HARMONIC_FIELDS = ("alpha", "phi", "fah", "psi")

#: What each parameter is, in words (``--help`` and the TOML example use these).
DESCRIPTIONS = {
    "z11": "damping ratio of the pinion bearing",
    "z22": "damping ratio of the gear bearing",
    "z13": "mesh damping ratio seen by the pinion bearing",
    "z23": "mesh damping ratio seen by the gear bearing",
    "z33": "mesh damping ratio",
    "k11": "stiffness ratio of the pinion bearing",
    "k22": "stiffness ratio of the gear bearing",
    "k13": "mesh stiffness ratio seen by the pinion bearing",
    "k23": "mesh stiffness ratio seen by the gear bearing",
    "fm": "mean external load on the mesh",
    "fb1": "preload of the pinion bearing",
    "fb2": "preload of the gear bearing",
    "b1": "clearance of the pinion bearing, half the gap",
    "b2": "clearance of the gear bearing, half the gap",
    "b": "mesh backlash b3, half the gap",
    "omega": "mesh frequency ratio Omega = mesh frequency / natural frequency",
    "alpha": "amplitudes of the mesh stiffness harmonics, k = 1 + sum alpha_j cos(j Omega tau + phi_j)",
    "phi": "phases of the mesh stiffness harmonics in rad",
    "fah": "amplitudes of the static transmission error harmonics e_j",
    "psi": "phases of the transmission error harmonics in rad; pi puts the largest error where the stiffness is lowest",
}

#: Plain scalar fields that must be >= 0 (damping, stiffness, clearances).
_NON_NEGATIVE = ("z11", "z22", "z13", "z23", "z33", "k11", "k22", "k13", "k23", "b1", "b2", "b")


@dataclass(frozen=True, slots=True)
class ModelParams:
    """The shared base of the models' parameter dataclasses (frozen, self-checking).

    A subclass is a ``@dataclass(frozen=True, slots=True)`` of the model's fields
    (the scalars, then ``alpha``, ``phi``, ``fah``, ``psi``) and says three things
    as class attributes: ``SLOTS`` (scalar name -> index in the flat array, the
    indices 0 .. n-1), ``NON_NEGATIVE`` (the fields that must be >= 0) and
    ``trace``; it adds its own checks in ``_check``. Everything else is here.
    """

    SLOTS: ClassVar[dict] = {}
    NON_NEGATIVE: ClassVar[tuple] = ()
    _array: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        check_fields(self, self.NON_NEGATIVE)
        self._check()
        object.__setattr__(self, "_array", self._pack())

    def _check(self) -> None:
        """The model's own checks beyond `check_fields` (none here)."""

    @property
    def period(self) -> float:
        """Forcing period T = 2 pi / Omega."""
        return 2.0 * math.pi / self.omega

    def replace(self, **changes):
        """A copy with ``changes`` applied (and checked)."""
        return dataclasses.replace(self, **changes)

    def with_scalars(self, **changes):
        """`replace` for scalar fields, checking only what changed (a map line's 201 parameter sets).

        The same object `replace` makes, field for field and array bit for bit,
        in a tenth of the time: the other fields were checked when ``self`` was
        made, and the array is ``self``'s with the changed slots set. A change
        that is not a plain scalar, or a class that packs or checks its own
        way, goes through `replace`.
        """
        cls = type(self)
        if (cls._pack is not ModelParams._pack or cls.__post_init__ is not ModelParams.__post_init__
                or not all(name in self.SLOTS for name in changes)):
            return self.replace(**changes)
        new = object.__new__(cls)
        for name in self._field_names():
            object.__setattr__(new, name, getattr(self, name))
        for name, value in changes.items():
            value = _as_float(name, value)
            if name in self.NON_NEGATIVE and value < 0:
                raise ParameterError(f"{name} must be >= 0, got {value!r}")
            object.__setattr__(new, name, value)
        if new.omega <= 0:
            raise ParameterError(f"omega must be > 0, got {new.omega!r}")
        new._check()
        array = self._array.copy()
        for name in changes:
            array[self.SLOTS[name]] = getattr(new, name)
        array.setflags(write=False)
        object.__setattr__(new, "_array", array)
        return new

    @classmethod
    def _field_names(cls) -> tuple[str, ...]:
        names = cls.__dict__.get("_FIELD_NAMES")
        if names is None:
            names = tuple(f.name for f in dataclasses.fields(cls) if f.name != "_array")
            cls._FIELD_NAMES = names
        return names

    def as_dict(self) -> dict:
        """Every parameter by name; harmonic fields as lists."""
        out = {}
        for f in dataclasses.fields(self):
            if f.name != "_array":
                v = getattr(self, f.name)
                out[f.name] = list(v) if isinstance(v, tuple) else v
        return out

    def to_array(self) -> np.ndarray:
        """The flat float64 array the kernels read (read-only)."""
        return self._array

    def _pack(self) -> np.ndarray:
        # here, not at the top: the excitation module is numba code, and the command line
        # takes these parameters' names and help without loading numba
        from geardyn.models._excitation import pack as pack_harmonics

        p = np.zeros(len(self.SLOTS))
        for name, idx in self.SLOTS.items():
            p[idx] = getattr(self, name)
        p = np.concatenate([p, pack_harmonics(self.alpha, self.phi, self.fah, self.psi)])
        p.setflags(write=False)
        return p

    # -- construction from files ---------------------------------------------
    @classmethod
    def from_mapping(cls, values: dict, base=None):
        """Parameters from a name -> value mapping; unknown names are refused."""
        known = {f.name for f in dataclasses.fields(cls) if f.name != "_array"}
        for key in values:
            if key not in known:
                raise ParameterError(f"unknown parameter {key!r} (known: {', '.join(sorted(known))})")
        return dataclasses.replace(base or cls(), **values)

    @classmethod
    def from_toml(cls, path: str | Path, base=None):
        """Parameters from a TOML file of ``name = value`` lines, or of a ``[params]`` table.

        Every key is read or refused: an unknown name, a table other than
        ``[params]``, or a key beside the ``[params]`` table is an error that
        names it (a misspelt key would otherwise leave its default in force).
        """
        where = f"--params {str(path)!r}"
        data = read_toml(path, "--params")
        if "params" in data:
            others = [k for k in data if k != "params"]
            if not isinstance(data["params"], dict):
                raise ParameterError(f"{where}: 'params' must be a table [params], "
                                     f"got {data['params']!r}")
            if others:
                raise ParameterError(f"{where}: {_names(others)} outside the [params] table "
                                     "would not be read; move them into it")
            data = data["params"]
        tables = [k for k, v in data.items() if isinstance(v, dict)]
        if tables:
            raise ParameterError(f"{where}: table {_names(tables)} is not read (parameters are "
                                 "name = value lines, optionally in one [params] table)")
        try:
            return cls.from_mapping(data, base)
        except ParameterError as exc:
            raise ParameterError(f"{where}: {exc}") from None


@dataclass(frozen=True, slots=True)
class GearParams(ModelParams):
    """Dimensionless parameters of the 6-state gear model; the defaults are those of docs/model.md section 2.

    A frozen dataclass that checks itself: every value must be finite, the damping
    ratios, stiffness ratios and clearances >= 0, ``omega`` > 0, each harmonic needs
    its phase, and sum ``abs(alpha_j)`` < 1 keeps the mesh stiffness positive. The
    default point (b = 0.1, Omega = 1.5275) is the validation point of docs/model.md
    section 5.

    Parameters
    ----------
    z11, z22 : float
        Damping ratios of the pinion and gear bearings.
    z13, z23 : float
        Mesh damping ratios seen by the pinion and gear bearings.
    z33 : float
        Mesh damping ratio.
    k11, k22 : float
        Stiffness ratios of the pinion and gear bearings.
    k13, k23 : float
        Mesh stiffness ratios seen by the pinion and gear bearings.
    fm : float
        Mean external load on the mesh.
    fb1, fb2 : float
        Preloads of the pinion and gear bearings.
    b1, b2 : float
        Clearances of the pinion and gear bearings (half gaps; 0: linear bearings).
    b : float
        Mesh backlash b3, half the gap.
    omega : float
        Mesh frequency ratio Omega = mesh frequency / natural frequency.
    alpha, phi : tuple of float
        Amplitudes and phases (rad) of the mesh-stiffness harmonics,
        k(tau) = 1 + sum_j alpha_j cos(j Omega tau + phi_j); entry j-1 is harmonic j.
    fah, psi : tuple of float
        Amplitudes and phases of the static transmission error harmonics,
        e(tau) = sum_j fah_j cos(j Omega tau + psi_j).

    Raises
    ------
    ParameterError
        A value outside its domain; the message names it and its value.

    See Also
    --------
    SdofParams : the single-degree-of-freedom model's parameters.
    GearPair : a pair in SI units, whose ``params`` gives these.

    Examples
    --------
    >>> from geardyn import GearParams
    >>> p = GearParams(b=0.2)
    >>> q = p.replace(omega=1.4)           # a checked copy
    >>> q.b, q.omega, round(q.period, 4)
    (0.2, 1.4, 4.488)
    >>> GearParams(b=-0.1)
    Traceback (most recent call last):
        ...
    geardyn.errors.ParameterError: b must be >= 0, got -0.1
    """

    z11: float = 0.02
    z22: float = 0.02
    z13: float = 0.0125
    z23: float = 0.0125
    z33: float = 0.05
    k11: float = 1.25
    k22: float = 1.25
    k13: float = 0.25
    k23: float = 0.25
    fm: float = 0.20
    fb1: float = 0.10
    fb2: float = 0.10
    b1: float = 0.0
    b2: float = 0.0
    b: float = 0.1
    omega: float = 1.5275
    alpha: tuple[float, ...] = (0.20,)
    phi: tuple[float, ...] = (0.0,)
    fah: tuple[float, ...] = (0.05,)
    psi: tuple[float, ...] = (math.pi,)
    SLOTS: ClassVar[dict] = L.SCALARS
    NON_NEGATIVE: ClassVar[tuple] = _NON_NEGATIVE

    @property
    def trace(self) -> float:
        """Trace of the Jacobian, the same in every region (docs/model.md section 3)."""
        return -2.0 * (self.z11 + self.z22 + self.z33 + self.z13 + self.z23)


def _names(keys) -> str:
    return ", ".join(repr(k) for k in keys)


def check_fields(params, non_negative) -> None:
    """Coerce and check the fields of a parameter dataclass in place (shared by every model).

    Numbers become floats, harmonic fields tuples of floats, all finite;
    ``non_negative`` fields must be >= 0, omega > 0, each harmonic needs its
    phase, and sum |alpha_j| < 1 keeps the mesh stiffness positive.
    """
    for f in dataclasses.fields(params):
        if f.name == "_array":
            continue
        value = getattr(params, f.name)
        if f.name in HARMONIC_FIELDS:
            value = _as_tuple(f.name, value)
            for v in value:
                _check_finite(f.name, v)
        else:
            value = _as_float(f.name, value)
        object.__setattr__(params, f.name, value)
    for name in non_negative:
        if getattr(params, name) < 0:
            raise ParameterError(f"{name} must be >= 0, got {getattr(params, name)!r}")
    if params.omega <= 0:
        raise ParameterError(f"omega must be > 0, got {params.omega!r}")
    for amp, phase in (("alpha", "phi"), ("fah", "psi")):
        if len(getattr(params, amp)) != len(getattr(params, phase)):
            raise ParameterError(
                f"{amp} and {phase} need one entry per harmonic, got "
                f"{amp}={getattr(params, amp)!r}, {phase}={getattr(params, phase)!r}")
    if sum(abs(a) for a in params.alpha) >= 1:
        raise ParameterError(
            f"alpha: sum of |alpha_j| must be < 1 so the mesh stiffness stays positive, "
            f"got alpha={params.alpha!r}")


def read_toml(path: str | Path, option: str) -> dict:
    """The TOML file given with ``option``, as a mapping.

    A missing, unreadable or malformed file is a `ParameterError` that names the
    option and the file.
    """
    path = Path(path)
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise ParameterError(f"{option}: no such file {str(path)!r}") from None
    except OSError as exc:   # a directory, no permission
        raise ParameterError(f"{option} {str(path)!r}: cannot read it ({exc.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ParameterError(f"{option} {str(path)!r} is not valid TOML ({exc})") from None


def _as_float(name: str, value) -> float:
    if isinstance(value, bool):
        raise ParameterError(f"{name} must be a number, got {value!r}")
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ParameterError(f"{name} must be a number, got {value!r}") from None
    _check_finite(name, v)
    return v


def _as_tuple(name: str, value) -> tuple[float, ...]:
    if isinstance(value, (int, float, np.floating)) and not isinstance(value, bool):
        value = (value,)
    elif isinstance(value, str):
        value = [v for v in value.split(",") if v.strip()]
    try:
        items = tuple(value)
    except TypeError:
        raise ParameterError(f"{name} must be a number or a list of numbers, got {value!r}") from None
    return tuple(_as_float(name, v) for v in items)


def _check_finite(name: str, v: float) -> None:
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be finite, got {v!r}")
