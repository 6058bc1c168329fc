"""Moist-air psychrometrics in SI units, thin wrappers over :mod:`psychrolib`.

:mod:`psychrolib` implements the ASHRAE Handbook—Fundamentals (2017) ch. 1 formulae
(Hyland–Wexler saturation pressure, ideal-gas mixture). It is set to SI once, here, at import.

The closed-form relations (enthalpy, temperature from enthalpy, cp) are written out with
numpy arithmetic, identical to psychrolib's equations (ASHRAE HoF 2017 ch. 1 eq. 30–32), so
they vectorise and cost no function-call overhead inside the plant step. Functions that need
the saturation pressure call psychrolib (scalar) and vectorise through :func:`numpy.vectorize`
when given arrays.

Units: temperature [°C], humidity ratio w [kg water / kg dry air], enthalpy [J/kg dry air],
pressure [Pa].
"""

from __future__ import annotations

import math

import numpy as np
import psychrolib

from vavlab.errors import InputError

psychrolib.SetUnitSystem(psychrolib.SI)

#: Standard atmospheric pressure [Pa].
P_ATM = 101325.0
#: Specific heat of dry air used by the ASHRAE enthalpy equation [J/(kg K)].
CP_DRY_AIR = 1006.0
#: Specific heat of water vapour used by the ASHRAE enthalpy equation [J/(kg K)].
CP_VAPOUR = 1860.0
#: Latent heat of vaporisation at 0 °C used by the ASHRAE enthalpy equation [J/kg].
H_FG0 = 2501000.0

# Scalar psychrolib entry point, bound once.
_sat_vap_pres = psychrolib.GetSatVapPres

_T0 = psychrolib.ZERO_CELSIUS_AS_KELVIN  # 273.15 K
_T_TRIPLE = psychrolib.TRIPLE_POINT_WATER_SI  # 0.01 °C
_W_MIN = psychrolib.MIN_HUM_RATIO  # 1e-7 kg/kg
_exp, _log, _pow = math.exp, math.log, math.pow


def _sat_hum_ratio(t: float, pressure: float) -> float:
    """Saturation humidity ratio [kg/kg] at dry bulb ``t`` [°C] and ``pressure`` [Pa].

    The plant's hot path (4–10 calls per plant step). ASHRAE HoF 2017 ch. 1 eq. 5–6
    (Hyland–Wexler saturation pressure over ice / liquid water, split at the triple point)
    and eq. 36 solved for W, written with exactly psychrolib's SI expressions and the same
    operation order, so the result is bit-identical to ``psychrolib.GetSatHumRatio`` (tested
    over -100…200 °C in ``tests/hvac/test_psychro.py``); it only skips psychrolib's unit
    system dispatch and its two nested calls.
    """
    if t < -100 or t > 200:  # as psychrolib: NaN passes and gives NaN
        raise InputError("Dry bulb temperature must be in range [-100, 200]°C")
    T = t + _T0
    if t <= _T_TRIPLE:
        ln_pws = (
            -5.6745359e03 / T
            + 6.3925247
            - 9.677843e-03 * T
            + 6.2215701e-07 * T**2
            + 2.0747825e-09 * _pow(T, 3)
            - 9.484024e-13 * _pow(T, 4)
            + 4.1635019 * _log(T)
        )
    else:
        ln_pws = (
            -5.8002206e03 / T
            + 1.3914993
            - 4.8640239e-02 * T
            + 4.1764768e-05 * T**2
            - 1.4452093e-08 * _pow(T, 3)
            + 6.5459673 * _log(T)
        )
    p_ws = _exp(ln_pws)
    w = 0.621945 * p_ws / (pressure - p_ws)
    return _W_MIN if _W_MIN > w else w  # max(w, _W_MIN), NaN kept as max() keeps it


def _vectorised(fun):
    vfun = np.vectorize(fun, otypes=[float])

    def call(*args):
        if all(np.ndim(a) == 0 for a in args):
            return fun(*(float(a) for a in args))
        return vfun(*args)

    call.__name__ = fun.__name__
    call.__doc__ = fun.__doc__
    return call


def enthalpy(t, w):
    """Moist-air specific enthalpy per kg dry air.

    h = 1006 t + w (2 501 000 + 1860 t)  (ASHRAE HoF 2017 ch. 1 eq. 32).

    Parameters
    ----------
    t : float or array
        Dry-bulb temperature [°C].
    w : float or array
        Humidity ratio [kg/kg].

    Returns
    -------
    float or array
        Enthalpy [J/kg dry air].
    """
    return CP_DRY_AIR * t + w * (H_FG0 + CP_VAPOUR * t)


def temperature_from_enthalpy(h, w):
    """Dry-bulb temperature from enthalpy and humidity ratio (inverse of :func:`enthalpy`).

    Parameters
    ----------
    h : float or array
        Enthalpy [J/kg dry air].
    w : float or array
        Humidity ratio [kg/kg].

    Returns
    -------
    float or array
        Dry-bulb temperature [°C].
    """
    return (h - H_FG0 * w) / (CP_DRY_AIR + CP_VAPOUR * w)


def humidity_ratio_from_enthalpy(h, t):
    """Humidity ratio from enthalpy and dry-bulb temperature (inverse of :func:`enthalpy`).

    Parameters
    ----------
    h : float or array
        Enthalpy [J/kg dry air].
    t : float or array
        Dry-bulb temperature [°C].

    Returns
    -------
    float or array
        Humidity ratio [kg/kg] (not bounded: may be negative for inconsistent inputs).
    """
    return (h - CP_DRY_AIR * t) / (H_FG0 + CP_VAPOUR * t)


def cp_moist_air(w):
    """Specific heat of moist air per kg dry air, cp = 1006 + 1860 w [J/(kg K)].

    Consistent with :func:`enthalpy`: dh/dt at constant w.

    Parameters
    ----------
    w : float or array
        Humidity ratio [kg/kg].
    """
    return CP_DRY_AIR + CP_VAPOUR * w


def _sat_humidity_ratio(t: float, pressure: float = P_ATM) -> float:
    """Saturation humidity ratio [kg/kg] at dry-bulb ``t`` [°C] and ``pressure`` [Pa]
    (ASHRAE HoF 2017 ch. 1 eq. 5–6 and 36, via psychrolib)."""
    return _sat_hum_ratio(t, pressure)


def _humidity_ratio_from_rh(t: float, rh: float, pressure: float = P_ATM) -> float:
    """Humidity ratio [kg/kg] from dry-bulb ``t`` [°C], relative humidity ``rh`` [0–1]
    and ``pressure`` [Pa] (ASHRAE HoF 2017 ch. 1 eq. 12, 20, via psychrolib)."""
    return psychrolib.GetHumRatioFromRelHum(t, rh, pressure)


def _humidity_ratio_from_dew_point(t_dew: float, pressure: float = P_ATM) -> float:
    """Humidity ratio [kg/kg] of air with dew point ``t_dew`` [°C] at ``pressure`` [Pa]
    (ASHRAE HoF 2017 ch. 1 eq. 5–6, 20, via psychrolib)."""
    return psychrolib.GetHumRatioFromVapPres(_sat_vap_pres(t_dew), pressure)


def _dew_point(t: float, w: float, pressure: float = P_ATM) -> float:
    """Dew-point temperature [°C] of air at dry-bulb ``t`` [°C], humidity ratio ``w`` [kg/kg]
    and ``pressure`` [Pa] (ASHRAE HoF 2017 ch. 1, via psychrolib)."""
    return psychrolib.GetTDewPointFromHumRatio(t, w, pressure)


def _relative_humidity(t: float, w: float, pressure: float = P_ATM) -> float:
    """Relative humidity [0–1] of air at ``t`` [°C], ``w`` [kg/kg], ``pressure`` [Pa]
    (via psychrolib)."""
    return psychrolib.GetRelHumFromHumRatio(t, w, pressure)


def _density(t: float, w: float, pressure: float = P_ATM) -> float:
    """Moist-air density [kg moist air / m³] at ``t`` [°C], ``w`` [kg/kg], ``pressure`` [Pa]
    (ASHRAE HoF 2017 ch. 1 eq. 11, via psychrolib)."""
    return psychrolib.GetMoistAirDensity(t, w, pressure)


def _sat_air_enthalpy(t: float, pressure: float = P_ATM) -> float:
    """Enthalpy [J/kg dry air] of saturated air at ``t`` [°C] and ``pressure`` [Pa]."""
    ws = _sat_hum_ratio(t, pressure)
    return CP_DRY_AIR * t + ws * (H_FG0 + CP_VAPOUR * t)


def _sat_temperature_from_enthalpy(h: float, pressure: float = P_ATM) -> float:
    """Temperature [°C] of saturated air with enthalpy ``h`` [J/kg dry air].

    Newton iteration on :func:`sat_air_enthalpy` (monotone, convex in t); converges to
    ~1e-5 K in 2 iterations from the start value below.
    """
    # Start: a cubic fit of t(ln(h/1e4 + 2)) on -5…45 °C (max error 0.12 K at 101 325 Pa),
    # so that two Newton steps reach ~1e-5 K.
    x = math.log(max(h / 1e4 + 2.0, 0.05))
    t = ((-1.21566502 * x + 8.60484452) * x + 2.86571304) * x - 11.52986507
    t = min(max(t, -50.0), 90.0)
    for _ in range(30):
        ws = _sat_hum_ratio(t, pressure)
        f = CP_DRY_AIR * t + ws * (H_FG0 + CP_VAPOUR * t) - h
        # dws/dt from Clausius–Clapeyron: d ln(p_ws)/dT ≈ h_fg/(R_v T²) = 5417/T², and
        # d ln(ws)/d ln(p_ws) = 1 + ws/0.622. Only the step length depends on it.
        dws = ws * 5417.0 / (t + 273.15) ** 2 * (1.0 + ws / 0.621945)
        dfdt = CP_DRY_AIR + CP_VAPOUR * ws + (H_FG0 + CP_VAPOUR * t) * dws
        step = f / dfdt
        t -= step
        if abs(step) < 1e-3:  # near-quadratic convergence: < 1e-4 K left
            break
    return t


sat_humidity_ratio = _vectorised(_sat_humidity_ratio)
humidity_ratio_from_rh = _vectorised(_humidity_ratio_from_rh)
humidity_ratio_from_dew_point = _vectorised(_humidity_ratio_from_dew_point)
dew_point = _vectorised(_dew_point)
relative_humidity = _vectorised(_relative_humidity)
density = _vectorised(_density)
sat_air_enthalpy = _vectorised(_sat_air_enthalpy)
sat_temperature_from_enthalpy = _vectorised(_sat_temperature_from_enthalpy)

__all__ = [
    "P_ATM",
    "CP_DRY_AIR",
    "CP_VAPOUR",
    "H_FG0",
    "enthalpy",
    "temperature_from_enthalpy",
    "humidity_ratio_from_enthalpy",
    "cp_moist_air",
    "sat_humidity_ratio",
    "humidity_ratio_from_rh",
    "humidity_ratio_from_dew_point",
    "dew_point",
    "relative_humidity",
    "density",
    "sat_air_enthalpy",
    "sat_temperature_from_enthalpy",
]
