"""The gymnasium environment: API checks, determinism, reward bookkeeping, action handling.

One weekday (07-03, 26 control steps of 30 min between 06:00 and 19:00) keeps every reset
(an EnergyPlus start, ~1–2 s) cheap.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from vavlab.control.a2006 import ASHRAE2006Controller
from vavlab.control.schedule import StudySchedule
from vavlab.env.gym_env import AHUSupervisoryEnv
from vavlab.env.reward import operating_reward_terms, reward, sat_violation_term, zat_violation_term
from vavlab.env.run import simulate
from vavlab.rl.spaces import rescaled
from vavlab.spec import RunSpec

DAY = RunSpec(start="07-03", end="07-03")
COMPONENTS = ("energy_fan_kWh", "energy_chiller_kWh", "zat_violation", "sat_violation")


@pytest.fixture(scope="module")
def env():
    e = AHUSupervisoryEnv(DAY)
    yield e
    e.close()


def _rollout(env: AHUSupervisoryEnv, actions: np.ndarray, seed: int):
    obs, _ = env.reset(seed=seed)
    out_obs, out_r, infos = [obs], [], []
    for a in actions:
        obs, r, terminated, truncated, info = env.step(a)
        out_obs.append(obs)
        out_r.append(r)
        infos.append(info)
        if terminated or truncated:
            break
    return np.array(out_obs), np.array(out_r), infos


@pytest.mark.slow
def test_gymnasium_check_env(env):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        # the physical action box is deliberately not [-1, 1]: learning uses rescaled()
        warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
        check_env(env, skip_render_check=True)


def test_sb3_check_env_raw_and_rescaled(env):
    from stable_baselines3.common.env_checker import check_env

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, warn=True)
    assert any("symmetric" in str(w.message) for w in caught)  # the physical box, as documented
    learn_env = rescaled(env)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(learn_env, warn=True)
    # the rescaled environment is what SAC sees: SB3 has nothing to object to
    assert not [str(w.message) for w in caught if "symmetric" in str(w.message) or "precision" in str(w.message)]
    assert learn_env.action_space.low.tolist() == [-1.0] * 3 and learn_env.action_space.high.tolist() == [1.0] * 3


def test_same_seed_same_trajectory():
    # forecast noise makes the seed matter (it seeds the forecast errors)
    rng = np.random.default_rng(3)
    noisy = DAY.replace(forecast_noise_std=0.5)
    a, b = AHUSupervisoryEnv(noisy), AHUSupervisoryEnv(noisy)
    try:
        actions = np.column_stack([rng.uniform(4, 15, 30), rng.uniform(0.2, 1, 30), rng.uniform(0, 1, 30)])
        obs_a, r_a, _ = _rollout(a, actions, seed=11)
        obs_b, r_b, _ = _rollout(b, actions, seed=11)
        np.testing.assert_array_equal(obs_a, obs_b)
        np.testing.assert_array_equal(r_a, r_b)
        obs_c, _, _ = _rollout(b, actions[:2], seed=12)
        fc = slice(-4, None)  # the forecast entries differ with another seed
        assert not np.array_equal(obs_a[:3, fc], obs_c[:3, fc])
        assert len(r_a) == 26  # 06:00-19:00 in 30-min steps
    finally:
        a.close()
        b.close()


def _terms_from_timeseries(ts, setpoint: float = 24.0) -> dict[str, float]:
    """Eq. 2 terms over the operating zone steps of an ``evaluate`` time series.

    Independent bookkeeping: ``evaluate`` records zone-step mean powers, the zone temperatures
    at the end of each zone step and the SAT of its last HVAC step.
    """
    sched = StudySchedule()
    start = ts["hour"] - ts["dt_s"] / 3600.0
    on = np.array(
        [sched.hvac_available(h, int(d), bool(hol)) for h, d, hol in zip(start, ts["day_of_week"], ts["holiday"])]
    )
    op = ts[on]
    zat = op[[c for c in op.columns if c.startswith("zat:")]].to_numpy()
    return {
        "energy_fan_kWh": float((op["fan_power"] * op["dt_s"]).sum() / 3.6e6),
        "energy_chiller_kWh": float((op["chiller_power"] * op["dt_s"]).sum() / 3.6e6),
        "zat_violation": zat_violation_term(zat, setpoint),
        "sat_violation": sat_violation_term(op["supply_air_temperature"].to_numpy()),
    }


def test_expert_reward_terms_match_independent_a2006_run(env, tmp_path):
    env.reset(seed=0)
    sums = dict.fromkeys(COMPONENTS, 0.0)
    total = 0.0
    done = False
    while not done:
        _, r, terminated, truncated, info = env.expert_step()
        done = terminated or truncated
        # the reward is Eq. 2 of its own terms
        assert r == pytest.approx(reward(*(info[k] for k in COMPONENTS)), rel=1e-12)
        for k in COMPONENTS:
            sums[k] += info[k]
        total += r
    res = simulate(ASHRAE2006Controller(), tmp_path, spec=DAY, plots=False)
    ref = _terms_from_timeseries(res.timeseries)
    # the product's own sums of a run's time series (the training's deployment row)
    product = operating_reward_terms(res.timeseries)
    # same deterministic A2006 loop, two bookkeepings: equal to round-off
    for k in COMPONENTS:
        assert sums[k] == pytest.approx(ref[k], rel=1e-9, abs=1e-9), k
        assert product[k] == pytest.approx(sums[k], rel=1e-9, abs=1e-9), k
    assert total == pytest.approx(reward(*(ref[k] for k in COMPONENTS)), rel=1e-9)
    assert ref["energy_chiller_kWh"] > 1.0 and ref["energy_fan_kWh"] > 0.1  # a real cooling day


def test_nan_action_raises(env):
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN or infinite"):
        env.step(np.array([np.nan, 0.5, 0.5]))
    with pytest.raises(ValueError, match="3 values"):
        env.step(np.array([8.0, 0.5]))


def test_out_of_range_clipped_and_counted(env):
    env.reset(seed=0)
    _, _, _, _, info = env.step(np.array([20.0, -1.0, 0.5]))  # SWT and damper outside
    assert info["clipped"] == 2 and info["clipped_total"] == 2
    swt, damper, valve = info["applied_action"]
    assert swt == pytest.approx(15.0)
    assert damper >= env.action_space.low[1] - 1e-12
    _, _, _, _, info = env.step(np.array([8.0, 0.5, 1.7]))
    assert info["clipped"] == 1 and info["clipped_total"] == 3
    assert info["applied_action"][2] == pytest.approx(1.0)


def test_valve_applied_in_tenths(env):
    env.reset(seed=0)
    env.step(np.array([8.0, 0.5, 0.5]))  # 06:00: past the fan start
    for v, expected in ((0.437, 0.4), (0.46, 0.5), (0.04, 0.0), (0.96, 1.0)):
        _, _, _, _, info = env.step(np.array([8.0, 0.5, v]))
        # the fan runs through the step, so the mean applied valve is the held, rounded value
        assert info["applied_action"][2] == pytest.approx(expected, abs=1e-12)
        assert info["applied_action"][0] == pytest.approx(8.0)


@pytest.mark.slow
def test_gymnasium_check_env_portable_observation():
    from gymnasium.utils.env_checker import check_env

    e = AHUSupervisoryEnv(DAY, observation="portable")
    try:
        assert e.observation_space.shape == (24,)
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message=".*symmetric and normalized.*")
            check_env(e, skip_render_check=True)
    finally:
        e.close()
