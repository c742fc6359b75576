"""The env's task pieces are declared once: a throw-away observation set with a new sensor
(added to the registry only) reaches the layout, the preset check, the observation space
and bounds, the scaling, the sim-to-real noise and bias, the docs table and the compiled
``observe``'s fill loop without any other edit."""

from __future__ import annotations

import numpy as np
import pytest

from wagon_env.envs import layouts, realism
from wagon_env.envs import observations as obs_mod
from wagon_env.envs.damping import WagonDampingEnv
from wagon_env.envs.layouts import Block, ObservationSet, Sensor, put
from wagon_env.envs.presets import load_preset
from wagon_env.jit import njit
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.suspension.dampers import DA_FMAX
from wagon_env.vehicle import pindex as p

SHORT = {"episode": {"duration": 0.05}}


@njit
def _fill_twice_speed(row, x, box_acc, x_static, P, action, inv, j, low, high, obs):
    put(obs, j, 2.0 * P[p.SPEED] * inv[j], low, high)


THROWAWAY = Sensor(Block("twice_speed", 1, "m/s", 20.0, "test only: twice the speed",
                         noise_std=0.5, bias_std=0.25), _fill_twice_speed, 0.0, 3.0)


@pytest.fixture
def throwaway(monkeypatch: pytest.MonkeyPatch) -> ObservationSet:
    """``sensors`` plus the throw-away sensor, registered as set ``throwaway``."""
    obs_set = ObservationSet("throwaway", "test only", (*layouts.SENSOR_LIST, THROWAWAY))
    monkeypatch.setattr(layouts, "OBSERVATION_SETS", (*layouts.OBSERVATION_SETS, obs_set))
    return obs_set


def test_a_declared_sensor_reaches_layout_space_noise_and_docs(throwaway) -> None:
    n = layouts.SENSORS.size + 1
    layout = layouts.observation_layout("throwaway")
    assert layout.size == n and layout.names[-1] == "twice_speed"
    assert layout.units()[-1] == "m/s"
    assert load_preset("laden_120", {"observation": "throwaway"})["observation"] == "throwaway"
    env = WagonDampingEnv("laden_120", observation="throwaway", **SHORT)
    assert env.observation_space.shape == (n,) and env.observation_names == layout.names
    assert env.observation_space.low[-1] == 0.0 and env.observation_space.high[-1] == 3.0
    with pytest.raises(ValueError, match="declared after the compiled observe"):
        env.reset(seed=0)  # the compiled kernel holds the registry of the sources
    inv = obs_mod.inverse_scale(np.zeros((1, p.N_PARAMS)) + 1.0, "throwaway")
    assert inv[0, -1] == 1.0 / 20.0
    assert "| 30 | `twice_speed` | test only: twice the speed | 20 m/s | [0, 3] | 0.5 m/s " \
           "| 0.25 m/s |" in obs_mod.observation_table("throwaway")
    spec = realism.validate({"sensor_noise": 1.0, "sensor_bias": 1.0}, "throwaway")
    low, high = obs_mod.bounds("throwaway")
    real = realism.make(spec, 1, n, 0.01, "throwaway", (low, high))
    assert real.noise_entry[-1] == 0.5 and real.bias_entry[-1] == 0.25
    assert not real.keep[-1] and real.keep[layout.slice("action")].all()


def test_a_declared_sensor_is_filled_by_the_observe_loop(throwaway, monkeypatch) -> None:
    """``observe`` (run as Python over the dispatch table the registry gives) fills the new
    block with its own function and every other block as the compiled sensors set does."""
    fills, kinds, starts = obs_mod.fill_table(layouts.OBSERVATION_SETS)
    monkeypatch.setattr(obs_mod, "FILLS", fills)
    monkeypatch.setattr(obs_mod, "FILL_KIND", kinds)
    monkeypatch.setattr(obs_mod, "FILL_START", starts)
    rng = np.random.default_rng(0)
    P = np.zeros((1, p.N_PARAMS))
    P[0, p.SPEED] = 25.0
    P[0, p.DLA0 + DA_FMAX] = P[0, p.DYA0 + DA_FMAX] = 1.0e4  # actuator force limits [N]
    row, x, box_acc = rng.normal(size=O.N_OUT), rng.normal(size=L.N_STATE), rng.normal(size=2)
    action = rng.uniform(-1, 1, L.N_DAMPER)
    out = {}
    for kind in ("sensors", "throwaway"):
        low, high = (b.astype(np.float64) for b in obs_mod.bounds(kind))
        obs = np.zeros(low.size, dtype=np.float32)
        obs_mod.observe.py_func(obs_mod.observation_kind(kind), row, x, box_acc, x,
                                obs_mod.inverse_scale(P, kind)[0], P[0], action, low, high, obs)
        out[kind] = obs
    assert out["throwaway"][-1] == np.float32(min(2.0 * 25.0 / 20.0, 3.0))
    np.testing.assert_array_equal(out["throwaway"][:-1], out["sensors"])


def test_every_set_declares_its_fill_scale_and_bounds() -> None:
    for obs_set in layouts.OBSERVATION_SETS:
        low, high = obs_mod.bounds(obs_set.name)
        assert (low < high).all(), obs_set.name
        inv = obs_mod.inverse_scale(np.ones((2, p.N_PARAMS)), obs_set.name)
        assert inv.shape == (2, obs_set.layout.size) and np.isfinite(inv).all()
    assert obs_mod.COMPILED_SETS == layouts.observation_names() == ("sensors", "sensors_load",
                                                                     "full")
    with pytest.raises(ValueError, match="observation = 'nope' is not allowed"):
        layouts.observation_layout("nope")
    with pytest.raises(ValueError, match="exactly one"):
        Sensor(Block("b", 1, "m", None, ""), THROWAWAY.fill)
