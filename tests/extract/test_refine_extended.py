"""Closed-loop refinement of rule books from extended-action models (issue 17) and the
refinement's selection at the comfort bounds.

The selection tests are hand-made tables with the expected pick worked out in each comment.
The closed-loop tests deploy for one weekday (07-03, 26 decisions, a few seconds each): an
untrained, seeded 4-action SAC stands in for a trained extended model (the wiring is under
test, not the policy), and its offset labels are checked against the actor network evaluated
by hand in numpy.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from extract_testutils import analytic_teacher

from vavlab.env.run import simulate
from vavlab.errors import ConfigError
from vavlab.extract import extract, load_rules, teacher_controller
from vavlab.extract.refine import select_iteration
from vavlab.kpi.comfort import ComfortBounds
from vavlab.spec import RunSpec

DAY = RunSpec(start="07-03", end="07-03")
EXTENDED = ("swt", "damper", "valve", "zone_offset")


def _table(energy, zat, tdis) -> pd.DataFrame:
    return pd.DataFrame({"energy_total_kWh": energy, "zat_violation_degC": zat, "tdis_Kh_per_zone": tdis})


def test_selection_holds_rules_to_the_bounds_their_teacher_meets():
    # iteration 0: lowest energy, ZAT 0.9 °C·h: within the teacher's margin (0 + max(1, 0) = 1)
    # but outside 0.5 °C·h; 1: tdis 0.2 > 0.1; 2: within both -> kept (the margin alone keeps 0)
    t = _table([100.0, 101.0, 103.0], [0.9, 0.2, 0.3], [0.05, 0.2, 0.05])
    k, feasible = select_iteration(t, 0.0, teacher_tdis=0.02)
    assert k == 2 and feasible.tolist() == [False, False, True]
    k_old, feasible_old = select_iteration(t, 0.0, teacher_tdis=0.02, comfort=None)
    assert k_old == 0 and feasible_old.tolist() == [True, True, True]
    # looser bounds (ZAT 1 °C·h, tdis 0.3 K·h/zone): all three meet them -> the lowest energy, 0
    assert select_iteration(t, 0.0, teacher_tdis=0.02, comfort=ComfortBounds(zat_max=1.0, tdis_max=0.3))[0] == 0


def test_selection_with_a_teacher_outside_the_bounds_is_the_margin_rule():
    # teacher 10 °C·h (outside 0.5): the bounds do not apply; margin max(1, 0.5) = 1 -> ZAT <= 11
    t = _table([100.0, 99.0, 98.0], [10.5, 11.5, 10.9], [3.0, 3.0, 3.0])
    k, feasible = select_iteration(t, 10.0, teacher_tdis=2.0)
    assert k == 2 and feasible.tolist() == [True, False, True]
    # a teacher whose tdis is unknown (NaN) never meets the bounds either
    t2 = _table([100.0, 101.0], [0.9, 0.1], [0.05, 0.05])
    assert select_iteration(t2, 0.0)[0] == 0


def test_selection_when_none_is_feasible():
    # teacher within the bounds, no rule set is: the smallest excess max(ZAT/0.5, tdis/0.1)
    # (1.6, 3.0, 1.6): iterations 0 and 2 tie, 2 has the lower energy
    t = _table([100.0, 90.0, 95.0], [0.8, 0.2, 0.4], [0.05, 0.3, 0.16])
    k, feasible = select_iteration(t, 0.0, teacher_tdis=0.0, margin_abs=0.1)
    assert not feasible.any() and k == 2
    # teacher outside the bounds, none within its margin: the lowest ZAT violation (as before)
    assert select_iteration(_table([1.0, 2.0], [30.0, 25.0], [1.0, 9.0]), 10.0, teacher_tdis=1.0)[0] == 1


def _actor_by_hand(model, obs: np.ndarray) -> np.ndarray:
    """SAC's deterministic action in [-1, 1] from the actor's weights: ReLU MLP, linear mean, tanh."""
    sd = {k: v.detach().cpu().numpy().astype(float) for k, v in model.policy.state_dict().items()}
    h = np.asarray(obs, dtype=float)
    layers = sorted({k.split(".")[2] for k in sd if k.startswith("actor.latent_pi.")}, key=int)
    for i in layers:
        h = np.maximum(sd[f"actor.latent_pi.{i}.weight"] @ h + sd[f"actor.latent_pi.{i}.bias"], 0.0)
    return np.tanh(sd["actor.mu.weight"] @ h + sd["actor.mu.bias"])


@pytest.fixture(scope="module")
def extended_drl(tmp_path_factory):
    """A 4-action SAC (untrained, seeded) deployed for one weekday: a folder with model.zip."""
    policy = pytest.importorskip("vavlab.rl.policy")
    import gymnasium as gym
    from stable_baselines3 import SAC

    class Shapes(gym.Env):
        observation_space = gym.spaces.Box(-100.0, 100.0, (25,), np.float32)
        action_space = gym.spaces.Box(-1.0, 1.0, (4,), np.float32)

    drl = tmp_path_factory.mktemp("extended_drl")
    SAC("MlpPolicy", Shapes(), seed=0, policy_kwargs={"net_arch": [16, 16]}).save(drl / "model.zip")
    simulate(policy.drl_controller(drl / "model.zip"), drl, spec=DAY, plots=False)
    return drl


def test_refined_extended_book_labels_and_refits_the_offset(extended_drl, tmp_path):
    from stable_baselines3 import SAC

    from vavlab.controllers import deployment_teacher

    drl = extended_drl
    deployed = pd.read_parquet(drl / "decisions.parquet")
    assert "zone_offset" in deployed.columns and len(deployed) == 26
    res = extract(drl, tmp_path / "out", teacher=deployment_teacher(drl), refine=1, n_splits=2, figures=False)
    assert res.refinement is not None
    # every iteration's rule book has a zone-offset rule set, and the kept one is the file's
    for book in res.refinement.books:
        assert tuple(book.rulesets) == EXTENDED and book.rulesets["zone_offset"].rules
    assert tuple(load_rules(tmp_path / "out" / "rules.json").rulesets) == EXTENDED
    table = pd.read_csv(tmp_path / "out" / "refinement.csv")
    assert table["n_rules_zone_offset"].ge(1).all() and np.isfinite(table["mae_zone_offset"]).all()
    assert table.loc[1, "n_samples"] == table.loc[0, "n_samples"] + table.loc[0, "n_visited"]  # DAgger
    first = res.refinement.decisions[0]
    # the shadow's 4th label is the model's offset on the logged observation, evaluated by hand:
    # offset = low + (a + 1) / 2 * (high - low), low = -1, high = 1 K (the extended action space)
    model = SAC.load(drl / "model.zip", device="cpu")
    obs_cols = [c for c in deployed.columns if c in first.columns and "[" in c][:25]
    assert len(obs_cols) == 25
    for i in (0, 7, 20):
        obs = first[obs_cols].iloc[i].to_numpy(np.float32)
        a = _actor_by_hand(model, obs)
        assert first["teacher_zone_offset"].iloc[i] == pytest.approx(-1.0 + (a[3] + 1.0) / 2.0 * 2.0, abs=1e-5)
        assert first["teacher_swt"].iloc[i] == pytest.approx(4.0 + (a[0] + 1.0) / 2.0 * 11.0, abs=1e-4)
    # the first decision is at the state of the DRL's own first decision (A2006 before it)
    assert first["teacher_zone_offset"].iloc[0] == pytest.approx(deployed["zone_offset"].iloc[0], abs=1e-6)
    # the refit's offset targets are those labels: iteration 1's tree was fitted on them too
    assert res.refinement.fits[1]["zone_offset"].metrics["n_samples"] == table.loc[1, "n_samples"]
    # the rules apply their offset in closed loop: the logged offset is the rules' decision
    np.testing.assert_allclose(
        first["zone_offset"].to_numpy(float),
        res.refinement.books[0].predict({f: first[f].to_numpy(np.float32).astype(float) for f in obs_cols})[
            "zone_offset"
        ],
        atol=1e-12,
    )


def _extended_teacher(v: np.ndarray) -> np.ndarray:
    """The analytic teacher and an offset of +0.8 K above 27 °C outdoors, +0.2 K below."""
    return np.append(analytic_teacher(v), 0.8 if v[8] > 27.0 else 0.2)


@pytest.fixture(scope="module")
def extended_teacher_run(tmp_path_factory):
    """The callable extended teacher deployed for one weekday (no model.zip)."""
    src = tmp_path_factory.mktemp("extended_teacher")
    simulate(teacher_controller(_extended_teacher, actions="extended"), src, spec=DAY, plots=False)
    return src


def test_refinement_with_a_callable_extended_teacher(extended_teacher_run, tmp_path):
    src = extended_teacher_run
    res = extract(src, tmp_path / "out", teacher=_extended_teacher, refine=1, n_splits=2, figures=False)
    assert res.refinement is not None
    d = res.refinement.decisions[1]
    obs = d[[c for c in d.columns if "[" in c]].to_numpy(float)[:, :25]
    want = np.array([_extended_teacher(v)[3] for v in obs])
    np.testing.assert_allclose(d["teacher_zone_offset"].to_numpy(float), want)
    kpis = json.loads((src / "kpis.json").read_text())
    assert res.refinement.table["teacher_tdis_Kh_per_zone"].iloc[0] == pytest.approx(kpis["tdis_Kh_per_zone"])


def test_a_paper_teacher_cannot_refine_an_extended_book(extended_teacher_run, tmp_path):
    src = extended_teacher_run
    with pytest.raises(ConfigError, match=r"the rules need labels for \['zone_offset'\]"):
        extract(src, tmp_path / "out", teacher=teacher_controller(analytic_teacher), refine=1, figures=False)
    with pytest.raises(ValueError, match=r"expected 4 finite values \[swt, damper, valve, zone_offset\]"):
        simulate(teacher_controller(analytic_teacher, actions="extended"), tmp_path / "bad", spec=DAY, plots=False)
