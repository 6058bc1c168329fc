"""``vavlab protocol``: train, select on validation, test; baselines on every period; the statistics.

The protocol, fixed before any test number is looked at:

1. **train** every preset × seed on the training period (default 1–31 July, Chicago O'Hare
   TMY3) with :func:`vavlab.rl.train.train` and the preset's settings
   (:data:`vavlab.rl.presets.PRESETS`; ``episodes`` overrides the preset's episode count);
2. **validate**: deploy every checkpoint (``select_every=k``: every k-th, the last always) on
   the validation period (default 1–30 June, Chicago), never used for testing, and **select**
   the best one (:func:`vavlab.protocol.select.select_checkpoint`: lowest energy, or with
   ``objective="cost"`` lowest ``cost_total``, among those with occupied ZAT violation
   <= 0.5 °C·h and tdis <= 0.1 K·h/zone);
3. **test** the selected checkpoint on each test period (default: July, the paper's period and
   the training period; August; July in Tampa, the TMY3 file shipped with EnergyPlus);
   with ``rules=True`` (default) also the **rules** of each selected checkpoint: the IF-THEN
   rules extracted (``vavlab extract``'s defaults) from its validation deployment, never from a
   test deployment, deployed on each test period as the learned row ``<row>/rules``
   (:func:`rules_row`, :func:`rules_trials`);
4. run the **baselines** (default ``a2006``, ``g36``, ``reference``; extra ones as ``(name,
   controller kwargs)``, e.g. ``("search", {"params": "search.json"})``) on the validation
   period and every test period;
5. the **statistics** (:mod:`vavlab.protocol.summary`): per test period and row the per-seed
   values, median, IQM, bootstrap CIs, seeds beating G36 at the comfort bounds, the share of the
   G36 → ``search`` gap captured, the paired daily energy difference against G36.

Every run is a trial in ``trials/<trial_id>/`` (:mod:`vavlab.protocol.trials`), run on the
engines of :mod:`vavlab.parallel` (a spawn process pool of ``jobs`` workers, one fresh process
and one BLAS thread per trial) in three waves: training and baselines, then the validation
deployments, then the test deployments and the rules trials. Resumable: a rerun skips every trial whose
``DONE.json`` matches its inputs (an interrupted training resumes from its checkpoints); a
failed trial is recorded (``FAILED.json``) and the others go on; the trials that depend on it
are reported as not run. The deployments face the test period's own :class:`RunSpec` (its
seed included), the same for every row, so the days are paired across controllers.

Layout of ``out_dir``: ``protocol.json`` (the settings, the training and baseline trials),
``trials/`` (trials of earlier runs with other settings stay there, unused),
``selection.json``, ``protocol.parquet`` (one row per trial), ``summary.parquet``,
``cells.parquet``/``cells.csv`` (per test cell, row and seed against G36 on the cell) and the
heat map ``cells.png`` (:mod:`vavlab.protocol.cells`), ``summary.md``.

A test period is a **cell**: its RunSpec's period, weather and building (None: the generated
small office). Every baseline and the selected checkpoint of every learned row run on every
cell with the cell's building; a model of the ``"portable"`` observation reads no zone by name
and runs on any building, a model of zone-specific observations on a building with other
zones fails its test trial with the :class:`vavlab.env.building_record.OtherBuildingError` of
:func:`vavlab.env.building_record.match_building` (recorded, the other trials go on).
Periods overlap when they share the weather and the building (:func:`place`: file digests)
and some days.
"""

from __future__ import annotations

import re
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any

import pandas as pd

from vavlab.errors import ConfigError
from vavlab.io import layout
from vavlab.io.results import write_json_atomic
from vavlab.kpi.comfort import REFERENCE_ROW, ComfortBounds
from vavlab.parallel import TrialProgress
from vavlab.protocol.select import check_objective, checkpoints_to_validate, select_checkpoint
from vavlab.protocol.trials import (
    SIM_DIR,
    TRAIN_DIR,
    ProtocolTrial,
    checkpoint_model,
    completed,
    execute_trial,
    kwarg_digest_key,
)
from vavlab.spec import CostSettings, RunSpec

#: The second climate: Tampa International Airport TMY3 (shipped with EnergyPlus, WeatherData).
TAMPA_EPW = "USA_FL_Tampa.Intl.AP.722110_TMY3.epw"
DEFAULT_TRAIN = RunSpec(start="07-01", end="07-31")
DEFAULT_VALIDATION = RunSpec(start="06-01", end="06-30")
DEFAULT_TESTS: Mapping[str, RunSpec] = MappingProxyType(
    {
        "july": RunSpec(start="07-01", end="07-31"),
        "august": RunSpec(start="08-01", end="08-31"),
        "tampa_july": RunSpec(start="07-01", end="07-31", weather=TAMPA_EPW),
    }
)
DEFAULT_BASELINES = ("a2006", "g36", "reference")
#: The row whose energy is the lower end of the gap a learned row should capture.
BEST_ROW = "search"
#: Two-day periods of ``--quick`` (2017: 3–6 July, 5–6 June and 1–2 August are weekdays).
QUICK_TRAIN = RunSpec(start="07-03", end="07-04")
QUICK_VALIDATION = RunSpec(start="06-05", end="06-06")
QUICK_TESTS: Mapping[str, RunSpec] = MappingProxyType(
    {
        "july": RunSpec(start="07-05", end="07-06"),
        "august": RunSpec(start="08-01", end="08-02"),
        "tampa_july": RunSpec(start="07-05", end="07-06", weather=TAMPA_EPW),
    }
)
#: Episodes of ``--quick`` unless given: two training episodes, so two checkpoints to select from.
QUICK_EPISODES = 3

_NAME = re.compile(r"^[A-Za-z0-9_.-]+$")
#: Row names (baselines such as ``g36+0.5K``, learned rows such as ``vavlab+actions=extended``).
_ROW = re.compile(r"^[A-Za-z0-9_.+=/-]+$")
_RESERVED_PERIODS = ("train", "validation")
#: The rules row of a learned row ``R`` is ``R/rules`` (:func:`rules_row`).
RULES_SUFFIX = "/rules"


def rules_row(row: str) -> str:
    """The row of the rules extracted from learned row ``row``'s selected checkpoints."""
    return f"{row}{RULES_SUFFIX}"


@dataclass(frozen=True)
class Baseline:
    """A controller run once per period: ``make_controller(name, **kwargs)``, shown as ``label``.

    Attributes
    ----------
    name : str
        Controller name (:func:`vavlab.controllers.make_controller`).
    kwargs : mapping
        Its keyword arguments (JSON-able; a string naming an existing file is a file input:
        made absolute, its content part of the trial's identity).
    label : str, optional
        Row name (default: ``name``).
    """

    name: str
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    label: str | None = None

    @property
    def row(self) -> str:
        return self.label or self.name


def as_baseline(item: str | Baseline | tuple[Any, ...]) -> Baseline:
    """A :class:`Baseline` from a name, a ``(name, kwargs)`` or ``(label, name, kwargs)`` tuple, or a Baseline."""
    if isinstance(item, Baseline):
        return item
    if isinstance(item, str):
        return Baseline(item)
    if isinstance(item, tuple) and len(item) == 2 and isinstance(item[1], Mapping):
        return Baseline(str(item[0]), dict(item[1]))
    if isinstance(item, tuple) and len(item) == 3 and isinstance(item[2], Mapping):
        return Baseline(str(item[1]), dict(item[2]), label=str(item[0]))
    raise ConfigError(
        f"baseline {item!r} is not a name, (name, kwargs) or (label, name, kwargs). "
        'Fix: e.g. "g36" or ("search", {"params": "search.json"})'
    )


@dataclass(frozen=True)
class LearnedRow:
    """A learned row: training preset ``preset`` with ``overrides`` of its settings, shown as ``label``.

    Attributes
    ----------
    preset : str
        Training preset (:data:`vavlab.rl.presets.PRESETS`).
    overrides : mapping
        :class:`vavlab.rl.config.TrainConfig` fields set on top of the preset (typed values, e.g.
        ``{"actions": "extended", "comfort_weight": 50.0}``): ablations and variants of a recipe.
    label : str, optional
        Row name (default: the preset's name, then ``+key=value`` per override).
    """

    preset: str
    overrides: Mapping[str, Any] = field(default_factory=dict)
    label: str | None = None

    @property
    def row(self) -> str:
        if self.label:
            return self.label
        return self.preset + "".join(f"+{k}={_text(v)}" for k, v in self.overrides.items())


def _text(value: Any) -> str:
    if isinstance(value, tuple | list):
        return "/".join(_text(v) for v in value)
    return f"{value:g}" if isinstance(value, float) else str(value)


def _typed_override(name: str, value: Any) -> Any:
    """``value`` (a string from the command line, or already typed) as the type of TrainConfig's
    field ``name`` (tuples written ``a/b/c``); ConfigError naming the fields if unknown."""
    from dataclasses import fields

    from vavlab.rl.config import TrainConfig

    defaults = {f.name: getattr(TrainConfig(), f.name) for f in fields(TrainConfig)}
    settable = sorted(set(defaults) - {"run", "preset"})
    if name not in settable:
        raise ConfigError(
            f"--preset override {name!r} is not a training setting. Fix: one of {', '.join(settable)} (or label)"
        )
    if not isinstance(value, str):
        return tuple(value) if isinstance(value, list) else value
    default = defaults[name]
    text = value.strip()
    try:
        if isinstance(default, bool):
            if text.lower() not in ("true", "false", "1", "0", "yes", "no"):
                raise ConfigError(text)
            return text.lower() in ("true", "1", "yes")
        if isinstance(default, int) and not isinstance(default, bool):
            return int(text)
        if isinstance(default, float):
            return float(text)
        if isinstance(default, tuple):
            kind = int if name == "net_arch" else float
            return tuple(kind(v) for v in text.split("/") if v.strip())
        if name == "cell_days":  # "7/14" or "7-14": (shortest, longest) whole days
            return tuple(int(v) for v in re.split(r"[/-]", text) if v.strip())
        if name == "ent_coef":  # "auto", "auto_0.1" or a number
            return text if text.startswith("auto") else float(text)
        if default is None:  # search_params: a path
            return text
        return text
    except ValueError:
        raise ConfigError(
            f"--preset override {name}={value!r} is not a {type(default).__name__}. Fix: e.g. {name}={_text(default)}"
        ) from None


def as_learned(item: str | LearnedRow | tuple[Any, ...]) -> LearnedRow:
    """A :class:`LearnedRow` from a preset name, a ``(preset, overrides)`` or ``(label, preset,
    overrides)`` tuple, or a LearnedRow (override values typed as TrainConfig's fields)."""
    from vavlab.rl.presets import preset

    if isinstance(item, str):
        item = LearnedRow(item)
    elif isinstance(item, tuple) and len(item) == 2 and isinstance(item[1], Mapping):
        item = LearnedRow(str(item[0]), dict(item[1]))
    elif isinstance(item, tuple) and len(item) == 3 and isinstance(item[2], Mapping):
        item = LearnedRow(str(item[1]), dict(item[2]), label=str(item[0]))
    elif not isinstance(item, LearnedRow):
        raise ConfigError(
            f"learned row {item!r} is not a preset name, (preset, overrides) or (label, preset, overrides). "
            'Fix: e.g. "vavlab" or ("vavlab", {"actions": "extended"})'
        )
    overrides = dict(item.overrides)
    label = item.label or overrides.pop("label", None)
    typed = {str(k): _typed_override(str(k), v) for k, v in overrides.items()}
    row = LearnedRow(preset(item.preset).name, MappingProxyType(typed), label=None if label is None else str(label))
    if not _ROW.match(row.row):
        raise ConfigError(f"learned row label {row.row!r} must be letters, digits, '_', '.', '-', '+', '=', '/'")
    return row


@dataclass
class ProtocolResult:
    """Outcome of :func:`run_protocol`.

    Attributes
    ----------
    out_dir : Path
    trials : list of ProtocolTrial
        Every trial of this run (those blocked by a failed dependency are not in it).
    table : DataFrame
        ``protocol.parquet``: one row per trial (also the blocked ones, status ``not run``).
    summary : DataFrame
        ``summary.parquet``: one row per controller row and period.
    selection : dict
        ``selection.json``: per ``preset/seed`` the selected checkpoint and its validation KPIs.
    skipped : list of str
        Trial ids found complete and not rerun.
    failed : list of str
        Trial ids that failed or were not run.
    wall_time_s : float
    """

    out_dir: Path
    trials: list[ProtocolTrial]
    table: pd.DataFrame
    summary: pd.DataFrame
    selection: dict[str, Any]
    skipped: list[str]
    failed: list[str]
    wall_time_s: float
    outcomes: dict[str, dict[str, Any]] = field(default_factory=dict)

    @property
    def summary_md(self) -> Path:
        return self.out_dir / layout.SUMMARY_MD


def _weather_path(value: str | None, what: str) -> str | None:
    """Absolute path of a weather file (a bare name is looked up in EnergyPlus's WeatherData)."""
    if value is None:
        return None
    path = Path(value).expanduser()
    if path.is_file():
        return str(path.resolve())
    if len(path.parts) == 1:
        from vavlab.energyplus.install import weather_dir

        cand = weather_dir() / path.name
        if cand.is_file():
            return str(cand.resolve())
    raise ConfigError(
        f"{what}: weather file '{value}' not found (nor in EnergyPlus's WeatherData). "
        "Fix: give an existing .epw path or a file name of EnergyPlus's WeatherData"
    )


def _resolved(spec: RunSpec, what: str, weathers: dict[str | None, Any]) -> RunSpec:
    """``spec`` with absolute file paths, its weather read (once, into ``weathers``) and its period checked.

    Bad input: ConfigError before any work.
    """
    from vavlab.env.run import check_period
    from vavlab.weather.epw import read_epw

    if not isinstance(spec, RunSpec):
        raise ConfigError(f"{what} must be a vavlab.spec.RunSpec, got {type(spec).__name__}")
    weather = _weather_path(spec.weather, what)
    building = spec.building
    if building is not None:
        bpath = Path(building).expanduser()
        if not bpath.is_file():
            raise ConfigError(f"{what}: building file '{building}' not found. Fix: give an existing IDF or None")
        building = str(bpath.resolve())
    out = RunSpec(**{**spec.to_dict(), "weather": weather, "building": building})
    try:
        if weather not in weathers:
            weathers[weather] = read_epw(weather)
        check_period(weathers[weather], out)
    except (ValueError, OSError) as exc:
        raise ConfigError(f"{what}: {exc}") from None
    return out


#: The building of a spec without one: the generated DOE small office.
SMALL_OFFICE = "small office"


def place(spec: RunSpec) -> tuple[str, str]:
    """The weather and the building of ``spec`` (of resolved paths) as file identities: their
    SHA-256 digests (two copies of a file are the same place); no weather is EnergyPlus's
    Chicago O'Hare TMY3 file (its digest), no building the generated small office."""
    from vavlab.energyplus.install import default_weather_path
    from vavlab.io.stages import file_digest

    weather = spec.weather if spec.weather is not None else default_weather_path()
    weather_id = file_digest(weather) if Path(weather).is_file() else str(weather)
    building_id = file_digest(spec.building) if spec.building is not None else SMALL_OFFICE
    return weather_id, building_id


def _same_place(a: RunSpec, b: RunSpec) -> bool:
    """Same weather and same building (:func:`place`)."""
    return place(a) == place(b)


def _overlap(a: RunSpec, b: RunSpec) -> bool:
    return _same_place(a, b) and a.period.overlaps(b.period)


def _digests(spec: RunSpec) -> dict[str, str]:
    from vavlab.io.stages import file_digest

    return {
        "weather": file_digest(spec.weather) if spec.weather else "default",
        "building": file_digest(spec.building) if spec.building else "default",
    }


def _check_seeds(seeds: Sequence[int]) -> tuple[int, ...]:
    out = []
    for s in seeds:
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise ConfigError(f"seed {s!r} must be a non-negative integer. Fix: e.g. --seeds 0-4")
        out.append(int(s))
    if not out:
        raise ConfigError("no seeds given. Fix: e.g. --seeds 0-4")
    if len(set(out)) != len(out):
        raise ConfigError(f"seeds {out} repeat a seed. Fix: give each seed once")
    return tuple(out)


def _prepare_baselines(baselines: Sequence[Any]) -> list[Baseline]:
    """Baselines with file kwargs made absolute; each controller made once (bad name or kwargs: ConfigError)."""
    from vavlab.controllers import canonical_name, make_controller

    prepared = []
    for item in baselines:
        b = as_baseline(item)
        canonical_name(b.name)  # unknown name: ConfigError listing the known ones
        if not _ROW.match(b.row):
            raise ConfigError(f"baseline label {b.row!r} must be letters, digits, '_', '.', '-', '+', '=', '/'")
        kwargs = {}
        for k, v in b.kwargs.items():
            if isinstance(v, (str, Path)) and Path(v).expanduser().is_file():
                v = str(Path(v).expanduser().resolve())
            kwargs[k] = str(v) if isinstance(v, Path) else v
        try:
            make_controller(b.name, **kwargs)
        except (TypeError, ValueError, FileNotFoundError) as exc:
            raise ConfigError(
                f"baseline {b.row} ({b.name}, {kwargs}): {exc}. Fix: the controller's keyword arguments"
            ) from None
        prepared.append(Baseline(b.name, kwargs, label=b.label))
    rows = [b.row for b in prepared]
    if len(set(rows)) != len(rows):
        raise ConfigError(f"baseline rows {rows} repeat a name. Fix: give repeated controllers a label")
    if REFERENCE_ROW not in rows:
        raise ConfigError(
            f"the baselines {rows} leave out {REFERENCE_ROW}, the reference every learned row is compared "
            f"with. Fix: add {REFERENCE_ROW}"
        )
    return prepared


def _baseline_digests(b: Baseline) -> dict[str, str]:
    from vavlab.io.stages import file_digest

    return {
        kwarg_digest_key(k): file_digest(v)
        for k, v in b.kwargs.items()
        if isinstance(v, str) and Path(v).is_absolute() and Path(v).is_file()
    }


def _baseline_name(b: Any) -> str:
    """Controller name of a baseline given as a name, (name, kwargs), (label, name, kwargs) or Baseline."""
    if isinstance(b, Baseline):
        return b.name
    if isinstance(b, str):
        return b
    return str(b[1] if len(b) == 3 else b[0])


def _search_digest(path: str | None) -> dict[str, str]:
    """The content digest of a training's search prior file (part of the trial's identity)."""
    if path is None:
        return {}
    from vavlab.io.stages import file_digest

    return {"search_params_sha256": file_digest(Path(path))}


@dataclass(frozen=True)
class _Plan:
    """The validated settings of one protocol run."""

    presets: tuple[str, ...]
    seeds: tuple[int, ...]
    train_spec: RunSpec
    validation: RunSpec
    tests: Mapping[str, RunSpec]
    baselines: tuple[Baseline, ...]
    episodes: int | None
    select_every: int
    comfort: ComfortBounds
    search_params: str | None = None
    #: The learned rows (``presets`` holds their row names, in the same order).
    learned: tuple[LearnedRow, ...] = ()
    #: What the learning reward and the checkpoint selection minimise: "energy" or "cost".
    objective: str = "energy"
    #: Extract rules from every selected checkpoint and test them (the rows ``<row>/rules``).
    rules: bool = False

    def rules_rows(self) -> dict[str, str]:
        """Rules row -> its learned row (empty without ``rules``)."""
        return {rules_row(r): r for r in self.presets} if self.rules else {}

    def learned_rows(self) -> list[str]:
        """The learned rows of the tables: each preset row, its rules row right after it."""
        return [name for r in self.presets for name in (r, *([rules_row(r)] if self.rules else []))]

    def periods(self) -> dict[str, RunSpec]:
        return {"validation": self.validation, **self.tests}

    def as_dict(self) -> dict[str, Any]:
        from dataclasses import asdict

        return {
            "presets": list(self.presets),
            "learned": [{"row": r.row, "preset": r.preset, "overrides": _json(r.overrides)} for r in self.learned],
            "seeds": list(self.seeds),
            "train": self.train_spec.to_dict(),
            "validation": self.validation.to_dict(),
            "tests": {k: v.to_dict() for k, v in self.tests.items()},
            "baselines": [{"row": b.row, "name": b.name, "kwargs": dict(b.kwargs)} for b in self.baselines],
            "episodes": self.episodes,
            "select_every": self.select_every,
            "comfort": asdict(self.comfort),
            "search_params": self.search_params,
            "objective": self.objective,
            "rules": self.rules,
        }


def _json(overrides: Mapping[str, Any]) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in overrides.items()}


def plan(
    *,
    presets: Sequence[Any] = ("vavlab",),
    seeds: Sequence[int] = (0, 1, 2, 3, 4),
    train_spec: RunSpec = DEFAULT_TRAIN,
    validation: RunSpec = DEFAULT_VALIDATION,
    tests: Mapping[str, RunSpec] | None = None,
    baselines: Sequence[Any] = DEFAULT_BASELINES,
    episodes: int | None = None,
    select_every: int = 1,
    comfort: ComfortBounds | None = None,
    search_params: str | Path | None = None,
    cost: CostSettings | None = None,
    objective: str = "energy",
) -> _Plan:
    """Validate the settings of :func:`run_protocol` (ConfigError naming the fix; nothing is run)."""
    from vavlab.rl.config import TrainConfig

    check_objective(objective)
    if cost is not None:  # every run of the protocol is priced alike (None: each spec's own)
        if not isinstance(cost, CostSettings):
            raise ConfigError(f"cost must be a vavlab.spec.CostSettings, got {type(cost).__name__}")
        train_spec, validation = train_spec.replace(cost=cost), validation.replace(cost=cost)
        tests = {k: v.replace(cost=cost) for k, v in (DEFAULT_TESTS if tests is None else tests).items()}

    learned = tuple(as_learned(p) for p in presets)  # unknown preset or setting: ConfigError with the choices
    names = tuple(r.row for r in learned)
    if not names:
        raise ConfigError("no training preset given. Fix: e.g. --preset vavlab")
    if len(set(names)) != len(names):
        raise ConfigError(f"learned rows {list(names)} repeat a row. Fix: give each once (or a label=)")
    for r in learned:  # a setting the preset cannot take: ConfigError now, not in a worker
        TrainConfig.from_preset(r.preset, **_with_objective(r.overrides, objective))
    tests = DEFAULT_TESTS if tests is None else tests
    if not tests:
        raise ConfigError("no test period given. Fix: give at least one (name -> RunSpec)")
    for name in tests:
        if not _NAME.match(str(name)) or name in _RESERVED_PERIODS:
            raise ConfigError(
                f"test period name {name!r} must be letters, digits, '_', '.', '-' and not {_RESERVED_PERIODS}"
            )
    if episodes is not None:
        TrainConfig(episodes=int(episodes))  # >= 2: ConfigError
    if int(select_every) != select_every or select_every < 1:
        raise ConfigError(f"select_every must be an integer >= 1, got {select_every}")
    seeds_ok = _check_seeds(seeds)
    search_file: str | None = None
    if search_params is not None:
        from vavlab.control.search import read_search_file

        read_search_file(search_params)  # missing, malformed or a hindsight bound: ConfigError naming the fix
        search_file = str(Path(search_params).resolve())
        if not any(_baseline_name(b) == "search" for b in baselines):
            baselines = [*baselines, ("search", {"params": search_file})]
    baselines_ok = tuple(_prepare_baselines(baselines))
    clash = set(names) & {b.row for b in baselines_ok}
    if clash:
        raise ConfigError(f"rows {sorted(clash)} are both learned and baseline rows. Fix: label one of them")
    weathers: dict[str | None, Any] = {}  # each weather file read once
    train_r = _resolved(train_spec, "training period", weathers)
    val_r = _resolved(validation, "validation period", weathers)
    tests_r = {str(k): _resolved(v, f"test period {k}", weathers) for k, v in tests.items()}
    if _overlap(val_r, train_r):
        raise ConfigError(
            f"the validation period {val_r.period} overlaps the training period "
            f"{train_r.period} (same weather and building). Fix: validate on other days"
        )
    for k, t in tests_r.items():
        if _overlap(val_r, t):
            raise ConfigError(
                f"the validation period {val_r.period} overlaps test period {k} "
                f"({t.period}, same weather and building): a period used for selection is never used "
                "for testing. Fix: validate on other days"
            )
    return _Plan(
        presets=names,
        seeds=seeds_ok,
        train_spec=train_r,
        validation=val_r,
        tests=MappingProxyType(tests_r),
        baselines=baselines_ok,
        episodes=None if episodes is None else int(episodes),
        select_every=int(select_every),
        comfort=comfort or ComfortBounds(),
        search_params=search_file,
        learned=learned,
        objective=objective,
    )


def _with_objective(overrides: Mapping[str, Any], objective: str) -> dict[str, Any]:
    """A learned row's overrides with the protocol's objective (a row's own ``objective=`` wins;
    the energy objective adds nothing, so the trials of earlier versions keep their identity)."""
    out = dict(overrides)
    if objective != "energy":
        out.setdefault("objective", objective)
    return out


def train_trials(p: _Plan) -> list[ProtocolTrial]:
    """The training trials: one per preset and seed."""
    from vavlab.rl.config import TrainConfig

    out = []
    for learned in p.learned:
        for seed in p.seeds:
            run = p.train_spec.replace(seed=seed)
            given = {"episodes": p.episodes, **_with_objective(learned.overrides, p.objective)}
            config = TrainConfig.from_preset(learned.preset, run=run, **given)
            tuned = config.residual and config.residual_prior != "g36"  # a G36 prior is G36, not a rule
            if p.search_params is not None and tuned and "residual_prior" not in learned.overrides:
                # the recipe's prior: the search rule tuned on the validation period
                config = TrainConfig.from_preset(
                    learned.preset, run=run, **given, residual_prior="search", search_params=p.search_params
                )
            out.append(
                ProtocolTrial(
                    kind="train",
                    row=learned.row,
                    period="train",
                    spec=run,
                    seed=seed,
                    train=config.as_dict(),
                    digests={**_digests(run), **_search_digest(config.search_params)},
                )
            )
    return out


def baseline_trials(p: _Plan) -> list[ProtocolTrial]:
    """Every baseline on the validation period and on every test period."""
    out = []
    for b in p.baselines:
        for period, spec in p.periods().items():
            out.append(
                ProtocolTrial(
                    kind="baseline",
                    row=b.row,
                    period=period,
                    spec=spec,
                    controller=b.name,
                    controller_kwargs=dict(b.kwargs),
                    digests={**_digests(spec), **_baseline_digests(b)},
                )
            )
    return out


def deployment_trial(kind: str, train: ProtocolTrial, folder: Path, episode: int, period: str, spec: RunSpec):
    """The deployment of checkpoint ``episode`` of training trial ``train`` (in ``folder``) on ``period``."""
    return ProtocolTrial(
        kind=kind,
        row=train.row,
        period=period,
        spec=spec,
        seed=train.seed,
        source=train.trial_id,
        checkpoint=int(episode),
        model=str(checkpoint_model(folder / TRAIN_DIR, episode)),
        digests=_digests(spec),
    )


def expected_checkpoints(train: ProtocolTrial) -> list[int]:
    """Checkpoint episodes a training trial writes: 0 (after the warm start, before any online
    episode) .. episodes − 1 (the last episode is the deployment)."""
    return list(range(0, int(train.train["episodes"])))


def _run_wave(
    trials: Sequence[ProtocolTrial],
    trials_dir: Path,
    *,
    engine: str,
    jobs: int,
    bar: TrialProgress,
    skipped: list[str],
    outcomes: dict[str, dict[str, Any]],
) -> None:
    """Run the trials not complete yet (:func:`vavlab.parallel.trials.run_trials`)."""
    from vavlab.parallel.trials import pending, run_trials

    folders = [trials_dir / t.trial_id for t in trials]
    todo_at, found = pending(trials, folders, completed)
    skipped.extend(found)
    bar.skip(len(found))
    if not todo_at:
        return
    todo = [trials[i] for i in todo_at]

    def on_done(i: int, outcome: dict[str, Any]) -> None:
        outcomes[todo[i].trial_id] = outcome
        bar.done(todo[i], outcome)

    run_trials(
        execute_trial,
        todo,
        [folders[i] for i in todo_at],
        engine=engine,
        jobs=min(jobs, len(todo)),
        on_start=lambda i: bar.start(todo[i]),
        on_done=on_done,
        crash_pid=False,
    )


def _select(
    train: ProtocolTrial, validations: Sequence[ProtocolTrial], trials_dir: Path, p: _Plan
) -> tuple[dict[str, Any], str]:
    """(selection record of a training trial, why none was selected or ""); ``checkpoint`` None when none."""
    key = f"{train.row}/s{train.seed}"
    cands = []
    for v in validations:
        marker = completed(v, trials_dir / v.trial_id)
        kpis = (marker or {}).get("summary", {}).get("kpis", {})
        cands.append({"checkpoint": v.checkpoint, **kpis})
    try:
        chosen = select_checkpoint(cands, comfort=p.comfort, objective=p.objective)
    except ValueError as exc:
        trained = completed(train, trials_dir / train.trial_id) is not None
        why = str(exc) if trained else f"training trial {train.trial_id} failed"
        reason = f"no checkpoint selected for {key}: {why}"
        return {"preset": train.row, "seed": train.seed, "checkpoint": None, "error": reason}, reason
    return {"preset": train.row, "seed": train.seed, "train_trial": train.trial_id, **chosen}, ""


def run_protocol(
    out_dir: str | Path,
    *,
    presets: Sequence[Any] = ("vavlab",),
    seeds: Sequence[int] = (0, 1, 2, 3, 4),
    train_spec: RunSpec = DEFAULT_TRAIN,
    validation: RunSpec = DEFAULT_VALIDATION,
    tests: Mapping[str, RunSpec] | None = None,
    baselines: Sequence[Any] = DEFAULT_BASELINES,
    episodes: int | None = None,
    select_every: int = 1,
    comfort: ComfortBounds | None = None,
    jobs: int = 2,
    engine: str = "local",
    progress: bool = True,
    search_params: str | Path | None = None,
    cost: CostSettings | None = None,
    objective: str = "energy",
    rules: bool = True,
    cells: str | Path | None = None,
    buildings: str | Path | None = None,
) -> ProtocolResult:
    """Run (or resume) the evaluation protocol into ``out_dir``; see the module docstring.

    Parameters
    ----------
    out_dir : path
        Protocol folder (created; locked while running, ``INCOMPLETE`` until it ends).
    presets : sequence
        Learned rows, one each: training preset names (:data:`vavlab.rl.presets.PRESETS`),
        ``(preset, overrides)`` or ``(label, preset, overrides)`` tuples, or :class:`LearnedRow`
        (a preset with some settings overridden: recipe variants and ablations).
    seeds : sequence of int
        Training seeds, the same for every preset.
    train_spec, validation : RunSpec
        Training period (July) and validation period (June), both Chicago by default.
    tests : mapping of str to RunSpec, optional
        Test periods by name (default :data:`DEFAULT_TESTS`: july, august, tampa_july). A bare
        weather file name is looked up in EnergyPlus's WeatherData.
    baselines : sequence
        Names, ``(name, kwargs)`` or ``(label, name, kwargs)`` tuples, or :class:`Baseline`;
        must include ``g36``.
    episodes : int, optional
        Episodes per training run (default: the preset's).
    select_every : int
        Validate every k-th checkpoint (the last always).
    comfort : ComfortBounds, optional
        Bounds of the selection and of "beats G36" (default 0.5 °C·h, 0.1 K·h/zone).
    jobs : int
        Trials at once.
    engine : str
        ``local`` (spawn process pool), ``serial`` (this process) or ``ray``.
    progress : bool
        Progress bar over the trials.
    search_params : path, optional
        A ``search.json`` of ``vavlab search`` (tuned on the validation period): the presets
        that learn residual actions (``vavlab``) learn them around this tuned rule instead of
        the reference rule, and a ``search`` baseline row is added unless one is given.
    cost : CostSettings, optional
        Price, demand charge and emission factor of every run (training, validation, test,
        baselines): replaces the ``cost`` of every period's RunSpec (None: each keeps its own,
        by default ``CostSettings()``; trial ids are those of earlier versions then).
    objective : str
        ``"energy"`` (default) or ``"cost"``: the learning reward's energy term of every
        learned row (:attr:`vavlab.rl.config.TrainConfig.objective`, unless a row overrides it)
        and the checkpoint selection's KPI (``cost_total``). Recorded in ``protocol.json``,
        ``selection.json`` and the summary.
    rules : bool
        Extract IF-THEN rules from every selected checkpoint's validation deployment and test them
        on every test period (the learned rows ``<row>/rules``; about one more deployment per
        seed and test period). A rerun with rules of a finished protocol runs only the rules trials.
    cells : str or path, optional
        A cell set (:meth:`vavlab.env.cells.CellSet.load`: a TOML file or ``"default"``): its one
        validation cell replaces ``validation`` and its test cells replace ``tests``
        (:func:`cell_periods`; given together with ``tests`` or a non-default ``validation``:
        ConfigError). A learned row that trains over cells must train over this set. Generated
        small-office variants are written into ``out_dir/cells``.
    buildings : path, optional
        Folder of the cell set's model files named by file name (the default's test cells: the
        public prototype buildings).
    """
    from vavlab.io.runfolder import run_folder
    from vavlab.parallel import check_engine, check_jobs
    from vavlab.protocol.summary import write_outputs

    t0 = time.perf_counter()
    check_engine(engine)
    jobs = check_jobs(jobs)
    keep: tuple[str, ...] = (layout.TRIALS_DIR,)
    if cells is not None:
        if tests is not None or validation != DEFAULT_VALIDATION:
            raise ConfigError(
                "a cell set gives the validation and test periods. Fix: give either cells or validation/tests"
            )
        _check_rows_cells(presets, cells)
        validation, tests = cell_periods(cells, buildings=buildings, work_dir=Path(out_dir) / CELLS_DIR)
        keep = (*keep, CELLS_DIR)
    p = plan(
        presets=presets,
        seeds=seeds,
        train_spec=train_spec,
        validation=validation,
        tests=tests,
        baselines=baselines,
        episodes=episodes,
        select_every=select_every,
        comfort=comfort,
        search_params=search_params,
        cost=cost,
        objective=objective,
    )
    p = with_rules(p, rules)
    with run_folder(out_dir, command="protocol", keep=keep) as out:
        trials_dir = layout.trials_dir(out)
        trains = train_trials(p)
        bases = baseline_trials(p)
        total = _trial_count(p, trains, bases)
        write_json_atomic(
            out / layout.PROTOCOL_FILE,
            {"settings": p.as_dict(), "trials": [{"trial_id": t.trial_id, **t.inputs()} for t in trains + bases]},
        )
        waves = _Waves(trials_dir, TrialProgress(total, desc="vavlab protocol", enabled=progress), engine, jobs)
        try:
            waves.run("training and baselines", trains + bases)
            validations = _validation_trials(p, trains, trials_dir, waves.blocked)
            waves.bar.skip(len(waves.blocked))
            waves.run("validation", validations)
            selection, tests_todo = _select_and_plan_tests(p, trains, validations, trials_dir, waves.blocked)
            rules_todo = rules_trials(p, trains, validations, selection, trials_dir, waves.blocked)
            write_json_atomic(out / layout.SELECTION_FILE, selection)
            n_planned = len(trains) * len(p.tests) * (2 if p.rules else 1)
            waves.bar.skip(n_planned - len(tests_todo) - len(rules_todo))
            waves.run("test", tests_todo + rules_todo)
        finally:
            waves.bar.close()
        all_trials = trains + bases + validations + tests_todo + rules_todo
        table, summary = write_outputs(out, p, all_trials, list(waves.blocked.values()), selection, trials_dir)
    failed = table.loc[table["status"] != "done", "trial_id"].tolist()
    return ProtocolResult(
        out_dir=Path(out),
        trials=all_trials,
        table=table,
        summary=summary,
        selection=selection,
        skipped=waves.skipped,
        failed=failed,
        wall_time_s=time.perf_counter() - t0,
        outcomes=waves.outcomes,
    )


#: Folder of a protocol's generated small-office variants (the cells' buildings), kept on resume.
CELLS_DIR = "cells"


def cell_period_name(name: str) -> str:
    """A cell's name as a protocol period name (every run of characters other than letters,
    digits, ``_``, ``.`` and ``-`` as one ``_``: ``san-francisco/5ZoneAirCooled/07-01..07-31`` →
    ``san-francisco_5ZoneAirCooled_07-01..07-31``)."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", str(name)).strip("_")


def cell_periods(
    cells: str | Path, *, buildings: str | Path | None = None, work_dir: str | Path, base: RunSpec | None = None
) -> tuple[RunSpec, dict[str, RunSpec]]:
    """The validation period and the test periods of a cell set (:mod:`vavlab.env.cells`).

    Returns ``(validation, tests)``: the run spec of the set's one validation cell and one run
    spec per test cell, named by :func:`cell_period_name` (``base``: the other settings, default
    ``RunSpec()``; variants written into ``work_dir/buildings``). The set's own checks (no test
    cell in a trained or validated climate or building, no validation cell overlapping training)
    hold for them.

    Raises
    ------
    ConfigError
        The set has no test cell or not exactly one validation cell (the checkpoint selection
        reads one validation period), a model file is missing, or two cells share a period name.
    """
    from vavlab.env.cells import CellSet

    cs = CellSet.load(cells, buildings=buildings)
    if len(cs.validation) != 1:
        names = ", ".join(c.name for c in cs.validation) or "none"
        raise ConfigError(
            f"the protocol selects checkpoints on one validation cell; cell set {cells} has {len(cs.validation)} "
            f"({names}). Fix: give its [[validation]] group exactly one cell"
        )
    if not cs.test:
        raise ConfigError(f"cell set {cells} has no test cell. Fix: give it a [[test]] group")
    validation = cs.validation[0].run_spec(base, work_dir=work_dir)
    tests: dict[str, RunSpec] = {}
    for c in cs.test:
        name = cell_period_name(c.name)
        if name in tests:
            raise ConfigError(f"test cells {c.name!r} and another have the same period name {name!r}. Fix: rename one")
        tests[name] = c.run_spec(base, work_dir=work_dir)
    return validation, tests


def _check_rows_cells(presets: Sequence[Any], cells: str | Path) -> None:
    """Refuse a learned row that trains over another cell set than the protocol's ``cells``."""
    from vavlab.rl.config import TrainConfig

    for item in presets:
        row = as_learned(item)
        config = TrainConfig.from_preset(row.preset, **dict(row.overrides))
        if config.cells is not None and str(config.cells) != str(cells):
            raise ConfigError(
                f"learned row {row.row} trains over cell set {config.cells}, the protocol tests on {cells}: its "
                "test cells could be training cells of the other set. Fix: the same cells for both (e.g. "
                f"{row.preset}:cells={cells})"
            )


def _trial_count(p: _Plan, trains: Sequence[ProtocolTrial], bases: Sequence[ProtocolTrial]) -> int:
    """Trials of the whole protocol: training, baselines, validation deployments, test deployments,
    rules trials."""
    n_val = sum(len(checkpoints_to_validate(expected_checkpoints(t), every=p.select_every)) for t in trains)
    n_rules = len(trains) * len(p.tests) if p.rules else 0
    return len(trains) + len(bases) + n_val + len(trains) * len(p.tests) + n_rules


@dataclass
class _Waves:
    """The waves of a protocol run and what they found: trials skipped (complete), outcomes, trials blocked.

    ``blocked``: trial id -> (the trial, why it cannot run: a failed training, no checkpoint selected).
    """

    trials_dir: Path
    bar: TrialProgress
    engine: str
    jobs: int
    skipped: list[str] = field(default_factory=list)
    outcomes: dict[str, dict[str, Any]] = field(default_factory=dict)
    blocked: dict[str, tuple[ProtocolTrial, str]] = field(default_factory=dict)

    def run(self, name: str, trials: Sequence[ProtocolTrial]) -> None:
        """Wave ``name``: the trials not complete yet (:func:`_run_wave`)."""
        self.bar.set_wave(name)
        _run_wave(
            trials,
            self.trials_dir,
            engine=self.engine,
            jobs=self.jobs,
            bar=self.bar,
            skipped=self.skipped,
            outcomes=self.outcomes,
        )


def _validation_trials(
    p: _Plan, trains: Sequence[ProtocolTrial], trials_dir: Path, blocked: dict[str, tuple[ProtocolTrial, str]]
) -> list[ProtocolTrial]:
    """The validation deployments of each training trial's checkpoints; those of a failed training go
    to ``blocked``."""
    validations: list[ProtocolTrial] = []
    for t in trains:
        folder = trials_dir / t.trial_id
        done = completed(t, folder)
        eps = checkpoints_to_validate(expected_checkpoints(t), every=p.select_every)
        for ep in eps:
            v = deployment_trial("validation", t, folder, ep, "validation", p.validation)
            if done is None:
                blocked[v.trial_id] = (v, f"training trial {t.trial_id} failed")
            else:
                validations.append(v)
    return validations


def _select_and_plan_tests(
    p: _Plan,
    trains: Sequence[ProtocolTrial],
    validations: Sequence[ProtocolTrial],
    trials_dir: Path,
    blocked: dict[str, tuple[ProtocolTrial, str]],
) -> tuple[dict[str, Any], list[ProtocolTrial]]:
    """``(selection, tests)``: per training trial the checkpoint selected on validation, and its test
    deployments on every test period (without a selected checkpoint: blocked, with the reason)."""
    selection: dict[str, Any] = {}
    tests_todo: list[ProtocolTrial] = []
    for t in trains:
        key = f"{t.row}/s{t.seed}"
        selection[key], reason = _select(t, [v for v in validations if v.source == t.trial_id], trials_dir, p)
        chosen = selection[key]["checkpoint"]
        for period, spec in p.tests.items():
            folder = trials_dir / t.trial_id
            if chosen is None:
                # no checkpoint was selected: record the test as not run, with the reason
                not_run = ProtocolTrial(kind="test", row=t.row, period=period, spec=spec, seed=t.seed)
                blocked[not_run.trial_id] = (not_run, reason)
            else:
                tests_todo.append(deployment_trial("test", t, folder, chosen, period, spec))
    return selection, tests_todo


def with_rules(p: _Plan, rules: bool) -> _Plan:
    """``p`` with its rules rows on (``rules``) or off; ConfigError when a rules row is already a
    learned or a baseline row."""
    from dataclasses import replace

    if not isinstance(rules, bool):
        raise ConfigError(f"rules must be True or False, got {rules!r}")
    out = replace(p, rules=rules)
    clash = set(out.rules_rows()) & (set(p.presets) | {b.row for b in p.baselines})
    if clash:
        raise ConfigError(
            f"rows {sorted(clash)} are also the rules rows of learned rows (<row>{RULES_SUFFIX}). "
            "Fix: label those rows otherwise, or run without rules (--no-rules)"
        )
    return out


def rules_trial(validation: ProtocolTrial, trials_dir: Path, period: str, spec: RunSpec) -> ProtocolTrial:
    """The rules trial of test period ``period``: the rules extracted from the deployment of
    ``validation`` (a validation trial, in ``trials_dir``) deployed on ``spec``; its identity
    holds the validation trial's id (whose hash holds the training trial and the checkpoint)."""
    if validation.kind != "validation":
        raise ConfigError(
            f"rules are extracted from a validation deployment, not from a {validation.kind} trial "
            f"({validation.trial_id}): the rules must not see a test period"
        )
    return ProtocolTrial(
        kind="rules",
        row=rules_row(validation.row),
        period=period,
        spec=spec,
        seed=validation.seed,
        controller="rules",
        source=validation.trial_id,
        checkpoint=validation.checkpoint,
        source_dir=str(trials_dir / validation.trial_id / SIM_DIR),
        digests=_digests(spec),
    )


def rules_trials(
    p: _Plan,
    trains: Sequence[ProtocolTrial],
    validations: Sequence[ProtocolTrial],
    selection: Mapping[str, Any],
    trials_dir: Path,
    blocked: dict[str, tuple[ProtocolTrial, str]],
) -> list[ProtocolTrial]:
    """The rules trials (none without ``p.rules``): per training trial with a selected checkpoint
    (``selection``, of :func:`_select_and_plan_tests`) one per test period, extracting from that
    checkpoint's validation trial; without a selected checkpoint they go to ``blocked`` with the reason."""
    out: list[ProtocolTrial] = []
    if not p.rules:
        return out
    for t in trains:
        s = selection[f"{t.row}/s{t.seed}"]
        chosen = s.get("checkpoint")
        source = [v for v in validations if v.source == t.trial_id and v.checkpoint == chosen]
        for period, spec in p.tests.items():
            if chosen is None or not source:
                reason = s.get("error") or f"no validation trial of checkpoint {chosen} of {t.trial_id}"
                not_run = ProtocolTrial(
                    kind="rules", row=rules_row(t.row), period=period, spec=spec, seed=t.seed, controller="rules"
                )
                blocked[not_run.trial_id] = (not_run, str(reason))
            else:
                out.append(rules_trial(source[0], trials_dir, period, spec))
    return out
