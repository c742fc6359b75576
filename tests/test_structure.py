"""Structure: named layouts, the reward-term and controller registries, one-way imports."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from agents.controllers import CONTROLLERS, controller_env_kwargs, make_controller
from agents.evaluate import policy_env_overrides
from wagon_env.config import ConfigError
from wagon_env.envs.damping import WagonDampingEnv
from wagon_env.envs.layouts import ACTIONS, FULL, SENSORS, Block, NamedLayout
from wagon_env.envs.presets import DEFAULTS, load_preset
from wagon_env.envs.rewards import INFO_TERMS, REWARD_TERMS, TERMS, reward_settings, terms_table
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O

ROOT = Path(__file__).resolve().parents[1]
SHORT = {"episode": {"duration": 0.05}}


@pytest.fixture(scope="module")
def env() -> WagonDampingEnv:
    e = WagonDampingEnv("laden_120", **SHORT)
    e.reset(seed=0)
    return e


def test_named_layout_slices_names_and_errors() -> None:
    lay = NamedLayout([Block("a", 2, "m", 1.0, ""), Block("b", 1, "s", (2.0,), "")])
    assert lay.size == 3 and lay.names == ("a_0", "a_1", "b")
    assert lay.slice("a") == slice(0, 2) and lay.index("b") == 2
    assert lay.structure() == {"a": 2, "b": 1} and lay.units() == ("m", "m", "s")
    np.testing.assert_array_equal(lay.scales(["b", "a"]), [2.0, 1.0, 1.0])
    with pytest.raises(KeyError, match="use slice"):
        lay.index("a")
    with pytest.raises(KeyError, match="no block 'c'"):
        lay.slice("c")
    with pytest.raises(ValueError, match="twice"):
        NamedLayout([Block("a", 1, "", 1.0, ""), Block("a", 1, "", 1.0, "")])


def test_env_exposes_the_layouts(env: WagonDampingEnv) -> None:
    assert env.observation_names == SENSORS.names
    assert sum(env.observation_structure.values()) == env.observation_space.shape[0]
    assert list(env.observation_structure) == [b.name for b in SENSORS.blocks]
    assert env.action_names == ACTIONS.names and len(env.action_names) == env.action_space.shape[0]
    assert ACTIONS.size == L.N_DAMPER
    full = WagonDampingEnv("laden_120", observation="full", **SHORT)
    assert full.observation_names == FULL.names and full.observation_structure["state"] == L.N_STATE
    assert full.observation_space.shape == (FULL.size,)


def test_sensor_blocks_carry_their_named_signals(env: WagonDampingEnv) -> None:
    """Each sensor block is its output signal divided by the block's scale (clipped)."""
    env.reset(seed=0)
    action = np.full(ACTIONS.size, 0.3, dtype=np.float32)
    obs, *_ = env.step(action)
    row = env.last_row
    for block, out in (("cb_acc_y", O.S_ACC_Y), ("damper_stroke", O.S_DAMP_S),
                       ("damper_rate", O.S_DAMP_V)):
        expect = np.clip(row[out] / SENSORS.scales([block]), -5.0, 5.0)
        np.testing.assert_allclose(obs[SENSORS.slice(block)], expect, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(obs[SENSORS.slice("action")], action)
    assert obs[SENSORS.index("speed")] == pytest.approx(1.2)


def test_shared_signals_on_a_known_row() -> None:
    row = np.zeros(O.N_OUT)
    row[O.S_RAIL_DY] = [0.001, 0.003, -0.002, -0.004]
    row[O.S_Y] = [10e3, -20e3, -5e3, 5e3]
    row[O.S_Q] = [50e3, 40e3, 0.0, 50e3]
    np.testing.assert_allclose(O.wheelset_lateral(row), [0.002, -0.003])
    np.testing.assert_allclose(O.sum_y(row), [-10e3, 0.0])
    np.testing.assert_allclose(O.y_over_q(row), [0.2, 0.5, -5e3, -0.1])  # Q floored at 1 N
    rows = np.stack([row, 2 * row])
    assert O.wheelset_lateral(rows).shape == (2, L.N_WS)
    np.testing.assert_allclose(O.sum_y(rows)[1], 2 * O.sum_y(row))


def test_reward_terms_declared_once_drive_info_defaults_and_validation(env: WagonDampingEnv
                                                                       ) -> None:
    assert TERMS == tuple(t.name for t in REWARD_TERMS)
    assert DEFAULTS["reward"]["weights"] == {t.name: t.weight for t in REWARD_TERMS}
    for st in reward_settings():
        assert DEFAULTS["reward"][st.key] == st.default
    env.reset(seed=0)
    *_, info = env.step(np.zeros(ACTIONS.size))
    assert [k for k in info if k.startswith("reward_")] == list(INFO_TERMS)
    for st in reward_settings():
        bad = "nope" if st.choices else st.high * 10.0
        with pytest.raises(ConfigError, match=f"reward.{st.key}"):
            load_preset("laden_120", {"reward": {st.key: bad}})
    with pytest.raises(ConfigError, match="reward.weights.hunting"):
        load_preset("laden_120", {"reward": {"weights": {"hunting": -1.0}}})


def test_docs_reward_table_is_the_generated_one() -> None:
    assert terms_table() in (ROOT / "docs" / "model" / "env.md").read_text()


def test_every_controller_declares_an_env_it_runs_on() -> None:
    assert controller_env_kwargs("lqr") == {"observation": "full"}
    assert controller_env_kwargs("kbps") == {"damper_mode": "active+passive"}
    for name in CONTROLLERS:
        kwargs = controller_env_kwargs(name)
        assert policy_env_overrides(name) == kwargs
        load_preset("laden_120", kwargs)  # a valid preset
    assert policy_env_overrides("runs/model.zip") == {}
    pol = make_controller("skyhook", control_period=0.02)
    assert pol.control_period == 0.02
    with pytest.raises(ValueError, match="unknown controller"):
        controller_env_kwargs("nope")


@pytest.mark.parametrize(("module", "forbidden"), [
    ("wagon_env.vehicle.params", "wagon_env.sim"),
    ("wagon_env.vehicle.parts", "wagon_env.sim"),
    ("agents.lqr", "agents.controllers"),
    ("wagon_env.envs.presets", "wagon_env.sim.kernel"),
])
def test_imports_run_one_way(module: str, forbidden: str) -> None:
    code = (f"import sys, {module}; bad = [m for m in sys.modules if m == {forbidden!r} or "
            f"m.startswith({forbidden!r} + '.')]; print(bad); sys.exit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=ROOT)
    assert out.returncode == 0, out.stdout + out.stderr
