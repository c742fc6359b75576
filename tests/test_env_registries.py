"""The env's task pieces are declared once: a throw-away reward term, observation set with a
new sensor, termination and info producer (each added to its registry only) reach
everything that derives from the registry without any other edit: layout, preset check,
spaces, scaling, noise, defaults, docs tables, and the fill / check / term loops of the
compiled step (run here as Python over the table the patched registry gives: numba freezes
the registry of the sources when it compiles, and caches by the sources)."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from wagon_env.envs import layouts, realism, rewards
from wagon_env.envs import observations as obs_mod
from wagon_env.envs.damping import WagonDampingEnv
from wagon_env.envs.layouts import Block, ObservationSet, Sensor, put
from wagon_env.envs.presets import DEFAULTS, load_preset, validate_preset
from wagon_env.jit import njit
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.suspension.dampers import DA_FMAX
from wagon_env.vehicle import pindex as p

ROOT = Path(__file__).resolve().parents[1]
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


# ------------------------------------------------------------------ terminations, info
def test_docs_termination_and_info_tables_are_the_generated_ones() -> None:
    from wagon_env.envs.fused import INFO_PRODUCERS
    from wagon_env.envs.info import info_table
    from wagon_env.envs.rewards import termination_table

    doc = (ROOT / "docs" / "model" / "env.md").read_text()
    assert termination_table() in doc
    assert info_table(INFO_PRODUCERS) in doc


def test_step_info_keys_are_the_declared_ones_in_order() -> None:
    from wagon_env.envs.fused import INFO_NAMES, INFO_PRODUCERS
    from wagon_env.envs.rewards import REASONS, TERMINATIONS

    declared = [k for prod in INFO_PRODUCERS for k in prod.names]
    env = WagonDampingEnv("laden_120", **SHORT)
    env.reset(seed=0)
    *_, info = env.step(np.zeros(L.N_DAMPER, dtype=np.float32))
    assert list(info) == declared
    assert list(INFO_NAMES) == [k for prod in INFO_PRODUCERS if not prod.text
                                for k in prod.names]
    assert REASONS == ("", *(t.name for t in TERMINATIONS)) and REASONS[-1] == "numerical"
    assert env.unwrapped.core.task.settings.size == rewards.N_SETTINGS


_LIMIT = rewards.N_SETTINGS  # the throw-away setting's place in the settings vector
_SIGNAL = O.O_ACC_Y  # no other criterion reads it


@njit
def _acc_above(row, ds, c, s, yq_count, lift_count):
    return row[_SIGNAL] > s[_LIMIT]


def test_a_declared_termination_reaches_defaults_validation_docs_and_check(monkeypatch) -> None:
    """A throw-away criterion (one ``Termination`` inserted before ``numerical``) gets its
    preset default and range check, its row of the docs table and its code from the check
    loop (``wagon_check`` run as Python over the table the registry gives)."""
    from wagon_env.config import ConfigError
    from wagon_env.envs.rewards import Setting, Termination

    extra = Termination("throwaway", "test only: acc above the limit",
                        (Setting("throwaway_limit", 1.0, 0.0, 10.0, "m"),), _acc_above)
    terms = (*rewards.TERMINATIONS[:-1], extra, rewards.TERMINATIONS[-1])
    monkeypatch.setattr(rewards, "TERMINATIONS", terms)
    assert rewards.termination_defaults()["throwaway_limit"] == 1.0
    assert load_preset("laden_120")["termination"]["throwaway_limit"] == 1.0
    cfg = copy.deepcopy(DEFAULTS)  # the key tree of overrides is read at import
    cfg["termination"] = {"throwaway_limit": 11.0}
    with pytest.raises(ConfigError, match="termination.throwaway_limit"):
        validate_preset(cfg)
    assert "| `throwaway` | test only: acc above the limit | `throwaway_limit` 1 m |" in \
        rewards.termination_table()
    checks, codes = rewards.check_table(terms)
    monkeypatch.setattr(rewards, "CHECKS", checks)
    monkeypatch.setattr(rewards, "CHECK_CODES", codes)
    row, c = np.zeros(O.N_OUT), np.zeros(rewards.N_CONST)
    s = np.zeros(rewards.N_SETTINGS + 1)
    s[rewards.S_TERMINATION["y_over_q_limit"]] = 0.8
    s[rewards.S_TERMINATION["flange_climb_offset"]] = 0.015
    s[-1] = 0.5
    row[O.O_Q:O.O_Q + L.N_WHEEL] = 1.0  # above the (zero) lift threshold
    counts = np.zeros(L.N_WHEEL, np.int64), np.zeros(L.N_WHEEL, np.int64)
    assert rewards.wagon_check.py_func(row, 0.1, c, s, *counts) == rewards.NONE
    row[_SIGNAL] = 1.0
    assert rewards.wagon_check.py_func(row, 0.1, c, s, *counts) == len(terms) - 1


@njit
def _twice_speed_info(row, x, P, track, out):
    out[0] = 2.0 * P[p.SPEED]


def test_a_declared_info_producer_reaches_the_row_docs_and_fill(monkeypatch) -> None:
    from wagon_env.envs import fused
    from wagon_env.envs.info import InfoKey, InfoProducer, info_table

    extra = InfoProducer("throwaway", (InfoKey("twice_speed", "m/s", "test only"),),
                         _twice_speed_info, "tests/test_env_registries.py")
    producers = (*fused.INFO_PRODUCERS, extra)
    assert "| `twice_speed` | m/s | test only | `tests/test_env_registries.py` |" in \
        info_table(producers)
    fills, start, stop = fused.fill_table(producers)
    assert stop[-1] == fused.N_INFO + 1 and start[-1] == fused.N_INFO
    P = np.zeros(p.N_PARAMS)
    P[p.SPEED], P[p.Q0], P[p.A] = 25.0, 1.0e5, 4.5
    track = np.zeros((4, 12))  # not read: the table below leaves out the curving producer
    monkeypatch.setattr(fused, "INFO_FILLS", (fills[0], fills[-1]))
    monkeypatch.setattr(fused, "INFO_START", start[[0, -1]])
    monkeypatch.setattr(fused, "INFO_STOP", stop[[0, -1]])
    info = np.zeros(fused.N_INFO + 1)
    fused.fill_info.py_func(np.ones(O.N_OUT), np.zeros(L.N_STATE), P, track, info)
    assert info[-1] == 50.0 and info[fused.I_DIAG + 2] == 1.0 / 1.0e5  # q_min_ratio
    with pytest.raises(ValueError, match="come after"):
        fused.fill_table((*producers, fused.INFO_PRODUCERS[1]))


@njit
def _speed_term(row, x, c, s):
    return 2.0 * row[_SIGNAL]


def test_a_declared_reward_term_reaches_defaults_docs_and_the_term_loop(monkeypatch) -> None:
    """A throw-away term (one ``RewardTerm`` before ``termination``) gets its default weight
    and setting, its row of the docs table and its column from ``wagon_terms`` (run as
    Python over the registry's functions)."""
    from wagon_env.envs.rewards import RewardTerm, Setting

    extra = RewardTerm("throwaway", 0.5, "test only: twice the acc", "none", _speed_term,
                       (Setting("throwaway_reference", 1.0, 0.1, 10.0, "m"),))
    terms = (*rewards.REWARD_TERMS[:-1], extra, rewards.REWARD_TERMS[-1])
    monkeypatch.setattr(rewards, "REWARD_TERMS", terms)
    defaults = rewards.reward_defaults()
    assert defaults["weights"]["throwaway"] == 0.5 and defaults["throwaway_reference"] == 1.0
    assert "| throwaway | test only: twice the acc | none | 0.5 | `throwaway_reference` |" in \
        rewards.terms_table()
    monkeypatch.setattr(rewards, "TERM_FUNCTIONS", tuple(t.compute for t in terms if t.compute))
    monkeypatch.setattr(rewards, "COMPUTED", tuple(k for k, t in enumerate(terms) if t.compute))
    row, s = np.zeros(O.N_OUT), np.zeros(rewards.N_SETTINGS)
    row[_SIGNAL], s[rewards.S_CLIP] = 3.0, 100.0
    out = np.full(len(terms), np.nan)
    with rewards.compiling_terms():
        rewards.wagon_terms.py_func(row, np.zeros(L.N_STATE), np.ones(rewards.N_CONST), s, out)
    assert out[len(terms) - 2] == 6.0 and out[-1] == 0.0  # the new term; termination: 0
