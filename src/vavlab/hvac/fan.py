"""Variable-speed supply fan: pressure curve with affinity scaling, efficiency, power, heat.

Pressure curve (fan laws, ASHRAE Handbook—HVAC Systems and Equipment 2020 ch. 21):

    dp(V, N) = dp_d · (s0·N² + s1·N·x + s2·x²),   x = V / V_nom

with N the speed ratio. Any curve of this form obeys the affinity laws exactly: the point
(N·V, N²·dp) lies on the speed-N curve when (V, dp) lies on the speed-1 curve, so on a
quadratic system curve flow ∝ N, dp ∝ N² and, with an efficiency that depends only on the
flow coefficient x/N, power ∝ N³.

Design choices (documented defaults, :data:`DEFAULT_CURVE`): at N = 1 the nominal flow gives
the design rise (s0 + s1 + s2 = 1); shut-off head s0 = 1.4 (a backward-curved centrifugal fan
typically shuts off at 1.2–1.5 × its design pressure); s1 = −0.1, s2 = −0.3 so the curve falls
monotonically and gets steeper beyond nominal (slope −0.7 dp_d per V_nom at x = 1), free
delivery at x ≈ 2.0. A monotone falling curve keeps the network solution unique.

Impeller efficiency as a function of the flow coefficient
φ = x / N, a parabola through zero flow and peaking at the best-efficiency point φ_b:

    η(φ) = η_max · (φ/φ_b) · (2 − φ/φ_b)

A parabola about the best-efficiency point is the usual first approximation of a fan
efficiency curve at fixed speed (see the typical fan performance curves in Jorgensen (ed.),
*Fan Engineering*, 9th ed., Howden Buffalo, 1999, ch. 13, and ASHRAE Handbook—HVAC Systems and
Equipment 2020 ch. 21, Fig. "conventional fan performance curve"). This particular parabola has
η → 0 at zero flow while P = V·dp/η stays finite (shut-off power = 0.7 × design power at
N = 1 with the curve above), as real fans draw power at shut-off. Defaults: η_max = 0.68 at
φ_b = 1 (the fan is selected at its best-efficiency point at nominal flow).

The efficiency above is the impeller (shaft) efficiency: P_shaft = V·dp/η. The electrical
chain follows EnergyPlus ``Fan:ComponentModel`` (direct drive, no belt), :class:`FanDrive`:

    η_motor = η_motor,max · MotorPartLoad(x_m),   x_m = P_shaft / P_motor,rated
    P_motor,in = P_shaft / η_motor
    η_VFD = VFDPartLoad(x_v),                     x_v = P_motor,in / P_VFD,rated  ("Power" type)
    P_elec = P_motor,in / η_VFD

with the EnergyPlus Input Output Reference's ``Curve:RectangularHyperbola2`` examples
(Group – Performance Curves) ``MotorPartLoad`` (an average-efficiency 4-pole motor:
y = 1.137209 x/(0.0502359 + x) − 0.0891503 x) and ``VFDPartLoad`` (y = 0.987405 x/(0.0155361 + x)
− 0.0059365 x), x clamped to [0, 1] and y to [0.01, 1] as there. Rated powers: motor rated
output = design shaft power × motor sizing factor (EnergyPlus default 1.0), VFD rated output
= motor rated output / η_motor,max. η_motor,max = 0.865: NEMA Premium full-load efficiency of a
2 hp (1.5 kW) 4-pole enclosed motor (NEMA MG 1 Table 12-12; the minimum of ASHRAE 90.1
Table 10.8-1), the size class of this fan's ≈ 1.6 kW design shaft power.

Heat to the air stream (EnergyPlus Engineering Reference, "Fan:VariableVolume" / component
model): the shaft power plus the motor losses times the motor-in-air-stream fraction (default 1,
draw-through fan with its motor in the air stream); the VFD sits in the electrical room, so
its losses never reach the air: Q_air = P_shaft + f_mot (P_motor,in − P_shaft), and the plant
adds T_out = T_in + Q_air / (ṁ·cp).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from vavlab.errors import ConfigError


@dataclass(frozen=True)
class FanCurve:
    """Dimensionless fan curve coefficients (see module docstring).

    Attributes
    ----------
    s0, s1, s2 : float
        Pressure coefficients, dp/dp_d = s0 N² + s1 N x + s2 x² [-]; s0 + s1 + s2 = 1.
    eta_max : float
        Peak impeller (shaft) efficiency [-]; the motor and VFD are in :class:`FanDrive`.
    phi_best : float
        Flow coefficient x/N at peak efficiency [-].
    """

    s0: float = 1.4
    s1: float = -0.1
    s2: float = -0.3
    eta_max: float = 0.68
    phi_best: float = 1.0

    def __post_init__(self) -> None:
        if abs(self.s0 + self.s1 + self.s2 - 1.0) > 1e-12:
            raise ConfigError(
                f"fan curve must pass the design point: s0 + s1 + s2 = {self.s0 + self.s1 + self.s2}, expected 1"
            )
        if not (self.s0 > 0 and self.s2 < 0 and self.s1 <= 0):
            raise ConfigError(
                "fan curve must fall monotonically with flow: need s0 > 0, s1 <= 0, s2 < 0; "
                f"got s0={self.s0}, s1={self.s1}, s2={self.s2}"
            )
        if not (0 < self.eta_max <= 1 and self.phi_best > 0):
            raise ConfigError(f"need 0 < eta_max <= 1 and phi_best > 0, got {self.eta_max}, {self.phi_best}")


DEFAULT_CURVE = FanCurve()


def rectangular_hyperbola2(
    x: float,
    c1: float,
    c2: float,
    c3: float,
    x_min: float = 0.0,
    x_max: float = 1.0,
    out_min: float = 0.01,
    out_max: float = 1.0,
) -> float:
    """EnergyPlus ``Curve:RectangularHyperbola2``: y = c1 x / (c2 + x) + c3 x, with the input
    clamped to [x_min, x_max] and the output to [out_min, out_max] [-]."""
    x = max(x_min, min(x, x_max))
    y = c1 * x / (c2 + x) + c3 * x
    return max(out_min, min(y, out_max))


#: EnergyPlus I/O Reference example ``MotorPartLoad`` (Curve:RectangularHyperbola2).
MOTOR_PART_LOAD = (1.137209, 0.0502359, -0.0891503)
#: EnergyPlus I/O Reference example ``VFDPartLoad`` (Curve:RectangularHyperbola2).
VFD_PART_LOAD = (0.987405, 0.0155361, -0.0059365)


@dataclass(frozen=True)
class FanDrive:
    """Motor and variable-frequency drive of the fan (see module docstring).

    Attributes
    ----------
    motor_max_efficiency : float
        Full-load motor efficiency η_motor,max [-].
    motor_sizing_factor : float
        Motor rated output / design shaft power [-].
    motor_in_airstream_fraction : float
        Share of the motor losses that heats the supply air [0–1].
    motor_part_load, vfd_part_load : tuple of 3 floats
        ``Curve:RectangularHyperbola2`` coefficients of the normalised motor efficiency
        (of motor load fraction) and the VFD efficiency (of VFD load fraction).
    """

    motor_max_efficiency: float = 0.865
    motor_sizing_factor: float = 1.0
    motor_in_airstream_fraction: float = 1.0
    motor_part_load: tuple[float, float, float] = MOTOR_PART_LOAD
    vfd_part_load: tuple[float, float, float] = VFD_PART_LOAD

    def __post_init__(self) -> None:
        if not (
            0 < self.motor_max_efficiency <= 1
            and self.motor_sizing_factor > 0
            and 0 <= self.motor_in_airstream_fraction <= 1
        ):
            raise ConfigError(
                "fan drive needs 0 < motor_max_efficiency <= 1, motor_sizing_factor > 0 and "
                f"0 <= motor_in_airstream_fraction <= 1; got {self.motor_max_efficiency}, "
                f"{self.motor_sizing_factor}, {self.motor_in_airstream_fraction}"
            )


DEFAULT_DRIVE = FanDrive()


def drive_power(shaft_power: float, motor_rated_output: float, drive: FanDrive = DEFAULT_DRIVE) -> tuple[float, float]:
    """Electric input and heat to the air stream of a fan motor + VFD.

    Parameters
    ----------
    shaft_power : float
        Fan shaft power [W], >= 0.
    motor_rated_output : float
        Motor rated output [W], > 0.
    drive : FanDrive

    Returns
    -------
    (electric, to_air) : tuple of float
        Electric power drawn by the VFD [W]; heat to the air stream [W].
    """
    if shaft_power <= 0.0:
        return 0.0, 0.0
    eta_m = drive.motor_max_efficiency * rectangular_hyperbola2(
        shaft_power / motor_rated_output, *drive.motor_part_load
    )
    p_motor = shaft_power / eta_m
    vfd_rated = motor_rated_output / drive.motor_max_efficiency
    p_elec = p_motor / rectangular_hyperbola2(p_motor / vfd_rated, *drive.vfd_part_load)
    return p_elec, shaft_power + drive.motor_in_airstream_fraction * (p_motor - shaft_power)


def fan_pressure_rise(volume_flow, speed, nominal_flow, design_pressure, curve=DEFAULT_CURVE):
    """Fan total pressure rise.

    Parameters
    ----------
    volume_flow : float or array
        Volume flow V [m³/s].
    speed : float or array
        Speed ratio N [-].
    nominal_flow : float
        V_nom [m³/s], the flow that gives ``design_pressure`` at N = 1.
    design_pressure : float
        dp_d [Pa].
    curve : FanCurve

    Returns
    -------
    float or array
        Pressure rise [Pa] (negative beyond free delivery).
    """
    x = volume_flow / nominal_flow
    return design_pressure * (curve.s0 * speed * speed + curve.s1 * speed * x + curve.s2 * x * x)


def fan_efficiency(volume_flow, speed, nominal_flow, curve=DEFAULT_CURVE):
    """Impeller (shaft) efficiency at the operating point.

    Parameters
    ----------
    volume_flow : float or array
        [m³/s]
    speed : float or array
        Speed ratio N [-], > 0.
    nominal_flow : float
        [m³/s]
    curve : FanCurve

    Returns
    -------
    float or array
        η [-], η_max φ/φ_b (2 − φ/φ_b) clipped at 0, φ = V/(N V_nom).
    """
    r = volume_flow / (speed * nominal_flow * curve.phi_best)
    return np.maximum(curve.eta_max * r * (2.0 - r), 0.0)


def fan_power(volume_flow, speed, nominal_flow, design_pressure, curve=DEFAULT_CURVE):
    """Fan shaft power P = V dp / η (impeller efficiency; the motor and VFD follow in
    :func:`drive_power`).

    Written as P = N V_nom φ_b dp / (η_max (2 − φ/φ_b)) so that it stays finite at zero flow.
    Beyond twice the best-efficiency flow (past free delivery for the default curve) the
    denominator is bounded at 0.05 η_max.

    Parameters
    ----------
    volume_flow : float or array
        [m³/s]
    speed : float or array
        [-], > 0
    nominal_flow : float
        [m³/s]
    design_pressure : float
        [Pa]
    curve : FanCurve

    Returns
    -------
    float or array
        [W], >= 0.
    """
    dp = fan_pressure_rise(volume_flow, speed, nominal_flow, design_pressure, curve)
    r = volume_flow / (speed * nominal_flow * curve.phi_best)
    p = speed * nominal_flow * curve.phi_best * dp / (curve.eta_max * np.maximum(2.0 - r, 0.05))
    return np.maximum(p, 0.0)


def fan_speed_for_pressure(volume_flow, pressure_rise, nominal_flow, design_pressure, curve=DEFAULT_CURVE):
    """Speed at which the fan delivers ``pressure_rise`` at ``volume_flow`` (inverse in N).

    Positive root of s0 N² + s1 x N + s2 x² − dp/dp_d = 0.

    Parameters
    ----------
    volume_flow : float or array
        [m³/s], >= 0
    pressure_rise : float or array
        [Pa], >= 0
    nominal_flow, design_pressure : float
        [m³/s], [Pa]
    curve : FanCurve

    Returns
    -------
    float or array
        N [-].
    """
    x = volume_flow / nominal_flow
    b = curve.s1 * x
    c = curve.s2 * x * x - pressure_rise / design_pressure
    return (-b + np.sqrt(b * b - 4.0 * curve.s0 * c)) / (2.0 * curve.s0)


def fan_heat_temperature_rise(power, mass_flow, cp):
    """Air temperature rise across a fan with its motor in the air stream.

    Parameters
    ----------
    power : float or array
        Fan electric power [W].
    mass_flow : float or array
        Air mass flow [kg/s], > 0.
    cp : float or array
        Moist-air specific heat [J/(kg K)].

    Returns
    -------
    float or array
        ΔT [K].
    """
    return power / (mass_flow * cp)


class Fan:
    """Supply fan of given nominal flow and design pressure (thin wrapper, scalar, fast)."""

    def __init__(
        self,
        nominal_flow: float,
        design_pressure: float,
        min_speed: float = 0.1,
        curve: FanCurve = DEFAULT_CURVE,
        drive: FanDrive = DEFAULT_DRIVE,
    ) -> None:
        if not (nominal_flow > 0 and design_pressure > 0):
            raise ConfigError(
                f"fan needs nominal_flow > 0 and design_pressure > 0, got {nominal_flow} m3/s, {design_pressure} Pa"
            )
        if not (0 < min_speed <= 1):
            raise ConfigError(f"fan min_speed must be in (0, 1], got {min_speed}")
        self.nominal_flow = float(nominal_flow)
        self.design_pressure = float(design_pressure)
        self.min_speed = float(min_speed)
        self.curve = curve
        # Coefficients in absolute units: dp = c0 N² + c1 N V + c2 V².
        self.c0 = design_pressure * curve.s0
        self.c1 = design_pressure * curve.s1 / nominal_flow
        self.c2 = design_pressure * curve.s2 / nominal_flow**2
        self.drive = drive
        #: Motor rated output [W]: design shaft power x motor sizing factor.
        self.motor_rated_output = drive.motor_sizing_factor * nominal_flow * design_pressure / curve.eta_max

    def pressure_rise(self, volume_flow: float, speed: float) -> float:
        """[Pa] at ``volume_flow`` [m³/s] and ``speed`` [-]."""
        return self.c0 * speed * speed + self.c1 * speed * volume_flow + self.c2 * volume_flow**2

    def speed_for(self, volume_flow: float, pressure_rise: float) -> float:
        """Speed [-] giving ``pressure_rise`` [Pa] at ``volume_flow`` [m³/s] (unclamped)."""
        b = self.c1 * volume_flow
        c = self.c2 * volume_flow * volume_flow - pressure_rise
        disc = b * b - 4.0 * self.c0 * c
        return (-b + math.sqrt(max(disc, 0.0))) / (2.0 * self.c0)

    def electric_power(self, volume_flow: float, speed: float) -> tuple[float, float, float, float]:
        """(η_total [-], P_elec [W], P_shaft [W], heat to air [W]) at the operating point;
        η_total = V·dp / P_elec (impeller × motor × VFD)."""
        eta, shaft = self.efficiency_power(volume_flow, speed)
        elec, to_air = drive_power(shaft, self.motor_rated_output, self.drive)
        return (eta * shaft / elec if elec > 0.0 else 0.0), elec, shaft, to_air

    def efficiency_power(self, volume_flow: float, speed: float) -> tuple[float, float]:
        """(impeller η [-], shaft power P_shaft [W]) at the operating point."""
        cv = self.curve
        q = speed * self.nominal_flow * cv.phi_best
        r = volume_flow / q
        dp = self.pressure_rise(volume_flow, speed)
        eta = max(cv.eta_max * r * (2.0 - r), 0.0)
        power = max(q * dp / (cv.eta_max * max(2.0 - r, 0.05)), 0.0)
        return eta, power
