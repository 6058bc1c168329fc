"""The whole study in one call: baselines, SAC training, DRL and RE deployments, refinement, report.

:func:`reproduce` runs these stages, each in its own folder of ``out_dir`` and resumable
(:mod:`vavlab.study.stages`: a ``DONE.json`` marker written last, skipped when present with
the same inputs):

========== ==================================================================================
a2006      ASHRAE 2006 baseline (:func:`vavlab.env.run.simulate`)
g36        Guideline 36 baseline
train      SAC with the A2006 imitation warm start, ``episodes`` episodes, the last the
           deterministic deployment (:func:`vavlab.rl.train.train`; resumes from checkpoints)
drl        the DRL deployment: train's deployment outputs and ``model.zip`` (simulated anew
           with :func:`vavlab.rl.policy.drl_controller` when train left none)
extract    one regression tree per action from the DRL deployment, rules and exports
           (:func:`vavlab.extract.extract`, ``refine=0``: the paper's one-shot extraction)
rules      deployment of the extracted rules (RE controller), rule usage (Fig. 11)
refined    closed-loop (DAgger) refinement, ``refine`` iterations; the best rule set's
           deployment is copied to the folder's top level
report     tables, figures, discussion (:func:`vavlab.report.build.build_report`);
           ``report.md`` and ``report.html`` are also copied to ``out_dir``; rebuilt when
           an upstream stage or the report package's code changed
========== ==================================================================================

``out_dir/stages.json`` records each stage's wall time, whether it was skipped, and its
inputs hash. ``quick=True`` runs the same stages on a short period with few episodes.
"""

from __future__ import annotations

import json
import shutil
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from tqdm.auto import tqdm

from vavlab.errors import ConfigError, InputFileError
from vavlab.io.results import atomic_path, write_json_atomic
from vavlab.spec import RunSpec
from vavlab.study.stages import StageRecord, file_digest, run_stage

#: Stage names in execution order.
STAGES = ("a2006", "g36", "train", "drl", "extract", "rules", "refined", "report")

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
        SAC episodes in all, the last the deployment (paper: 20).
    refine : int
        DAgger refinement iterations of the rules (0 = none; the paper has none).
    quick : bool
        Whether this is the short demo configuration (recorded in the report).
    """

    run: RunSpec = field(default_factory=RunSpec)
    episodes: int = 20
    refine: int = 2
    quick: bool = False

    #: The short demo's period.
    QUICK_PERIOD = ("07-03", "07-05")

    @classmethod
    def make(
        cls, *, quick: bool = False, weather: str | Path | None = None, seed: int = 0, **overrides: Any
    ) -> StudyConfig:
        """The paper's month (July, 20 episodes) or, with ``quick``, three weekdays and 2 episodes.

        ``overrides`` are StudyConfig fields or RunSpec fields.
        """
        base: dict[str, Any] = dict(episodes=2, refine=1) if quick else {}
        run_fields: dict[str, Any] = dict(zip(("start", "end"), cls.QUICK_PERIOD)) if quick else {}
        run_names = set(RunSpec.__dataclass_fields__)
        for key, value in overrides.items():
            (run_fields if key in run_names else base)[key] = value
        run = RunSpec(weather=None if weather is None else str(weather), seed=int(seed), **run_fields)
        return cls(run=run, quick=quick, **base)

    def __post_init__(self) -> None:
        if self.episodes < 2:
            raise ConfigError(f"episodes must be >= 2 (training + the deployment), got {self.episodes}")
        if self.refine < 0:
            raise ConfigError(f"refine must be >= 0, got {self.refine}")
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
        Stage name -> :class:`~vavlab.study.stages.StageRecord`.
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


def train_config(config: StudyConfig):
    """The :class:`vavlab.rl.train.TrainConfig` of a study (the paper's SAC settings, the study's period)."""
    from vavlab.rl.train import TrainConfig

    return TrainConfig(episodes=config.episodes, run=config.run)


def _train(config: StudyConfig, progress: bool) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.rl.train import train

        # resume=True: an interrupted training continues from its last checkpoint
        res = train(train_config(config), folder, resume=True, progress=progress)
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
        from vavlab.control.hybrid import HybridController
        from vavlab.controllers import make_controller
        from vavlab.env.observation import observation_names
        from vavlab.env.run import simulate
        from vavlab.extract import load_rules, rules_never_fired
        from vavlab.extract.controller import write_rule_usage

        book = load_rules(extract_dir / "rules.json")
        ctrl = make_controller("rules", rules=book)
        assert isinstance(ctrl, HybridController)
        res = simulate(
            ctrl, folder, spec=config.run, controller_inputs={"rules": extract_dir / "rules.json"}, progress=progress
        )
        dec = ctrl.decision_table(observation_names(res.design))
        never = rules_never_fired(book, dec)
        write_rule_usage(book, dec, folder)  # rule_usage.csv, rules_never_fired.json, Fig. 11 PNGs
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


def _report(out: Path, config: StudyConfig, stages: dict[str, StageRecord]) -> Callable[[Path], dict[str, Any]]:
    def run(folder: Path) -> dict[str, Any]:
        from vavlab.report.build import build_report

        refined = stages.get("refined")
        ctx: dict[str, Any] = {
            "quick": config.quick,
            "episodes": config.episodes,
            "refine": config.refine,
            "seed": config.seed,
            "refined_iteration": refined.summary.get("selected_iteration") if refined else None,
        }
        if "train" in stages:
            ctx["train_wall_s"] = stages["train"].wall_time_s
        meta = out / "drl" / "metadata.json"
        if meta.is_file():
            wall = json.loads(meta.read_text(encoding="utf-8")).get("wall_time_s")
            if wall is not None:
                ctx["deployment_wall_s"] = float(wall)
        timing = {n: {"wall_time_s": r.wall_time_s, "skipped": r.skipped} for n, r in stages.items()}
        rep = build_report(out, folder, context=ctx, stages=timing)
        return {"missing": rep.missing, "discussion_numbers": rep.discussion.numbers, "figures": sorted(rep.figures)}

    return run


def _no_refine(folder: Path) -> dict[str, Any]:
    return {"selected_iteration": None, "skipped_reason": "refine = 0"}


def reproduce(
    out_dir: str | Path,
    *,
    quick: bool = False,
    weather: str | Path | None = None,
    seed: int = 0,
    force: bool = False,
    progress: bool = True,
    config: StudyConfig | None = None,
    on_stage: Callable[[StageRecord], None] | None = None,
    sizing: str = "auto",
    ach: float | None = None,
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
        Seed of every simulation and of training.
    force : bool
        Redo every stage even when its marker matches.
    progress : bool
        tqdm progress bars inside the stages.
    config : StudyConfig, optional
        Full settings (overrides ``quick``, ``weather`` and ``seed``).
    on_stage : callable, optional
        Called with each :class:`StageRecord` when its stage is done or skipped.
    sizing, ach
        Plant sizing (:attr:`vavlab.spec.RunSpec.sizing`; default ``"auto"``: the small
        office's documented 4/6 ACH design, as in the paper).
    """
    t0 = time.perf_counter()
    cfg = config or StudyConfig.make(quick=quick, weather=weather, seed=seed, sizing=sizing, ach=ach)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    common = _common_inputs(cfg)
    records: dict[str, StageRecord] = {}
    bar = tqdm(total=len(STAGES), desc="vavlab reproduce", unit="stage", disable=not progress)

    def stage(name: str, inputs: dict[str, Any], fn: Callable[[Path], dict[str, Any]]) -> StageRecord:
        bar.set_postfix_str(name)
        rec = run_stage(name, out / name, inputs, fn, force=force)
        records[name] = rec
        _write_stages(out, cfg, records)
        bar.update(1)
        if on_stage is not None:
            on_stage(rec)
        return rec

    try:
        a = stage("a2006", {**common}, _baseline("a2006", cfg, progress))
        g = stage("g36", {**common}, _baseline("g36", cfg, progress))
        # every SAC setting is part of the inputs: other defaults never resume an old checkpoint
        tr = stage("train", {**common, "train_config": train_config(cfg).as_dict()}, _train(cfg, progress))
        drl = stage("drl", {"train": tr.inputs_hash}, _drl(cfg, out / "train", progress))
        ex = stage("extract", {"drl": drl.inputs_hash}, _extract(out / "drl"))
        rules_ = stage(
            "rules", {**common, "extract": ex.inputs_hash}, _rules_deployment(cfg, out / "extract", progress)
        )
        rf = stage(
            "refined",
            {"drl": drl.inputs_hash, "refine": cfg.refine},
            _refined(cfg, out / "drl") if cfg.refine > 0 else _no_refine,
        )
        upstream = {r.name: r.inputs_hash for r in (a, g, tr, drl, ex, rules_, rf)}
        stage(
            "report",
            {"upstream": upstream, "quick": cfg.quick, "code": report_code_digest()},
            _report(out, cfg, records),
        )
    finally:
        bar.close()
    for name in ("report.md", "report.html"):
        src = out / "report" / name
        text = src.read_text(encoding="utf-8")
        if name == "report.md":
            text = text.replace("](figures/", "](report/figures/")
        with atomic_path(out / name) as tmp:
            tmp.write_text(text, encoding="utf-8")
    kpis = {}
    for key, folder in (
        ("a2006", "a2006"),
        ("g36", "g36"),
        ("drl", "drl"),
        ("rules", "rules"),
        ("rules_refined", "refined"),
    ):
        if (out / folder / "kpis.json").is_file():
            kpis[key] = _kpis(out / folder)
    wall = time.perf_counter() - t0
    _write_stages(out, cfg, records, total=wall)
    return StudyResult(out, cfg, records, kpis, out / "report.md", out / "report.html", wall)


def _write_stages(out: Path, cfg: StudyConfig, records: dict[str, StageRecord], total: float | None = None) -> None:
    data: dict[str, Any] = {
        "config": asdict(cfg),
        "stages": {
            n: {
                "wall_time_s": r.wall_time_s,
                "skipped": r.skipped,
                "inputs_hash": r.inputs_hash,
                "folder": r.folder.name,
            }
            for n, r in records.items()
        },
    }
    if total is not None:
        data["total_wall_time_s"] = total
    write_json_atomic(out / "stages.json", data)
