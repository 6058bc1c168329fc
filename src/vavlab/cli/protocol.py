"""``vavlab protocol``: the evaluation protocol of learned supervisors
(:func:`vavlab.protocol.run_protocol`)."""

from __future__ import annotations

import argparse
from typing import Any

from vavlab.cli.common import (
    add_cost_arguments,
    add_objective_argument,
    check_out,
    cost_from_args,
    interrupted,
    print_trials,
)
from vavlab.errors import ConfigError
from vavlab.spec import RunSpec

#: The form of a test cell on the command line (``--test``).
TEST_FORM = "NAME=MM-DD..MM-DD[@EPW][,weather=EPW][,building=IDF]"
_TEST_EXAMPLE = (
    "--test tampa_5zone=07-01..07-31,weather=USA_FL_Tampa.Intl.AP.722110_TMY3.epw,building=5ZoneAirCooled.idf"
)


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Add ``vavlab protocol`` to ``subparsers``."""
    p = subparsers.add_parser(
        "protocol",
        help="the evaluation protocol of learned supervisors: train on July, select the checkpoint on June, "
        "test on July, August and Tampa (or any periods: --train-period, --validation-period, --test); "
        "baselines; median, IQM, bootstrap CIs, paired daily differences",
    )
    p.add_argument("--out", required=True, help="protocol folder (trials/, protocol.parquet, summary.parquet/.md)")
    p.add_argument(
        "--preset",
        action="append",
        default=None,
        metavar="PRESET[:KEY=VALUE,...]",
        help="training preset, one learned row each (repeat for several; default vavlab), with training "
        "settings overridden for variants and ablations, e.g. vavlab:actions=extended or "
        "vavlab:residual=false,label=no-residual (tuples as a/b/c); the row is named PRESET+KEY=VALUE unless "
        "label= names it",
    )
    p.add_argument("--seeds", default=None, help="training seeds, e.g. 0-4 or 0,1,2 (default 0-4; --quick: 0-1)")
    p.add_argument("--episodes", type=int, default=None, help="episodes per training run (default: the preset's)")
    p.add_argument(
        "--baseline",
        action="append",
        default=None,
        metavar="NAME[:KEY=VALUE,...]",
        help="baseline controller with its keyword arguments, e.g. g36 or search:params=search.json "
        "(repeat; default a2006, g36, reference; g36 is required)",
    )
    p.add_argument(
        "--search-params",
        default=None,
        help="search.json of `vavlab search` (tuned on the validation period): the vavlab preset learns its "
        "residuals around this rule, and a search baseline row is added",
    )
    p.add_argument(
        "--select-every", type=int, default=1, help="validate every k-th checkpoint, the last always (default 1)"
    )
    p.add_argument("--jobs", type=int, default=2, help="trials at once (default 2)")
    p.add_argument(
        "--engine", choices=("local", "ray", "serial"), default="local", help="local: process pool (default)"
    )
    p.add_argument(
        "--train-period",
        default=None,
        metavar="MM-DD..MM-DD",
        help="training period, any days of the year (default 07-01..07-31; --quick: 07-03..07-04)",
    )
    p.add_argument(
        "--validation-period",
        default=None,
        metavar="MM-DD..MM-DD",
        help="checkpoint-selection period (default 06-01..06-30; --quick: 06-05..06-06)",
    )
    p.add_argument(
        "--test",
        action="append",
        default=None,
        metavar=TEST_FORM,
        help="a test cell: period, weather and building (repeat for several; replaces the default july, "
        "august and tampa_july), with its own weather file after @ or as weather=, its own building "
        "(EnergyPlus model; default the generated small office) as building=, e.g. january=01-01..01-31, "
        "tampa_jan=01-01..01-31@USA_FL_Tampa.Intl.AP.722110_TMY3.epw or "
        "tampa_5zone=07-01..07-31,weather=USA_FL_Tampa.Intl.AP.722110_TMY3.epw,building=5ZoneAirCooled.idf; "
        "every baseline and learned row runs on every cell, cells.csv and cells.png give the change vs G36 "
        "per cell",
    )
    p.add_argument(
        "--cells",
        default=None,
        metavar="FILE|default",
        help="a cell set (TOML, or default: docs/usage.md 'Training over cells'): its validation cell and its "
        "test cells (climate x building) replace --validation-period and --test; the portable preset trains "
        "over its train cells",
    )
    p.add_argument(
        "--buildings",
        default=None,
        metavar="DIR",
        help="folder of the cell set's model files named by file name (the default's test cells are the public "
        "prototype buildings 5ZoneAirCooled.idf, RefBldgMediumOfficeNew2004_Chicago.idf, "
        "ASHRAE901_OfficeMedium_STD2019_Denver.idf)",
    )
    p.add_argument(
        "--quick",
        action="store_true",
        help="smoke run: two-day periods, seeds 0-1 and 3 episodes unless given",
    )
    add_cost_arguments(p)
    add_objective_argument(p, "the learning reward's energy term and the checkpoint selection on the validation period")
    p.add_argument(
        "--rules",
        action=argparse.BooleanOptionalAction,
        default=True,
        help="extract IF-THEN rules (`vavlab extract` defaults) from every selected checkpoint's validation "
        "deployment and test them on every test period as the row <preset>/rules (default; about one more "
        "deployment per seed and test period); --no-rules skips them",
    )
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def parse_seeds(text: str) -> tuple[int, ...]:
    """``"0-4"`` -> (0, 1, 2, 3, 4); ``"0,2,5"`` -> (0, 2, 5); ``"3"`` -> (3,) (ConfigError otherwise)."""
    seeds: list[int] = []
    for part in str(text).split(","):
        part = part.strip()
        lo, sep, hi = part.partition("-")
        if not (lo.isdigit() and (not sep or hi.isdigit())):
            raise ConfigError(f"--seeds {text!r} is not a list of seeds. Fix: e.g. --seeds 0-4 or --seeds 0,1,2")
        first, last = int(lo), int(hi) if sep else int(lo)
        if last < first:
            raise ConfigError(f"--seeds {text!r}: the range {part} ends before it starts. Fix: e.g. 0-4")
        seeds += range(first, last + 1)
    return tuple(seeds)


def parse_baseline(
    text: str, *, option: str = "--baseline", example: str = "search:params=search.json", what: str = "controller"
) -> tuple[str, dict[str, str]]:
    """``"g36"`` -> ("g36", {}); ``"search:params=search.json"`` -> ("search", {"params": "search.json"})."""
    name, _, rest = str(text).partition(":")
    kwargs: dict[str, str] = {}
    for item in filter(None, (r.strip() for r in rest.split(","))):
        key, eq, value = item.partition("=")
        if not eq or not key.strip():
            raise ConfigError(f"{option} {text!r}: {item!r} is not KEY=VALUE. Fix: e.g. {option} {example}")
        kwargs[key.strip()] = value.strip()
    if not name.strip():
        raise ConfigError(f"{option} {text!r} names no {what}. Fix: e.g. {option} {example.partition(':')[0]}")
    return name.strip(), kwargs


def parse_test_period(text: str) -> tuple[str, RunSpec]:
    """A test cell, its period, weather and building: ``"january=01-01..01-31"`` -> ("january",
    its RunSpec); ``"x=01-01..01-31@file.epw"`` with that weather file; ``",weather=EPW"`` and
    ``",building=IDF"`` after the period give the weather and the building (EnergyPlus model;
    without it the generated small office). ConfigError naming the form otherwise."""
    name, eq, rest = str(text).partition("=")
    head, *items = rest.split(",")
    period, at, weather = head.partition("@")
    bad_name = not name.strip() or "," in name or "@" in name
    if not eq or bad_name or not period.strip() or (at and not weather.strip()):
        raise ConfigError(f"--test {text!r} is not {TEST_FORM}. Fix: e.g. --test january=01-01..01-31")
    if "@" in weather:
        raise ConfigError(
            f"--test {text!r} gives more than one file after @ (only the weather goes there). "
            f"Fix: the building as ,building=IDF, e.g. {_TEST_EXAMPLE}"
        )
    files: dict[str, str] = {"weather": weather.strip()} if at else {}
    for item in items:
        key, is_kv, value = item.partition("=")
        key = key.strip()
        if key not in ("weather", "building") or not is_kv:
            raise ConfigError(
                f"--test {text!r}: {item.strip()!r} is not weather=EPW or building=IDF. Fix: e.g. {_TEST_EXAMPLE}"
            )
        if not value.strip():
            raise ConfigError(f"--test {text!r}: {key}= names no file. Fix: e.g. {_TEST_EXAMPLE}")
        if key in files:
            raise ConfigError(f"--test {text!r} gives the {key} twice. Fix: give it once")
        files[key] = value.strip()
    try:
        spec = RunSpec(weather=files.get("weather"), building=files.get("building")).with_period(period.strip())
    except ConfigError as exc:
        raise ConfigError(f"--test {name.strip()}: {exc}") from None
    return name.strip(), spec


def _period_spec(text: str, option: str) -> RunSpec:
    try:
        return RunSpec().with_period(text)
    except ConfigError as exc:
        raise ConfigError(f"{option}: {exc}") from None


def run(args: argparse.Namespace) -> int:
    from vavlab import protocol

    check_out(args)
    kwargs: dict[str, Any] = {}
    if args.quick:
        kwargs.update(train_spec=protocol.QUICK_TRAIN, validation=protocol.QUICK_VALIDATION, tests=protocol.QUICK_TESTS)
    if args.train_period is not None:
        kwargs["train_spec"] = _period_spec(args.train_period, "--train-period")
    if args.validation_period is not None:
        kwargs["validation"] = _period_spec(args.validation_period, "--validation-period")
    if args.test:
        tests = dict(parse_test_period(t) for t in args.test)
        if len(tests) != len(args.test):
            raise ConfigError(f"--test names a period twice in {args.test}. Fix: give each test period its own name")
        kwargs["tests"] = tests
    if args.cells is not None:
        given = [o for o, v in (("--test", args.test), ("--validation-period", args.validation_period)) if v]
        if given or args.quick:
            raise ConfigError(
                f"--cells gives the validation and test cells, so {', '.join(given) or '--quick'} would not apply. "
                "Fix: leave them out, or give the periods without --cells"
            )
        kwargs.update(cells=args.cells, buildings=args.buildings)
    elif args.buildings is not None:
        raise ConfigError("--buildings is the folder of a cell set's model files. Fix: give --cells too")
    episodes = args.episodes if args.episodes is not None else (protocol.QUICK_EPISODES if args.quick else None)
    seeds = parse_seeds(args.seeds) if args.seeds is not None else ((0, 1) if args.quick else (0, 1, 2, 3, 4))
    baselines: list[Any] = (
        [parse_baseline(b) for b in args.baseline] if args.baseline else list(protocol.DEFAULT_BASELINES)
    )
    try:
        result = protocol.run_protocol(
            args.out,
            presets=tuple(
                parse_baseline(t, option="--preset", example="vavlab:actions=extended", what="preset")
                for t in (args.preset or ("vavlab",))
            ),
            seeds=seeds,
            baselines=baselines,
            episodes=episodes,
            select_every=args.select_every,
            jobs=args.jobs,
            engine=args.engine,
            progress=not args.quiet,
            search_params=args.search_params,
            cost=cost_from_args(args),
            objective=args.objective,
            rules=args.rules,
            **kwargs,
        )
    except KeyboardInterrupt:
        return interrupted("protocol", "finished trials", args.out)
    return print_trials(result, len(result.table))
