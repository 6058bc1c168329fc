"""``vavlab search``: tune the ``search`` rule's parameters by CMA-ES on the validation period.

The search rule (:mod:`vavlab.control.search`, 8 parameters with physical bounds) is tuned by
CMA-ES (the ``cma`` package: Hansen's reference implementation) over the unit cube of its
parameters, starting from the reference rule's values (evaluated first, so the result is never
worse than that start). Each candidate is one closed-loop :func:`vavlab.env.run.simulate` of the
validation period (default 1–30 June, Chicago; never a test period); a generation's candidates
run in parallel worker processes (:func:`vavlab.parallel.run_jobs`, one BLAS thread each).

Objective (minimised) = validation ``energy_total_kWh`` + :class:`ComfortPenalty`: zero while
occupied ``zat_violation_degC`` ≤ 0.5 °C·h and ``tdis_Kh_per_zone`` ≤ 0.1 K·h/zone, else a
1000 kWh step (about a whole validation month's energy, so every candidate that holds comfort
ranks above every one that does not) plus 10⁴ kWh per °C·h and 10⁵ kWh per K·h/zone beyond
the limits (a slope that leads the search back to comfort). With ``objective="cost"``
(``vavlab search --objective cost``) the validation ``cost_total`` [$] (energy cost under the
run spec's :class:`vavlab.spec.CostSettings` and demand charge, :mod:`vavlab.kpi.cost`) takes
the place of the energy, with the same comfort limits and the penalty's numbers read in $ (a
1000 $ step is about ten validation months' electricity cost, so a candidate that holds comfort
still ranks above every one that does not); the history's penalty column is then
``penalty_usd`` and ``search.json`` has ``objective_usd``. ``search.json`` records the
``objective``.

Families (``family=``, ``vavlab search --family``): ``"default"`` (the 8 parameters, results
unchanged) or ``"precool"`` (:class:`vavlab.control.search.PrecoolRuleSettings`: and the
pre-cool/peak schedule, 12 parameters; its peak window comes from ``spec.cost.price``,
:func:`vavlab.control.search.peak_window`, and is recorded as ``peak_window`` in
``search.json``), started at the default rule's values with no pre-cool, offset or floor.

Hindsight bound (``hindsight=True``, ``vavlab search --hindsight``): the same tuning on the
*test* period itself. Its best KPIs bound from above what any policy of the family reaches on
that period (no policy tuned elsewhere can do better than the best one found there, up to the
optimiser's budget); it is written as such (``"hindsight": true``, ``"label": "hindsight bound,
not a controller"``, ``hindsight_kpis`` in place of ``validation_kpis``) and
:func:`vavlab.control.search.read_search_file` refuses to run it as a controller unless asked.

Outputs in ``out_dir``:

- ``search.json``: best parameters, their validation KPIs and objective, the start point's,
  settings, seed, budget, run spec (:func:`vavlab.control.search.load_search_settings` reads it);
- ``history.parquet`` / ``history.csv``: every evaluation (generation, member, unit point,
  parameters, KPIs, penalty, objective), written atomically after each one;
- ``search_settings.json``: what the history belongs to (a rerun with other settings is refused).

Determinism and resume: CMA-ES is seeded and replayed from the start on every run; a
candidate already in the history (same generation, member and point) is not evaluated again,
so an interrupted run continued gives the same result as one uninterrupted run.
"""

from __future__ import annotations

import math
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from vavlab.control.search import (
    HINDSIGHT_LABEL,
    PrecoolRuleSettings,
    SearchController,
    SearchRuleSettings,
    check_family,
    peak_window,
)
from vavlab.env.run import simulate
from vavlab.errors import ConfigError, InputError
from vavlab.io.results import run_metadata, write_csv_atomic, write_json_atomic, write_parquet_atomic
from vavlab.io.runfolder import run_folder
from vavlab.parallel import check_jobs, run_jobs
from vavlab.spec import Period, RunSpec

#: The validation period of the evaluation protocol (tuning and selection only).
VALIDATION = Period("06-01", "06-30")

#: KPIs recorded per evaluation.
KPI_NAMES = ("energy_total_kWh", "zat_violation_degC", "tdis_Kh_per_zone", "ventilation_deficit_share")

#: Objectives of the search (``objective=``): the KPI minimised (with the comfort penalty).
OBJECTIVE_KPIS = {"energy": "energy_total_kWh", "cost": "cost_total"}
#: Unit of the objective and of the penalty.
OBJECTIVE_UNITS = {"energy": "kWh", "cost": "usd"}


def kpi_names(objective: str = "energy") -> tuple[str, ...]:
    """KPIs recorded per evaluation: :data:`KPI_NAMES`, and ``cost_total`` with the cost objective."""
    return KPI_NAMES if objective == "energy" else (*KPI_NAMES, OBJECTIVE_KPIS[objective])


SEARCH_JSON = "search.json"
HISTORY_PARQUET = "history.parquet"
HISTORY_CSV = "history.csv"
SETTINGS_JSON = "search_settings.json"

#: Point-match tolerance when a rerun replays the history (unit cube).
_MATCH_TOL = 1e-9


@dataclass(frozen=True)
class ComfortPenalty:
    """Steep comfort penalty added to the energy [kWh] (see the module doc).

    Attributes
    ----------
    zat_limit : float
        Largest allowed occupied ZAT violation [°C·h].
    tdis_limit : float
        Largest allowed thermal discomfort [K·h/zone].
    step_kWh : float
        Penalty of any breach of a limit [kWh].
    zat_slope : float
        Penalty per °C·h beyond ``zat_limit`` [kWh/(°C·h)].
    tdis_slope : float
        Penalty per K·h/zone beyond ``tdis_limit`` [kWh/(K·h/zone)].
    """

    zat_limit: float = 0.5
    tdis_limit: float = 0.1
    step_kWh: float = 1000.0
    zat_slope: float = 1.0e4
    tdis_slope: float = 1.0e5

    def __call__(self, kpis: dict[str, Any]) -> float:
        """Penalty [kWh] of the KPIs ``kpis`` (``zat_violation_degC``, ``tdis_Kh_per_zone``); NaN counts as a breach."""
        zat = float(kpis["zat_violation_degC"])
        tdis = float(kpis["tdis_Kh_per_zone"])
        if not (math.isfinite(zat) and math.isfinite(tdis)):
            return float("inf")
        over_zat = max(0.0, zat - self.zat_limit)
        over_tdis = max(0.0, tdis - self.tdis_limit)
        if over_zat == 0.0 and over_tdis == 0.0:
            return 0.0
        return self.step_kWh + self.zat_slope * over_zat + self.tdis_slope * over_tdis

    def objective(self, kpis: dict[str, Any]) -> float:
        """Energy plus penalty [kWh]."""
        return float(kpis["energy_total_kWh"]) + self(kpis)


@dataclass(frozen=True)
class SearchSettings:
    """Settings of one tuning (everything but the run spec and the budget, which may grow on resume).

    Attributes
    ----------
    popsize : int
        CMA-ES population (candidates per generation, >= 2).
    sigma0 : float
        Initial CMA-ES step size in the unit cube [-] (0.1: a tenth of each parameter's range; at
        0.25, 7 of the 8 first June candidates broke the tdis limit, the reference start alone held it).
    seed : int
        Seed of CMA-ES (and of the runs' :class:`RunSpec`).
    penalty : ComfortPenalty
    start : SearchRuleSettings
        Start point (mean of the first generation, evaluated as its first member).
    """

    popsize: int = 8
    sigma0: float = 0.1
    seed: int = 0
    penalty: ComfortPenalty = ComfortPenalty()
    start: SearchRuleSettings = SearchRuleSettings()
    objective: str = "energy"
    hindsight: bool = False

    def __post_init__(self) -> None:
        if self.objective not in OBJECTIVE_KPIS:
            raise ConfigError(
                f"objective {self.objective!r} is not one of {', '.join(OBJECTIVE_KPIS)}. Fix: e.g. --objective cost"
            )
        if isinstance(self.popsize, bool) or int(self.popsize) != self.popsize or self.popsize < 2:
            raise ConfigError(f"popsize must be an integer >= 2 (CMA-ES needs two parents), got {self.popsize}")
        if not 0.0 < self.sigma0 <= 1.0:
            raise ConfigError(f"sigma0 must be in (0, 1] (unit cube), got {self.sigma0}")

    @property
    def family(self) -> str:
        """The search family of :attr:`start` (``"default"`` or ``"precool"``)."""
        return self.start.FAMILY

    def to_dict(self) -> dict[str, Any]:
        """Every field (``objective`` left out at ``"energy"``, ``hindsight`` when False, the
        family unless ``"precool"``: the settings record of a search made before these existed
        still matches)."""
        out = asdict(self)
        if self.objective == "energy":
            del out["objective"]
        if not self.hindsight:
            del out["hindsight"]
        if self.family != "default":
            out["family"] = self.family
        return out


@dataclass
class SearchResult:
    """Outcome of :func:`tune_search`.

    Attributes
    ----------
    out_dir : Path
    settings : SearchRuleSettings
        The best parameters.
    kpis : dict
        Their validation KPIs.
    objective : float
        Their objective [kWh, or $ with the cost objective].
    feasible : bool
        They hold the comfort limits.
    history : DataFrame
        Every evaluation.
    evaluated, reused : int
        Evaluations run now / taken from an earlier run's history.
    wall_time_s : float
    objective_name : str
        ``"energy"`` or ``"cost"``.
    hindsight : bool
        The result is a hindsight bound (tuned on the period it is evaluated on), not a controller.
    """

    out_dir: Path
    settings: SearchRuleSettings
    kpis: dict[str, float]
    objective: float
    feasible: bool
    history: pd.DataFrame
    evaluated: int
    reused: int
    wall_time_s: float
    objective_name: str = "energy"
    hindsight: bool = False

    @property
    def search_json(self) -> Path:
        return self.out_dir / SEARCH_JSON


def evaluate_candidate(
    params: dict[str, float], spec: dict[str, Any], objective: str = "energy", family: str = "default"
) -> dict[str, Any]:
    """Simulate the search rule of ``family`` with ``params`` over ``spec`` (a :meth:`RunSpec.to_dict`); its KPIs.

    A module-level function (pickled to worker processes). The run's files go to a temporary
    folder that is removed afterwards: only the KPIs and the wall time come back. The precool
    family's peak window is that of the spec's price scenario.
    """
    run_spec = RunSpec.from_dict(spec)
    if family == "default":
        ctrl = SearchController(SearchRuleSettings(**params))
    else:
        ctrl = SearchController(check_family(family)(**params), price=run_spec.cost.price)
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="vavlab-search-") as tmp:
        result = simulate(ctrl, Path(tmp) / "run", spec=run_spec, plots=False)
    return {**{k: float(result.kpis[k]) for k in kpi_names(objective)}, "wall_s": time.perf_counter() - t0}


# A batch evaluator: ``evaluate(points, each)`` evaluates the unit points of one generation and
# calls ``each(j, kpis)`` as soon as point ``j``'s KPIs are known (in any order).
BatchEvaluator = Callable[[list[np.ndarray], Callable[[int, dict[str, Any]], None]], None]
# Called with each new history record as soon as it exists.
OnRecord = Callable[[dict[str, Any]], None]


def cma_minimize(
    evaluate: BatchEvaluator,
    *,
    settings: SearchSettings,
    generations: int,
    history: Sequence[dict[str, Any]] = (),
    on_record: OnRecord | None = None,
) -> list[dict[str, Any]]:
    """Run ``generations`` CMA-ES generations over the unit cube of the family's parameters
    (``settings.start``'s :attr:`~vavlab.control.search.SearchRuleSettings.PARAMETERS`); the full history.

    The strategy starts at ``settings.start`` (injected as the first member of generation 0)
    with step ``settings.sigma0``, bounds [0, 1] per coordinate, seeded by ``settings.seed``.
    Records of ``history`` (dicts with ``generation``, ``member``, ``x_<i>`` and the KPIs) are
    reused where the replayed strategy asks the same point; the others are evaluated, one
    generation's at a time, by ``evaluate``; ``on_record(record)`` is called for each new record
    as soon as its evaluation ends.

    Raises
    ------
    ConfigError
        ``history`` holds a different point at a (generation, member): it was made with other settings.
    """
    import cma

    known = {(int(r["generation"]), int(r["member"])): r for r in history}
    dim = len(settings.start.PARAMETERS)
    x0 = settings.start.to_unit()
    opts = {
        "bounds": [0.0, 1.0],
        "popsize": int(settings.popsize),
        "seed": int(settings.seed) + 1,  # cma: seed 0 means "from the clock"
        "verbose": -9,
        "verb_log": 0,
        "verb_disp": 0,
    }
    saved = np.random.get_state()  # cma draws from numpy's global generator; keep it to itself
    try:
        es = cma.CMAEvolutionStrategy(x0, settings.sigma0, opts)
        rng_state = np.random.get_state()
    finally:
        np.random.set_state(saved)
    out: list[dict[str, Any]] = []
    for g in range(generations):
        saved = np.random.get_state()
        np.random.set_state(rng_state)
        try:
            if g == 0:
                es.inject([x0], force=True)
            points = [np.asarray(x, dtype=float) for x in es.ask()]
            rng_state = np.random.get_state()
        finally:
            np.random.set_state(saved)
        todo = []
        records: list[dict[str, Any] | None] = []
        for k, x in enumerate(points):
            rec = known.get((g, k))
            if rec is not None:
                old = np.array([float(rec[f"x_{i}"]) for i in range(dim)])
                if not np.allclose(old, x, rtol=0.0, atol=_MATCH_TOL):
                    raise ConfigError(
                        f"the search history has another point at generation {g}, member {k}: it was made "
                        "with other settings. Fix: use another --out, or --no-resume to start afresh"
                    )
                records.append(dict(rec))
            else:
                records.append(None)
                todo.append(k)
        if todo:

            def each(
                j: int,
                kpis: dict[str, Any],
                g: int = g,
                todo: list[int] = todo,
                points: list[np.ndarray] = points,
                records: list[dict[str, Any] | None] = records,
            ) -> None:
                k = todo[j]
                rec = _record(g, k, points[k], kpis, settings.penalty, settings.objective, type(settings.start))
                records[k] = rec
                if on_record is not None:
                    on_record(rec)  # persisted at once: an interrupted generation keeps its finished members

            evaluate([points[k] for k in todo], each)
        done = [r for r in records if r is not None]
        assert len(done) == len(points)
        out.extend(done)
        saved = np.random.get_state()
        np.random.set_state(rng_state)
        try:
            es.tell(points, [float(r["objective"]) for r in done])
            rng_state = np.random.get_state()
        finally:
            np.random.set_state(saved)
    return out


def _record(
    generation: int,
    member: int,
    x: np.ndarray,
    kpis: dict[str, Any],
    penalty: ComfortPenalty,
    objective: str = "energy",
    family: type[SearchRuleSettings] = SearchRuleSettings,
) -> dict:
    params = family.from_unit(x).to_dict()
    pen = penalty(kpis)
    return {
        "generation": generation,
        "member": member,
        **{f"x_{i}": float(v) for i, v in enumerate(x)},
        **params,
        **{k: float(kpis[k]) for k in kpi_names(objective)},
        f"penalty_{OBJECTIVE_UNITS[objective]}": pen,
        "objective": float(kpis[OBJECTIVE_KPIS[objective]]) + pen,
        "feasible": pen == 0.0,
        "wall_s": float(kpis.get("wall_s", float("nan"))),
    }


def best_record(history: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """The record of lowest objective (ties: the earliest generation and member)."""
    if not history:
        raise InputError("no evaluations")
    return min(history, key=lambda r: (float(r["objective"]), int(r["generation"]), int(r["member"])))


def _settings_record(spec: RunSpec, settings: SearchSettings) -> dict[str, Any]:
    return {"run_spec": spec.to_dict(), **settings.to_dict()}


def _read_history(out: Path, expected: dict[str, Any]) -> list[dict[str, Any]]:
    import json

    path, meta = out / HISTORY_PARQUET, out / SETTINGS_JSON
    if not path.is_file() or not meta.is_file():
        return []
    recorded = json.loads(meta.read_text(encoding="utf-8"))
    if recorded != json.loads(json.dumps(expected)):
        raise ConfigError(
            f"{out} holds a search with other settings ({meta.name}: period, weather, seed, popsize, "
            "sigma0, penalty, start, family or hindsight differ). Fix: use another --out, or --no-resume "
            "to start afresh"
        )
    return list(pd.read_parquet(path).to_dict("records"))


def tune_search(
    out_dir: str | Path = "results/search",
    *,
    spec: RunSpec | None = None,
    budget: int = 48,
    popsize: int = 8,
    jobs: int = 1,
    seed: int = 0,
    sigma0: float = 0.1,
    penalty: ComfortPenalty | None = None,
    resume: bool = True,
    progress: bool = False,
    engine: str | None = None,
    objective: str = "energy",
    family: str = "default",
    hindsight: bool = False,
    start_from: str | Path | None = None,
) -> SearchResult:
    """Tune the search rule by CMA-ES on ``spec``'s period and write ``out_dir`` (see the module doc).

    Parameters
    ----------
    out_dir : path
        Output folder.
    spec : RunSpec, optional
        The validation runs (default: 1–30 June, Chicago, the small office; ``seed`` replaces its seed).
    budget : int
        Largest number of evaluations; whole generations of ``popsize`` are run
        (``budget // popsize`` generations, at least 1).
    popsize : int
        Candidates per generation (>= 2).
    jobs : int
        Evaluations at once (worker processes; 1: in this process).
    seed : int
        Seed of CMA-ES and of the runs.
    sigma0 : float
        Initial step size in the unit cube.
    penalty : ComfortPenalty, optional
        Comfort penalty (default: 0.5 °C·h and 0.1 K·h/zone limits).
    resume : bool
        Continue from the history in ``out_dir`` (default); False starts afresh.
    progress : bool
        tqdm bar over the evaluations.
    engine : str, optional
        :func:`vavlab.parallel.run_jobs` engine (default: ``serial`` for one job, else ``local``).
    objective : str
        ``"energy"`` (default: validation energy + penalty [kWh]) or ``"cost"`` (validation
        ``cost_total`` under ``spec.cost`` + penalty [$]); see the module doc.
    family : str
        ``"default"`` (8 parameters) or ``"precool"`` (and the pre-cool/peak schedule around
        the peak window of ``spec.cost.price``: ``dynamic`` or ``constant``, which has none).
    hindsight : bool
        Tune on ``spec``'s period as a hindsight bound (the test period itself; see the module
        doc): ``search.json`` is labelled so and refused as a controller. ``spec`` is then required.
    start_from : path, optional
        A ``search.json`` of the same family whose parameters are the start point (the first
        generation's mean, evaluated as its first member) in place of the family's default: a
        hindsight search started at the rule tuned on the validation period can only end at or
        below that rule's objective on the test period. A precool start keeps this run's peak
        window (that of ``spec.cost.price``).

    Raises
    ------
    ConfigError
        Bad budget, popsize, sigma0, jobs or family, a price without a peak window for the
        precool family, hindsight without a spec, or a history made with other settings.
    """
    from tqdm.auto import tqdm

    if hindsight and spec is None:
        raise ConfigError(
            "a hindsight bound is tuned on the test period itself, which has no default. "
            "Fix: give the test period (--start MM-DD --end MM-DD; spec= in Python)"
        )
    spec = (spec or RunSpec().with_period(VALIDATION)).replace(seed=seed)
    cls = check_family(family)
    window: tuple[float, float] | None = None
    start_point = SearchRuleSettings()
    if cls is PrecoolRuleSettings:
        window = peak_window(spec.cost.price)  # ConfigError for a price without a daily window
        start_point = PrecoolRuleSettings(peak_window=window)
    if start_from is not None:
        from dataclasses import replace

        from vavlab.control.search import read_search_file

        found = read_search_file(start_from)  # ConfigError: missing, unreadable, out of bounds, a bound
        if type(found.settings) is not cls:
            raise ConfigError(
                f"the start point {start_from} is of the {found.family} family, this search of the "
                f"{cls.FAMILY} family. Fix: a search.json of `vavlab search --family {cls.FAMILY}`"
            )
        start_point = found.settings
        if isinstance(start_point, PrecoolRuleSettings):
            start_point = replace(start_point, peak_window=window)
    settings = SearchSettings(
        popsize=popsize,
        sigma0=sigma0,
        seed=seed,
        penalty=penalty or ComfortPenalty(),
        start=start_point,
        objective=objective,
        hindsight=bool(hindsight),
    )
    params_of = type(start_point).PARAMETERS
    names = [p.name for p in params_of]
    unit = OBJECTIVE_UNITS[settings.objective]
    if isinstance(budget, bool) or int(budget) != budget or budget < popsize:
        raise ConfigError(
            f"budget must be an integer >= popsize ({popsize}): at least one generation, got {budget}. "
            f"Fix: e.g. --budget {4 * popsize}"
        )
    jobs = check_jobs(jobs)  # ConfigError unless an integer >= 1
    generations = max(1, int(budget) // int(popsize))
    engine = engine or ("serial" if jobs == 1 else "local")
    out_path = Path(out_dir)
    kept = (HISTORY_PARQUET, HISTORY_CSV, SETTINGS_JSON) if resume else ()
    t0 = time.perf_counter()
    expected = _settings_record(spec, settings)
    if resume:  # refused before the run folder is cleaned: the other search's files stay
        _read_history(out_path, expected)
    with run_folder(out_path, command="search", keep=kept, inputs=[spec.building, spec.weather]) as out:
        previous = _read_history(out, expected) if resume else []
        write_json_atomic(out / SETTINGS_JSON, expected)
        history: list[dict[str, Any]] = list(previous)
        spec_dict = spec.to_dict()
        total = generations * settings.popsize
        reused = sum(1 for r in previous if int(r["generation"]) < generations)
        bar = tqdm(total=total, initial=reused, desc="vavlab search", unit="run", disable=not progress)
        evaluated = 0

        def keep(rec: dict[str, Any]) -> None:
            nonlocal evaluated
            history.append(rec)
            evaluated += 1
            _write_history(out, history)
            bar.update(1)
            best = best_record(history)
            bar.set_postfix_str(f"best {best['objective']:.1f} {unit}")

        def evaluate(points: list[np.ndarray], each: Callable[[int, dict[str, Any]], None]) -> None:
            extra: tuple[str, ...] = () if settings.objective == "energy" else (settings.objective,)
            if cls is not SearchRuleSettings:
                extra = (settings.objective, settings.family)
            calls = [(cls.from_unit(x).to_dict(), spec_dict, *extra) for x in points]
            run_jobs(evaluate_candidate, calls, engine=engine, jobs=jobs, on_done=each)

        try:
            full = cma_minimize(evaluate, settings=settings, generations=generations, history=previous, on_record=keep)
        finally:
            bar.close()
        _write_history(out, history)
        best = best_record(full)
        start = next(r for r in full if int(r["generation"]) == 0 and int(r["member"]) == 0)
        fixed: dict[str, Any] = {"peak_window": window} if cls is PrecoolRuleSettings else {}
        best_settings = cls(**{n: float(best[n]) for n in names}, **fixed)
        kpis = {k: float(best[k]) for k in kpi_names(settings.objective)}
        wall = time.perf_counter() - t0
        label: dict[str, Any] = {}
        if hindsight:
            label = {
                "hindsight": True,
                "label": HINDSIGHT_LABEL,
                "note": (
                    f"tuned on the period it is evaluated on ({spec.start} to {spec.end}): an upper bound on "
                    f"what any policy of the {settings.family} family reaches on that period (up to the "
                    "optimiser's budget), not a controller to deploy"
                ),
            }
        family_doc: dict[str, Any] = {"family": settings.family}
        if cls is PrecoolRuleSettings:
            family_doc["peak_window"] = list(window) if window is not None else None
            family_doc["peak_window_price"] = spec.cost.price
            if window is None:
                family_doc["peak_window_note"] = (
                    f"price {spec.cost.price} has no peak window: the offsets are 0 and there is no SWT floor "
                    "(the precool parameters have no effect)"
                )
        doc = {
            "controller": "search",
            **label,
            **family_doc,
            "parameters": best_settings.to_dict(),
            "unit_point": [float(best[f"x_{i}"]) for i in range(len(params_of))],
            ("hindsight_kpis" if hindsight else "validation_kpis"): kpis,
            "objective": settings.objective,
            f"objective_{unit}": float(best["objective"]),
            "feasible": bool(best["feasible"]),
            "best_evaluation": {"generation": int(best["generation"]), "member": int(best["member"])},
            "start": {
                # as evaluated: CMA-ES's bound handling moves start coordinates on a bound slightly inside
                "parameters": {n: float(start[n]) for n in names},
                "nominal": settings.start.to_dict(),
                ("hindsight_kpis" if hindsight else "validation_kpis"): {
                    k: float(start[k]) for k in kpi_names(settings.objective)
                },
                f"objective_{unit}": float(start["objective"]),
            },
            "bounds": {p.name: {"low": p.low, "high": p.high, "unit": p.unit, "doc": p.doc} for p in params_of},
            "optimizer": {"name": "CMA-ES", "package": "cma", "version": _cma_version()},
            "seed": seed,
            "budget": int(budget),
            "popsize": settings.popsize,
            "generations": generations,
            "evaluations": len(full),
            "evaluated_now": evaluated,
            "settings": settings.to_dict(),
            "run_spec": spec_dict,
            "wall_time_s": wall,
            "evaluation_wall_s_sum": float(sum(float(r["wall_s"]) for r in full)),
            "metadata": run_metadata({"weather": spec.weather, "building": spec.building}, seed=seed),
        }
        write_json_atomic(out / SEARCH_JSON, doc)
    return SearchResult(
        out_dir=out_path,
        settings=best_settings,
        kpis=kpis,
        objective=float(best["objective"]),
        feasible=bool(best["feasible"]),
        history=pd.DataFrame(full),
        evaluated=evaluated,
        reused=len(full) - evaluated,
        wall_time_s=wall,
        objective_name=settings.objective,
        hindsight=bool(hindsight),
    )


def _write_history(out: Path, history: list[dict[str, Any]]) -> None:
    frame = pd.DataFrame(history)
    if not frame.empty:
        frame = frame.sort_values(["generation", "member"], kind="stable").reset_index(drop=True)
    write_parquet_atomic(out / HISTORY_PARQUET, frame)
    write_csv_atomic(out / HISTORY_CSV, frame, index=False)


def _cma_version() -> str:
    import cma

    return str(getattr(cma, "__version__", "unknown"))
