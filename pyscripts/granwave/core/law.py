"""The gran/ep contact law from Python, evaluated by the same C++ header as the pair style.

Examples
--------
>>> from granwave.core.law import ContactLaw
>>> law = ContactLaw("pag", E=115e9, nu=0.3, sigma_y=550e6)
>>> rstar = 4.7625e-3 / 2
>>> round(law.force_y(rstar), 3)  # F_y of Eq. 3: "around 5 N" for brass (paper, Sect. 2.2.1)
5.002
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import ArrayLike, NDArray

from granwave.core.plugin import LAW_LIBRARY, library_path


class _Law(ctypes.Structure):
    _fields_ = [
        ("model", ctypes.c_int),
        ("pag_form", ctypes.c_int),
        ("pressure", ctypes.c_int),
        ("estar", ctypes.c_double),
        ("sigma_y", ctypes.c_double),
    ]


class _Branch(ctypes.Structure):
    _fields_ = [
        ("alpha_max", ctypes.c_double),
        ("f_max", ctypes.c_double),
        ("alpha_r", ctypes.c_double),
        ("n", ctypes.c_double),
    ]


_DP = ctypes.POINTER(ctypes.c_double)
_LP = ctypes.POINTER(_Law)


# gw_jam's callback as each stage ends: (stage, FIRE iterations)
JAM_STAGE_DONE = ctypes.CFUNCTYPE(None, ctypes.c_long, ctypes.c_long)


@cache
def library() -> ctypes.CDLL:
    """The granwave law library (``LAW_LIBRARY``), every C entry point's signature declared."""
    lib = ctypes.CDLL(library_path(LAW_LIBRARY))
    for name in ("gw_alpha_y", "gw_force_y"):
        getattr(lib, name).argtypes = [_LP, ctypes.c_double]
        getattr(lib, name).restype = ctypes.c_double
    lib.gw_area_switch.argtypes = [_LP]
    lib.gw_area_switch.restype = ctypes.c_double
    lib.gw_loading_force.argtypes = [_LP, ctypes.c_double, ctypes.c_int, _DP, _DP]
    lib.gw_branch_of.argtypes = [_LP, ctypes.c_double, ctypes.c_double, ctypes.POINTER(_Branch)]
    lib.gw_force_state.argtypes = [_LP, ctypes.c_double, ctypes.c_int, _DP, _DP, _DP, _DP]
    lib.gw_loading_work.argtypes = [_LP, ctypes.c_double, ctypes.c_double, ctypes.c_double]
    lib.gw_loading_work.restype = ctypes.c_double
    lib.gw_dissipation.argtypes = [_LP, ctypes.c_double, ctypes.c_int, _DP, _DP]
    lib.gw_branch_power.argtypes = [ctypes.c_int, _DP, ctypes.c_double, _DP]
    lib.gw_effective_modulus.argtypes = [ctypes.c_double] * 4
    lib.gw_effective_modulus.restype = ctypes.c_double
    lib.gw_min_pulse_steps.restype = ctypes.c_double
    # values rounded as a %.12g dump writes them (granwave.core.samples.round_like_dump)
    lib.gw_round_like_dump.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long,
                                       ctypes.c_int]
    lib.gw_round_like_dump.restype = ctypes.c_int
    # the numbers of a text dump's rows (granwave.core.dumps)
    lib.gw_parse_rows.argtypes = [ctypes.c_char_p, ctypes.c_long, ctypes.c_long,
                                  ctypes.c_void_p]
    lib.gw_parse_rows.restype = ctypes.c_long
    # spheres deposited one by one (granwave.packing.deposit)
    lib.gw_deposit.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long, ctypes.c_double,
                               ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_char_p,
                               ctypes.c_long]
    lib.gw_deposit.restype = ctypes.c_long
    # disks jammed under a pressure (granwave.packing.jam)
    lib.gw_jam.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_long,
                           ctypes.c_double, ctypes.c_int, ctypes.c_void_p, ctypes.c_void_p,
                           ctypes.c_long, ctypes.c_double, ctypes.c_long, ctypes.c_void_p,
                           JAM_STAGE_DONE, ctypes.c_char_p, ctypes.c_long]
    lib.gw_jam.restype = ctypes.c_long
    return lib


def effective_modulus(E: float, nu: float, E2: float | None = None,
                      nu2: float | None = None) -> float:
    """E* of two spheres, 1/E* = (1 - nu^2)/E + (1 - nu2^2)/E2 (Pa); of one material (``E2``,
    ``nu2`` not given) E / (2 (1 - nu^2)). The pair style's own function (contact_law.h)."""
    E2 = E if E2 is None else E2
    nu2 = nu if nu2 is None else nu2
    return float(library().gw_effective_modulus(E, nu, E2, nu2))


# fewest time steps per half-sine pulse that resolve its shape (halfsine_pulse.h: fix halfsine
# warns below it)
MIN_PULSE_STEPS = float(library().gw_min_pulse_steps())


def _names(kind: str) -> dict[str, int]:
    """The C++ list of names of one option (``gw_<kind>_count``/``gw_<kind>_name``), by index."""
    lib = library()
    count, name = getattr(lib, f"gw_{kind}_count"), getattr(lib, f"gw_{kind}_name")
    count.restype, name.restype, name.argtypes = ctypes.c_int, ctypes.c_char_p, [ctypes.c_int]
    return {name(k).decode(): k for k in range(count())}


def _warning_texts() -> dict[str, str]:
    """The plugin's warnings Python recognises (granwave_warnings.h): name -> the text each
    message starts with."""
    lib = library()
    count, name, text = lib.gw_warning_count, lib.gw_warning_name, lib.gw_warning_text
    count.restype = ctypes.c_int
    for f in (name, text):
        f.restype, f.argtypes = ctypes.c_char_p, [ctypes.c_int]
    return {name(k).decode(): text(k).decode() for k in range(count())}


# the plugin's warnings, name -> start of the message, from their one list in C++
WARNING_TEXTS = _warning_texts()

# the names of models and options, from their one list in contact_law.h (by index)
MODELS = _names("model")
PAG_FORMS = _names("pag_form")
THORNTON_PRESSURES = _names("thornton_pressure")


def check_names(model: str, pag_form: str) -> None:
    """Raise ValueError naming an unknown model or PAG form (the names of contact_law.h)."""
    if model not in MODELS:
        raise ValueError(f"unknown model {model!r}: expected one of {tuple(MODELS)}")
    if pag_form not in PAG_FORMS:
        raise ValueError(f"unknown pag_form {pag_form!r}: expected one of {tuple(PAG_FORMS)}")


def build_id() -> str:
    """The plugin build's id: a sha256 of its sources and LAMMPS version (``gw_build_id``)."""
    fn = library().gw_build_id
    fn.restype = ctypes.c_char_p
    return str(fn().decode())


def _array(x: ArrayLike) -> NDArray[np.float64]:
    return np.ascontiguousarray(np.atleast_1d(np.asarray(x, dtype=np.float64)))


def _ptr(a: NDArray[np.float64]) -> ctypes._Pointer:
    return a.ctypes.data_as(_DP)


@dataclass(frozen=True)
class Branch:
    """Unloading/reloading branch ``F = f_max ((a - alpha_r)/(alpha_max - alpha_r))**n``."""

    alpha_max: float
    f_max: float
    alpha_r: float
    n: float


class ContactLaw:
    """One gran/ep contact law for spheres of one material (or a mixed ``estar``).

    Parameters
    ----------
    model : {"pag", "thornton", "hertz"}
        Contact model, as in ``pair_coeff``.
    E, nu : float
        Young's modulus and Poisson's ratio; ``E* = E / (2 (1 - nu**2))``. Ignored if
        ``estar`` is given.
    sigma_y : float
        Yield strength (unused by ``hertz``).
    pag_form : {"printed", "continuous"}
        Form of the PAG law, as the ``pag_form`` keyword of ``pair_style gran/ep``.
    thornton_pressure : {"p_y", "sigma_y"}
        Pressure in Thornton's plastic line, as the ``thornton_pressure`` keyword.
    estar : float, optional
        Effective modulus, overriding ``E`` and ``nu``.

    Raises
    ------
    ValueError
        For an unknown option or a non-physical material constant.
    """

    def __init__(
        self,
        model: str,
        E: float = 0.0,
        nu: float = 0.0,
        sigma_y: float = 0.0,
        pag_form: str = "printed",
        thornton_pressure: str = "p_y",
        estar: float | None = None,
    ) -> None:
        if model not in MODELS:
            raise ValueError(f"unknown model {model!r}: expected one of {sorted(MODELS)}")
        if pag_form not in PAG_FORMS:
            raise ValueError(f"unknown pag_form {pag_form!r}: expected {sorted(PAG_FORMS)}")
        if thornton_pressure not in THORNTON_PRESSURES:
            raise ValueError(
                f"unknown thornton_pressure {thornton_pressure!r}: "
                f"expected {sorted(THORNTON_PRESSURES)}"
            )
        if estar is None:
            if not E > 0:
                raise ValueError(f"Young's modulus E must be > 0, got {E}")
            if not -1 < nu < 0.5:
                raise ValueError(f"Poisson's ratio nu must be in (-1, 0.5), got {nu}")
            estar = effective_modulus(E, nu)
        if not estar > 0:
            raise ValueError(f"effective modulus estar must be > 0, got {estar}")
        if model != "hertz" and not sigma_y > 0:
            raise ValueError(f"yield strength sigma_y must be > 0 for {model}, got {sigma_y}")
        self.model = model
        self.pag_form = pag_form
        self.thornton_pressure = thornton_pressure
        self.estar = float(estar)
        self.sigma_y = float(sigma_y)
        self._c = _Law(
            MODELS[model],
            PAG_FORMS[pag_form],
            THORNTON_PRESSURES[thornton_pressure],
            self.estar,
            self.sigma_y,
        )

    def alpha_y(self, rstar: float) -> float:
        """Overlap at the onset of yield, Eq. 2."""
        return float(library().gw_alpha_y(ctypes.byref(self._c), rstar))

    def force_y(self, rstar: float) -> float:
        """Force at the onset of yield, Eq. 3."""
        return float(library().gw_force_y(ctypes.byref(self._c), rstar))

    def area_switch(self) -> float:
        """alpha/alpha_y where the area law turns linear (177.6 as printed)."""
        return float(library().gw_area_switch(ctypes.byref(self._c)))

    def loading_force(self, rstar: float, alpha: ArrayLike) -> NDArray[np.float64]:
        """Force on the first-loading curve (zero for ``alpha <= 0``)."""
        a = _array(alpha)
        out = np.empty_like(a)
        library().gw_loading_force(ctypes.byref(self._c), rstar, a.size, _ptr(a), _ptr(out))
        return out

    def branch(self, rstar: float, alpha_max: float) -> Branch:
        """Unloading branch that starts on the loading curve at ``alpha_max``."""
        b = _Branch()
        library().gw_branch_of(ctypes.byref(self._c), rstar, alpha_max, ctypes.byref(b))
        return Branch(b.alpha_max, b.f_max, b.alpha_r, b.n)

    def force(
        self, rstar: float, alpha: ArrayLike, alpha_max: ArrayLike
    ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Force and recoverable elastic energy in state (alpha, alpha_max).

        ``alpha_max`` is the largest overlap before this one; where ``alpha`` exceeds it the
        contact is on the loading curve.
        """
        a = _array(alpha)
        am = np.ascontiguousarray(np.broadcast_to(_array(alpha_max), a.shape))
        f = np.empty_like(a)
        u = np.empty_like(a)
        library().gw_force_state(
            ctypes.byref(self._c), rstar, a.size, _ptr(a), _ptr(am), _ptr(f), _ptr(u)
        )
        return f, u

    def loading_work(self, rstar: float, alpha_a: float, alpha_b: float) -> float:
        """Work of the loading curve from ``alpha_a`` to ``alpha_b``."""
        return float(library().gw_loading_work(ctypes.byref(self._c), rstar, alpha_a, alpha_b))

    def dissipation(self, rstar: float, alpha_max: ArrayLike) -> NDArray[np.float64]:
        """Energy dissipated by one load-unload cycle up to ``alpha_max``."""
        a = _array(alpha_max)
        out = np.empty_like(a)
        library().gw_dissipation(ctypes.byref(self._c), rstar, a.size, _ptr(a), _ptr(out))
        return out

    @staticmethod
    def power(x: ArrayLike, y: float) -> NDArray[np.float64]:
        """``x^y`` for ``x`` in (0, 1] as the unloading branches take it (``ContactLaw::power``:
        a table within 1 ulp for the printed exponent 1.35, ``x sqrt(x)`` for 3/2, else libm)."""
        a = _array(x)
        out = np.empty_like(a)
        library().gw_branch_power(a.size, _ptr(a), y, _ptr(out))
        return out
