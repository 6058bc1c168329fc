"""Sweep specification (TOML) and its expansion into trials.

A spec names the *axes* of a sweep (each a list; the sweep is their Cartesian product), the
*fixed* settings (one value each) and, for ``controller = "drl"``, named training *presets*::

    name = "quick"                      # optional, shown in summary.md

    [axes]
    controller = ["a2006", "g36"]       # a2006, g36, drl; a2006/g36 with a fixed offset: "g36+0.5K"
    weather = ["default", "USA_FL_Tampa.Intl.AP.722110_TMY3.epw"]
    seed = [0, 1, 2, 3, 4]

    [fixed]
    period = "07-03..07-05"             # MM-DD..MM-DD, both days included (vavlab.spec.Period)
    hvac_step_s = 60.0

    [presets.short]                     # TrainConfig fields (vavlab.rl.config), drl only
    episodes = 3

Axes (in ``[axes]`` as lists, or in ``[fixed]`` as one value): ``controller``, ``preset``,
``seed``, ``weather``, ``building``, ``period``, ``actions``. ``actions`` (``"paper"``,
``"extended"`` or ``"g36"``, :data:`vavlab.control.hybrid.ACTION_SETS`) is the DRL action set: it
overrides the preset's ``actions`` and, for ``"extended"`` and ``"g36"``, shows in the trial's
preset label as ``PRESET+extended`` / ``PRESET+g36`` (so the sets' trials group apart);
baselines ignore it. A fixed
zone cooling-setpoint offset of a baseline is in its name (``"a2006+0.5K"``, ``"g36+1K"``;
:func:`vavlab.controllers.parse_offset_name`). Fixed-only settings: ``hvac_step_s``,
``timesteps_per_hour``, ``forecast_noise_std``, ``sizing`` (``"auto"``, ``"loads"`` or
``"ach"``, :attr:`vavlab.spec.RunSpec.sizing`) and ``ach``, and the pricing of the cost KPIs
(:class:`vavlab.spec.CostSettings`, as ``--price`` and ``--demand-charge``): ``price`` (a
scenario ``"constant"``, ``"dynamic"``, ``"highly_dynamic"`` or the path of a CSV of hourly
prices, relative to the spec file's folder; its content is part of the trial's identity) and
``demand_charge`` [$/kW per month]; a preset's ``objective = "cost"`` trains on that price.
Defaults: controller a2006, seed 0, the default weather and building, period 07-01..07-31, the
constant price and no demand charge (trials without ``price`` or ``demand_charge`` keep the
ids of earlier versions).

Files: ``weather`` is ``"default"`` (Chicago O'Hare TMY3), a path (relative paths are taken
from the spec file's folder) or the name of a file in EnergyPlus's ``WeatherData`` folder;
``building`` is ``"default"`` (the generated DOE small office) or a path to an IDF.
Baselines ignore training presets: a2006/g36 trials are not repeated per preset.
"""

from __future__ import annotations

import itertools
import tomllib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from vavlab.control.hybrid import ACTION_SETS
from vavlab.errors import ConfigError, InputFileError
from vavlab.io.layout import trial_name
from vavlab.io.stages import file_digest, inputs_hash
from vavlab.spec import Period

AXES = ("controller", "preset", "seed", "weather", "building", "period", "actions")
FIXED_ONLY = ("hvac_step_s", "timesteps_per_hour", "forecast_noise_std", "sizing", "ach", "price", "demand_charge")
CONTROLLERS = ("a2006", "g36", "drl")
#: The built-in training preset: the paper's SAC settings (vavlab.rl.config.TrainConfig defaults).
PAPER_PRESET = "paper"
#: Columns that identify a group of trials that differ only by seed.
GROUP_COLUMNS = ("controller", "preset", "weather", "building", "period")


class SweepSpecError(ConfigError):
    """A sweep spec that cannot be run; the message names the problem and the fix."""


@dataclass(frozen=True)
class Trial:
    """One run of a sweep: everything its results depend on.

    Attributes
    ----------
    controller : str
        ``a2006``, ``g36``, a baseline with a fixed zone offset (``g36+0.5K``) or ``drl`` (SAC
        training then its deployment).
    preset : str or None
        Training preset name (drl only; None for baselines), ``NAME+extended`` with the
        extended action set.
    train : dict
        The preset's :class:`vavlab.rl.config.TrainConfig` overrides (empty for baselines).
    seed : int
    weather, building : str or None
        Absolute file paths; None = the default (Chicago O'Hare TMY3; generated small office).
    weather_label, building_label : str
        Short names for tables and folder names.
    start, end : str
        Period ``MM-DD``, both days included.
    hvac_step_s : float
        Plant/controller step [s].
    timesteps_per_hour : int
        EnergyPlus zone steps per hour.
    forecast_noise_std : float
        Outdoor-temperature forecast error at 1 h [K].
    sizing : str
        Plant sizing method (:attr:`vavlab.spec.RunSpec.sizing`).
    ach : float, optional
        Air changes per hour with ``sizing="ach"``.
    cost : dict
        The :meth:`vavlab.spec.CostSettings.to_dict` of the trial's pricing (empty: the default
        ``CostSettings()``; a tariff file is an absolute path, its content in ``digests``).
    digests : dict
        SHA-256 (16 hex) of the weather and building files (part of the trial's identity).
    """

    controller: str
    preset: str | None
    seed: int
    weather: str | None
    building: str | None
    weather_label: str
    building_label: str
    start: str
    end: str
    hvac_step_s: float = 60.0
    timesteps_per_hour: int = 12
    forecast_noise_std: float = 0.0
    sizing: str = "auto"
    ach: float | None = None
    cost: Mapping[str, Any] = field(default_factory=dict)
    train: Mapping[str, Any] = field(default_factory=dict)
    digests: Mapping[str, str] = field(default_factory=dict)

    @property
    def period(self) -> Period:
        """The trial's :class:`~vavlab.spec.Period` (its text is the ``period`` column of the tables)."""
        return Period(self.start, self.end)

    def inputs(self) -> dict[str, Any]:
        """JSON-able inputs: the trial's identity (its hash names its folder)."""
        d = asdict(self)
        d["train"] = dict(self.train)
        d["digests"] = dict(self.digests)
        # the absolute paths do not matter, the file contents do (a sweep folder can move)
        d.pop("weather")
        d.pop("building")
        if d["sizing"] == "auto" and d["ach"] is None:  # the default: same ids as before these fields
            d.pop("sizing")
            d.pop("ach")
        if self.controller == "drl" and self.train.get("actions") == "extended":
            from vavlab.rl.config import TrainConfig

            if not TrainConfig(**dict(self.train)).residual:  # the offset's bounds changed (TrainConfig.as_dict)
                d["zone_offset_range"] = TrainConfig(**dict(self.train)).as_dict()["zone_offset_range"]
        if not self.cost:  # the default pricing: same ids as before the field
            d.pop("cost")
        elif "price" in self.digests:  # a tariff file: its content (in digests), not its path
            d["cost"] = {**dict(self.cost), "price": "file"}
        else:
            d["cost"] = dict(self.cost)
        return d

    @property
    def trial_id(self) -> str:
        """Folder name: readable fields and a hash of all inputs."""
        parts = (
            [self.controller]
            + ([self.preset] if self.preset else [])
            + [self.weather_label, self.building_label, f"{self.start}_{self.end}", f"s{self.seed}"]
        )
        return trial_name(parts, inputs_hash(self.inputs()))

    def group(self) -> tuple[str, ...]:
        """The trial's group: every axis but the seed."""
        return (self.controller, self.preset or "-", self.weather_label, self.building_label, str(self.period))


@dataclass(frozen=True)
class SweepSpec:
    """A parsed sweep spec.

    Attributes
    ----------
    name : str
    axes : dict
        Axis name -> tuple of values (the values of the spec, validated; ``period``: :class:`~vavlab.spec.Period`).
    fixed : dict
        Fixed settings.
    presets : dict
        Preset name -> TrainConfig overrides.
    base_dir : Path
        Folder that relative file paths are taken from (the spec file's).
    """

    name: str
    axes: Mapping[str, tuple[Any, ...]]
    fixed: Mapping[str, Any]
    presets: Mapping[str, Mapping[str, Any]]
    base_dir: Path

    def trials(self) -> list[Trial]:
        """All trials of the sweep, in spec order, without duplicates (see :func:`expand`)."""
        return expand(self)


def _as_list(name: str, value: Any) -> list[Any]:
    if not isinstance(value, list) or not value:
        raise SweepSpecError(
            f"axis '{name}' must be a non-empty list, got {value!r}. "
            f"Fix: e.g. {name} = [{value!r}], or move it to [fixed]"
        )
    return value


def _period(value: Any) -> Period:
    if not isinstance(value, str):
        raise SweepSpecError(f"period {value!r} is not 'MM-DD..MM-DD'. Fix: e.g. period = \"07-03..07-05\"")
    try:
        return Period.parse(value)
    except ConfigError as exc:
        raise SweepSpecError(str(exc)) from None


def _controller(value: Any) -> str:
    """The one name of a sweep's controller (``drl``, a baseline, or a baseline with a fixed offset)."""
    from vavlab.controllers import canonical_name, parse_offset_name

    text = str(value)
    try:
        if parse_offset_name(text) is not None:
            return canonical_name(text)
    except ConfigError as exc:
        raise SweepSpecError(str(exc)) from None
    if text not in CONTROLLERS:
        raise SweepSpecError(
            f"controller {value!r} is not one a sweep runs. Fix: use {', '.join(CONTROLLERS)}"
            " (or a2006/g36 with a fixed zone offset, e.g. g36+0.5K)"
        )
    return text


def _resolve_file(kind: str, value: Any, base: Path) -> tuple[str | None, str]:
    """(absolute path or None for the default, label)."""
    if not isinstance(value, str) or not value.strip():
        raise SweepSpecError(f'{kind} {value!r} must be a file path or "default"')
    if value.strip().lower() == "default":
        return None, "default"
    path = Path(value).expanduser()
    candidates = [path if path.is_absolute() else base / path]
    if kind == "weather" and len(path.parts) == 1:
        from vavlab.sweep.trial import weather_search_dir

        candidates.append(weather_search_dir() / path.name)
    for cand in candidates:
        if cand.is_file():
            return str(cand.resolve()), cand.stem
    looked = " and ".join(str(c.parent) for c in candidates)
    raise SweepSpecError(
        f"{kind} file '{value}' not found (looked in {looked}). Fix: give an existing file "
        '(relative paths are taken from the spec\'s folder) or "default"'
    )


def parse_spec(data: Mapping[str, Any], base_dir: str | Path = ".") -> SweepSpec:
    """Validate a spec given as a mapping (the parsed TOML); see the module docstring."""
    base = Path(base_dir).resolve()
    unknown = set(data) - {"name", "axes", "fixed", "presets"}
    if unknown:
        raise SweepSpecError(
            f"unknown top-level key(s) {sorted(unknown)} in the sweep spec. "
            "Fix: use name, [axes], [fixed] and [presets.NAME]"
        )
    axes_in = dict(data.get("axes", {}))
    fixed_in = dict(data.get("fixed", {}))
    for table, allowed in (("axes", AXES), ("fixed", AXES + FIXED_ONLY)):
        bad = set(data.get(table, {})) - set(allowed)
        if bad:
            raise SweepSpecError(f"unknown key(s) {sorted(bad)} in [{table}]. Fix: use {', '.join(allowed)}")
    both = set(axes_in) & set(fixed_in)
    if both:
        raise SweepSpecError(f"{sorted(both)} given both in [axes] and [fixed]. Fix: keep one")
    presets_in = data.get("presets", {})
    if not isinstance(presets_in, Mapping) or not all(isinstance(v, Mapping) for v in presets_in.values()):
        raise SweepSpecError("[presets] must hold tables, e.g. [presets.short] with episodes = 3")
    presets = {PAPER_PRESET: {}, **{str(k): dict(v) for k, v in presets_in.items()}}
    from vavlab.sweep.trial import check_preset

    for pname, overrides in presets.items():
        try:
            check_preset(overrides)
        except (TypeError, ValueError) as exc:
            raise SweepSpecError(f"preset '{pname}': {exc}") from None

    values: dict[str, list[Any]] = {name: _as_list(name, v) for name, v in axes_in.items()}
    for name in AXES:
        if name not in values:
            default = {
                "controller": "a2006",
                "preset": None,
                "seed": 0,
                "weather": "default",
                "building": "default",
                "period": "07-01..07-31",
                "actions": None,
            }[name]
            values[name] = [fixed_in.get(name, default)]
    values["controller"] = [_controller(c) for c in values["controller"]]
    for a in values["actions"]:
        if a is not None and a not in ACTION_SETS:
            raise SweepSpecError(f"actions {a!r} is not an action set. Fix: use {', '.join(ACTION_SETS)}")
    for s in values["seed"]:
        if not isinstance(s, int) or isinstance(s, bool) or s < 0:
            raise SweepSpecError(f"seed {s!r} must be a non-negative integer")
    for p in values["preset"]:
        if p is not None and p not in presets:
            raise SweepSpecError(
                f"preset {p!r} is not defined. Fix: add a [presets.{p}] table (defined: {', '.join(presets)})"
            )
    if any(p is not None for p in values["preset"]) and "drl" not in values["controller"]:
        raise SweepSpecError('presets are training settings: they need controller "drl" in the sweep')
    values["period"] = [_period(v) for v in values["period"]]
    for kind in ("weather", "building"):
        for v in values[kind]:
            _resolve_file(kind, v, base)
    fixed = {k: fixed_in[k] for k in FIXED_ONLY if k in fixed_in}
    if not (isinstance(fixed.get("hvac_step_s", 60.0), (int, float)) and fixed.get("hvac_step_s", 60.0) > 0):
        raise SweepSpecError("hvac_step_s must be a number of seconds > 0")
    tph = fixed.get("timesteps_per_hour", 12)
    if not isinstance(tph, int) or tph < 1:
        raise SweepSpecError("timesteps_per_hour must be an integer >= 1")
    from vavlab.spec import RunSpec

    try:
        RunSpec(sizing=fixed.get("sizing", "auto"), ach=fixed.get("ach"))
    except ConfigError as exc:
        raise SweepSpecError(f"[fixed] {exc}") from None
    _cost(fixed, base)  # a bad price or demand charge: SweepSpecError now
    return SweepSpec(str(data.get("name", "sweep")), {k: tuple(v) for k, v in values.items()}, fixed, presets, base)


def _cost(fixed: Mapping[str, Any], base: Path) -> tuple[dict[str, Any], str | None]:
    """(the CostSettings dict of ``price`` and ``demand_charge`` in ``[fixed]``, empty when neither is
    given; the absolute path of a tariff file or None)."""
    from vavlab.spec import PRICE_SCENARIOS, CostSettings

    if "price" not in fixed and "demand_charge" not in fixed:
        return {}, None
    out: dict[str, Any] = {}
    path: str | None = None
    price = fixed.get("price")
    if price is not None:
        if not isinstance(price, str):
            raise SweepSpecError(
                f"[fixed] price {price!r} is not a price. Fix: one of {', '.join(PRICE_SCENARIOS)} or the path of "
                "a CSV of hourly prices"
            )
        if price in PRICE_SCENARIOS:
            out["price"] = price
        else:
            file = Path(price) if Path(price).is_absolute() else base / price
            if not file.is_file():
                raise SweepSpecError(
                    f"[fixed] price {price!r} is neither one of {', '.join(PRICE_SCENARIOS)} nor an existing CSV "
                    f"file (looked for {file}). Fix: name a scenario or give the path of a CSV of hourly prices"
                )
            path = str(file.resolve())
            out["price"] = path
    if "demand_charge" in fixed:
        out["demand_charge_usd_per_kw"] = fixed["demand_charge"]
    try:
        settings = CostSettings(**out)
    except ConfigError as exc:
        raise SweepSpecError(f"[fixed] {exc}. Fix: demand_charge = a number of $/kW >= 0") from None
    # the default pricing given explicitly is the default: the trial ids of specs without it
    return ({}, None) if settings == CostSettings() else (settings.to_dict(), path)


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec TOML file."""
    path = Path(path)
    if not path.is_file():
        raise InputFileError(f"sweep spec {path} does not exist. Fix: give a TOML file (see examples/sweep_quick.toml)")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as exc:
        raise SweepSpecError(f"sweep spec {path} is not valid TOML: {exc}") from None
    return parse_spec(data, path.parent)


def expand(spec: SweepSpec) -> list[Trial]:
    """The Cartesian product of the axes as trials (baselines once, whatever the presets)."""
    digest_cache: dict[str, str] = {}

    def digest(path: str | None) -> str:
        if path is None:
            return "default"
        if path not in digest_cache:
            digest_cache[path] = file_digest(path)
        return digest_cache[path]

    trials: list[Trial] = []
    seen: set[str] = set()
    ax = spec.axes
    cost, tariff = _cost(spec.fixed, spec.base_dir)
    price_digest = {"price": digest(tariff)} if tariff is not None else {}
    for controller, preset, weather, building, period, seed, actions in itertools.product(
        ax["controller"], ax["preset"], ax["weather"], ax["building"], ax["period"], ax["seed"], ax["actions"]
    ):
        train: dict[str, Any] = {}
        label: str | None = None  # baselines ignore presets and action sets
        if controller == "drl":
            preset = PAPER_PRESET if preset is None else preset
            train = dict(spec.presets[preset])
            if actions == "paper":  # the default: the same trial (and id) as without the axis
                train.pop("actions", None)
            elif actions is not None:
                train["actions"] = actions
            chosen = train.get("actions", "paper")
            label = f"{preset}+{chosen}" if chosen != "paper" else preset
        wpath, wlabel = _resolve_file("weather", weather, spec.base_dir)
        bpath, blabel = _resolve_file("building", building, spec.base_dir)
        trial = Trial(
            controller=controller,
            preset=label,
            seed=int(seed),
            weather=wpath,
            building=bpath,
            weather_label=wlabel,
            building_label=blabel,
            start=period.start,
            end=period.end,
            hvac_step_s=float(spec.fixed.get("hvac_step_s", 60.0)),
            timesteps_per_hour=int(spec.fixed.get("timesteps_per_hour", 12)),
            forecast_noise_std=float(spec.fixed.get("forecast_noise_std", 0.0)),
            sizing=str(spec.fixed.get("sizing", "auto")),
            ach=None if spec.fixed.get("ach") is None else float(spec.fixed["ach"]),
            cost=cost,
            train=train,
            digests={"weather": digest(wpath), "building": digest(bpath), **price_digest},
        )
        if trial.trial_id not in seen:
            seen.add(trial.trial_id)
            trials.append(trial)
    return trials
