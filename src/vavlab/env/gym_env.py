"""Gymnasium environment of the paper's DRL supervisory controller (``vavlab/AHUSupervisory-v0``).

One ``step`` = 30 min of HVAC operating time. The agent's three actions (SWT setpoint, OA
damper, cooling valve; physical units, see :mod:`vavlab.control.hybrid`) are held while the
plant runs at its HVAC step with the hybrid controller (A2006 fan and VAV logic). Time
outside operating hours (nights, weekends, EnergyPlus warm-up) runs with the expert schedule
(A2006, system off) and is skipped over: the next observation is that of the next operating
instant. An episode is the whole run period (default July), or some of its days with
``reset(options={"period": "07-03..07-09"})`` (the same plant sizing and design). Its end is a time limit, not a
terminal state of the plant: the last step returns ``terminated=False, truncated=True``, so a
learner bootstraps through it (SB3 stores it as ``TimeLimit.truncated``).

Every step's ``info`` also says what the skipped off-hours were: ``off_hours_h`` (hours of
non-operating time between this step's end and the next observation: 0 inside a day, 11 h
over an ordinary night, 59 h over a weekend) and ``day_end`` (True when it is > 0). The
``"vavlab"`` observation variant (:mod:`vavlab.env.observation`) carries the day of week, the
hours since today's start and the length of the last off period, so a night and a weekend
transition do not alias, and the heating coil and reheat loads (fractions of their design
duties) and the share of zones in reheat; ``"paper"`` (default) is Table 3 exactly.

With ``actions="extended"`` the agent has a fourth action, the common zone
cooling-setpoint offset [K] (−1 to +1 K; :mod:`vavlab.control.hybrid`), added to A2006's
occupied cooling setpoint while the action is held; ``info["applied_zone_offset"]`` is the
offset applied over the step (0 with the paper's three actions). The reward's ZAT term stays
measured from the fixed ``cooling_setpoint`` (24 °C, the 23–25 °C band), not from the moved
setpoint: a warmer zone costs what it costs.

With ``actions="g36"`` the plant runs Guideline 36 (:class:`~vavlab.control.g36.Guideline36Controller`
with the climate's economizer high limit, as ``vavlab simulate --controller g36`` runs it) and
the agent's three actions are offsets of G36's own set points (SAT setpoint ±2 K, chilled-water
supply setpoint ±3 K, occupied zone cooling setpoint ±1 K; :mod:`vavlab.control.hybrid`): the
zero action, the Box's centre, is plain G36 and so is :meth:`AHUSupervisoryEnv.expert_step`;
``info["applied_action"]`` is the offsets' mean effect over the step (after G36's clamps).

Reward: Eq. 2 of the paper (:mod:`vavlab.env.reward`), every term in ``info``:
``energy_fan_kWh``, ``energy_chiller_kWh``, ``energy_heating_kWh`` (the boiler's fuel, 0 in the
cooling season), ``zat_violation``, ``sat_violation``. ``info`` also
has ``comfort_Kh``: the step's occupied zone-air deviation from the 23–25 °C band, summed over
zones and zone steps [K·h] (the KPIs' measure: BOPTEST tdis × zones; not from the setpoint,
not counting the unoccupied start-up hours), for learning rewards aligned with the KPIs.
For the cost objective (:func:`vavlab.env.reward.cost_energy_term`) ``info`` has
``energy_cost_usd`` (each HVAC step's electric energy × the price of its clock hour under
``spec.cost``, :mod:`vavlab.kpi.cost`) and ``peak_rise_kW`` (the step's rise of the running
monthly peak of the clock-aligned 15-min demand, :class:`vavlab.env.reward.MonthlyPeak`, over
the HVAC steps of the agent's steps; the open window is closed at each day's and the episode's
end; the skipped off-hours, A2006 with the system off, are not counted).
Actions outside the action space are clipped (``info["clipped"]`` counts the clipped
components, ``info["clipped_total"]`` the episode total); NaN or infinite actions raise
ValueError.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from vavlab.building import prepare_model
from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.base import ControlObservation
from vavlab.control.economizer import high_limit_for_climate, set_high_limit
from vavlab.control.g36 import Guideline36Controller
from vavlab.control.hybrid import (
    HeldAction,
    HybridController,
    SupervisoryActionSpace,
    check_actions,
    min_oa_damper_position,
)
from vavlab.control.schedule import StudySchedule
from vavlab.env.observation import check_variant, observation_names, observation_space, observation_vector
from vavlab.env.reward import MonthlyPeak, reward, sat_violation_term, zat_violation_term
from vavlab.env.run import check_period, prepare_building, size_from_spec
from vavlab.env.system import HVACSystem
from vavlab.errors import CallOrderError, ConfigError, InputError, ModelCompatibilityError
from vavlab.hvac.types import PlantDesign
from vavlab.kpi.metrics import J_PER_KWH, band_deviation
from vavlab.spec import Period, RunSpec
from vavlab.weather import OutdoorForecast, read_epw
from vavlab.weather.climate import climate_zone_for_weather

__all__ = ["AHUSupervisoryEnv", "min_oa_damper_position"]  # the bound lives in vavlab.control.hybrid


class AHUSupervisoryEnv(gym.Env):
    """The DRL supervisory control environment.

    Parameters
    ----------
    spec : RunSpec, optional
        Episode period, weather, building, HVAC step, zone steps per hour and forecast error
        (default ``RunSpec()``: July, Chicago O'Hare TMY3, the generated small office). The
        forecast noise of an episode is seeded by ``reset(seed=...)``, not by ``spec.seed``.
    control_step_s : float
        Agent step [s] (1800).
    cooling_setpoint : float
        T_set of the reward's ZAT term and of A2006 [°C].
    schedule : StudySchedule, optional
        The one schedule of the A2006 controller, the observations and the operating
        instants (default: :class:`~vavlab.control.schedule.StudySchedule`).
    work_dir : path, optional
        Folder for the prepared model and EnergyPlus output (default: a temporary folder).
    observation : str
        Observation variant, ``"paper"`` (Table 3, 25 values), ``"vavlab"`` (Table 3 and
        three calendar and three heating features, 31 values) or ``"portable"`` (zone aggregates, 24 values on
        any building); see :mod:`vavlab.env.observation`.
    actions : str
        Action set, ``"paper"`` (SWT, OA damper, cooling valve), ``"extended"`` (and the
        zone cooling-setpoint offset [K]) or ``"g36"`` (offsets [K] of Guideline 36's SAT,
        chilled-water and zone cooling setpoints, G36 running the plant); see
        :mod:`vavlab.control.hybrid`.
    """

    metadata = {"render_modes": []}

    def __init__(
        self,
        spec: RunSpec | None = None,
        *,
        control_step_s: float = 1800.0,
        cooling_setpoint: float = 24.0,
        schedule: StudySchedule | None = None,
        work_dir: str | Path | None = None,
        observation: str = "paper",
        actions: str = "paper",
    ) -> None:
        super().__init__()
        self.observation_variant = check_variant(observation)
        actions = check_actions(actions)
        # (not ``self.spec``: gymnasium's Env.spec is the registration EnvSpec)
        self.run_spec = spec = spec or RunSpec()
        if control_step_s < spec.hvac_step_s:
            raise ConfigError(f"control_step_s ({control_step_s} s) must be >= hvac_step_s ({spec.hvac_step_s} s)")
        self.weather = read_epw(spec.weather)
        self._perfect_forecast: OutdoorForecast | None = None
        check_period(self.weather, spec)
        # the economizer high limit of the weather's climate zone, as vavlab.simulate applies it
        climate = climate_zone_for_weather(self.weather, spec.climate_zone)
        self.economizer_high_limit = high_limit_for_climate(climate.zone, spec.economizer_high_limit)
        self._tmp = None
        if work_dir is None:
            self._tmp = tempfile.TemporaryDirectory(prefix="vavlab-env-")
            work_dir = self._tmp.name
        self.work_dir = Path(work_dir)
        study_model = prepare_building(spec, self.work_dir / "model", epw=self.weather.path)
        self.model = study_model.prepared
        self._episode_model: Path = self.model.idf_path  # the model of the episode's period
        self._period_models: dict[Period, Path] = {spec.period: self.model.idf_path}
        # the plant sizing of the spec (loads: one EnergyPlus design-day run, here, once)
        self.sizing = size_from_spec(spec, study_model, self.weather.path, self.work_dir / "sizing")
        self.control_step_s = float(control_step_s)
        self.hvac_step_s = float(spec.hvac_step_s)
        self.forecast_noise_std = float(spec.forecast_noise_std)
        self.cooling_setpoint = float(cooling_setpoint)
        self.schedule = schedule if schedule is not None else StudySchedule()
        self._system: HVACSystem | None = None
        self.controller: HybridController | None = None
        self._obs: ControlObservation | None = None
        # Spaces need the plant design, which comes from EnergyPlus's zone geometry: size once.
        self.design = self._probe_design()
        self.observation_space = observation_space(self.design, self.observation_variant)
        self.names = observation_names(self.design, self.observation_variant)
        self.actions = SupervisoryActionSpace.for_design(self.design, actions=actions)
        self.action_space = spaces.Box(low=self.actions.low, high=self.actions.high, dtype=np.float32)
        self._clipped_total = 0
        self._last_vector: np.ndarray = np.zeros(0, dtype=np.float32)
        self._prices = hourly_price_array(spec)
        self._peak = MonthlyPeak()

    # ------------------------------------------------------------------ internals
    def _new_system(self, seed: int | None) -> HVACSystem:
        if self.forecast_noise_std > 0:
            forecast = OutdoorForecast(self.weather, noise_std=self.forecast_noise_std, seed=seed)
        else:  # a perfect forecast holds no random state: one for all episodes, with its memo
            if self._perfect_forecast is None:
                self._perfect_forecast = OutdoorForecast(self.weather)
            forecast = self._perfect_forecast
        return HVACSystem(
            self._episode_model,
            self.weather.path,
            self.work_dir / "eplus",
            self.model.zones,
            forecast=forecast,
            schedule=self.schedule,
            config=self.sizing.system_config(self.hvac_step_s, self.run_spec),
        )

    def _probe_design(self) -> PlantDesign:
        system = self._new_system(seed=0)
        try:
            system.reset()
            assert system.design is not None
            return system.design
        finally:
            system.close()

    def _operating(self, obs: ControlObservation) -> bool:
        assert self.controller is not None
        sched = self.controller.base.schedule
        return (not obs.warmup) and sched.hvac_available(obs.hour, obs.day_of_week, obs.holiday)

    def _skip_to_operating(self) -> None:
        """Run the expert schedule until the next operating instant (or the end)."""
        assert self._system is not None and self.controller is not None
        if self._obs is None or self._operating(self._obs):
            return
        self.controller.hold(None)
        self._obs = self._system.advance(self.controller, until=self._operating)

    def _advance(self, action: HeldAction | None) -> dict[str, Any]:
        """Hold ``action`` (None = the base, A2006 or G36, decides) for one control step of operating time."""
        assert self._system is not None and self.controller is not None and self._obs is not None
        system, ctrl = self._system, self.controller
        ctrl.hold(action)
        dt = system.dt
        n_sub = system.steps_per_zone_step
        acc = {"fan": 0.0, "chiller": 0.0, "heating": 0.0, "n": 0, "cost": 0.0, "rise": 0.0}
        prices, peak = self._prices, self._peak
        applied = np.zeros(4)  # SWT, damper, valve (g36: the three offsets), zone offset
        zat_samples: list[np.ndarray] = []
        occupied: list[bool] = []
        sat_samples: list[float] = []
        schedule = self.schedule

        def on_hvac_step(o: ControlObservation, _cmd: Any, state: Any) -> None:
            sub = system.substep
            if sub == 0 and acc["n"]:
                zat_samples.append(o.zone_temperature)  # end of the previous zone step
                occupied.append(schedule.occupied(o.hour, o.day_of_week, o.holiday))
            acc["fan"] += state.fan_power * dt
            acc["chiller"] += state.chiller_power * dt
            acc["heating"] += state.boiler_fuel_power * dt
            acc["n"] += 1
            if not o.warmup:
                power = state.fan_power + state.chiller_power
                start_s = second_of_year(o.month, o.day, o.hour)
                price = prices[int(start_s // 3600.0)]
                if price != price:  # NaN: a partial tariff
                    raise InputError(_missing_price(start_s))
                acc["cost"] += power * dt / J_PER_KWH * price
                acc["rise"] += peak.add(start_s, dt, power, o.month)
            applied[:3] += ctrl.applied
            applied[3] += ctrl.applied_offset
            if sub == n_sub - 1:
                sat_samples.append(state.supply_air_temperature)

        zone_steps = max(int(round(self.control_step_s / system.zone_state.timestep_s)), 1)
        self._obs = system.advance(
            ctrl, until=lambda o: not self._operating(o), zone_steps=zone_steps, on_hvac_step=on_hvac_step
        )
        if self._obs is not None:
            end = self._obs.zone_temperature
            end_occupied = schedule.occupied(self._obs.hour, self._obs.day_of_week, self._obs.holiday)
        else:
            assert system.last_zone_state is not None
            end = system.last_zone_state.zone_temperature
            end_occupied = bool(occupied[-1]) if occupied else False
        if acc["n"]:
            zat_samples.append(end)
            occupied.append(end_occupied)
        e_fan, e_ch = acc["fan"] / J_PER_KWH, acc["chiller"] / J_PER_KWH
        e_heat = acc["heating"] / J_PER_KWH
        zat = zat_violation_term(np.array(zat_samples), self.cooling_setpoint) if zat_samples else 0.0
        sat = sat_violation_term(np.array(sat_samples)) if sat_samples else 0.0
        zone_step_h = system.zone_state.timestep_s / 3600.0
        comfort = (
            float(band_deviation(np.array(zat_samples)[np.array(occupied)]).sum()) * zone_step_h
            if any(occupied)
            else 0.0
        )
        return {
            "comfort_Kh": comfort,
            "energy_fan_kWh": e_fan,
            "energy_chiller_kWh": e_ch,
            "energy_heating_kWh": e_heat,
            "zat_violation": zat,
            "sat_violation": sat,
            "reward": reward(e_fan, e_ch, zat, sat, e_heat),
            "energy_cost_usd": acc["cost"],
            "peak_rise_kW": acc["rise"],
            "applied_action": (applied / max(acc["n"], 1))[: len(self.actions.names)],
            "applied_zone_offset": float(applied[3] / max(acc["n"], 1)),
            "hvac_steps": acc["n"],
        }

    def _vector(self) -> np.ndarray:
        if self._obs is None:  # episode over: a terminal observation inside the space
            box = self.observation_space
            assert isinstance(box, spaces.Box)
            return np.clip(self._last_vector, box.low, box.high)
        self._last_vector = self._observe(self._obs)
        return self._last_vector

    def _observe(self, obs: ControlObservation) -> np.ndarray:
        return observation_vector(obs, self.design, variant=self.observation_variant, schedule=self.schedule)

    @property
    def control_observation(self) -> ControlObservation | None:
        """What a controller sees at the current decision (None after the episode's end)."""
        return self._obs

    def _skip_with_gap(self) -> float:
        """:meth:`_skip_to_operating`; returns the skipped non-operating time [h]."""
        before = self._obs
        self._skip_to_operating()
        if before is None or self._obs is None or self._obs is before:
            return 0.0
        return max(self._obs.time_s - before.time_s, 0.0) / 3600.0

    def _time_info(self) -> dict[str, Any]:
        if self._obs is None:
            return {}
        o = self._obs
        return {"month": o.month, "day": o.day, "hour": o.hour, "day_of_week": o.day_of_week}

    # ------------------------------------------------------------------ gymnasium API
    def _episode_period(self, options: dict[str, Any] | None) -> Path:
        """The prepared model of the period of ``options["period"]`` (default: the spec's)."""
        options = dict(options or {})
        value = options.pop("period", None)
        if options:
            raise ConfigError(f"unknown reset option(s) {sorted(options)}. Fix: the one option is 'period'")
        whole = self.run_spec.period
        period = whole if value is None else Period.of(value)
        if not (whole.first <= period.first and period.last <= whole.last):
            raise ConfigError(
                f"episode period {period} is not within the environment's period {whole}. Fix: give days of "
                f"{whole}, or an environment over a longer period"
            )
        if period not in self._period_models:  # the prepared model again, over the episode's days
            model = prepare_model(
                self.model.idf_path,
                self.work_dir / "model" / f"episode-{period.start}-{period.end}.idf",
                run_period=period.as_tuple(),
                timesteps_per_hour=self.run_spec.timesteps_per_hour,
                output_frequency="Hourly",
            )
            if model.zones != self.model.zones:  # preparing a prepared model keeps it (prepare_model)
                raise ModelCompatibilityError(f"the episode model's zones {model.zones} differ from {self.model.zones}")
            self._period_models[period] = model.idf_path
        return self._period_models[period]

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        """Start an episode; ``options={"period": "07-03..07-09"}`` runs it over those days of the
        spec's period only (the same plant sizing and design; default: the whole period)."""
        super().reset(seed=seed)
        self.close_system()
        self._episode_model = self._episode_period(options)
        noise_seed = int(self.np_random.integers(0, 2**31 - 1))
        self._system = self._new_system(seed=noise_seed)
        base: ASHRAE2006Controller | Guideline36Controller
        if self.actions.actions == "g36":
            base = Guideline36Controller(cooling_setpoint_occupied=self.cooling_setpoint, schedule=self.schedule)
        else:
            base = ASHRAE2006Controller(cooling_setpoint_occupied=self.cooling_setpoint, schedule=self.schedule)
        self.controller = HybridController(
            base, control_step_s=self.control_step_s, name="drl", actions=self.actions.actions
        )
        set_high_limit(self.controller, self.economizer_high_limit)
        self._obs = self._system.reset()
        assert self._system.design is not None
        self.controller.reset(self._system.design, self._system.dt)
        self._clipped_total = 0
        self._peak = MonthlyPeak()
        self._last_vector = self._observe(self._obs)
        self._skip_to_operating()
        return self._vector(), self._time_info()

    def _check_action(self, action: np.ndarray) -> tuple[HeldAction, int]:
        a = np.asarray(action, dtype=float).reshape(-1)
        n = len(self.actions.names)
        if a.shape != (n,):
            units = {
                "swt": "SWT [°C]",
                "damper": "damper [-]",
                "valve": "valve [-]",
                "zone_offset": "zone offset [K]",
                "sat_offset": "SAT offset [K]",
                "chw_offset": "CHW offset [K]",
            }
            raise InputError(
                f"action must have {n} values ({', '.join(units[k] for k in self.actions.names)};"
                f" action set '{self.actions.actions}'), got shape {a.shape}"
            )
        if not np.all(np.isfinite(a)):
            raise InputError(
                f"action contains NaN or infinite values: {a.tolist()}; expected finite values "
                f"in [{self.actions.low.tolist()}, {self.actions.high.tolist()}]"
            )
        clipped = np.clip(a, self.actions.low, self.actions.high)
        n_clipped = int(np.sum(np.abs(clipped - a) > 1e-6))
        return self.actions.from_array(clipped), n_clipped

    def step(self, action: np.ndarray):
        if self._system is None or self._obs is None:
            raise CallOrderError("step() called before reset() or after the episode ended; call reset()")
        act, n_clipped = self._check_action(action)
        self._clipped_total += n_clipped
        info = self._advance(act)
        info["held_action"] = self.actions.to_array(act)
        return self._finish_step(info, n_clipped)

    def _finish_step(self, info: dict[str, Any], n_clipped: int):
        gap = self._skip_with_gap()
        truncated = self._obs is None
        if gap > 0.0 or truncated:  # the day's (or episode's) last demand window closes
            info["peak_rise_kW"] += self._peak.flush()
        info.update(
            clipped=n_clipped,
            clipped_total=self._clipped_total,
            off_hours_h=gap,
            day_end=gap > 0.0,
            **self._time_info(),
        )
        # The end of the period is a time limit (truncated), never a terminal state.
        obs = self._vector()
        if truncated:
            self.close_system()
        return obs, float(info["reward"]), False, truncated, info

    def expert_step(self):
        """One control step with A2006 deciding all actions (for the imitation warm start);
        with ``actions="g36"`` plain G36 (all offsets 0).

        Returns the same tuple as :meth:`step`; ``info["applied_action"]`` holds the mean SWT
        setpoint, OA damper and cooling valve that A2006 applied during the step (g36: the
        offsets applied, 0).
        """
        if self._system is None or self._obs is None:
            raise CallOrderError("expert_step() called before reset() or after the episode ended; call reset()")
        info = self._advance(None)
        return self._finish_step(info, 0)

    def close_system(self) -> None:
        if self._system is not None:
            self._system.close()
            self._system = None
        self._obs = None

    def close(self) -> None:
        self.close_system()
        if self._tmp is not None:
            self._tmp.cleanup()
            self._tmp = None
        super().close()


#: Day of the year of each month's first day, 0-based (:data:`vavlab.spec.MODEL_YEAR`, not a leap year).
_DAY_OF_YEAR = dict(zip(range(1, 13), np.cumsum([0, 31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30]).tolist()))


def second_of_year(month: int, day: int, hour: float) -> float:
    """Seconds since 1 January 00:00 of the instant ``hour`` [h, fractional] of ``month``/``day``
    (rounded to the millisecond, so an HVAC step's start lies in its clock hour)."""
    return round((_DAY_OF_YEAR[int(month)] + int(day) - 1) * 86400.0 + float(hour) * 3600.0, 3)


def hourly_price_array(spec: RunSpec) -> np.ndarray:
    """The price [$/kWh] of every hour of the year under ``spec.cost`` (NaN where a tariff has none)."""
    from vavlab.kpi.cost import HOURS_PER_YEAR, hourly_prices

    return hourly_prices(spec.cost.price).reindex(range(HOURS_PER_YEAR)).to_numpy(dtype=float)


def _missing_price(start_s: float) -> str:
    hour = int(start_s // 3600.0)
    return (
        f"the tariff has no price for hour of year {hour}, which the episode needs. Fix: give prices for "
        "every hour of the run period"
    )
