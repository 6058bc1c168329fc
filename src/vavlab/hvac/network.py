"""Supply air network: fan, upstream resistances, discharge pressure, 5 (n) VAV branches.

Topology (standard-density volume flows, ρ = 1.2 kg/m³; density variations of a few
per cent are neglected in the pressure drops)::

    ambient ─ mixing box ─ filter ─ coils ─ FAN ─ [p_dis] ─┬─ VAV damper_i ─ duct_i ─ zone_i
    (OA / return paths)                                    └─ ... (n branches)

with every zone, the return plenum and the relief at ambient pressure. The discharge static
pressure is p_dis = dp_fan(V, N) − (R_mix + R_up) V², and each branch takes
V_i = √(p_dis / (R_dam(y_i) + R_duct,i)).

Sizing (:func:`size_network`, design choices):

- fan: dp_d = 802 Pa at V_nom (curve in :mod:`vavlab.hvac.fan`);
- at nominal flow the discharge pressure is the top of the static-pressure reset range,
  410 Pa, so the upstream drops are 802 − 410 = 392 Pa: 40 Pa in the mixing box with one path
  fully open (:func:`vavlab.hvac.mixing.size_mixing_box`), 125 Pa filter and 227 Pa coils
  (heating + cooling coil sections) as one fixed resistance R_up = 352 Pa / V_nom²;
- each branch passes its zone design flow at 410 Pa with its damper fully open: 50 Pa across
  the open VAV damper, 360 Pa across duct, terminal and diffuser.

Quasi-steady inner loops (:mod:`vavlab.hvac.types`): the VFD holds p_dis at its setpoint with
speed N in [N_min, 1]; each VAV damper takes the position that gives its airflow setpoint at
that pressure, clamped to [0, 1]. A damper that saturates open passes less than its setpoint;
one that would need to close beyond y = 0 passes its leakage flow. When the fan saturates at
full speed the pressure falls below the setpoint; at minimum speed it rises above it and the
dampers throttle. Both are solved for p_dis with N fixed, f(p) = dp_fan(V(p), N) − R V(p)² − p,
which decreases strictly in p (V(p) is non-decreasing and the fan curve falls), by the
Illinois (modified regula falsi) method. Otherwise the speed is closed-form (a quadratic root).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from vavlab.errors import ConfigError
from vavlab.hvac.damper import DEFAULT_DAMPER, Damper, DamperCharacteristic
from vavlab.hvac.fan import DEFAULT_CURVE, Fan, FanCurve


@dataclass(slots=True)
class NetworkSolution:
    """Operating point of the supply network.

    Attributes
    ----------
    duct_static_pressure : float
        Fan discharge static pressure [Pa].
    fan_speed : float
        [-]
    total_flow : float
        [m³/s]
    branch_flow : list of float
        [m³/s]
    damper_position : list of float
        [0–1]
    fan_pressure_rise : float
        [Pa]
    fan_efficiency : float
        Total efficiency V·dp / P_elec (impeller × motor × VFD) [-]
    fan_power : float
        Electric power [W]
    fan_shaft_power : float
        [W]
    fan_heat_to_air : float
        Shaft power plus the motor losses in the air stream [W]
    """

    duct_static_pressure: float
    fan_speed: float
    total_flow: float
    branch_flow: list
    damper_position: list
    fan_pressure_rise: float
    fan_efficiency: float
    fan_power: float
    fan_shaft_power: float
    fan_heat_to_air: float


def illinois(f, lo: float, f_lo: float, hi: float, f_hi: float, xtol: float = 1e-5, maxiter: int = 100) -> float:
    """Root of ``f`` in a bracket [lo, hi] with f(lo) and f(hi) of opposite signs.

    Illinois variant of regula falsi (Dowell & Jarratt, BIT 11 (1971) 168–174): superlinear,
    never leaves the bracket.
    """
    if f_lo == 0.0:
        return lo
    if f_hi == 0.0:
        return hi
    if (f_lo > 0) == (f_hi > 0):
        raise ValueError(f"root not bracketed: f({lo})={f_lo}, f({hi})={f_hi}")
    side = 0
    x = lo
    for _ in range(maxiter):
        x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        fx = f(x)
        if fx == 0.0 or abs(hi - lo) < xtol:
            return x
        if (fx > 0) == (f_hi > 0):
            hi, f_hi = x, fx
            if side == -1:
                f_lo *= 0.5
            side = -1
        else:
            lo, f_lo = x, fx
            if side == 1:
                f_hi *= 0.5
            side = 1
        if abs(hi - lo) < xtol:
            return x
    return x


class SupplyNetwork:
    """Fan + upstream resistance + n branches, solved quasi-steadily (see module docstring)."""

    def __init__(
        self, fan: Fan, r_upstream: float, branch_dampers: list[Damper], branch_duct_resistance: list[float]
    ) -> None:
        if len(branch_dampers) != len(branch_duct_resistance) or not branch_dampers:
            raise ConfigError(
                f"need one duct resistance per branch damper and at least one branch; got "
                f"{len(branch_dampers)} dampers, {len(branch_duct_resistance)} ducts"
            )
        if r_upstream < 0 or any(r < 0 for r in branch_duct_resistance):
            raise ConfigError("resistances must be >= 0")
        self.fan = fan
        self.r_upstream = float(r_upstream)
        self.dampers = list(branch_dampers)
        self.r_duct = [float(r) for r in branch_duct_resistance]
        self.r_min = [d.r_open + r for d, r in zip(self.dampers, self.r_duct)]
        self.r_max = [d.r_closed + r for d, r in zip(self.dampers, self.r_duct)]
        # V = c √p with c = 1/√R: fully open and fully closed (leakage) branch coefficients.
        self._c_min = [1.0 / math.sqrt(r) for r in self.r_min]
        self._c_max = [1.0 / math.sqrt(r) for r in self.r_max]

    def branch_flows(self, p: float, v_set: list[float]) -> list[float]:
        """Branch flows [m³/s] at discharge pressure ``p`` [Pa] with dampers tracking ``v_set``."""
        sp = math.sqrt(p)
        out = []
        for vs, a, b in zip(v_set, self._c_max, self._c_min):
            lo = sp * a
            hi = sp * b
            out.append(hi if vs > hi else (lo if vs < lo else vs))
        return out

    def _tracking(self, p: float, v_set: list[float]) -> bool:
        """True when every damper can pass its setpoint at pressure ``p`` [Pa]."""
        sp = math.sqrt(p)
        for vs, a, b in zip(v_set, self._c_max, self._c_min):
            if vs > sp * b or vs < sp * a:
                return False
        return True

    def solve(self, p_set: float, v_set: list[float], r_mix: float) -> NetworkSolution:
        """Operating point for pressure setpoint ``p_set`` [Pa], branch setpoints ``v_set``
        [m³/s] and mixing-box resistance ``r_mix`` [Pa/(m³/s)²]."""
        fan = self.fan
        r_up = r_mix + self.r_upstream
        p = p_set if p_set > 0.0 else 0.0
        v = sum(self.branch_flows(p, v_set))
        n = fan.speed_for(v, p + r_up * v * v)
        if n > 1.0 or n < fan.min_speed:
            n = 1.0 if n > 1.0 else fan.min_speed
            c0n2 = fan.c0 * n * n
            c1n = fan.c1 * n
            c2r = fan.c2 - r_up
            # First try: every damper keeps tracking its setpoint, so V = Σ V_set and the
            # pressure follows from the fan curve directly.
            vt = sum(v_set)
            p_try = c0n2 + c1n * vt + c2r * vt * vt
            if p_try > 0.0 and self._tracking(p_try, v_set):
                p = p_try
            else:

                def f(pp: float) -> float:
                    vv = sum(self.branch_flows(pp, v_set))
                    return c0n2 + c1n * vv + c2r * vv * vv - pp

                f_p = c0n2 + c1n * v + c2r * v * v - p
                if n == 1.0:  # too little fan: the pressure falls below the setpoint
                    lo, f_lo = 0.0, c0n2
                    if 0.0 < p_try < p:
                        f_try = f(p_try)
                        if f_try > 0.0:
                            lo, f_lo = p_try, f_try
                    p = illinois(f, lo, f_lo, p, f_p)
                else:  # too much fan at minimum speed: the pressure rises above the setpoint
                    hi = c0n2
                    p = illinois(f, p, f_p, hi, f(hi))
        # Final flows and positions; a saturated damper is exactly at its end stop.
        sp = math.sqrt(p)
        flows = []
        positions = []
        for vs, a, b, dam, rd in zip(v_set, self._c_max, self._c_min, self.dampers, self.r_duct):
            hi = sp * b
            lo = sp * a
            if vs >= hi:
                flows.append(hi)
                positions.append(1.0)
            elif vs <= lo:
                flows.append(lo)
                positions.append(0.0)
            else:
                flows.append(vs)
                positions.append(dam.position_for_resistance(p / (vs * vs) - rd))
        v = sum(flows)
        dp_fan = p + r_up * v * v
        eta, power, shaft, to_air = fan.electric_power(v, n)
        return NetworkSolution(p, n, v, flows, positions, dp_fan, eta, power, shaft, to_air)


def size_network(
    zone_design_flow: list[float],
    fan_nominal_flow: float,
    fan_design_pressure: float = 802.0,
    fan_min_speed: float = 0.1,
    design_static_pressure: float = 410.0,
    dp_mixing_box: float = 40.0,
    dp_filter: float = 125.0,
    dp_vav_damper_open: float = 50.0,
    fan_curve: FanCurve = DEFAULT_CURVE,
    damper: DamperCharacteristic = DEFAULT_DAMPER,
) -> SupplyNetwork:
    """Size the network from design values (see module docstring).

    Parameters
    ----------
    zone_design_flow : list of float
        Zone design flows [m³/s].
    fan_nominal_flow : float
        [m³/s]
    fan_design_pressure : float
        [Pa]
    fan_min_speed : float
        [-]
    design_static_pressure : float
        Discharge static pressure at nominal flow, top of the reset range [Pa].
    dp_mixing_box : float
        Mixing-box drop at nominal flow through one fully open path [Pa] (must match the
        mixing box, :func:`vavlab.hvac.mixing.size_mixing_box`).
    dp_filter : float
        Filter drop at nominal flow [Pa]; the coils take the rest of the upstream drop.
    dp_vav_damper_open : float
        Fully-open VAV damper drop at zone design flow [Pa].
    """
    upstream = fan_design_pressure - design_static_pressure
    if not upstream > dp_mixing_box + dp_filter:
        raise ConfigError(
            f"design static pressure {design_static_pressure} Pa leaves {upstream} Pa upstream "
            f"of the fan, less than mixing box + filter {dp_mixing_box + dp_filter} Pa"
        )
    if not 0 < dp_vav_damper_open < design_static_pressure:
        raise ConfigError(f"dp_vav_damper_open must be in (0, {design_static_pressure}) Pa, got {dp_vav_damper_open}")
    if any(not (v > 0) for v in zone_design_flow):
        raise ConfigError(f"zone design flows must be > 0, got {list(zone_design_flow)}")
    fan = Fan(fan_nominal_flow, fan_design_pressure, fan_min_speed, fan_curve)
    r_up = (upstream - dp_mixing_box) / fan_nominal_flow**2
    dampers = [Damper(dp_vav_damper_open, v, damper) for v in zone_design_flow]
    ducts = [(design_static_pressure - dp_vav_damper_open) / v**2 for v in zone_design_flow]
    return SupplyNetwork(fan, r_up, dampers, ducts)
