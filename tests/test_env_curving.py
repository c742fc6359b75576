"""Curving quantities and the wear term in the env (issue 18): the env's per-step info on the
thesis R400 case against the validation's quasi-static study (same model, within 2 %), and
the wear term's sign and normalisation."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

from wagon_env.envs import ENV_ID
from wagon_env.envs.curving_info import CURVING_INFO
from wagon_env.sim.curving import WEAR_REFERENCE

#: the R400 case of the validation (analysis.golden.CURVE): laden, 92 km/h, mu 0.4, ideal
#: track, no supplementary dampers (zero action in active mode = no damper force)
R400 = {"randomise": {"track": ["r400_curve"], "speed": 92.0 / 3.6, "mu": 0.4,
                      "track_seed": None},
        "disturbance": {"kind": "none"}, "episode": {"duration": 19.5}}


@pytest.fixture(scope="module")
def env_r400():
    env = gymnasium.make(ENV_ID, preset="laden_120", reward={"weights": {"wear": 1.0}}, **R400)
    env.reset(seed=0)
    infos, rewards, done = [], [], False
    while not done:
        _, r, term, trunc, info = env.step(np.zeros(6))
        infos.append(info)
        rewards.append(r)
        done = term or trunc
    env.close()
    return {k: np.array([i[k] for i in infos]) for k in (*CURVING_INFO, "distance",
                                                          "reward_wear")}


def test_env_curving_info_equals_the_r400_study(env_r400) -> None:
    from wagon_env.analysis import curving, golden
    from wagon_env.analysis.curving import SETTLE

    run = curving.run_curve(golden.CURVE)
    summ, geo = run.summary, run.geometry
    s = env_r400["distance"]
    m = (s >= geo.curve_start + SETTLE) & (s <= geo.end)
    assert m.sum() > 100
    wear = np.stack([env_r400[f"wear_w{w}"][m] for w in range(4)], axis=1).mean(axis=0)
    np.testing.assert_allclose(wear, summ.e_diss, rtol=0.02)
    assert env_r400["wear_lead_outer"][m].mean() == pytest.approx(summ.e_diss[summ.outer],
                                                                  rel=0.02)
    # left curve: outer = right wheel, recorded Y < 0 pushes it outward
    assert env_r400["guiding_force"][m].mean() == pytest.approx(-summ.Y[summ.outer], rel=0.02)
    ratio = env_r400["yaw_rel_lead"][m] / env_r400["radial_yaw_lead"][m]  # Eq. 82 ratio
    assert ratio.mean() == pytest.approx(summ.radial_ratio[0], rel=0.02)
    assert env_r400["yaw_lead"][m].mean() == pytest.approx(summ.ws_yaw[0], rel=0.02, abs=2e-6)
    assert env_r400["radial_yaw_lead"][m].mean() == pytest.approx(4.5 / 400, rel=1e-9)
    assert env_r400["sum_y_lead"][m].mean() > 0 and env_r400["y_over_q_lead_outer"][m].mean() > 0
    # on the tangent ahead of the transition nothing is curving; every value finite
    assert (env_r400["radial_yaw_lead"][s < 40.0] == 0.0).all()
    assert all(np.isfinite(env_r400[k]).all() for k in CURVING_INFO)


def test_wear_term_is_the_wheels_wear_over_the_reference(env_r400) -> None:
    wear = sum(env_r400[f"wear_w{w}"] for w in range(4))
    np.testing.assert_allclose(env_r400["reward_wear"], wear / WEAR_REFERENCE, rtol=1e-12)
    assert env_r400["reward_wear"].min() >= 0.0  # a cost: the reward falls with wear
    s = env_r400["distance"]
    curve = env_r400["reward_wear"][s > 200.0].mean()
    # the leading outer wheel alone is 1 by construction of the reference; the other wheels
    # add less than that
    assert 1.0 < curve < 2.0
    assert env_r400["reward_wear"][s < 40.0].mean() < 0.05 * curve


def test_wear_term_off_in_tangent_presets_and_changes_the_reward_only_when_weighted() -> None:
    rewards = {}
    for w in (0.0, 2.0):
        env = gymnasium.make(ENV_ID, preset="laden_120", reward={"weights": {"wear": w}},
                             episode={"duration": 0.05})
        assert env.unwrapped.reward_weights["wear"] == w
        env.reset(seed=3)
        out = [env.step(np.zeros(6))[1:5:3] for _ in range(5)]
        rewards[w] = [(r, i["reward_wear"]) for r, i in out]
        env.close()
    base = gymnasium.make(ENV_ID, preset="laden_120").unwrapped.reward_weights
    assert base["wear"] == 0.0
    for (r0, t0), (r2, t2) in zip(rewards[0.0], rewards[2.0]):
        assert t0 == t2 > 0.0  # QN2 track: creepage dissipates a little energy
        assert r2 == pytest.approx(r0 - 2.0 * t2, rel=1e-12)
