"""The load-signal observation ``sensors_load`` (measured static wheelset load), the mixed
tangent / route preset ``train_general`` and the generalist checkpoint selection."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from agents.select_checkpoint import best_checkpoint, is_safe, run_observation
from wagon_env.config import ConfigError
from wagon_env.envs import realism
from wagon_env.envs.damping import WagonDampingEnv
from wagon_env.envs.episode import EpisodeFactory
from wagon_env.envs.layouts import (
    FULL,
    LOAD_SCALE,
    SENSORS,
    SENSORS_LOAD,
    observation_of_size,
)
from wagon_env.envs.presets import load_preset
from wagon_env.envs.vector import WagonDampingVectorEnv
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O

SHORT = {"episode": {"duration": 0.3}}
LOAD = SENSORS_LOAD.slice("static_load")


def test_sensors_load_layout_extends_sensors_unchanged() -> None:
    assert SENSORS.size == 30 and SENSORS_LOAD.size == 32
    assert SENSORS_LOAD.names[:SENSORS.size] == SENSORS.names
    assert SENSORS_LOAD.names[SENSORS.size:] == ("static_load_0", "static_load_1")
    assert SENSORS_LOAD.units()[LOAD] == ("N", "N")
    assert LOAD_SCALE == pytest.approx(22.5e3 * 9.81)
    plain = WagonDampingEnv("laden_120", **SHORT)
    load = WagonDampingEnv("laden_120", observation="sensors_load", **SHORT)
    assert plain.observation_space.shape == (30,) and plain.observation_names == SENSORS.names
    assert load.observation_space.shape == (32,)
    assert load.observation_names == SENSORS_LOAD.names
    assert load.observation_structure["static_load"] == L.N_WS
    assert [observation_of_size(n) for n in (30, 32, FULL.size)] == ["sensors", "sensors_load",
                                                                     "full"]
    with pytest.raises(ValueError, match="no observation set has 31"):
        observation_of_size(31)


@pytest.mark.parametrize("preset", ["empty_100", "laden_120"])
def test_static_load_is_the_static_wheelset_load(preset: str) -> None:
    """The block reads the wheelset's static load: the two wheels' Q at the simulator's
    static equilibrium (an independent computation), within 1 %."""
    env = WagonDampingEnv(preset, observation="sensors_load", **SHORT)
    obs, _ = env.reset(seed=3)
    q = env.sim.static_outputs().data[0, O.S_Q]  # wheels 2 w + side
    per_ws = q.reshape(L.N_WS, 2).sum(axis=1)
    np.testing.assert_allclose(obs[LOAD] * LOAD_SCALE, per_ws, rtol=0.01)
    expect = {"empty_100": 6.5e3 * 9.81 / LOAD_SCALE, "laden_120": 1.0}[preset]
    np.testing.assert_allclose(obs[LOAD], expect, rtol=0.01)
    for _ in range(5):  # constant over the episode (a static signal)
        o, *_ = env.step(np.zeros(6, dtype=np.float32))
        np.testing.assert_array_equal(o[LOAD], obs[LOAD])


def test_noise_and_bias_apply_to_the_load_signal_in_newtons() -> None:
    def loads(**rl):
        env = WagonDampingEnv("laden_120", observation="sensors_load", realism=rl,
                              episode={"duration": 1.0})
        out = [env.reset(seed=1)[0][LOAD]]
        out += [env.step(np.zeros(6, dtype=np.float32))[0][LOAD] for _ in range(60)]
        return np.array(out, dtype=np.float64) * LOAD_SCALE

    clean = loads()
    noisy = loads(sensor_noise=1.0)
    biased = loads(sensor_bias=3.0)
    assert np.ptp(clean) == 0.0
    assert np.std(noisy - clean) == pytest.approx(realism.NOISE_STD["static_load"], rel=0.3)
    offset = biased - clean
    assert np.ptp(offset, axis=0).max() < 1.0 and np.all(np.abs(offset[0]) > 0.0)  # per episode
    assert np.abs(offset[0]).max() < 5 * 3.0 * realism.BIAS_STD["static_load"]


def test_vector_env_observes_the_same_load_signal() -> None:
    venv = WagonDampingVectorEnv(2, preset="train_general", **SHORT,
                                 realism={"sensor_noise": 0.0, "sensor_bias": 0.0})
    obs, info = venv.reset(seed=[4, 5], options={"track": "qn2"})
    want = {"kbps_empty": 63765.0, "kbps_test": 176580.0, "kbps_laden": 220725.0}
    for i in range(2):
        case = venv.episodes[i]["load_case"]
        np.testing.assert_allclose(obs[i, LOAD] * LOAD_SCALE, want[case], rtol=0.01)
    venv.close()


def test_observation_key_is_strict() -> None:
    with pytest.raises(ConfigError, match=r"observation.*'sensor_load'.*sensors_load"):
        load_preset("laden_120", {"observation": "sensor_load"})
    with pytest.raises(ConfigError, match="sensor observations"):
        load_preset("laden_120", {"observation": "full", "realism": {"sensor_noise": 1.0}})
    assert load_preset("train_general")["observation"] == "sensors_load"


def test_train_general_mixes_tangent_tracks_and_routes_with_their_speed_rules() -> None:
    spec = load_preset("train_general")
    real = load_preset("train_real")
    for key in ("load_case", "suspension_longitudinal", "suspension_lateral",
                "contact_combination", "mu", "speed"):
        assert spec["randomise"][key] == real["randomise"][key]
    assert spec["realism"] == real["realism"] and spec["reward"]["weights"]["wear"] > 0
    assert spec["randomise"]["track_seed"] == (0, 499999)
    factory = EpisodeFactory(spec)
    rng = np.random.default_rng(0)
    draws = [factory.draw(rng) for _ in range(45)]
    routes = [d for d in draws if d["track"] == "route_random"]
    tangents = [d for d in draws if d["track"] != "route_random"]
    assert 6 <= len(routes) <= 25 and tangents
    lo, hi = spec["randomise"]["speed"]
    assert all(lo <= d["speed"] <= hi for d in tangents)
    for d in routes:  # the generator's speed, inside the route's cant-deficiency window
        route = factory.route(d)
        assert d["speed"] == pytest.approx(route.speed)
        assert route.speed_window[0] - 1e-9 <= d["speed"] <= route.speed_window[1] + 1e-9
        assert 60 / 3.6 - 1e-3 <= d["speed"] <= 100 / 3.6 + 1e-3
    on_route = factory.draw(rng, {"track": "route_random", "track_seed": 7})  # options pick it
    assert on_route["speed"] == pytest.approx(factory.route(on_route).speed)
    assert factory.draw(rng, {"track": "qn2"})["speed"] >= lo  # the band on tangent track
    assert factory.draw(rng, {"track": "route_random", "speed": 20.0})["speed"] == 20.0
    with pytest.raises(ConfigError, match="speed_on_routes"):
        load_preset("train_general", {"randomise": {"speed_on_routes": "fast"}})
    band = load_preset("train_general", {"randomise": {"speed_on_routes": "band"}})
    with pytest.raises(ConfigError, match="random route"):
        EpisodeFactory(band)


def test_checkpoint_selection_observation_and_safety_preference(tmp_path: Path) -> None:
    assert run_observation(tmp_path) == {}
    (tmp_path / "config.yml").write_text(yaml.safe_dump(
        {"algo": "ppo", "preset": "train_general", "env_kwargs": {}}))
    assert run_observation(tmp_path) == {"observation": "sensors_load"}
    safe = {"max_Y_over_Q": 0.5, "min_wheel_load_ratio": 0.4}
    assert is_safe(safe) and not is_safe({**safe, "max_Y_over_Q": 0.9})
    assert not is_safe({**safe, "min_wheel_load_ratio": 0.05})
    rows = [{"steps": 1, "score": 0.3, "safe": False}, {"steps": 2, "score": 0.5, "safe": True}]
    assert best_checkpoint(rows)["steps"] == 1
    assert best_checkpoint(rows, require_safe=True)["steps"] == 2
    assert best_checkpoint(rows[:1], require_safe=True)["steps"] == 1


def test_vector_env_stacks_episode_infos_with_and_without_a_fault() -> None:
    """train_real / train_general draw a fault in some episodes only: the vector env's
    stacked info must hold both (it failed on None beside a dict)."""
    venv = WagonDampingVectorEnv(6, preset="train_general", **SHORT,
                                 realism={"fault": {"probability": 0.5}})
    _, info = venv.reset(seed=0)
    modes = list(info["episode_params"]["realism"]["fault"]["mode"])
    assert "none" in modes and len(set(modes)) > 1
    venv.close()
