"""Cells, cell sets (TOML, product expansion, overlap checks), variant IDFs, the multi-cell environment."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from vavlab.building.idf import Idf
from vavlab.env.cells import Cell, CellSet, SmallOfficeVariant
from vavlab.errors import ConfigError
from vavlab.spec import Period, RunSpec

PRODUCT = """
[variants]
rotated = { north_axis = 90.0 }
light = { wall_u = 1.5 }

[[train]]
weather = ["chicago", "tampa"]
building = ["small-office", "rotated", "light"]
months = [5, 6, 7, 8, 9]

[[train]]
name = "extra"
weather = "chicago"
building = "small-office"
period = "10-01..10-14"

[[validation]]
weather = "sterling"
building = "light"
periods = ["06-01..06-15", "08-01..08-15"]
"""


def test_product_expansion_counts_and_names():
    cells = CellSet.parse(PRODUCT)
    # 2 weathers x 3 buildings x 5 months + 1 explicit; 1 x 1 x 2 periods
    assert len(cells.train) == 2 * 3 * 5 + 1
    assert len(cells.validation) == 2 and cells.test == ()
    names = [c.name for c in cells.train]
    assert names[0] == "chicago/small-office/05" and names[-1] == "extra"
    assert "tampa/rotated/09" in names
    july = next(c for c in cells.train if c.name == "tampa/light/07")
    assert july.period == Period("07-01", "07-31") and july.weather == "tampa"
    assert isinstance(july.building, SmallOfficeVariant) and july.building.overrides == (("wall_u", 1.5),)
    sept = next(c for c in cells.train if c.name == "chicago/rotated/09")
    assert sept.period.days == 30
    assert next(c for c in cells.train if c.name == "extra").building is None
    assert cells.validation[1].period == Period("08-01", "08-15")


def test_default_cell_set():
    cells = CellSet.load("default")
    assert (len(cells.train), len(cells.validation), len(cells.test)) == (20, 1, 9)
    train_climates = {c.climate for c in cells.train}
    assert train_climates == {"USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.epw"}
    assert {c.climate for c in cells.test} & (train_climates | {c.climate for c in cells.validation}) == set()


def _entry(group: str, weather: str, building: str, period: str) -> str:
    return f'[[{group}]]\nweather = "{weather}"\nbuilding = "{building}"\nperiod = "{period}"\n'


VARIANTS = "[variants]\nrotated = { north_axis = 90.0 }\nglazed = { window_shgc = 0.6 }\n"


def test_overlapping_validation_cell_is_refused_naming_both():
    text = (
        VARIANTS
        + _entry("train", "chicago", "rotated", "07-01..07-31")
        + _entry("validation", "chicago", "rotated", "07-20..08-10")
    )
    with pytest.raises(ConfigError, match=r"chicago/rotated/07-20\.\.08-10.*overlaps.*chicago/rotated/07-01\.\.07-31"):
        CellSet.parse(text)


def test_same_climate_other_building_or_other_days_is_no_overlap():
    text = (
        VARIANTS
        + _entry("train", "chicago", "rotated", "07-01..07-31")
        + _entry("validation", "chicago", "glazed", "07-01..07-31")  # another building
        + _entry("validation", "chicago", "rotated", "08-01..08-31")  # other days
    )
    assert len(CellSet.parse(text).validation) == 2


def test_test_cell_in_a_trained_climate_or_building_is_refused():
    base = VARIANTS + _entry("train", "chicago", "rotated", "07-01..07-31")
    climate = base + _entry("test", "chicago", "glazed", "01-01..01-31")
    with pytest.raises(ConfigError, match=r"test cell 'chicago/glazed.*climate of train cell 'chicago/rotated"):
        CellSet.parse(climate)
    building = base + _entry("test", "tampa", "rotated", "01-01..01-31")
    with pytest.raises(ConfigError, match=r"test cell 'tampa/rotated.*building of train cell 'chicago/rotated"):
        CellSet.parse(building)
    # the same parameters under another name are the same building
    alias = base.replace("[variants]\n", "[variants]\nturned = { north_axis = 90.0 }\n") + _entry(
        "test", "tampa", "turned", "07-01..07-31"
    )
    with pytest.raises(ConfigError, match="building of train cell"):
        CellSet.parse(alias)
    assert len(CellSet.parse(base + _entry("test", "tampa", "glazed", "07-01..07-31")).test) == 1


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("[[train]]\nweather = 'chicago'\nmonths = [13]\n", "months must be whole numbers 1-12"),
        ("[[train]]\nweather = 'chicago'\n", "exactly one of months, period, periods"),
        ("[[train]]\nweather = 'chicago'\nbuilding = 'nope'\nmonths = [7]\n", "building 'nope' is neither"),
        ("[[train]]\nname = 'x'\nweather = ['chicago', 'tampa']\nmonths = [7]\n", "'name' names one cell"),
        ("[variants]\nv = { north_axs = 1.0 }\n[[train]]\nweather = 'chicago'\nmonths = [7]\n", "north_axs"),
        ("[variants]\nv = { wall_u = 9.0 }\n[[train]]\nweather = 'chicago'\nmonths = [7]\n", "outside the allowed"),
        ("[[validation]]\nweather = 'chicago'\nmonths = [7]\n", "no train cells"),
        ("train = 3\n[foo]\n", "unknown key"),
    ],
)
def test_bad_cell_files_are_refused(text, message):
    with pytest.raises(ConfigError, match=re.escape(message)):
        CellSet.parse(text)


def test_relative_building_paths_resolve_against_the_root(tmp_path):
    (tmp_path / "m.idf").write_text("! empty\n", encoding="utf-8")
    text = "[[test]]\nweather = 'tampa'\nbuilding = 'm.idf'\nmonths = [7]\n" + _entry(
        "train", "chicago", "small-office", "07-01..07-02"
    )
    cells = CellSet.parse(text, buildings=tmp_path)
    assert cells.test[0].run_spec(work_dir=tmp_path).building == str((tmp_path / "m.idf").resolve())
    missing = CellSet.parse(text, buildings=tmp_path / "nowhere")
    with pytest.raises(ConfigError, match="--buildings DIR"):
        missing.test[0].run_spec(work_dir=tmp_path)


def test_variant_idf_is_deterministic_and_carries_its_parameter(tmp_path):
    variant = SmallOfficeVariant("rot", (("north_axis", 90.0), ("window_shgc", 0.55)))
    cell = Cell("c", "chicago", variant, "07-03..07-04")
    spec = cell.run_spec(RunSpec(seed=3), work_dir=tmp_path / "a")
    again = cell.run_spec(RunSpec(seed=3), work_dir=tmp_path / "b")
    text = open(spec.building, encoding="utf-8").read()
    assert text == open(again.building, encoding="utf-8").read()
    idf = Idf.read(spec.building)
    assert float(idf.by_class("Building")[0].get(1)) == 90.0  # Name, North Axis [deg], ...
    assert float(idf.by_class("WindowMaterial:SimpleGlazingSystem")[0].get(2)) == 0.55  # Name, U, SHGC
    default = Idf.read(
        Cell("p", "chicago", SmallOfficeVariant("u", (("wall_u", 0.78),)), DAYS).run_spec(work_dir=tmp_path).building
    )
    assert float(default.by_class("Building")[0].get(1)) == 0.0
    assert (spec.start, spec.end, spec.seed, spec.sizing) == ("07-03", "07-04", 3, "ach")
    assert spec.weather.endswith("USA_IL_Chicago-OHare.Intl.AP.725300_TMY3.epw")
    other = Cell("d", "tampa", variant, "07-03..07-04").run_spec(work_dir=tmp_path / "a")
    assert other.building != spec.building  # Site:Location of another weather: another file
    plain = Cell("e", "chicago", SmallOfficeVariant("none"), "07-03..07-04")
    assert plain.building is None and plain.run_spec(work_dir=tmp_path).building is None


def test_variant_sizing_of_the_cell_set(tmp_path):
    text = """
variant_sizing = "{sizing}"
[variants]
glazed = {{ window_to_wall_ratio = 0.35 }}
[[train]]
weather = "chicago"
building = ["small-office", "glazed"]
period = "07-03..07-04"
"""
    loads = CellSet.parse(text.format(sizing="loads"))
    plain, glazed = (c.run_spec(work_dir=tmp_path) for c in loads.train)
    assert (plain.sizing, glazed.sizing) == ("auto", "loads")  # the small office keeps its documented design
    assert glazed.replace(sizing="ach") == CellSet.parse(text.format(sizing="ach")).train[1].run_spec(work_dir=tmp_path)
    assert (
        CellSet.parse(text.format(sizing="ach").replace('variant_sizing = "ach"', "")).train[1].variant_sizing == "ach"
    )
    assert loads.train[1].run_spec(RunSpec(sizing="ach"), work_dir=tmp_path).sizing == "ach"  # an explicit sizing wins
    with pytest.raises(ConfigError, match="variant_sizing must be 'ach' or 'loads', got 'area'"):
        CellSet.parse(text.format(sizing="area"))
    assert CellSet.load("default").train[5].variant_sizing == "loads"  # the portable recipe's default


# ---------------------------------------------------------------- the multi-cell environment

ROTATED = SmallOfficeVariant("rotated", (("north_axis", 90.0),))
GAINS = SmallOfficeVariant("gains", (("plug_power_density", 16.0),))
DAYS = "07-03..07-05"  # Monday to Wednesday


@pytest.fixture(scope="module")
def multi(tmp_path_factory):
    from vavlab.env.multicell import MultiCellEnv

    cells = [
        Cell("plain", "chicago", None, DAYS),
        Cell("rotated", "chicago", ROTATED, DAYS),
        Cell("gains", "chicago", GAINS, DAYS),
    ]
    env = MultiCellEnv(cells, work_dir=tmp_path_factory.mktemp("multi"), episode_days=(1, 1))
    yield env
    env.close()


def _draws(env, seeds):
    out = []
    for s in seeds:
        _obs, info = env.reset(seed=s)
        out.append((info["cell"], info["period"]))
    return out


def test_same_seed_same_cells_other_seed_other_cells(multi):
    first = [_draws(multi, [s])[0] for s in range(6)]
    again = [_draws(multi, [s])[0] for s in range(6)]
    assert first == again
    other = [_draws(multi, [100 + s])[0] for s in range(6)]
    assert other != first
    # a seeded reset followed by unseeded ones: one sequence per seed
    seq = _draws(multi, [7, None, None])
    assert seq == _draws(multi, [7, None, None])


def test_every_cell_is_drawn_and_episodes_are_windows(multi):
    draws = [_draws(multi, [s])[0] for s in range(15)]
    assert {c for c, _p in draws} == {"plain", "rotated", "gains"}
    assert {p for _c, p in draws} <= {"07-03..07-03", "07-04..07-04", "07-05..07-05"}
    assert len({p for _c, p in draws}) > 1


def test_step_forwards_and_names_the_cell(multi):
    _obs, info = multi.reset(seed=3)
    n, done = 0, False
    while not done:
        obs, _r, term, trunc, step_info = multi.step(multi.action_space.sample())
        assert step_info["cell"] == info["cell"] and obs in multi.observation_space
        n, done = n + 1, term or trunc
    assert n == 26  # one operating day, 06:00-19:00 in 30-min steps
    building = multi.current.run_spec.building
    assert (building is None) == (info["cell"] == "plain")
    assert building is None or building.endswith(".idf") and info["cell"] in building


def test_gymnasium_check_env(multi):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        # the physical action box is deliberately not [-1, 1] (as AHUSupervisoryEnv's)
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        check_env(multi, skip_render_check=True)


def test_non_portable_observation_across_buildings_is_refused(tmp_path):
    from vavlab.env.multicell import MultiCellEnv

    cells = [Cell("a", "chicago", None, DAYS), Cell("b", "chicago", str(tmp_path / "other.idf"), DAYS)]
    with pytest.raises(ConfigError, match=r"'paper' observation.*'a'.*'b'.*observation='portable'"):
        MultiCellEnv(cells, observation="paper", work_dir=tmp_path)


def test_episode_period_outside_the_spec_is_refused(multi):
    with pytest.raises(ConfigError, match="not within"):
        multi.current.reset(seed=0, options={"period": "08-01..08-02"})
    assert np.isfinite(multi.reset(seed=0)[0]).all()
