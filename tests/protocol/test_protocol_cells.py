"""The protocol's test set as cells (weather × building): the --test syntax, the overlap check
with buildings, the per-cell table, the worst cell and the median over cells, the heat map.

The per-cell numbers are checked against a hand-made trial table whose changes against G36 are
computed by hand in the comments.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from vavlab.cli import main
from vavlab.cli.protocol import parse_test_period
from vavlab.errors import ConfigError
from vavlab.protocol.cells import (
    cell_markdown,
    cell_statistics,
    cell_table,
    heatmap_matrix,
    plot_cell_heatmap,
    row_statistics,
)
from vavlab.protocol.run import SMALL_OFFICE, place, plan
from vavlab.spec import RunSpec

TAMPA = "USA_FL_Tampa.Intl.AP.722110_TMY3.epw"


# --- the --test syntax ---------------------------------------------------------------------


def test_test_cells_with_weather_and_building():
    assert parse_test_period("july=07-01..07-31") == ("july", RunSpec(start="07-01", end="07-31"))
    # the old form: the weather after @
    assert parse_test_period(f"t=07-01..07-31@{TAMPA}") == ("t", RunSpec(start="07-01", end="07-31", weather=TAMPA))
    name, spec = parse_test_period(f"tampa_5z=07-01..07-02,weather={TAMPA},building=5ZoneAirCooled.idf")
    assert name == "tampa_5z" and (spec.weather, spec.building) == (TAMPA, "5ZoneAirCooled.idf")
    assert spec.period.as_tuple() == ("07-01", "07-02")
    # a building in Chicago (no weather), and @EPW with a building
    assert parse_test_period("b=01-10..01-12,building=x.idf")[1] == RunSpec(
        start="01-10", end="01-12", building="x.idf"
    )
    assert parse_test_period(f"c=01-10..01-12@{TAMPA},building=x.idf")[1] == RunSpec(
        start="01-10", end="01-12", weather=TAMPA, building="x.idf"
    )


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("x=07-01..07-02,climate=x", "'climate=x' is not weather=EPW or building=IDF"),
        ("x=07-01..07-02,building", "'building' is not weather=EPW or building=IDF"),
        ("x=07-01..07-02,building=", "building= names no file"),
        ("x=07-01..07-02@a.epw,weather=b.epw", "gives the weather twice"),
        ("x=07-01..07-02,building=a.idf,building=b.idf", "gives the building twice"),
        ("x=07-01..07-02@a.epw@b.idf", "more than one file after @"),
        (",building=a.idf", "is not NAME=MM-DD..MM-DD[@EPW][,weather=EPW][,building=IDF]"),
        ("x=,building=a.idf", "is not NAME=MM-DD..MM-DD[@EPW][,weather=EPW][,building=IDF]"),
    ],
)
def test_bad_test_cells_name_the_fix(text, message):
    with pytest.raises(ConfigError, match="Fix:") as info:
        parse_test_period(text)
    assert message in str(info.value)


def test_a_missing_building_exits_2_without_work(tmp_path, capsys):
    out = tmp_path / "out"
    rc = main(["protocol", "--out", str(out), "--quiet", "--test", f"x=08-01..08-02,building={tmp_path / 'no.idf'}"])
    err = capsys.readouterr().err
    assert rc == 2 and "test period x: building file" in err and "not found" in err, err
    assert not (out / "trials").exists()


# --- overlap: the same weather, the same building and some days ----------------------------


def _idf(path, text):
    path.write_text(text)
    return str(path)


def test_overlap_needs_the_same_weather_and_the_same_building(tmp_path):
    a = _idf(tmp_path / "a.idf", "Version,24.1;\n")
    a_copy = _idf(tmp_path / "a_copy.idf", "Version,24.1;\n")  # the same building under another name
    b = _idf(tmp_path / "b.idf", "Version,24.1;\nZone,Other;\n")
    june = RunSpec(start="06-01", end="06-30")
    # the validation days on another building (or the small office against a building) are another cell
    p = plan(validation=june.replace(building=a), tests={"june_b": june.replace(building=b)}, baselines=("g36",))
    assert p.tests["june_b"].building == b
    plan(validation=june, tests={"june_a": june.replace(building=a)}, baselines=("g36",))
    # the same weather and the same building (by content) on overlapping days: refused
    for other in (a, a_copy):
        with pytest.raises(ConfigError, match="never used for testing"):
            plan(validation=june.replace(building=a), tests={"x": RunSpec(start="06-30", end="07-02", building=other)})
    with pytest.raises(ConfigError, match="overlaps the training period"):
        plan(
            train_spec=RunSpec(start="07-01", end="07-31", building=a),
            validation=RunSpec(start="07-30", end="08-02", building=a_copy),
            baselines=("g36",),
        )
    # another weather, the same building: another cell
    plan(validation=june.replace(building=a), tests={"t": june.replace(building=a, weather=TAMPA)}, baselines=("g36",))


def test_place_is_the_files_content(tmp_path):
    from vavlab.energyplus.install import default_weather_path
    from vavlab.io.stages import file_digest

    a = _idf(tmp_path / "a.idf", "Version,24.1;\n")
    chicago = str(default_weather_path())
    # no weather is the Chicago file itself: the same place as naming it
    assert place(RunSpec()) == place(RunSpec(weather=chicago)) == (file_digest(chicago), SMALL_OFFICE)
    assert place(RunSpec(building=a)) == (file_digest(chicago), file_digest(a))


# --- the per-cell table, the worst cell and the median over cells --------------------------


def _trial_table() -> pd.DataFrame:
    """Cells a (G36 100 kWh), b (G36 200 kWh) and c (G36 100 kWh); learned row L (3 seeds),
    baselines g36, a2006.

    Change vs G36 [%] by hand:
      a: L 90 -> -10, 102 -> +2, 110 -> +10 (median +2); a2006 120 -> +20
      b: L 212 -> +6 (zat 0.6: out of bounds), 208 -> +4, 190 -> -5 (tdis 0.2: out of bounds)
         (median +4); a2006 190 -> -5
      c: L 100 -> 0, 101 -> +1, 130 -> +30 (median +1); a2006 100 -> 0
    Within +3 % of G36 at the bounds: a: L -10 and +2 -> 2/3, a2006 0/1; b: L 0/3, a2006 1/1;
    c: L 0 and +1 -> 2/3, a2006 1/1.
    Worst cell: L b (+4), a2006 a (+20), g36 a (0, the first of ties); median over cells: L 2
    (the mean would be 2.33), a2006 0 (mean 5), g36 0.
    """
    rows = [
        # kind, row, period, seed, status, energy, zat, tdis
        ("baseline", "g36", "a", None, "done", 100.0, 0.0, 0.0),
        ("baseline", "g36", "b", None, "done", 200.0, 0.0, 0.0),
        ("baseline", "g36", "validation", None, "done", 50.0, 0.0, 0.0),  # not a cell
        ("baseline", "a2006", "a", None, "done", 120.0, 0.0, 0.0),
        ("baseline", "a2006", "b", None, "done", 190.0, 0.1, 0.01),
        ("test", "L", "a", 0, "done", 90.0, 0.1, 0.05),
        ("test", "L", "a", 1, "done", 102.0, 0.2, 0.05),
        ("test", "L", "a", 2, "done", 110.0, 0.1, 0.05),
        ("validation", "L", "a", 0, "done", 1.0, 0.0, 0.0),  # a validation run: not a test
        ("test", "L", "b", 0, "done", 212.0, 0.6, 0.05),
        ("test", "L", "b", 1, "done", 208.0, 0.0, 0.0),
        ("test", "L", "b", 2, "done", 190.0, 0.0, 0.2),
        ("test", "L", "b", 3, "failed", np.nan, np.nan, np.nan),  # failed: no result
        ("baseline", "g36", "c", None, "done", 100.0, 0.0, 0.0),
        ("baseline", "a2006", "c", None, "done", 100.0, 0.0, 0.0),
        ("test", "L", "c", 0, "done", 100.0, 0.0, 0.0),
        ("test", "L", "c", 1, "done", 101.0, 0.5, 0.1),  # at the bounds: within
        ("test", "L", "c", 2, "done", 130.0, 0.0, 0.0),
    ]
    frame = pd.DataFrame(
        rows,
        columns=[
            "kind",
            "row",
            "period",
            "seed",
            "status",
            "energy_total_kWh",
            "zat_violation_degC",
            "tdis_Kh_per_zone",
        ],
    )
    frame["seed"] = frame["seed"].astype("Int64")
    frame["trial_id"] = [f"t{i}" for i in range(len(frame))]
    frame["weather"] = np.where(frame["period"] == "b", "USA_FL_Tampa.Intl.AP.722110_TMY3", "default")
    frame["building"] = np.where(frame["period"] == "b", "5ZoneAirCooled", "default")
    frame["cost_total"] = frame["energy_total_kWh"] * 0.1
    frame["error"] = np.where(frame["status"] == "failed", "boom", None)
    return frame


def _cells():
    return cell_table(_trial_table(), cells=["a", "b", "c"], presets=["L"], baselines=["g36", "a2006"])


def test_cell_table_has_every_seed_and_the_change_against_g36_of_its_cell():
    cells = _cells()
    assert len(cells) == 3 * 3 + 3 * 2  # L: 3 seeds per cell (the failed one left out); 2 baselines
    got = cells.set_index(["cell", "row", cells["seed"].fillna(-1)])["change_vs_g36_pct"]
    expected = {
        ("a", "L", 0): -10.0,
        ("a", "L", 1): 2.0,
        ("a", "L", 2): 10.0,
        ("b", "L", 0): 6.0,
        ("b", "L", 1): 4.0,
        ("b", "L", 2): -5.0,
        ("a", "a2006", -1): 20.0,
        ("b", "a2006", -1): -5.0,
        ("a", "g36", -1): 0.0,
        ("b", "g36", -1): 0.0,
        ("c", "L", 0): 0.0,
        ("c", "L", 1): 1.0,
        ("c", "L", 2): 30.0,
        ("c", "a2006", -1): 0.0,
    }
    for key, value in expected.items():
        assert got.loc[key] == pytest.approx(value, abs=1e-12), key
    b = cells[(cells["cell"] == "b") & (cells["row"] == "L")]
    assert set(b["weather"]) == {"USA_FL_Tampa.Intl.AP.722110_TMY3"} and set(b["building"]) == {"5ZoneAirCooled"}
    assert cells.loc[cells["row"] == "L", "cost_total"].tolist() == pytest.approx(
        [9.0, 10.2, 11.0, 21.2, 20.8, 19.0, 10.0, 10.1, 13.0]
    )


def test_seeds_within_g36_the_worst_cell_and_the_median_over_cells():
    per_cell = cell_statistics(_cells()).set_index(["row", "cell"])
    assert per_cell.loc[("L", "a"), "change_median_pct"] == pytest.approx(2.0)
    assert per_cell.loc[("L", "b"), "change_median_pct"] == pytest.approx(4.0)
    assert per_cell.loc[("L", "a"), "energy_median_kWh"] == pytest.approx(102.0)
    assert per_cell["n_within_g36"].to_dict() == {
        ("L", "a"): 2,
        ("L", "b"): 0,
        ("g36", "a"): 1,
        ("g36", "b"): 1,
        ("a2006", "a"): 0,
        ("a2006", "b"): 1,
        ("L", "c"): 2,
        ("g36", "c"): 1,
        ("a2006", "c"): 1,
    }
    assert per_cell.loc[("L", "b"), "n"] == 3
    per_row = row_statistics(cell_statistics(_cells())).set_index("row")
    assert per_row.loc["L", "worst_cell"] == "b" and per_row.loc["L", "worst_change_pct"] == pytest.approx(4.0)
    assert per_row.loc["a2006", "worst_cell"] == "a" and per_row.loc["a2006", "worst_change_pct"] == pytest.approx(20)
    assert per_row.loc["g36", "worst_cell"] == "a" and per_row.loc["g36", "worst_change_pct"] == 0.0
    assert per_row["median_change_pct"].to_dict() == pytest.approx({"L": 2.0, "a2006": 0.0, "g36": 0.0})
    assert per_row["n_cells"].tolist() == [3, 3, 3]


def test_a_cell_without_g36_has_no_change_and_no_seed_within():
    table = _trial_table()
    table = table[~((table["row"] == "g36") & (table["period"] == "b"))]
    cells = cell_table(table, cells=["a", "b"], presets=["L"], baselines=["g36", "a2006"])
    assert cells.loc[cells["cell"] == "b", "change_vs_g36_pct"].isna().all()
    per_cell = cell_statistics(cells)
    assert per_cell.loc[per_cell["cell"] == "b", "n_within_g36"].tolist() == [0, 0]
    per_row = row_statistics(per_cell).set_index("row")
    assert per_row.loc["L", "worst_cell"] == "a" and per_row.loc["L", "n_cells"] == 1


def test_heat_map_is_rows_by_cells_of_the_median_change(tmp_path):
    per_cell = cell_statistics(_cells())
    matrix = heatmap_matrix(per_cell, cells=["a", "b", "c"])
    assert matrix.index.tolist() == ["L", "a2006"] and matrix.columns.tolist() == ["a", "b", "c"]  # no g36 row
    np.testing.assert_allclose(matrix.to_numpy(), [[2.0, 4.0, 1.0], [20.0, -5.0, 0.0]])
    path, drawn = plot_cell_heatmap(matrix, tmp_path / "cells.png")
    assert drawn.shape == (2, 3)  # rows x cells
    np.testing.assert_allclose(drawn, matrix.to_numpy())
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    # a row without a result on a cell: NaN there, drawn masked
    matrix3 = heatmap_matrix(per_cell[~((per_cell["row"] == "a2006") & (per_cell["cell"] == "b"))], cells=["a", "b"])
    assert matrix3.shape == (2, 2) and np.isnan(matrix3.loc["a2006", "b"])


def test_summary_section_and_files(tmp_path):
    from vavlab.protocol.summary import markdown, write_cells

    p = plan(
        presets=(("L", "vavlab", {}),),
        tests={
            "a": RunSpec(start="08-01", end="08-02"),
            "b": RunSpec(start="08-01", end="08-02", weather=TAMPA),
            "c": RunSpec(start="08-03", end="08-04"),
        },
        baselines=("g36", "a2006"),
    )
    lines = write_cells(tmp_path, p, _trial_table())
    text = "\n".join(lines)
    assert "| L | +2.0 % (2/3) | +4.0 % (0/3) | +1.0 % (2/3) | +2.0 % | b (+4.0 %) |" in text
    assert "| a2006 | +20.0 % (0/1) | -5.0 % (1/1) | +0.0 % (1/1) | +0.0 % | a (+20.0 %) |" in text
    assert "| g36 |" not in text and "![Energy change against G36 per row and cell](cells.png)" in text
    assert "b: 08-01..08-02, USA_FL_Tampa.Intl.AP.722110_TMY3" in text
    csv = pd.read_csv(tmp_path / "cells.csv")
    assert len(csv) == 15 and list(csv.columns)[:4] == ["cell", "weather", "building", "row"]
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "cells.parquet"), _cells())
    assert (tmp_path / "cells.png").is_file()
    # no result on any cell: no heat map (none stale from an earlier run), no link
    empty = _trial_table().assign(status="failed")
    assert "cells.png" not in "\n".join(write_cells(tmp_path, p, empty))
    assert not (tmp_path / "cells.png").exists()
    # the section sits in summary.md before every seed's table
    summary = pd.DataFrame(columns=["row", "kind", "period", "n_expected"])
    md = markdown(p, _trial_table(), summary, {}, lines)
    assert md.index("## Cells: change against G36") < md.index("## Every seed")


def test_cell_markdown_marks_missing_results():
    per_cell = cell_statistics(_cells())
    per_cell = per_cell[~((per_cell["row"] == "L") & (per_cell["cell"] == "b"))]
    from vavlab.kpi.comfort import ComfortBounds

    lines = cell_markdown(
        per_cell,
        row_statistics(per_cell),
        cells=["a", "b", "c"],
        where={"a": "A", "b": "B", "c": "C"},
        comfort=ComfortBounds(),
        heatmap=None,
    )
    # L over a and c only: median of +2 and +1
    assert "| L | +2.0 % (2/3) | – | +1.0 % (2/3) | +1.5 % | a (+2.0 %) |" in lines


# --- a cell's building reaches every trial; a learned model on another building -----------


def test_every_row_runs_on_the_cells_building(tmp_path):
    from vavlab.io.stages import file_digest
    from vavlab.protocol.run import baseline_trials, deployment_trial, train_trials

    a = _idf(tmp_path / "a.idf", "Version,24.1;\n")
    p = plan(
        presets=("vavlab",),
        seeds=(0,),
        tests={"a": RunSpec(start="08-01", end="08-02", building=a), "office": RunSpec(start="08-01", end="08-02")},
        baselines=("g36", "a2006"),
    )
    bases = [t for t in baseline_trials(p) if t.period == "a"]
    assert len(bases) == 2 and {t.spec.building for t in bases} == {a}
    assert {t.digests["building"] for t in bases} == {file_digest(a)}
    (train,) = train_trials(p)
    assert train.spec.building is None  # the training side is untouched
    test = deployment_trial("test", train, tmp_path / train.trial_id, 0, "a", p.tests["a"])
    office = deployment_trial("test", train, tmp_path / train.trial_id, 0, "office", p.tests["office"])
    assert test.spec.building == a and test.digests["building"] == file_digest(a)
    assert test.trial_id != office.trial_id


def _sac_model(path, n_obs, record):
    pytest.importorskip("stable_baselines3")
    import gymnasium as gym
    from stable_baselines3 import SAC

    from vavlab.env.building_record import write_model_record

    class Shapes(gym.Env):
        observation_space = gym.spaces.Box(-200.0, 200.0, (n_obs,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (3,), np.float32)

    SAC("MlpPolicy", Shapes(), seed=0, policy_kwargs={"net_arch": [16, 16]}).save(path)
    write_model_record(path, record)
    return str(path)


def test_a_zone_specific_model_on_another_building_fails_its_test_trial_saying_why(tmp_path):
    """An untrained SAC (the wiring is under test) of the paper observation recorded as made on a
    5-zone building with other zone names, deployed by the protocol's test trial on the small
    office (5 zones): the trial fails with the building check's error (no zone mapping by order),
    recorded in FAILED.json."""
    import json

    from vavlab.env.building_record import building_record
    from vavlab.env.observation import n_observations
    from vavlab.hvac.sizing import size_plant
    from vavlab.protocol.run import _digests
    from vavlab.protocol.trials import ProtocolTrial, execute_trial

    five = size_plant(["A", "B", "C", "D", "E"], [100.0] * 5, [300.0] * 5)
    model = _sac_model(
        tmp_path / "model.zip",
        n_observations(five, "paper"),
        building_record(five, building="five-zone", observation="paper"),
    )
    spec = RunSpec(start="07-03", end="07-03")
    trial = ProtocolTrial(
        kind="test",
        row="L",
        period="c",
        spec=spec,
        seed=0,
        source="x",
        checkpoint=0,
        model=model,
        digests=_digests(spec),
    )
    outcome = execute_trial(trial, tmp_path / "trial")
    assert outcome["status"] == "failed"
    failed = json.loads((tmp_path / "trial" / "FAILED.json").read_text())
    assert "was made on a building (five-zone) with 5 zones ['A', 'B', 'C', 'D', 'E']" in failed["error"]
    assert "Fix: use one made on this building" in failed["error"]


def test_a_portable_model_runs_on_a_cell_of_another_building(tmp_path):
    """An untrained SAC of the portable observation recorded as made on the small office (5
    zones), deployed by the protocol's test trial on a one-day cell of the 5-zone EnergyPlus
    example building (other zone names): the trial runs there, with that building's zones."""
    import json

    from shared_testutils import SHARED, require_file
    from vavlab.building.prepare import DOE_ZONE_ORDER
    from vavlab.env.building_record import building_record
    from vavlab.env.observation import PORTABLE_NAMES
    from vavlab.hvac.sizing import size_plant
    from vavlab.protocol.run import _digests
    from vavlab.protocol.trials import ProtocolTrial, execute_trial

    building = require_file(SHARED / "buildings" / "5ZoneAirCooled.idf", "EnergyPlus example building")
    office = size_plant(list(DOE_ZONE_ORDER), [100.0] * 5, [300.0] * 5)
    model = _sac_model(tmp_path / "model.zip", len(PORTABLE_NAMES), building_record(office, observation="portable"))
    spec = RunSpec(start="07-03", end="07-03", building=str(building))
    trial = ProtocolTrial(
        kind="test",
        row="L",
        period="five_zone",
        spec=spec,
        seed=0,
        source="x",
        checkpoint=0,
        model=model,
        digests=_digests(spec),
    )
    outcome = execute_trial(trial, tmp_path / "trial")
    assert outcome["status"] == "done", outcome.get("error")
    kpis = json.loads((tmp_path / "trial" / "DONE.json").read_text())["summary"]["kpis"]
    assert np.isfinite(kpis["energy_total_kWh"]) and kpis["energy_total_kWh"] > 0
    ts = pd.read_parquet(tmp_path / "trial" / "sim" / "timeseries.parquet")
    zones = sorted(c[4:] for c in ts.columns if c.startswith("zat:"))
    assert len(zones) == 5 and not set(zones) & set(DOE_ZONE_ORDER)  # the cell's building, not the office
