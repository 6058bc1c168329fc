"""The whole study in one call: baselines, SAC training, DRL and RE deployments, refinement, report.

:func:`reproduce` runs these stages, each in its own folder of ``out_dir`` and resumable
(:mod:`vavlab.io.stages`: a ``DONE.json`` marker written last, skipped when present with
the same inputs):

========== ==================================================================================
a2006      ASHRAE 2006 baseline (:func:`vavlab.env.run.simulate`)
g36        Guideline 36 baseline
reference  the ``reference`` hand rule (:mod:`vavlab.control.reference`) in the DRL's action space
search     the ``search`` rule tuned by CMA-ES on the validation period (:func:`vavlab.tuning.tune_search`,
           ``tuning/``), then simulated on the study period: the best known policy in the action space
train      SAC with the A2006 imitation warm start, ``episodes`` episodes, the last the
           deterministic deployment (:func:`vavlab.rl.train.train`; resumes from checkpoints)
drl        the DRL deployment: train's deployment outputs and ``model.zip`` (simulated anew
           with :func:`vavlab.rl.policy.drl_controller` when train left none)
extract    one regression tree per action from the DRL deployment, rules and exports
           (:func:`vavlab.extract.extract`, ``refine=0``: the paper's one-shot extraction)
rules      deployment of the extracted rules (RE controller), rule usage (Fig. 11)
refined    closed-loop (DAgger) refinement, ``refine`` iterations; the best rule set's
           deployment is copied to the folder's top level
vavlab_*   the same for the ``vavlab`` training preset (its recipe: residual actions
           around the reference rule, KPI-aligned learning reward; ``vavlab_episodes``
           episodes): ``vavlab_train``, ``vavlab_drl``, ``vavlab_extract``, ``vavlab_rules``
report     tables, figures, discussion (:func:`vavlab.report.build.build_report`);
           ``report.md`` and ``report.html`` are also copied to ``out_dir``; rebuilt when
           an upstream stage, the report package's code or the protocol results
           (``out_dir/protocol/summary.parquet``, or ``protocol_dir``) changed
========== ==================================================================================

``out_dir/stages.json`` records each stage's wall time, whether it was skipped, and its
inputs hash. ``quick=True`` runs the same stages on a short period with few episodes.

``seeds=N`` (N > 1) runs the per-seed stages (:data:`SEED_STAGES`: train, drl, extract,
rules, refined) once per seed ``seed, seed + 1, …`` in ``out_dir/seeds/<seed>/<stage>/``,
each seed a job of :mod:`vavlab.parallel` (``jobs`` at once; ``jobs=1``: one after another in
this process with one BLAS thread, as in the workers, so the result of a seed does not
depend on ``jobs``); the baselines run once, the report shows every seed and the spread
(:mod:`vavlab.report.build`). Each seed resumes on its own stage markers.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from vavlab.errors import ConfigError, InputFileError
from vavlab.io import layout
from vavlab.io.layout import (
    BASELINE_STAGES,
    CHILLER_STAGE,
    CHILLER_TABLE,
    CONTROLLER_FOLDERS,
    REPORT_STAGE,
    SEED_CONTROLLERS,
    SEED_STAGES,
    STAGES,
)
from vavlab.io.results import atomic_path, write_json_atomic
from vavlab.io.runfolder import run_folder
from vavlab.io.stages import StageRecord, file_digest, run_stage
from vavlab.spec import Period, RunSpec

__all__ = [  # BASELINE_STAGES, SEED_STAGES, STAGES: vavlab.io.layout's
    "BASELINE_STAGES",
    "PROTOCOL_FILES",
    "RESULT_FILES",
    "SEED_STAGES",
    "STAGES",
    "StudyConfig",
    "StudyResult",
    "check_seeds",
    "copy_result",
    "protocol_digests",
    "report_code_digest",
    "reproduce",
    "run_seed_stages",
    "seed_config",
    "train_config",
    "validation_spec",
]

#: Files of a simulate() output folder that the later stages and the report read.
RESULT_FILES = (
    "timeseries.parquet",
    "kpis.json",
    "metadata.json",
    "decisions.parquet",
    "zone_temperatures_week.png",
    "cumulative_energy.png",
)


@dataclass(frozen=True)
class StudyConfig:
    """Settings of a study run.

    Attributes
    ----------
    run : RunSpec
        Period, weather, steps and seed of every simulation and training episode.
    episodes : int
        SAC episodes in all of the paper preset, the last the deployment (paper: 20).
    vavlab_episodes : int
        The same for the ``vavlab`` preset (its own default: 4; quick: 2).
    refine : int
        DAgger refinement iterations of the rules (0 = none; the paper has none).
    quick : bool
        Whether this is the short demo configuration (recorded in the report).
    validation : Period
        The validation period of the search tuning (default 06-01..06-30); anything
        :meth:`vavlab.spec.Period.of` reads (``"06-01..06-30"``, ``("06-01", "06-30")``).
    search_budget, search_popsize : int
        CMA-ES evaluations and candidates per generation of the search tuning.
    """

    run: RunSpec = field(default_factory=RunSpec)
    episodes: int = 20
    vavlab_episodes: int = 4
    refine: int = 2
    quick: bool = False
    validation: Period = Period("06-01", "06-30")
    search_budget: int = 48
    search_popsize: int = 8

    #: The short demo's period.
    QUICK_PERIOD = Period("07-03", "07-05")
    #: The short demo's validation period (the search is tuned on it) and search budget.
    QUICK_VALIDATION = Period("06-05", "06-07")
    QUICK_SEARCH = (4, 2)

    @classmethod
    def make(
        cls, *, quick: bool = False, weather: str | Path | None = None, seed: int = 0, **overrides: Any
    ) -> StudyConfig:
        """The paper's month (July, 20 episodes) or, with ``quick``, three weekdays and 2 episodes.

        ``overrides`` are StudyConfig fields or RunSpec fields.
        """
        base: dict[str, Any] = (
            dict(
                episodes=2,
                vavlab_episodes=2,
                refine=1,
                validation=cls.QUICK_VALIDATION,
                search_budget=cls.QUICK_SEARCH[0],
                search_popsize=cls.QUICK_SEARCH[1],
            )
            if quick
            else {}
        )
        run_fields: dict[str, Any] = dict(zip(("start", "end"), cls.QUICK_PERIOD.as_tuple())) if quick else {}
        run_names = set(RunSpec.__dataclass_fields__)
        for key, value in overrides.items():
            (run_fields if key in run_names else base)[key] = value
        run = RunSpec(weather=None if weather is None else str(weather), seed=int(seed), **run_fields)
        return cls(run=run, quick=quick, **base)

    def __post_init__(self) -> None:
        if self.episodes < 2 or self.vavlab_episodes < 2:
            raise ConfigError(
                f"episodes must be >= 2 (training + the deployment), got {self.episodes} (paper preset) and "
                f"{self.vavlab_episodes} (vavlab preset)"
            )
        if self.refine < 0:
            raise ConfigError(f"refine must be >= 0, got {self.refine}")
        if self.search_popsize < 2 or self.search_budget < self.search_popsize:
            raise ConfigError(
                f"search_popsize must be >= 2 and search_budget >= search_popsize, got "
                f"{self.search_popsize} and {self.search_budget}"
            )
        object.__setattr__(self, "validation", Period.of(self.validation))
        if self.run.weather is not None and not Path(self.run.weather).is_file():
            raise InputFileError(
                f"weather file {self.run.weather} does not exist. Fix: give an EPW file path, "
                "or leave it out for Chicago O'Hare TMY3"
            )

    @property
    def seed(self) -> int:
        """The run's seed (``run.seed``)."""
        return self.run.seed


@dataclass
class StudyResult:
    """Outcome of :func:`reproduce`.

    Attributes
    ----------
    out_dir : Path
    config : StudyConfig
    stages : dict
        Stage name -> :class:`~vavlab.io.stages.StageRecord`.
    kpis : dict
        Controller key -> KPIs (``a2006``, ``g36``, ``drl``, ``rules``, ``rules_refined``).
    report_md, report_html : Path
    wall_time_s : float
    """

    out_dir: Path
    config: StudyConfig
    stages: dict[str, StageRecord]
    kpis: dict[str, dict[str, float]]
    report_md: Path
    report_html: Path
    wall_time_s: float
    extra: dict[str, Any] = field(default_factory=dict)


def _weather_path(config: StudyConfig) -> Path:
    if config.run.weather is not None:
        return Path(config.run.weather)
    from vavlab.energyplus.install import default_weather_path

    return default_weather_path()


def _common_inputs(config: StudyConfig) -> dict[str, Any]:
    import vavlab

    wx = _weather_path(config)
    run = {k: v for k, v in config.run.to_dict().items() if k != "weather"}  # the file by name and content
    return {**run, "weather": wx.name, "weather_sha256": file_digest(wx), "vavlab": getattr(vavlab, "__version__", "?")}


def copy_result(src: Path, dst: Path, names: tuple[str, ...] = RESULT_FILES) -> list[str]:
    """Copy the result files of a simulate() folder, each atomically; returns the names copied."""
    copied = []
    dst.mkdir(parents=True, exist_ok=True)
    for name in names:
        if (src / name).is_file():
            with atomic_path(dst / name) as tmp:
                shutil.copyfile(src / name, tmp)
            copied.append(name)
    return copied


def report_code_digest() -> str:
    """Digest of the report package's sources: a changed report builder rebuilds the (cheap) report stage."""
    import hashlib

    import vavlab.report

    h = hashlib.sha256()
    for path in sorted(Path(vavlab.report.__file__).parent.glob("*.py")):
        h.update(path.name.encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


#: Files of a ``vavlab protocol`` folder the report reads.
PROTOCOL_FILES = (layout.SUMMARY_TABLE, layout.PROTOCOL_TABLE)


def protocol_digests(folder: str | Path) -> dict[str, str]:
    """File name -> digest of the protocol files the report reads ({} without a summary.parquet)."""
    d = Path(folder)
    if not (d / layout.SUMMARY_TABLE).is_file():
        return {}
    return {name: file_digest(d / name) for name in PROTOCOL_FILES if (d / name).is_file()}


def _kpis(folder: Path) -> dict[str, float]:
    data = json.loads((folder / "kpis.json").read_text(encoding="utf-8"))
    return {k: v for k, v in data.items() if k != "controller"}


# ---------------------------------------------------------------------------------------------
# stages
# ---------------------------------------------------------------------------------------------


def _baseline(name: str, config: StudyConfig, progress: bool) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.controllers import make_controller
        from vavlab.env.run import simulate

        res = simulate(make_controller(name), folder, spec=config.run, progress=progress)
        return {"kpis": res.kpis, "simulation_wall_s": res.wall_time_s}

    return run


def validation_spec(config: StudyConfig) -> RunSpec:
    """The validation runs of a study: its weather, building and steps over ``config.validation``."""
    return config.run.with_period(config.validation)


def _search(config: StudyConfig, jobs: int, progress: bool) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.controllers import make_controller
        from vavlab.env.run import simulate
        from vavlab.tuning import tune_search

        tuned = tune_search(
            folder / "tuning",
            spec=validation_spec(config),
            budget=config.search_budget,
            popsize=config.search_popsize,
            jobs=jobs,
            seed=config.seed,
            progress=progress,
        )
        ctrl = make_controller("search", params=tuned.search_json)
        res = simulate(
            ctrl, folder, spec=config.run, controller_inputs={"params": tuned.search_json}, progress=progress
        )
        return {
            "kpis": res.kpis,
            "parameters": tuned.settings.to_dict(),
            "validation_kpis": tuned.kpis,
            "feasible": tuned.feasible,
            "evaluations": int(len(tuned.history)),
        }

    return run


def train_config(config: StudyConfig, preset: str = "paper"):
    """The :class:`vavlab.rl.config.TrainConfig` of a study's ``preset`` (``"paper"``: the paper's
    SAC settings; ``"vavlab"``: the project's recipe), on the study's period."""
    from vavlab.rl.config import TrainConfig

    if preset == "paper":
        return TrainConfig(episodes=config.episodes, run=config.run)
    return TrainConfig.from_preset(preset, episodes=config.vavlab_episodes, run=config.run)


def _train(config: StudyConfig, progress: bool, preset: str = "paper") -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.rl.train import train

        # resume=True: an interrupted training continues from its last checkpoint
        res = train(train_config(config, preset), folder, resume=True, progress=progress)
        return {
            "deployment_kpis": res.deployment_kpis,
            "episodes": int(len(res.episodes)),
            "train_call_wall_s": res.wall_time_s,
        }

    return run


def _drl(config: StudyConfig, train_dir: Path, progress: bool) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        model = train_dir / "model.zip"
        with atomic_path(folder / "model.zip") as tmp:
            shutil.copyfile(model, tmp)
        deployment = train_dir / "deployment"
        if all((deployment / n).is_file() for n in ("timeseries.parquet", "kpis.json", "decisions.parquet")):
            copied = copy_result(deployment, folder)
            source = "train/deployment"
        else:
            from vavlab.controllers import make_controller
            from vavlab.env.run import simulate

            simulate(
                make_controller("drl", model=folder / "model.zip"),
                folder,
                spec=config.run,
                controller_inputs={"model": folder / "model.zip"},
                progress=progress,
            )
            copied, source = list(RESULT_FILES), "simulated"
        return {"kpis": _kpis(folder), "source": source, "files": copied}

    return run


def _extract(drl_dir: Path) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.extract import extract

        res = extract(drl_dir, folder, refine=0)
        return {"n_rules": dict(res.rules.n_rules), "metrics": res.metrics.to_dict(orient="records")}

    return run


def _rules_deployment(config: StudyConfig, extract_dir: Path, progress: bool) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.extract.controller import deploy_rules

        # the RE controller on the study's period; rule_usage.csv, rules_never_fired.json, Fig. 11 PNGs
        res, never = deploy_rules(extract_dir / "rules.json", folder, config.run, progress=progress)
        return {"kpis": res.kpis, "never_fired": never}

    return run


def _refined(config: StudyConfig, drl_dir: Path) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.controllers import deployment_teacher
        from vavlab.extract import extract

        res = extract(drl_dir, folder, teacher=deployment_teacher(drl_dir), refine=config.refine, seed=config.seed)
        assert res.refinement is not None
        k = int(res.refinement.selected)
        copy_result(folder / "refine" / f"iter_{k}", folder)
        return {
            "kpis": _kpis(folder),
            "selected_iteration": k,
            "refinement": res.refinement.table.to_dict(orient="records"),
        }

    return run


def _report(
    out: Path,
    config: StudyConfig,
    stages: dict[str, StageRecord],
    seed_dirs: dict[int, Path] | None = None,
    *,
    protocol_dir: str | Path | None = None,
) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.report.build import build_report, representative_seed

        learned = out
        ctx: dict[str, Any] = {
            "quick": config.quick,
            "episodes": config.episodes,
            "refine": config.refine,
            "seed": config.seed,
        }
        prefix = ""
        if seed_dirs is not None and len(seed_dirs) > 1:
            rep = representative_seed(seed_dirs)
            learned, prefix = seed_dirs[rep], layout.seed_prefix(rep, len(seed_dirs))
        refined = stages.get(f"{prefix}refined")
        ctx["refined_iteration"] = refined.summary.get("selected_iteration") if refined else None
        if f"{prefix}train" in stages:
            ctx["train_wall_s"] = stages[f"{prefix}train"].wall_time_s
        meta = learned / "drl" / "metadata.json"
        if meta.is_file():
            wall = json.loads(meta.read_text(encoding="utf-8")).get("wall_time_s")
            if wall is not None:
                ctx["deployment_wall_s"] = float(wall)
        timing = {n: {"wall_time_s": r.wall_time_s, "skipped": r.skipped} for n, r in stages.items()}
        rep_ = build_report(out, folder, context=ctx, stages=timing, seed_dirs=seed_dirs, protocol_dir=protocol_dir)
        return {"missing": rep_.missing, "discussion_numbers": rep_.discussion.numbers, "figures": sorted(rep_.figures)}

    return run


def _no_refine(folder: Path) -> dict[str, Any]:
    return {"selected_iteration": None, "skipped_reason": "refine = 0"}


def seed_config(config: StudyConfig, seed: int) -> StudyConfig:
    """``config`` with ``seed`` as the seed of its runs (the baselines' and every other setting kept)."""
    return replace(config, run=replace(config.run, seed=int(seed)))


def run_seed_stages(
    config: StudyConfig,
    folder: str | Path,
    *,
    force: bool = False,
    progress: bool = False,
    single_thread: bool = False,
    on_stage: Callable[[StageRecord], None] | None = None,
) -> list[StageRecord]:
    """The per-seed stages (:data:`SEED_STAGES`) of ``config`` (its ``run.seed``), resumable, in ``folder``.

    What :func:`reproduce` runs once per seed, in this process or in a worker of
    :mod:`vavlab.parallel` (a module-level function, so it pickles). ``single_thread`` limits
    this process's BLAS/OpenMP pools to one thread, as in the workers, so a serial run gives
    the workers' results bit for bit.
    """
    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    common = _common_inputs(config)
    records: list[StageRecord] = []

    def stage(name: str, inputs: dict[str, Any], fn: Callable[[Path], dict[str, Any]]) -> StageRecord:
        rec = run_stage(name, out / name, inputs, fn, force=force)
        records.append(rec)
        if on_stage is not None:
            on_stage(rec)
        return rec

    limit = contextlib.nullcontext()
    if single_thread:
        from vavlab.parallel import single_thread_pools

        limit = single_thread_pools()  # type: ignore[assignment]
    with limit:
        # every SAC setting is part of the inputs: other defaults never resume an old checkpoint
        tr = stage("train", {**common, "train_config": train_config(config).as_dict()}, _train(config, progress))
        drl = stage("drl", {"train": tr.inputs_hash}, _drl(config, out / "train", progress))
        ex = stage("extract", {"drl": drl.inputs_hash}, _extract(out / "drl"))
        stage("rules", {**common, "extract": ex.inputs_hash}, _rules_deployment(config, out / "extract", progress))
        stage(
            "refined",
            {"drl": drl.inputs_hash, "refine": config.refine},
            _refined(config, out / "drl") if config.refine > 0 else _no_refine,
        )
        # the vavlab preset: its own training, deployment, extraction and rules (no refinement)
        vtr = stage(
            "vavlab_train",
            {**common, "train_config": train_config(config, "vavlab").as_dict()},
            _train(config, progress, "vavlab"),
        )
        vdrl = stage("vavlab_drl", {"train": vtr.inputs_hash}, _drl(config, out / "vavlab_train", progress))
        vex = stage("vavlab_extract", {"drl": vdrl.inputs_hash}, _extract(out / "vavlab_drl"))
        stage(
            "vavlab_rules",
            {**common, "extract": vex.inputs_hash},
            _rules_deployment(config, out / "vavlab_extract", progress),
        )
    return records


def _seed_job(config: StudyConfig, folder: str, force: bool) -> list[StageRecord]:
    """A worker's job: one seed's stages, without progress bars (the engine's workers run one BLAS thread)."""
    return run_seed_stages(config, folder, force=force, progress=False)


def check_seeds(seeds: int) -> int:
    """``seeds`` as an int; ConfigError unless it is >= 1."""
    if isinstance(seeds, bool) or int(seeds) != seeds or seeds < 1:
        raise ConfigError(f"--seeds must be an integer >= 1 (the number of training seeds), got {seeds}")
    return int(seeds)


def reproduce(
    out_dir: str | Path,
    *,
    quick: bool = False,
    weather: str | Path | None = None,
    seed: int = 0,
    seeds: int = 1,
    jobs: int = 1,
    engine: str | None = None,
    address: str | None = None,
    force: bool = False,
    progress: bool = True,
    config: StudyConfig | None = None,
    on_stage: Callable[[StageRecord], None] | None = None,
    sizing: str = "auto",
    ach: float | None = None,
    protocol_dir: str | Path | None = None,
) -> StudyResult:
    """Run (or resume) the whole study into ``out_dir`` (stages in the module docstring).

    Parameters
    ----------
    out_dir : path
        Study folder (created).
    quick : bool
        Short period (07-03..07-05, weekdays), 2 SAC episodes, 1 refinement iteration.
    weather : path, optional
        EPW file (default Chicago O'Hare TMY3).
    seed : int
        Seed of every simulation and of training (the first seed when ``seeds > 1``).
    seeds : int
        Training seeds ``seed, seed + 1, …``. 1 (default): the per-seed stages in ``out_dir``
        itself, as always. More: seed ``s``'s stages (:data:`SEED_STAGES`) in
        ``out_dir/seeds/<s>/``; the baselines run once (with ``seed``); the report shows every
        seed and the spread.
    jobs : int
        Seeds at once (``seeds > 1``): 1 (default) one after another in this process.
    engine : str, optional
        :mod:`vavlab.parallel` engine of the seeds: ``serial`` (default for ``jobs=1``),
        ``local`` (spawn process pool, default for ``jobs > 1``) or ``ray``.
    address : str, optional
        Ray cluster address (``engine="ray"``).
    force : bool
        Redo every stage even when its marker matches.
    progress : bool
        tqdm progress bars inside the stages (not inside worker processes).
    config : StudyConfig, optional
        Full settings (overrides ``quick``, ``weather`` and ``seed``).
    on_stage : callable, optional
        Called with each :class:`StageRecord` when its stage is done or skipped (a worker's
        stages when its seed is done).
    sizing, ach
        Plant sizing (:attr:`vavlab.spec.RunSpec.sizing`; default ``"auto"``: the small
        office's documented 4/6 ACH design, as in the paper).
    protocol_dir : path, optional
        A ``vavlab protocol`` output folder whose ``summary.parquet`` the report shows (section
        "Held-out evaluation over seeds"). Default: ``out_dir/protocol`` when it holds one. The
        report stage's inputs include the digests of the protocol's summary.parquet and
        protocol.parquet, so changed protocol results rebuild the report.
    """
    from vavlab.parallel import check_engine, check_jobs

    _check_protocol_dir(protocol_dir)
    t0 = time.perf_counter()
    n_seeds = check_seeds(seeds)
    jobs = check_jobs(jobs)
    engine = check_engine(engine or ("serial" if jobs == 1 else "local"), address)
    cfg = config or StudyConfig.make(quick=quick, weather=weather, seed=seed, sizing=sizing, ach=ach)
    # the stages resume on their own (DONE.json markers): the study folder is locked and marked, not cleaned
    with run_folder(out_dir, command="reproduce", clean=False) as out:
        study = _Study(out, cfg, n_seeds, force=force, progress=progress, on_stage=on_stage)
        try:
            _baseline_stages(study, jobs)
            _chiller_stage(study, engine=engine, jobs=jobs, address=address)
            _seed_stages(study, engine=engine, jobs=jobs, address=address)
            study.order_records()
            _report_stage(study, protocol_dir)
        finally:
            study.bar.close()
        _copy_report(out)
        kpis, per_seed = _study_kpis(out, cfg, study.seed_dirs)
        wall = time.perf_counter() - t0
        _write_stages(out, cfg, study.records, total=wall, seeds=study.seed_list)
        return StudyResult(
            out, cfg, study.records, kpis, out / "report.md", out / "report.html", wall, {"seed_kpis": per_seed}
        )


def _check_protocol_dir(protocol_dir: str | Path | None) -> None:
    """InputFileError unless ``protocol_dir`` is None or holds a protocol summary."""
    if protocol_dir is not None and not (Path(protocol_dir) / layout.SUMMARY_TABLE).is_file():
        raise InputFileError(
            f"{Path(protocol_dir) / layout.SUMMARY_TABLE} is missing. Fix: run `vavlab protocol --out {protocol_dir}` "
            "first, or drop --protocol"
        )


class _Study:
    """A study being run: its folder, settings and seeds, the stage records so far, the progress bar.

    Every finished or skipped stage goes through :meth:`record`, which rewrites ``stages.json``
    at once (an interrupted study leaves the record of what it did).
    """

    def __init__(
        self,
        out: Path,
        cfg: StudyConfig,
        n_seeds: int,
        *,
        force: bool,
        progress: bool,
        on_stage: Callable[[StageRecord], None] | None,
    ) -> None:
        self.out, self.cfg, self.n_seeds = out, cfg, n_seeds
        self.force, self.progress, self.on_stage = force, progress, on_stage
        self.common = _common_inputs(cfg)
        self.records: dict[str, StageRecord] = {}
        self.bar = tqdm(
            total=len(BASELINE_STAGES) + 1 + n_seeds * len(SEED_STAGES) + 1,
            desc="vavlab reproduce",
            unit="stage",
            disable=not progress,
        )
        self.seed_list = [cfg.seed + k for k in range(n_seeds)]
        self.seed_dirs = layout.seed_dirs(out, self.seed_list)

    def prefix(self, s: int) -> str:
        """The stage-name prefix of seed ``s`` ('' for a one-seed study)."""
        return layout.seed_prefix(s, self.n_seeds)

    def record(self, rec: StageRecord, prefix: str = "") -> None:
        """Keep a stage's record (under ``prefix + name``), rewrite ``stages.json``, advance the bar."""
        self.records[prefix + rec.name] = rec
        _write_stages(self.out, self.cfg, self.records, seeds=self.seed_list)
        self.bar.set_postfix_str(prefix + rec.name)
        self.bar.update(1)
        if self.on_stage is not None:
            self.on_stage(rec)

    def stage(self, name: str, inputs: dict[str, Any], fn: Callable[[Path], dict[str, Any]]) -> StageRecord:
        """Run (or skip) stage ``name`` in ``out/name`` (:func:`vavlab.io.stages.run_stage`) and record it."""
        self.bar.set_postfix_str(name)
        rec = run_stage(name, self.out / name, inputs, fn, force=self.force)
        self.record(rec)
        return rec

    def order_records(self) -> None:
        """Put the records in stage order, seed by seed (not the order the seeds finished in)."""
        order = [*BASELINE_STAGES, CHILLER_STAGE, *(self.prefix(s) + n for s in self.seed_list for n in SEED_STAGES)]
        ordered = {n: self.records.pop(n) for n in order if n in self.records}
        self.records.update(ordered)


def _baseline_stages(study: _Study, jobs: int) -> None:
    """The stages run once whatever the seeds: A2006, G36, the reference rule, the tuned search rule."""
    cfg, common, progress = study.cfg, study.common, study.progress
    study.stage("a2006", {**common}, _baseline("a2006", cfg, progress))
    study.stage("g36", {**common}, _baseline("g36", cfg, progress))
    study.stage("reference", {**common}, _baseline("reference", cfg, progress))
    search_inputs = {
        **common,
        "validation": list(cfg.validation.as_tuple()),  # the stage input hash of earlier versions
        "budget": cfg.search_budget,
        "popsize": cfg.search_popsize,
    }
    study.stage("search", search_inputs, _search(cfg, max(jobs, 2), progress))


#: Chiller curve sets of the sensitivity stage (:data:`vavlab.hvac.chiller.CURVE_SETS`), the
#: default first: four manufacturers' air-cooled sets of the EnergyPlus DataSet, each clamped
#: to its own data.
SENSITIVITY_CHILLERS = ("carrier-30rb100", "trane-cgam20", "york-ylaa0091he", "mcquay-agz040d")
#: The rows run under each of them (the rule rows: no training).
SENSITIVITY_CONTROLLERS = ("a2006", "g36", "reference")


def _chiller_job(controller: str, spec: RunSpec, folder: str) -> dict[str, Any]:
    """One run of the sensitivity stage (module level: pickled to the workers of :mod:`vavlab.parallel`)."""
    from vavlab.controllers import make_controller
    from vavlab.env.run import simulate

    res = simulate(make_controller(controller), folder, spec=spec, progress=False)
    return dict(res.kpis)


def sensitivity_rows(kpis: dict[tuple[str, str], dict[str, Any]]) -> list[dict[str, Any]]:
    """Rows (chiller, controller, kWh, change vs G36 under the same chiller [%], share of chiller
    time outside the curve set's data) of ``kpis[(chiller, controller)]``."""
    rows = []
    for chiller in SENSITIVITY_CHILLERS:
        g36 = kpis.get((chiller, "g36"), {}).get("energy_total_kWh")
        for ctrl in SENSITIVITY_CONTROLLERS:
            k = kpis.get((chiller, ctrl))
            if k is None:
                continue
            e = float(k["energy_total_kWh"])
            rows.append(
                {
                    "chiller": chiller,
                    "controller": ctrl,
                    "energy_total_kWh": e,
                    "vs_g36_pct": 100.0 * (e - float(g36)) / float(g36) if g36 else float("nan"),
                    "chiller_outside_data_share": float(k.get("chiller_outside_data_share", float("nan"))),
                    "chiller_chw_outside_data_share": float(k.get("chiller_chw_outside_data_share", float("nan"))),
                }
            )
    return rows


def _chillers(
    config: StudyConfig, study_dir: Path, *, engine: str, jobs: int, address: str | None
) -> Callable[[Path], dict[str, Any]]:
    """The sensitivity stage: :data:`SENSITIVITY_CONTROLLERS` under every curve set of
    :data:`SENSITIVITY_CHILLERS` on the study's test period. The default set's rows are the
    baseline stages' own runs; the others run in parallel (:func:`vavlab.parallel.run_jobs`),
    each in ``<controller>__<chiller>/``; a run whose kpis.json is there is not run again, so an
    interrupted stage resumes."""

    def run(folder: Path) -> dict[str, Any]:
        from vavlab.parallel import run_jobs

        default = config.run.chiller
        kpis: dict[tuple[str, str], dict[str, Any]] = {}
        calls, keys = [], []
        for chiller in SENSITIVITY_CHILLERS:
            for ctrl in SENSITIVITY_CONTROLLERS:
                sub = study_dir / ctrl if chiller == default else folder / f"{ctrl}__{chiller}"
                if (sub / "kpis.json").is_file():
                    kpis[(chiller, ctrl)] = _kpis(sub)
                elif chiller == default:
                    raise InputFileError(f"{sub / 'kpis.json'} is missing. Fix: rerun `vavlab reproduce` to resume")
                else:
                    calls.append((ctrl, replace(config.run, chiller=chiller), str(sub)))
                    keys.append((chiller, ctrl))
        for key, res in zip(keys, run_jobs(_chiller_job, calls, engine=engine, jobs=jobs, address=address)):
            kpis[key] = {k: v for k, v in res.items() if k != "controller"}
        rows = sensitivity_rows(kpis)
        write_json_atomic(folder / CHILLER_TABLE, {"period": list(config.run.period.as_tuple()), "rows": rows})
        return {"rows": rows}

    return run


def _chiller_stage(study: _Study, *, engine: str, jobs: int, address: str | None) -> None:
    """The chiller sensitivity stage (inputs: the study's common inputs, the sets and rows, the baselines)."""
    inputs = {
        **study.common,
        "chillers": list(SENSITIVITY_CHILLERS),
        "controllers": list(SENSITIVITY_CONTROLLERS),
        "baselines": {n: study.records[n].inputs_hash for n in SENSITIVITY_CONTROLLERS if n in study.records},
    }
    study.stage(
        CHILLER_STAGE,
        inputs,
        _chillers(study.cfg, study.out, engine=engine, jobs=jobs, address=address),
    )


def _seed_stages(study: _Study, *, engine: str, jobs: int, address: str | None) -> None:
    """The per-seed stages of every seed: in this process (``serial``) or as jobs of :mod:`vavlab.parallel`."""
    from vavlab.parallel import run_jobs

    seed_list, seed_dirs, n_seeds = study.seed_list, study.seed_dirs, study.n_seeds
    configs = [seed_config(study.cfg, s) for s in seed_list]
    if engine == "serial":

        def one(k: int) -> list[StageRecord]:
            return run_seed_stages(
                configs[k],
                seed_dirs[seed_list[k]],
                force=study.force,
                progress=study.progress,
                single_thread=n_seeds > 1,  # as in the workers; one seed: as it always ran
                on_stage=lambda rec: study.record(rec, study.prefix(seed_list[k])),
            )

        run_jobs(one, [(k,) for k in range(n_seeds)], engine="serial")
        return

    def done(k: int, recs: list[StageRecord]) -> None:
        for rec in recs:
            study.record(rec, study.prefix(seed_list[k]))

    def crash(k: int, exc: BaseException, what: str) -> Any:
        if what == "job could not run" and isinstance(exc, Exception):
            raise exc  # the seed's own error (e.g. a ConfigError), as in a serial run
        raise RuntimeError(
            f"seed {seed_list[k]}: {what}: {type(exc).__name__}: {exc}. Fix: rerun the same command "
            f"to resume (finished stages are kept in {seed_dirs[seed_list[k]]})"
        ) from exc

    run_jobs(
        _seed_job,
        [(configs[k], str(seed_dirs[s]), study.force) for k, s in enumerate(seed_list)],
        engine=engine,
        jobs=jobs,
        address=address,
        on_done=done,
        on_crash=crash,
    )


def _report_stage(study: _Study, protocol_dir: str | Path | None) -> None:
    """The report stage; its inputs: every upstream stage's hash, the report code, the protocol files."""
    upstream = {n: r.inputs_hash for n, r in study.records.items() if n != REPORT_STAGE}
    report_inputs: dict[str, Any] = {"upstream": upstream, "quick": study.cfg.quick, "code": report_code_digest()}
    if study.n_seeds > 1:
        report_inputs["seeds"] = study.seed_list
    held = Path(protocol_dir) if protocol_dir is not None else study.out / "protocol"
    digests = protocol_digests(held)
    if digests:
        report_inputs["protocol"] = digests
    seed_dirs = study.seed_dirs if study.n_seeds > 1 else None
    study.stage(
        REPORT_STAGE,
        report_inputs,
        _report(study.out, study.cfg, study.records, seed_dirs, protocol_dir=protocol_dir),
    )


def _copy_report(out: Path) -> None:
    """``report.md`` and ``report.html`` also at the study folder's top (the Markdown's figure links adjusted)."""
    for name in ("report.md", "report.html"):
        src = out / REPORT_STAGE / name
        text = src.read_text(encoding="utf-8")
        if name == "report.md":
            text = text.replace("](figures/", "](report/figures/")
        with atomic_path(out / name) as tmp:
            tmp.write_text(text, encoding="utf-8")


def _study_kpis(
    out: Path, cfg: StudyConfig, seed_dirs: dict[int, Path]
) -> tuple[dict[str, dict[str, float]], dict[int, dict[str, dict[str, float]]]]:
    """``(kpis, per_seed)``: each controller's KPIs (the learned ones: medians over the seeds) and every seed's."""
    kpis: dict[str, dict[str, float]] = {}
    for key in BASELINE_STAGES:
        if (out / key / "kpis.json").is_file():
            kpis[key] = _kpis(out / key)
    per_seed: dict[int, dict[str, dict[str, float]]] = {}
    for s, folder in seed_dirs.items():
        per_seed[s] = {
            key: _kpis(folder / CONTROLLER_FOLDERS[key])
            for key in SEED_CONTROLLERS
            if (folder / CONTROLLER_FOLDERS[key] / "kpis.json").is_file()
        }
    if len(seed_dirs) == 1:
        kpis.update(per_seed[cfg.seed])
    else:
        from vavlab.report.build import median_kpis

        kpis.update(median_kpis(per_seed))
    return kpis, per_seed


def _write_stages(
    out: Path,
    cfg: StudyConfig,
    records: dict[str, StageRecord],
    total: float | None = None,
    seeds: list[int] | None = None,
) -> None:
    data: dict[str, Any] = {
        "config": {**asdict(cfg), "validation": list(cfg.validation.as_tuple())},  # the pair, as before
        "stages": {
            n: {
                "wall_time_s": r.wall_time_s,
                "skipped": r.skipped,
                "inputs_hash": r.inputs_hash,
                "folder": r.folder.relative_to(out).as_posix() if r.folder.is_relative_to(out) else r.folder.name,
            }
            for n, r in records.items()
        },
    }
    if seeds is not None and len(seeds) > 1:
        data["seeds"] = seeds
    if total is not None:
        data["total_wall_time_s"] = total
    write_json_atomic(out / layout.STAGES_FILE, data)
