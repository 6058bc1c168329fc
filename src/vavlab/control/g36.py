"""ASHRAE Guideline 36 baseline for one multi-zone VAV AHU (sequences.md §3).

B.2 zone-group operating modes with optimal start, B.3–B.5 terminal logic
(:mod:`vavlab.control.g36_zone`), B.6 duct static pressure trim & respond with a first-order
hold, B.7 SAT setpoint reset, B.8 uTSup loop and split range, B.9 economizer (high limit by
climate, by default fixed dry-bulb; minimum-OA damper limits: the mixing-box inverse as
feed-forward and the PI loop as a bounded trim), B.10 AHU minimum OA setpoint (the 62.1
requirement of :mod:`vavlab.kpi.ventilation`), cooling valve through
``SystemHysteresis``, SWT from :mod:`vavlab.control.swt`. With ``design.heating`` the boxes are
VAV reheat boxes (:mod:`vavlab.control.g36_zone`) and the AHU heating coil is commanded where
the SAT loop is in its heating segment, in warm-up / set-back and in stage 1 freeze protection;
without it the AHU and the boxes are cooling-only. Where the library and the guideline disagree
the guideline intent is implemented (see docs/sequences.md).
"""

from __future__ import annotations

from typing import Any, Final

import numpy as np

from vavlab.control.base import Controller
from vavlab.control.blocks import (
    PI,
    FirstOrderHold,
    Hysteresis,
    SystemHysteresis,
    TrimAndRespond,
    TrueDelay,
    TrueFalseHold,
    ZeroOrderHold,
    linear_map,
)
from vavlab.control.economizer import FIXED_DRY_BULB, HighLimit, HighLimitSwitch
from vavlab.control.g36_zone import G36Mode, G36Zone
from vavlab.control.memo import HVACStatusMemo
from vavlab.control.observation import ControlObservation
from vavlab.control.optimal_start import OptimalStart
from vavlab.control.schedule import StudySchedule
from vavlab.control.swt import ChilledWaterReset
from vavlab.errors import CallOrderError, ConfigError, InputError
from vavlab.hvac.chiller import X_RANGE
from vavlab.hvac.mixing import OutdoorAirInverse, sequenced_dampers
from vavlab.hvac.plant import measured_sat
from vavlab.hvac.sizing import RHO_AIR
from vavlab.hvac.types import PlantCommands, PlantDesign
from vavlab.kpi.ventilation import anticipated_oa_requirement

AIR_DENSITY = RHO_AIR  # [kg/m³] standard air (vavlab.hvac.sizing), the sequences' volume-flow convention

# operating modes (Final: compiled to literals, no module lookup per use)
_OCC: Final = 1
_CD: Final = 2
_SU: Final = 3
_WU: Final = 4
_SB: Final = 5
_FRE: Final = 6
_UNO: Final = 7
_FAN_MODES: Final = (_OCC, _CD, _SU, _WU, _SB)  # have_perZonRehBox = true: set-back and warm-up too


class Guideline36Controller(Controller):
    """Guideline 36 sequences (sequences.md §3) for one VAV AHU serving n zones.

    All parameters default to the sequences.md values; temperatures [°C], times [s],
    flows [m³/s], pressures [Pa].

    Parameters
    ----------
    schedule : StudySchedule, optional
        HVAC availability (the zone-group occupancy schedule).
    cooling_setpoint_occupied, cooling_setpoint_unoccupied : float
        24 / 30 °C; ``cooling_setpoint_occupied`` may be changed between steps.
    heating_setpoint_occupied, heating_setpoint_unoccupied : float
        20 / 12 °C: the mode logic and, with ``design.heating``, the zone heating loops.
    max_start_time : float
        preWarCooTim, earliest cool-down/warm-up start before occupancy (10 800 s).
    optimal_start_days, optimal_start_default : int, float
        Optimal start averaging days (3) and time before any learned slope (3600 s).
    setup_bound : float
        bouLim, set-up/set-back end when all zones are this far inside the setpoint (1 K).
    status_hysteresis : float
        Zone/group status comparison hysteresis (0.1 K).
    freeze_on, freeze_off : float
        Freeze protection set-back when a zone is below 4 °C, ends when all are above 7 °C.
    zone_k, zone_Ti : float
        B.3 zone cooling loop PI (0.1 /K, 120 s).
    zone_min_flow_ratio, zone_oa_factor : float
        VMin = max(zone_oa_factor * V_oz, zone_min_flow_ratio * VCooMax) (1.5, 0.15).
    area_oa_rate, people_oa_rate, occupant_density : float
        62.1 rates: 0.3e-3 m³/s·m², 2.5e-3 m³/s·person, 0.05 person/m².
    request_period : float
        Zone request sample period (120 s).
    duct_sp0, duct_sp_min, duct_sp_max : float
        B.6 T&R: 120, 25 Pa and the duct design maximum (default ``design.duct_pressure_max``,
        410 Pa; the library default is 1000 Pa).
    duct_delay, duct_period, duct_ignore, duct_trim, duct_respond, duct_max_respond
        600 s, 120 s, 2, -12, +15, +32 Pa.
    sat_min, sat_max, sat_oat_min, sat_oat_max : float
        B.7: 12 / 18 °C over OAT 16 / 21 °C.
    sat_deadband, sat_heating : float
        SAT setpoint with the fan off / in other modes (26 °C) and in warm-up/set-back (35 °C).
    sat_delay, sat_period, sat_ignore, sat_trim, sat_respond, sat_max_respond
        T-max T&R: 600 s, 120 s, 2, +0.1, -0.2, -0.6 K.
    sat_guideline_modes : bool
        True (default): cool-down -> sat_min and set-up -> reset, as G36 §5.16.2 intends;
        False: the library as coded (cool-down -> reset, set-up -> sat_min).
    sat_k, sat_Ti : float
        B.8 uTSup PI (0.05 /K, 600 s), reset to 0 on fan start.
    u_heating_max, u_cooling_min : float
        Split-range breakpoints (-0.25, +0.25); dampers switch at their mean.
    high_limit : float
        B.9 fixed dry-bulb high limit TCut (21 °C, climate 5A) when no
        ``economizer_high_limit`` is given.
    high_limit_hysteresis, econ_hold : float
        Re-enable below TCut - 1 K (and 1 kJ/kg below a fixed enthalpy limit); 600 s hold
        each way.
    economizer_high_limit : HighLimit, optional
        Economizer high limit (:mod:`vavlab.control.economizer`); None: fixed dry-bulb at
        ``high_limit``. :func:`vavlab.env.run.simulate` sets it from the weather file's
        climate zone.
    return_full_open_time, disable_delay : float
        On disable: return damper fully open 180 s; OA max to OA min after 15 s.
    min_oa_k, min_oa_Ti : float
        Minimum-OA damper limit PI (0.03, 120 s), occupied only: the trim on the feed-forward.
    min_oa_trim : float
        Bound of the PI trim on the damper limit signal (±0.2): the limit signal is the
        feed-forward (the signal at which the mixing box passes the setpoint at the measured
        supply flow, :class:`vavlab.hvac.mixing.OutdoorAirInverse` along the OA-min / return-max
        sequence) plus the trim.
    valve_threshold, valve_hysteresis, valve_delay, valve_min_on : float
        SystemHysteresis (0.1, 0.09, 30 s, 14 400 s).
    swt : ChilledWaterReset, optional
        SWT reset (the same curve as A2006 by default).
    zone_heating_k, zone_heating_Ti : float
        Zone heating loop PI of a reheat box (0.1 /K, 120 s, as the cooling loop).
    zone_dt_dis_max, zone_t_dis_min : float
        Reheat discharge setpoint at most THeaSet + 11 K; at least 10 °C in occupied mode.
    freeze_sat_low, freeze_sat_high, freeze_delay, freeze_sat_setpoint : float
        Stage 1 freeze protection (with ``design.heating``): on when the measured SAT has been
        below 4.4 °C for 300 s, off when above 7 °C for 300 s; meanwhile the OA damper is at
        its minimum and the heating coil holds the SAT at 6 °C at least.

    Attributes
    ----------
    sat_offset : float
        Supervisory adjustment [K] of the B.7 SAT setpoint (default 0), settable between steps:
        added where the setpoint is the T&R/OAT reset (occupied mode; set-up, and with
        ``sat_guideline_modes=False`` cool-down) and the sum clamped to the reset's range
        [``sat_min``, ``sat_max``]; warm-up, set-back, cool-down at ``sat_min``, the fan-off
        setpoint and freeze protection are untouched.
    chw_offset : float
        Supervisory adjustment [K] of the chilled-water supply setpoint of ``swt`` (default 0),
        settable between steps: added to the reset's output (not to its rate-limited state) and
        clamped to the chiller curves' leaving-water range :data:`vavlab.hvac.chiller.X_RANGE`
        (4–15 °C, the SWT action bounds of :mod:`vavlab.control.hybrid`).

    With both 0 (and ``cooling_setpoint_occupied`` unchanged) the commands are plain G36's, bit
    for bit (the offsets are not even added then). :meth:`info` reports the offsets applied at the
    last step (``applied_sat_offset``, ``applied_chw_offset``: the setpoints' change after the
    clamp, 0 where the offset does not act).
    """

    name = "g36"

    def __init__(
        self,
        *,
        schedule: StudySchedule | None = None,
        cooling_setpoint_occupied: float = 24.0,
        cooling_setpoint_unoccupied: float = 30.0,
        heating_setpoint_occupied: float = 20.0,
        heating_setpoint_unoccupied: float = 12.0,
        max_start_time: float = 10800.0,
        optimal_start_days: int = 3,
        optimal_start_default: float = 3600.0,
        setup_bound: float = 1.0,
        status_hysteresis: float = 0.1,
        freeze_on: float = 4.0,
        freeze_off: float = 7.0,
        zone_k: float = 0.1,
        zone_Ti: float = 120.0,
        zone_min_flow_ratio: float = 0.15,
        zone_oa_factor: float = 1.5,
        area_oa_rate: float = 0.3e-3,
        people_oa_rate: float = 2.5e-3,
        occupant_density: float = 0.05,
        request_period: float = 120.0,
        duct_sp0: float = 120.0,
        duct_sp_min: float = 25.0,
        duct_sp_max: float | None = None,
        duct_delay: float = 600.0,
        duct_period: float = 120.0,
        duct_ignore: int = 2,
        duct_trim: float = -12.0,
        duct_respond: float = 15.0,
        duct_max_respond: float = 32.0,
        sat_min: float = 12.0,
        sat_max: float = 18.0,
        sat_oat_min: float = 16.0,
        sat_oat_max: float = 21.0,
        sat_deadband: float = 26.0,
        sat_heating: float = 35.0,
        sat_delay: float = 600.0,
        sat_period: float = 120.0,
        sat_ignore: int = 2,
        sat_trim: float = 0.1,
        sat_respond: float = -0.2,
        sat_max_respond: float = -0.6,
        sat_guideline_modes: bool = True,
        sat_k: float = 0.05,
        sat_Ti: float = 600.0,
        u_heating_max: float = -0.25,
        u_cooling_min: float = 0.25,
        high_limit: float = 21.0,
        high_limit_hysteresis: float = 1.0,
        econ_hold: float = 600.0,
        economizer_high_limit: HighLimit | None = None,
        return_full_open_time: float = 180.0,
        disable_delay: float = 15.0,
        min_oa_k: float = 0.03,
        min_oa_Ti: float = 120.0,
        min_oa_trim: float = 0.2,
        valve_threshold: float = 0.1,
        valve_hysteresis: float = 0.09,
        valve_delay: float = 30.0,
        valve_min_on: float = 14400.0,
        swt: ChilledWaterReset | None = None,
        zone_heating_k: float = 0.1,
        zone_heating_Ti: float = 120.0,
        zone_dt_dis_max: float = 11.0,
        zone_t_dis_min: float = 10.0,
        freeze_sat_low: float = 4.4,
        freeze_sat_high: float = 7.0,
        freeze_delay: float = 300.0,
        freeze_sat_setpoint: float = 6.0,
    ) -> None:
        if not u_heating_max < 0.0 < u_cooling_min:
            raise ConfigError(f"need u_heating_max < 0 < u_cooling_min, got {u_heating_max}, {u_cooling_min}")
        if not sat_min < sat_max or not sat_oat_min < sat_oat_max:
            raise ConfigError(
                f"need sat_min < sat_max and sat_oat_min < sat_oat_max, got "
                f"{sat_min}, {sat_max}, {sat_oat_min}, {sat_oat_max}"
            )
        if not freeze_on < freeze_off:
            raise ConfigError(f"need freeze_on < freeze_off, got {freeze_on}, {freeze_off}")
        self.schedule = schedule if schedule is not None else StudySchedule()
        self._status = HVACStatusMemo()  # the schedule's HVAC status, memoised
        self.cooling_setpoint_occupied = float(cooling_setpoint_occupied)
        self.cooling_setpoint_unoccupied = float(cooling_setpoint_unoccupied)
        self.heating_setpoint_occupied = float(heating_setpoint_occupied)
        self.heating_setpoint_unoccupied = float(heating_setpoint_unoccupied)
        self.max_start_time = float(max_start_time)
        self.optimal_start_days, self.optimal_start_default = int(optimal_start_days), float(optimal_start_default)
        self.setup_bound, self.status_hysteresis = float(setup_bound), float(status_hysteresis)
        self.freeze_on, self.freeze_off = float(freeze_on), float(freeze_off)
        self.zone_k, self.zone_Ti = float(zone_k), float(zone_Ti)
        self.zone_min_flow_ratio, self.zone_oa_factor = float(zone_min_flow_ratio), float(zone_oa_factor)
        self.area_oa_rate, self.people_oa_rate = float(area_oa_rate), float(people_oa_rate)
        self.occupant_density = float(occupant_density)
        self.request_period = float(request_period)
        self.duct = dict(
            sp0=duct_sp0,
            sp_min=duct_sp_min,
            sp_max=duct_sp_max,
            delay=duct_delay,
            period=duct_period,
            n_ignore=duct_ignore,
            trim=duct_trim,
            respond=duct_respond,
            max_respond=duct_max_respond,
        )
        self.sat_tr = dict(
            sp0=sat_max,
            sp_min=sat_min,
            sp_max=sat_max,
            delay=sat_delay,
            period=sat_period,
            n_ignore=sat_ignore,
            trim=sat_trim,
            respond=sat_respond,
            max_respond=sat_max_respond,
        )
        self.sat_min, self.sat_max = float(sat_min), float(sat_max)
        self.sat_oat_min, self.sat_oat_max = float(sat_oat_min), float(sat_oat_max)
        self.sat_deadband, self.sat_heating = float(sat_deadband), float(sat_heating)
        self.sat_guideline_modes = bool(sat_guideline_modes)
        self.sat_k, self.sat_Ti = float(sat_k), float(sat_Ti)
        self.u_heating_max, self.u_cooling_min = float(u_heating_max), float(u_cooling_min)
        self.high_limit, self.high_limit_hysteresis = float(high_limit), float(high_limit_hysteresis)
        self.econ_hold = float(econ_hold)
        self.economizer_high_limit: HighLimit | None = economizer_high_limit
        self.return_full_open_time, self.disable_delay = float(return_full_open_time), float(disable_delay)
        self.min_oa_k, self.min_oa_Ti = float(min_oa_k), float(min_oa_Ti)
        if not 0.0 <= min_oa_trim <= 1.0:
            raise ConfigError(f"min_oa_trim must be in [0, 1], got {min_oa_trim}")
        self.min_oa_trim = float(min_oa_trim)
        self.valve = dict(
            on_threshold=valve_threshold, hysteresis=valve_hysteresis, delay=valve_delay, min_on=valve_min_on
        )
        self.swt = swt if swt is not None else ChilledWaterReset()
        self.zone_heating_k, self.zone_heating_Ti = float(zone_heating_k), float(zone_heating_Ti)
        self.zone_dt_dis_max, self.zone_t_dis_min = float(zone_dt_dis_max), float(zone_t_dis_min)
        if not freeze_sat_low < freeze_sat_high:
            raise ConfigError(f"need freeze_sat_low < freeze_sat_high, got {freeze_sat_low}, {freeze_sat_high}")
        self.freeze_sat_low, self.freeze_sat_high = float(freeze_sat_low), float(freeze_sat_high)
        self.freeze_delay, self.freeze_sat_setpoint = float(freeze_delay), float(freeze_sat_setpoint)
        #: Supervisory adjustments [K] (class doc), settable between steps; 0: plain G36.
        self.sat_offset = 0.0
        self.chw_offset = 0.0
        #: :meth:`info` reports the adjustments (set by a supervisor; plain G36's info, and so
        #: its result files, keep their columns).
        self.report_offsets = False
        #: The adjustments' effect at the last step [K] (after the clamps; 0 where they do not act).
        self.applied_sat_offset = 0.0
        self.applied_chw_offset = 0.0
        self.design: PlantDesign | None = None

    # ------------------------------------------------------------------ set-up
    def reset(self, design: PlantDesign, dt: float) -> None:
        if not dt > 0:
            raise ConfigError(f"dt must be > 0 s, got {dt!r}")
        n = design.n_zones
        if n < 1:
            raise ConfigError("design has no zones")
        if not design.oa_design_total > 0 or not design.oa_uncorrected > 0:
            raise ConfigError(
                "design.oa_design_total and oa_uncorrected must be > 0 m³/s, got "
                f"{design.oa_design_total}, {design.oa_uncorrected}"
            )
        heating = design.heating
        if heating is not None and len(heating.zone_heating_max_mass_flow) != n:
            raise ConfigError(
                f"design.heating.zone_heating_max_mass_flow has {len(heating.zone_heating_max_mass_flow)} values, "
                f"design has {n} zones: size the heating side for the same zones"
            )
        self.design, self.dt = design, float(dt)
        self._reheat = heating is not None
        self.zones: list[G36Zone] = []
        for i in range(n):
            v_max = float(design.zone_design_mass_flow[i]) / AIR_DENSITY
            v_min = max(self.zone_oa_factor * float(design.zone_min_oa[i]), self.zone_min_flow_ratio * v_max)
            area = float(design.floor_area[i])
            if heating is None:
                z = G36Zone(
                    v_max,
                    min(v_min, v_max),
                    self.area_oa_rate * area,
                    self.people_oa_rate * self.occupant_density * area,
                    k=self.zone_k,
                    Ti=self.zone_Ti,
                    sample_period=self.request_period,
                )
            else:
                z = G36Zone(
                    v_max,
                    min(v_min, v_max),
                    self.area_oa_rate * area,
                    self.people_oa_rate * self.occupant_density * area,
                    k=self.zone_k,
                    Ti=self.zone_Ti,
                    sample_period=self.request_period,
                    v_heat_max=float(heating.zone_heating_max_mass_flow[i]) / AIR_DENSITY,
                    heating_k=self.zone_heating_k,
                    heating_Ti=self.zone_heating_Ti,
                    dt_dis_max=self.zone_dt_dis_max,
                    t_dis_min=self.zone_t_dis_min,
                )
            self.zones.append(z)
        self._v_unc = float(design.oa_uncorrected)
        self._v_tot = float(design.oa_design_total)
        duct: dict[str, Any] = dict(self.duct)
        if duct["sp_max"] is None:
            duct["sp_max"] = float(design.duct_pressure_max)
        self._duct_max, self._duct_min = float(duct["sp_max"]), float(duct["sp_min"])
        self._tr_duct = TrimAndRespond(**duct)
        self._foh_duct = FirstOrderHold(self.request_period)
        sat_tr: dict[str, Any] = dict(self.sat_tr)
        self._tr_sat = TrimAndRespond(**sat_tr)
        self._req_clock = ZeroOrderHold(self.request_period)
        self._t_since_sample = 0.0
        self._opt_coo = OptimalStart(
            n, False, self.max_start_time, self.optimal_start_days, t_opt_default=self.optimal_start_default
        )
        self._opt_hea = OptimalStart(
            n, True, self.max_start_time, self.optimal_start_days, t_opt_default=self.optimal_start_default
        )
        h = self.status_hysteresis
        self._cd_hys = Hysteresis(-60.0, 0.0)
        self._wu_hys = Hysteresis(-60.0, 0.0)
        self._hot = [Hysteresis(-h, h) for _ in range(n)]
        self._cold = [Hysteresis(-h, h) for _ in range(n)]
        self._hot_avg = Hysteresis(-h, h)
        self._cold_avg = Hysteresis(-h, h)
        self._setup = self._setback = self._freeze = False
        self.mode = _UNO
        self._pi_sat = PI(self.sat_k, self.sat_Ti, -1.0, 1.0, reverse_acting=False, y_reset=0.0)
        trim = self.min_oa_trim
        self._pi_oa = PI(self.min_oa_k, self.min_oa_Ti, -trim, trim, reverse_acting=True, y_reset=0.0)
        self._oa_ff = OutdoorAirInverse(float(design.fan_nominal_mass_flow) / AIR_DENSITY, sequenced_dampers)
        self._v_bz = [z.v_area_oa + z.v_people_oa for z in self.zones]
        self._oa_at_min = 0
        limit = self.economizer_high_limit or HighLimit(FIXED_DRY_BULB, self.high_limit)
        self._hi_lim = HighLimitSwitch(limit, 0.0, self.high_limit_hysteresis, allowed_at_start=True)
        self._econ_hold = TrueFalseHold(self.econ_hold, self.econ_hold)
        self._econ_on = False
        self._t_dis = 1e9
        self._valve = SystemHysteresis(**self.valve)
        self.swt.reset()
        self._fre_on = TrueDelay(self.freeze_delay)
        self._fre_off = TrueDelay(self.freeze_delay)
        self._fre_low = Hysteresis(-0.25, 0.0)  # on freeze_sat_low - TSup: LessThreshold, h 0.25 K
        self._fre_high = Hysteresis(-0.25, 0.0)  # on TSup - freeze_sat_high: GreaterThreshold, h 0.25 K
        self._freeze_stage = 0
        self._h_sat = float("nan")
        self._vset = [0.0] * n
        self._last: tuple = ()

    # ------------------------------------------------------------------ B.2
    def _update_mode(self, tz: list[float], occupied: bool, t_next: float, dt: float) -> int:
        n = len(tz)
        sys_coo = self.mode in (_OCC, _CD)
        sys_hea = self.mode in (_OCC, _WU)
        t_opt_c = self._opt_coo.update(tz, self.cooling_setpoint_occupied, t_next, occupied, sys_coo, dt)
        t_opt_h = self._opt_hea.update(tz, self.heating_setpoint_occupied, t_next, occupied, sys_hea, dt)
        early = t_next <= self.max_start_time and not occupied
        cool_down = self._cd_hys.update(t_opt_c - t_next) and t_opt_c > 0.0 and early
        warm_up = self._wu_hys.update(t_opt_h - t_next) and t_opt_h > 0.0 and early
        if occupied or cool_down or warm_up:
            self._setup = self._setback = False
        else:
            # zone and group status (ZoneStatus / GroupStatus), needed in unoccupied mode only
            tcu, thu = self.cooling_setpoint_unoccupied, self.heating_setpoint_unoccupied
            hot, cold = self._hot, self._cold
            n_hot = n_cold = 0
            for i in range(n):
                if hot[i].update(tz[i] - tcu):
                    n_hot += 1
                if cold[i].update(thu - tz[i]):
                    n_cold += 1
            t_ave = sum(tz) / n
            hot_avg = self._hot_avg.update(t_ave - tcu)
            cold_avg = self._cold_avg.update(thu - t_ave)
            n_req = min(5, n)
            if self._setup:
                self._setup = max(tz) >= tcu - self.setup_bound
            else:
                self._setup = n_hot >= n_req or hot_avg
            if self._setback:
                self._setback = min(tz) <= thu + self.setup_bound
            else:
                self._setback = n_cold >= n_req or cold_avg
        if self._freeze:
            self._freeze = min(tz) <= self.freeze_off
        else:
            self._freeze = min(tz) < self.freeze_on
        if occupied:
            m = _OCC
        elif cool_down:
            m = _CD
        elif self._setup:
            m = _SU
        elif warm_up:
            m = _WU
        elif self._setback:
            m = _SB
        elif self._freeze:
            m = _FRE
        else:
            m = _UNO
        self.mode = m
        self._t_opt = max(t_opt_c, t_opt_h)
        return m

    # ------------------------------------------------------------------ step
    def predict(self, obs: ControlObservation) -> PlantCommands:
        if self.design is None:
            raise CallOrderError("call reset(design, dt) before predict()")
        dt = float(obs.dt)  # plain floats keep the block arithmetic fast (no numpy scalars)
        tz = obs.zone_temperature.tolist()
        n = len(tz)
        zones = self.zones
        if n != len(zones):
            raise InputError(f"zone_temperature has {n} values, design has {len(zones)} zones")
        t_out = float(obs.outdoor_drybulb)
        sched = self.schedule
        occupied, t_next = self._status.status(sched, obs.hour, obs.day_of_week, obs.holiday)
        pl = obs.plant
        if pl is not None:
            fan_proven = pl.fan_speed > 0.0
            t_sup = measured_sat(pl)
            v_out = float(pl.outdoor_air_volume_flow)
            v_sup = float(pl.supply_air_volume_flow)
            v_dis = pl.zone_volume_flow.tolist()
            dampers = pl.vav_damper.tolist()
        else:
            fan_proven, v_out, v_sup = False, 0.0, 0.0
            t_sup = sum(tz) / n
            v_dis = dampers = [0.0] * n
        reheat = self._reheat
        if reheat:
            # measured discharge air of the boxes (SAT where there is no reheat)
            t_dis = (
                pl.zone_discharge_temperature.tolist()
                if pl is not None and pl.zone_discharge_temperature is not None
                else [t_sup] * n
            )
        else:
            t_dis = []

        mode = self._update_mode(tz, occupied, t_next, dt)
        occ_sp = mode in (_OCC, _CD, _WU)
        t_coo = self.cooling_setpoint_occupied if occ_sp else self.cooling_setpoint_unoccupied
        t_hea = self.heating_setpoint_occupied if occ_sp else self.heating_setpoint_unoccupied
        fan_on = mode in _FAN_MODES

        # B.3-B.5 zones; requests from inputs sampled every request_period
        sample = self._req_clock.tick(dt)
        self._t_since_sample += dt
        n_sat = n_p = 0
        v_oa_sum = 0.0
        e_z = [1.0] * n
        vset = [0.0] * n
        vset_prev = self._vset
        for i in range(n):
            z, t = zones[i], tz[i]
            if reheat:
                uc, _, vset[i] = z.reheat_step(mode, t, t_coo, t_hea, t_sup, t_dis[i], dt)
            else:
                uc, vset[i] = z.step(mode, t, t_coo, t_sup, dt)  # cooling_loop + airflow_setpoint
            if sample:
                # the suppression samples the setpoint on the same 120 s clock and is only
                # read here, so it is advanced at the sample instants only
                z.suppression(t_coo, t, self._t_since_sample)
                z.requests(t, t_coo, uc, vset_prev[i], v_dis[i], dampers[i], self._t_since_sample)
            n_sat += z.sat_requests
            n_p += z.pressure_requests
            voz, voa = z.outdoor_air(mode, t_dis[i] if reheat else t_sup, t)
            if voz > 0.0:
                v_oa_sum += voa
                e_z[i] = voa / voz
        if sample:
            self._t_since_sample = 0.0
        self._vset = vset

        # B.6 duct static pressure T&R and first-order hold
        p_tr = self._tr_duct.update(n_p, fan_on, dt)
        p_set = self._foh_duct.update(p_tr, dt)
        p_set = self._duct_min if p_set < self._duct_min else (self._duct_max if p_set > self._duct_max else p_set)

        # B.7 SAT setpoint (the supervisory sat_offset acts where it is the reset's)
        self.applied_sat_offset = 0.0
        t_max = self._tr_sat.update(n_sat, fan_on, dt)
        t_reset = linear_map(t_out, self.sat_oat_min, self.sat_oat_max, t_max, self.sat_min)
        if not fan_on:
            t_sat_set = self.sat_deadband
        elif mode in (_WU, _SB):
            t_sat_set = self.sat_heating
        elif mode == _OCC:
            t_sat_set = self._adjusted_sat(t_reset)
        elif mode == _CD:
            t_sat_set = self.sat_min if self.sat_guideline_modes else self._adjusted_sat(t_reset)
        elif mode == _SU:
            t_sat_set = self._adjusted_sat(t_reset) if self.sat_guideline_modes else self.sat_min
        else:
            t_sat_set = self.sat_deadband

        # reheat boxes: discharge air temperature setpoints (DamperValves.mo)
        dis_set: np.ndarray | None = None
        if reheat:
            dis_set = np.array([zones[i].discharge_setpoint(mode, t_sat_set, t_hea, t_dis[i]) for i in range(n)])
            # stage 1 freeze protection (G36 §5.16.12.1) on the measured SAT, fan proven on
            if self._freeze_stage == 0:
                low = self._fre_low.update(self.freeze_sat_low - t_sup) and fan_proven
                if self._fre_on.update(low, dt):
                    self._freeze_stage = 1
                    self._fre_off.reset()
            else:
                high = self._fre_high.update(t_sup - self.freeze_sat_high) or not fan_on
                if self._fre_off.update(high, dt):
                    self._freeze_stage = 0
                    self._fre_on.reset()

        # B.10 minimum OA setpoint and B.9 damper limits (occupied, fan proven on)
        lim_on = fan_proven and mode == _OCC
        if lim_on:
            # every zone is occupied here (mode _OCC): V_ou and V_ot(t) of 62.1 (kpi.ventilation)
            v_ou = min(self._v_unc, v_oa_sum)
            v_eff = anticipated_oa_requirement(self._v_bz, e_z, v_dis, vset, v_ou, self._v_tot)
            # feed-forward: the limit signal that passes v_eff at the supply flow (the smaller of
            # the measured one and the sum of the box setpoints now sent, which the boxes reach
            # within the step: the larger signal); the PI loop on the measured OA flow trims it
            # within ±min_oa_trim [V_ot,design]
            pi_oa = self._pi_oa
            if self._oa_at_min >= 2:  # the measured flow is that of dampers at the limits: trim
                pi_oa.update(v_eff / self._v_tot, v_out / self._v_tot, dt, trigger=True)
            y_lim = self._oa_ff(v_eff + pi_oa.y * self._v_tot, min(v_sup, sum(vset)))
            oa_min = linear_map(y_lim, 0.0, 0.5, 0.0, 1.0)
            ret_max = linear_map(y_lim, 0.5, 1.0, 1.0, 0.0)
            oa_max, ret_min = 1.0, 0.0
        else:
            self._pi_oa.reset()
            v_eff = y_lim = 0.0
            oa_min = oa_max = 0.0
            ret_min = ret_max = 1.0

        # B.9 enable: the high limit (G36 intent: disable above TCut)
        t_ret = float(pl.return_air_temperature) if pl is not None else sum(tz) / n
        below = self._hi_lim.update(t_out, float(obs.outdoor_humidity_ratio), t_ret)
        allowed = self._econ_hold.update(below, dt)
        econ = allowed and fan_proven
        if econ:
            self._t_dis = 0.0
        else:
            self._t_dis = (self._t_dis + dt) if not self._econ_on else 0.0
        self._econ_on = econ
        if not econ:
            if self._t_dis >= self.disable_delay - 1e-6:
                oa_max = oa_min
            if self._t_dis < self.return_full_open_time - 1e-6:
                ret_min = ret_max = 1.0
            else:
                ret_min = ret_max
        if reheat and self._freeze_stage:
            # stage 1 freeze protection: the OA damper at its minimum position
            oa_max, ret_min = oa_min, ret_max

        # B.8 uTSup and the split range
        if fan_on:
            u = self._pi_sat.update(t_sat_set, t_sup, dt, trigger=True)
        else:
            self._pi_sat.reset()
            u = 0.0
        u_mid = 0.5 * (self.u_heating_max + self.u_cooling_min)
        oa = linear_map(u, self.u_heating_max, u_mid, oa_min, oa_max)
        ret = linear_map(u, u_mid, self.u_cooling_min, ret_max, ret_min)
        y_coo = linear_map(u, self.u_cooling_min, 1.0, 0.0, 1.0)
        if reheat and (mode == _WU or mode == _SB):
            # warm-up and set-back only heat (SAT setpoint Max_HeaSAT, the heating coil holds
            # it): the loop's reset to 0 at the fan start, with the SAT ~20 K below its setpoint,
            # leaves an integral that swings u into the cooling segment for ~25 min while the
            # measured SAT catches up, and the chilled water would cool the heated air
            y_coo = 0.0
        oa = min(oa, oa_max)
        ret = max(ret, ret_min)
        if not fan_on:
            oa, ret = 0.0, 1.0
        # consecutive steps with the dampers at the minimum limits: the measured OA flow (of the
        # previous step's dampers) shows the limits' flow from the second on; the trim runs only
        # then and holds while the economizer opens wider or the fan starts
        at_min = lim_on and v_sup > 0.05 * self._oa_ff.v_nominal and oa <= oa_min + 1e-9 and ret >= ret_max - 1e-9
        self._oa_at_min = self._oa_at_min + 1 if at_min else 0

        valve = self._valve.update(y_coo, fan_on, dt)
        t_chws = self.swt.update(t_out, fan_on, dt)
        off = self.chw_offset
        if off != 0.0:
            t_adj = t_chws + off
            lo, hi = X_RANGE
            t_adj = lo if t_adj < lo else (hi if t_adj > hi else t_adj)
            self.applied_chw_offset = t_adj - t_chws
            t_chws = t_adj
        else:
            self.applied_chw_offset = 0.0

        # AHU heating coil (holds the SAT at least at its setpoint; NaN: off): where G36 opens
        # the heating valve, the SAT loop's heating segment (u < uHea_max, the economizer at
        # its minimum), warm-up and set-back (SAT at Max_HeaSAT), stage 1 freeze protection
        h_sat = float("nan")
        if reheat:
            if fan_on and (u < self.u_heating_max or mode == _WU or mode == _SB):
                h_sat = t_sat_set
            if self._freeze_stage and fan_on:
                h_sat = self.freeze_sat_setpoint if not h_sat >= self.freeze_sat_setpoint else h_sat
        self._h_sat = h_sat

        self._last = (
            mode,
            t_coo,
            p_tr,
            p_set,
            n_p,
            t_max,
            t_sat_set,
            n_sat,
            u,
            v_eff,
            y_lim,
            oa_min,
            econ,
            oa,
            ret,
            y_coo,
            valve,
            t_chws,
            self._t_opt,
            occupied,
            t_next,
        )
        if reheat:
            return PlantCommands(fan_on, p_set, np.array(vset), oa, ret, valve, t_chws, h_sat, dis_set)
        return PlantCommands(fan_on, p_set, np.array(vset), oa, ret, valve, t_chws)

    def _adjusted_sat(self, t_reset: float) -> float:
        """The reset's SAT setpoint moved by :attr:`sat_offset`, clamped to [sat_min, sat_max]
        (unchanged, not even added to, at offset 0); records the change applied."""
        off = self.sat_offset
        if off == 0.0:
            self.applied_sat_offset = 0.0
            return t_reset
        t = t_reset + off
        lo, hi = self.sat_min, self.sat_max
        t = lo if t < lo else (hi if t > hi else t)
        self.applied_sat_offset = t - t_reset
        return t

    def info(self) -> dict[str, float]:
        """Mode, setpoints, request counts and loop outputs of the last step.

        With ``design.heating`` also ``heating_sat_setpoint`` (NaN: coil off) and
        ``freeze_stage`` (0 or 1). With :attr:`report_offsets` (a supervisor sets it) also
        ``sat_offset``, ``chw_offset`` (the adjustments set) and ``applied_sat_offset``,
        ``applied_chw_offset`` (their effect after the clamps).
        """
        keys = (
            "mode",
            "cooling_setpoint",
            "duct_pressure_tr",
            "duct_pressure_setpoint",
            "pressure_requests",
            "sat_t_max",
            "sat_setpoint",
            "sat_requests",
            "u_sat",
            "min_oa_setpoint",
            "y_min_oa",
            "oa_damper_min",
            "economizer_enabled",
            "oa_damper",
            "return_damper",
            "y_cooling",
            "cooling_valve",
            "chw_setpoint",
            "optimal_start_time",
            "hvac_available",
            "time_to_next_start",
        )
        out = {k: float(v) for k, v in zip(keys, self._last)}
        if self.report_offsets:
            out.update(
                sat_offset=self.sat_offset,
                chw_offset=self.chw_offset,
                applied_sat_offset=self.applied_sat_offset,
                applied_chw_offset=self.applied_chw_offset,
            )
        if self._reheat and self._last:
            out["heating_sat_setpoint"] = self._h_sat
            out["freeze_stage"] = float(self._freeze_stage)
        return out


__all__ = ["Guideline36Controller", "G36Mode"]
