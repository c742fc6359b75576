"""Agents: controllers, evaluation output, a smoke PPO run with save/load."""

from __future__ import annotations

import csv
import pickle
import re

import gymnasium
import numpy as np
import pytest

import wagon_env  # noqa: F401  (registers the env ids)
from agents import episodes, metrics, scenarios, writers
from agents import evaluate as ev
from agents import policy_specs as ps
from agents.controllers import (
    LinearFeedbackPolicy,
    PassivePolicy,
    SkyhookPolicy,
    ViscousPolicy,
    make_controller,
)
from wagon_env.analysis.controlled_ramp import SURVIVAL_AMPLITUDE, controlled_ramp, ramp_speeds

SHORT = {"episode": {"duration": 0.5}}  # s of simulated running: 50 control steps


def test_passive_policy_reproduces_zero_action_rewards() -> None:
    env = gymnasium.make("wagon_env/WagonDamping-v1", preset="test_100", **SHORT)
    env.reset(seed=3)
    ref, done = [], False
    while not done:
        _, r, term, trunc, _ = env.step(np.zeros(6, dtype=np.float32))
        ref.append(r)
        done = term or trunc
    out = episodes.run_episode(env, PassivePolicy(), seed=3)
    assert len(ref) == 50
    np.testing.assert_array_equal(out["rewards"], np.array(ref))
    assert np.all(out["F"] == 0.0)  # no actuator force without a command
    batch, _ = PassivePolicy().predict(np.ones((3, 30)))
    assert batch.shape == (3, 6) and not batch.any()


def test_skyhook_opposes_carbody_motion_and_resets() -> None:
    pol = SkyhookPolicy(c_lateral=4.0e4, c_yaw=4.0e5, control_period=0.01, tau=1.0)
    obs = np.zeros((2, 30), dtype=np.float32)
    obs[0, 0] = 1.0   # env 0: floor above ws 0 accelerating to +y
    obs[1, 2] = 1.0   # env 1: carbody yaw rate +0.015 rad/s
    act, state = pol.predict(obs)
    assert act.shape == (2, 6) and state.shape == (2, 2)
    assert np.all(act[0, 0:2] < 0.0) and np.all(act[0, 2:] == 0.0)
    # v = T a = 0.01 s * 1.5 m/s^2; u = -c v / 2 / F_max
    np.testing.assert_allclose(act[0, 0], -0.5 * 4.0e4 * 0.015 / 1.0e4, rtol=1e-6)
    np.testing.assert_allclose(act[1, 4:], -4.0e5 * 0.015 / 1.5e4, rtol=1e-6)
    act2, state2 = pol.predict(obs, state, episode_start=np.array([False, False]))
    assert act2[0, 0] < act[0, 0]  # velocity estimate keeps growing
    act3, state3 = pol.predict(obs, state2, episode_start=np.array([True, False]))
    assert act3[0, 0] == act[0, 0] and state3[1, 0] == state2[1, 0]
    single, s = pol.predict(obs[0])
    assert single.shape == (6,) and s.shape == (2,)


def test_linear_feedback_policy() -> None:
    gain = np.zeros((6, 30))
    gain[0, 11] = -2.0
    pol = LinearFeedbackPolicy(gain)
    obs = np.zeros(30)
    obs[11] = 0.25
    act, _ = pol.predict(obs)
    np.testing.assert_allclose(act, [-0.5, 0, 0, 0, 0, 0])
    obs[11] = 5.0
    assert pol.predict(obs)[0][0] == -1.0  # clipped to the action bound
    with pytest.raises(ValueError):
        LinearFeedbackPolicy(np.zeros((5, 30)))


def test_viscous_policy_opposes_the_stroke_rate_like_a_damper() -> None:
    pol = ViscousPolicy(c_lateral=30.0e3, c_yaw=100.0e3)
    obs = np.zeros((1, 30), dtype=np.float32)
    obs[0, 11] = 0.5   # lateral stroke rate box 0: +0.05 m/s
    obs[0, 16] = -1.0  # yaw stroke rate ws 1: -0.03 m/s
    act, _ = pol.predict(obs)
    # F = +c v along the stroke (on the carbody): the passive damper's sign convention
    np.testing.assert_allclose(act[0, 0], 30.0e3 * 0.05 / 1.0e4, rtol=1e-6)
    np.testing.assert_allclose(act[0, 5], -100.0e3 * 0.03 / 1.5e4, rtol=1e-6)
    assert np.all(act[0, [1, 2, 3, 4]] == 0.0)
    obs[0, 11] = 5.0  # 0.5 m/s: saturates at F_max
    assert pol.predict(obs)[0][0, 0] == 1.0
    with pytest.raises(ValueError, match="c_lateral"):
        ViscousPolicy(c_lateral=-1.0)
    # in the loop it absorbs power: mean F v > 0 over an episode
    env = gymnasium.make("wagon_env/WagonDamping-v1", preset="test_100", **SHORT)
    out = episodes.run_episode(env, pol, seed=1)
    from wagon_env.sim import outputs as O

    assert out["F"].shape[1] == 6 and np.abs(out["F"]).max() > 0.0
    row = env.unwrapped.sim.measure()
    assert np.isfinite(row[O.O_DAMP_V:O.O_DAMP_V + 6]).all()
    with pytest.raises(ValueError, match="unknown controller"):
        make_controller("lqr-typo")


def test_training_seeds_are_disjoint_from_the_evaluation_seeds() -> None:
    from wagon_env.envs.presets import load_preset

    for preset in ("train_laden", "train_random"):
        lo, hi = load_preset(preset)["randomise"]["track_seed"]
        assert hi < scenarios.HELD_OUT_SEED, preset


def test_env_set_speed_keeps_the_state_and_updates_the_speed_signal() -> None:
    env = gymnasium.make("wagon_env/WagonDamping-v1", preset="laden_120", **SHORT)
    obs0, _ = env.reset(seed=0)
    env.step(np.zeros(6, dtype=np.float32))
    x = env.unwrapped.sim.x.copy()
    env.unwrapped.set_speed(100.0 / 3.6)
    assert np.array_equal(env.unwrapped.sim.x, x)
    obs, _, _, _, info = env.step(np.zeros(6, dtype=np.float32))
    assert info["speed"] == pytest.approx(100.0 / 3.6)
    assert obs[23] == pytest.approx(1.0)  # speed / (100 km/h)
    assert obs0[23] == pytest.approx(1.2)
    with pytest.raises(ValueError, match="speed"):
        env.unwrapped.set_speed(-1.0)


def test_critical_speed_ramp_with_the_controller_in_the_loop() -> None:
    ramp = controlled_ramp(PassivePolicy(), "laden_120", step_kmh=40.0, hold=3.0,
                           v_start_kmh=160.0, v_stop_kmh=80.0)
    np.testing.assert_allclose(ramp["speed"] * 3.6, [160.0, 120.0, 80.0])
    amp = ramp["amplitude"]
    assert amp[0] > 2.0e-3  # the laden wagon hunts at 160 km/h after the kick
    assert amp[2] < amp[0]  # ... and the oscillation shrinks on the way down
    assert ramp["critical_speed"] in ramp["speed"][amp > SURVIVAL_AMPLITUDE]
    with pytest.raises(ValueError, match="ramp"):
        ramp_speeds(50.0, 160.0)


def test_parse_scenario() -> None:
    preset, opts = scenarios.parse_scenario("laden_120_kx3ky2_high")
    assert preset == "laden_120"
    assert opts == {"suspension_longitudinal": "kx3", "suspension_lateral": "ky2",
                    "contact_combination": "s1002_bv50i30w_1431"}
    with pytest.raises(ValueError):
        scenarios.parse_scenario("laden_120_low")
    preset, opts = scenarios.parse_scenario("empty_140_kx1ky5_low")  # load + speed, no such preset
    assert preset == "empty_100" and opts["speed"] == pytest.approx(140.0 / 3.6)
    with pytest.raises(ValueError, match="neither an env preset"):
        scenarios.parse_scenario("freight_120_kx3ky3_low")


def test_evaluation_writes_csv(tmp_path) -> None:
    rc = ev.main(["--policies", "passive", "skyhook", "--scenarios", "test_100_kx3ky3_low",
                  "--episodes", "1", "--duration", "0.5", "--out", str(tmp_path), "--no-ramp",
                  "--targets"])
    assert rc == 0
    with open(tmp_path / "targets.csv", newline="") as f:  # skyhook against passive
        assert [r["policy"] for r in csv.DictReader(f)] == ["skyhook"]
    with pytest.raises(SystemExit, match="--targets: the targets are judged against"):
        ev.main(["--policies", "skyhook", "--targets", "--no-ramp", "--out", str(tmp_path)])
    with open(tmp_path / "evaluation.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert tuple(rows[0]) == writers.COLUMNS
    assert [r["policy"] for r in rows] == ["passive", "skyhook"]
    passive, sky = rows
    assert float(passive["rms_actuator_force"]) == 0.0
    assert float(sky["rms_actuator_force"]) > 0.0
    for r in rows:
        assert 0.0 < float(r["rms_carbody_lat_acc"]) <= float(r["max_carbody_lat_acc"])
        assert float(r["p99_sumY"]) > 0.0 and r["critical_speed"] == "nan"
    assert (tmp_path / "evaluation.md").read_text().count("test_100_kx3ky3_low") == 2
    assert (tmp_path / "evaluation_p99_Y.png").stat().st_size > 0


def test_ppo_smoke_train_save_load(tmp_path) -> None:
    from agents.train import load_policy, main, train

    out = tmp_path / "ppo"
    rc = main(["--algo", "ppo", "--preset", "test_100", "--env-kwargs",
               '{"episode": {"duration": 0.5}}', "--n-envs", "2", "--timesteps", "2048",
               "--hyperparams", '{"n_steps": 128, "batch_size": 64, "n_epochs": 2}',
               "--eval-freq", "1024", "--eval-episodes", "1", "--checkpoint-freq", "512",
               "--seed", "1", "--out", str(out), "--no-progress"])
    assert rc == 0
    for name in ("model.zip", "vecnormalize.pkl", "monitor.csv", "eval/evaluations.npz",
                 "checkpoints/rl_model_512_steps.zip",
                 "checkpoints/rl_model_vecnormalize_512_steps.pkl", "training_curve.png"):
        assert (out / name).exists(), name
    with open(out / "vecnormalize.pkl", "rb") as f:
        vn = pickle.load(f)
    assert vn.obs_rms.count > 1000  # statistics of the 1024 training steps were saved
    pol = load_policy(out / "model.zip")
    env = gymnasium.make("wagon_env/WagonDamping-v1", preset="test_100", **SHORT)
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        obs, *_ = env.step(np.zeros(6, dtype=np.float32))
    act, _ = pol.predict(obs)
    ref, _ = pol.model.predict(vn.normalize_obs(obs), deterministic=True)
    np.testing.assert_array_equal(act, ref)
    raw, _ = pol.model.predict(obs, deterministic=True)
    assert not np.array_equal(raw, act)  # the normalisation is applied
    # checkpoint selection on validation seeds, copied atomically with its VecNormalize
    from agents.select_checkpoint import main as select_main

    assert select_main([str(out), "--scenario", "test_100_kx3ky3_low", "--episodes", "1",
                        "--copy-to", str(tmp_path / "picked"),
                        "--csv", str(tmp_path / "scores.csv")]) == 0
    import csv

    scores = list(csv.DictReader(open(tmp_path / "scores.csv")))
    assert len(scores) == len(list((out / "checkpoints").glob("rl_model_*_steps.zip")))
    assert sum(r["chosen"] == "True" for r in scores) == 1
    assert {"steps", "score", "safe", "test_100_kx3ky3_low/rms_carbody_lat_acc"} <= set(scores[0])
    picked = (tmp_path / "picked" / "model.zip").read_bytes()
    assert any(picked == p.read_bytes() for p in (out / "checkpoints").glob("rl_model_*.zip"))
    assert (tmp_path / "picked" / "vecnormalize.pkl").exists()
    # resume from the checkpoint, with its VecNormalize
    path = train("ppo", preset="test_100", out=tmp_path / "resumed", timesteps=256,
                 n_envs=2, env_kwargs=SHORT, resume=out / "checkpoints/rl_model_512_steps.zip",
                 eval_freq=0, checkpoint_freq=0, progress=False)
    assert path.exists() and (tmp_path / "resumed" / "vecnormalize.pkl").exists()
    assert (tmp_path / "resumed" / "resume_512.monitor.csv").exists()  # not monitor.csv
    # --hyperparams apply to a resumed run too: a fine-tune at a lower learning rate
    from stable_baselines3 import PPO

    train("ppo", preset="test_100", out=tmp_path / "tuned", timesteps=256, n_envs=2,
          env_kwargs=SHORT, resume=out / "checkpoints/rl_model_512_steps.zip", eval_freq=0,
          checkpoint_freq=0, progress=False, hyperparams={"learning_rate": 1.0e-5})
    tuned = PPO.load(tmp_path / "tuned" / "model.zip")
    import yaml

    resolved = yaml.safe_load((tmp_path / "tuned" / "config.yml").read_text())
    assert resolved["hyperparams"] == {"learning_rate": 1.0e-5}  # the run's record says so
    # (SB3 sets the optimiser's rate from lr_schedule at every update)
    assert tuned.learning_rate == 1.0e-5 and tuned.lr_schedule(1.0) == pytest.approx(1.0e-5)


@pytest.mark.parametrize("algo", ["sac", "td3", "tqc"])
def test_off_policy_configs_train(tmp_path, algo: str) -> None:
    from agents.train import load_config, load_policy, train

    cfg = load_config(algo)
    assert cfg["normalize"]["norm_obs"] and cfg["policy"] == "MlpPolicy"
    path = train(algo, preset="test_100", out=tmp_path, timesteps=64, n_envs=2,
                 env_kwargs=SHORT, eval_freq=0, checkpoint_freq=0, progress=False,
                 hyperparams={"learning_starts": 32, "batch_size": 16, "buffer_size": 1000,
                              "gradient_steps": 1})
    pol = load_policy(path)
    assert type(pol.model).__name__ == algo.upper()
    act, _ = pol.predict(np.zeros(30, dtype=np.float32))
    assert act.shape == (6,) and np.all(np.abs(act) <= 1.0)


def test_lqr_designed_on_the_linearised_model() -> None:
    from agents.lqr import LQRPolicy, linearise

    A, B, x0, scale = linearise("kbps_laden", 120.0 / 3.6)
    from wagon_env.sim import layout as L

    assert A.shape == (L.N_STATE, L.N_STATE) and B.shape == (L.N_STATE, 6)
    # inputs act on the actuator force states only, through the lag 1/tau
    nz = np.nonzero(np.abs(B).max(axis=1))[0]
    assert set(nz) == set(range(L.D0, L.D0 + 6))
    # position rows of A are the velocity identity
    np.testing.assert_allclose(A[:L.N_POS, L.V0:L.V0 + L.N_POS], np.eye(L.N_POS), atol=1e-6)
    pol = LQRPolicy(r=0.1)
    assert pol.gain.shape == (6, L.N_STATE) and np.isfinite(pol.gain).all()
    assert pol.closed_loop_growth <= pol.open_loop_growth + 1e-6
    with pytest.raises(ValueError, match="full-state"):
        pol.predict(np.zeros(30))
    env = gymnasium.make("wagon_env/WagonDamping-v1", preset="laden_120", observation="full",
                         **SHORT)
    out = episodes.run_episode(env, pol, seed=0)
    assert len(out["rewards"]) == 50 and np.abs(out["F"]).max() > 0.0


@pytest.mark.parametrize("name", ["reference_laden", "reference", "reference_mlp"])
def test_committed_policies_load_and_damp_the_laden_hunting(name: str) -> None:
    """The committed laden and generalist policies (model + VecNormalize, on the observation
    set of their training preset) reproduce their headline on a short held-out episode: much
    less carbody acceleration than the passive wagon."""
    path = ps.model_path(name)
    assert path.exists()
    env = gymnasium.make("wagon_env/WagonDamping-v1", preset="laden_120",
                         episode={"duration": 6.0}, **ps.policy_env_overrides(name))
    opts = {"track_seed": scenarios.HELD_OUT_SEED}
    passive = metrics.metrics([episodes.run_episode(env, PassivePolicy(), 0, opts)])
    ref = metrics.metrics([episodes.run_episode(env, ps.make_policy(name), 0, opts)])
    assert ref["rms_carbody_lat_acc"] < 0.7 * passive["rms_carbody_lat_acc"]
    assert ref["rms_actuator_force"] > 0.0
    assert ps.policy_name(str(path)) == name


def test_generalist_reads_the_load_signal() -> None:
    """The generalist observes ``sensors_load`` (its training preset's), the laden one the
    30 sensors."""
    assert ps.policy_env_overrides("reference")["observation"] == "sensors_load"
    assert ps.policy_env_overrides("reference_laden")["observation"] == "sensors"


def test_validation_seed_scoring_is_relative_to_the_passive_wagon() -> None:
    from agents.controllers import PassivePolicy
    from agents.metrics import score_on_validation_seeds
    from agents.passive_sweep import sweep

    kw = {"episode": {"duration": 0.5}}
    (key, m, score), = score_on_validation_seeds([("passive", PassivePolicy())],
                                                 "laden_120_kx3ky3_low", 1, kw)
    assert key == "passive" and score == 1.0 and m["rms_carbody_lat_acc"] > 0.0
    rows = sweep([60e3], [100e3], episodes=1, duration=0.5, progress=False)
    assert len(rows) == 1 and (rows[0]["c_lateral"], rows[0]["c_yaw"]) == (60e3, 100e3)
    assert np.isfinite(rows[0]["score"]) and rows[0]["score"] != 1.0


def test_timesteps_are_trained_as_asked_and_rounded_only_when_said_so(tmp_path) -> None:
    from agents.model_layout import preset_layout
    from agents.train import load_policy, train, training_steps

    assert training_steps(2048, 2, 128) == (2048, "")
    n, note = training_steps(300, 2, 128)
    assert n == 300 and "256 steps learned from" in note and "--round-to-rollout trains 512" \
        in note
    assert training_steps(300, 2, 128, round_to_rollout=True)[0] == 512
    assert training_steps(301 - 1, 2, None) == (300, "")  # off-policy: step by step
    for bad in (0, -4, 301):
        with pytest.raises(ValueError, match="multiple of n_envs = 2"):
            training_steps(bad, 2, 128)
    kw = {"preset": "test_100", "n_envs": 2, "env_kwargs": SHORT, "eval_freq": 0,
          "checkpoint_freq": 0, "progress": True,
          "hyperparams": {"n_steps": 64, "batch_size": 64, "n_epochs": 1}}
    exact = load_policy(train("ppo", out=tmp_path / "exact", timesteps=200, **kw))
    assert exact.model.num_timesteps == 200  # not 256 (two rollouts of 128)
    rounded = load_policy(train("ppo", out=tmp_path / "round", timesteps=200,
                                round_to_rollout=True, **kw))
    assert rounded.model.num_timesteps == 256
    # the layout the model reads is saved beside it and carried by the loaded policy
    assert exact.layout == preset_layout("test_100", SHORT)
    assert exact.layout["observation_names"][0] == "cb_acc_y_0"


@pytest.mark.parametrize("episodes", [8, 400])
def test_training_curve_legend_names_what_it_shows(tmp_path, monkeypatch, episodes: int) -> None:
    import agents.train as T

    seen = {}

    def capture(fig, path, **kw):
        seen["labels"] = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
        return path

    monkeypatch.setattr(T, "atomic_savefig", capture)
    rows = ["#{}", "r,l,t"] + [f"{-100.0 + i * 0.1},50,{i}" for i in range(episodes)]
    (tmp_path / "monitor.csv").write_text("\n".join(rows) + "\n")
    T.training_curve(tmp_path)
    assert seen["labels"][0] == f"training episodes ({episodes})"
    assert not any("mean of 1 " in t or t.endswith("mean of 1") for t in seen["labels"])
    assert any("rolling mean of 20 episodes" in t for t in seen["labels"]) == (episodes == 400)


def test_training_curve_of_a_resumed_run_starts_at_its_checkpoint(tmp_path, monkeypatch) -> None:
    import agents.train as T

    seen = {}

    def capture(fig, path, **kw):
        seen["x"] = np.concatenate([ln.get_xdata() for ln in fig.axes[0].get_lines()[:1]])
        return path

    monkeypatch.setattr(T, "atomic_savefig", capture)
    assert T.training_curve(tmp_path) is None  # no monitor file yet
    rows = ["#{}", "r,l,t"] + [f"-1.0,100,{i}" for i in range(3)]
    (tmp_path / "resume_5000.monitor.csv").write_text("\n".join(rows) + "\n")
    (tmp_path / "other.monitor.csv").write_text("\n".join(rows) + "\n")  # not this run's
    T.training_curve(tmp_path)
    assert list(seen["x"]) == [5100, 5200, 5300]
    (tmp_path / "monitor.csv").write_text("\n".join(rows) + "\n")  # the run before it
    T.training_curve(tmp_path)
    assert list(seen["x"]) == [100, 200, 300, 5100, 5200, 5300]


def test_the_train_extra_brings_what_sb3s_progress_bar_needs() -> None:
    import tomllib
    from pathlib import Path

    extras = tomllib.loads((Path(__file__).resolve().parents[1] / "pyproject.toml")
                           .read_text())["project"]["optional-dependencies"]
    names = {re.split(r"[<>=\[ ]", d)[0] for d in extras["train"]}
    assert {"stable-baselines3", "torch", "rich", "tqdm"} <= names
    assert {"rl-zoo3", "requests", "moviepy"} <= {re.split(r"[<>=\[ ]", d)[0]
                                                   for d in extras["zoo"]}
    assert any(d.startswith("moviepy") for d in extras["video"])
    from stable_baselines3.common.callbacks import ProgressBarCallback

    ProgressBarCallback()  # raises ImportError without tqdm and rich
