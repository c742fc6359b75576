"""Load-gated policy (agents.load_gate, issue 26 item 2)."""

from __future__ import annotations

import numpy as np
import pytest

from agents.load_gate import LoadGatedPolicy, load_gate
from agents.policy_specs import check_policy_spec, make_policy, policy_env_overrides
from wagon_env.config import CONFIG_ROOT
from wagon_env.envs.layouts import LOAD_SCALE, SENSORS_LOAD
from wagon_env.vehicle.params import GRAVITY


def _obs(axle_load_kg: np.ndarray, seed: int = 0) -> np.ndarray:
    """Observations whose static_load block reads ``axle_load_kg`` on both wheelsets."""
    rng = np.random.default_rng(seed)
    obs = rng.normal(0.0, 0.3, (len(axle_load_kg), SENSORS_LOAD.size))
    obs[:, SENSORS_LOAD.slice("static_load")] = (axle_load_kg * GRAVITY / LOAD_SCALE)[:, None]
    return obs


@pytest.mark.parametrize(("preset", "heavy"), [("empty_100", False), ("test_100", False),
                                               ("laden_120", True)])
def test_the_env_s_load_cases_fall_on_their_side_of_the_gate(preset: str, heavy: bool) -> None:
    """The sensor reads the axle load: 6.5 t empty, 18 t test, 22.5 t laden."""
    import gymnasium

    import wagon_env  # noqa: F401

    env = gymnasium.make("wagon_env/WagonDamping-v1", preset=preset, observation="sensors_load")
    obs, _ = env.reset(seed=900000)
    gate = LoadGatedPolicy(make_policy("reference"), make_policy("reference_laden"), 20250.0)
    assert bool(gate.axle_load(obs[None])[0] >= gate.threshold) is heavy
    env.close()


def test_the_measured_mass_picks_the_policy_per_episode_and_latches() -> None:
    light, heavy = make_policy("reference"), make_policy("reference_laden")
    gate = LoadGatedPolicy(light, heavy, 20250.0)
    masses = np.array([6500.0, 18000.0, 22500.0])
    obs = _obs(masses)
    action, state = gate.predict(obs, episode_start=np.ones(3, bool))
    # the generalist is recurrent: its action depends on its state, which the gate keeps
    want_light, light_state = light.predict(obs, episode_start=np.ones(3, bool))
    want_heavy, _ = heavy.predict(obs[:, :30])
    assert np.array_equal(action[:2], want_light[:2])  # empty and test: the generalist
    assert np.array_equal(action[2], want_heavy[2])  # laden: the specialist, on `sensors`
    # the load reading changes inside the episode (noise): the choice is latched
    swapped = _obs(masses[::-1], seed=1)
    action2, _ = gate.predict(swapped, state=state, episode_start=np.zeros(3, bool))
    assert np.array_equal(action2[2], heavy.predict(swapped[:, :30])[0][2])
    assert np.array_equal(action2[0], light.predict(swapped, state=light_state,
                                                    episode_start=np.zeros(3, bool))[0][0])
    # a new episode reads the load again
    action3, _ = gate.predict(swapped, state=state, episode_start=np.ones(3, bool))
    assert np.array_equal(action3[0], heavy.predict(swapped[:, :30])[0][0])


def test_the_spec_and_the_config_are_checked() -> None:
    assert check_policy_spec("load_gated") is None
    assert policy_env_overrides("load_gated")["observation"] == "sensors_load"
    gate = load_gate()
    assert (gate.light, gate.heavy, gate.threshold) == ("reference", "reference_laden", 20250.0)
    assert isinstance(make_policy("load_gated"), LoadGatedPolicy)


def test_a_gate_file_of_its_own_is_named_in_the_spec(tmp_path) -> None:
    """``load_gated:NAME`` reads configs/agents/NAME.yml (or a path) and labels its row
    ``load_gated-<NAME without load_gate_>``."""
    from agents.policy_specs import policy_name

    spec = "load_gated:load_gate_routes"
    assert check_policy_spec(spec) is None and policy_name(spec) == "load_gated-routes"
    assert load_gate("load_gate_routes").heavy == "reference_laden_routes"
    policy = make_policy(spec)
    assert isinstance(policy, LoadGatedPolicy) and "reference_laden_routes" in policy.source
    assert policy_env_overrides(spec)["observation"] == "sensors_load"
    path = tmp_path / "gate.yml"
    path.write_text("light: reference\nheavy: reference_seed0\nthreshold: 20000\n")
    assert make_policy(f"load_gated:{path}").policies[1].source != policy.policies[1].source
    with pytest.raises(ValueError, match="not found"):
        check_policy_spec("load_gated:no_such_gate")


@pytest.mark.parametrize(("text", "message"), [
    ("light: reference\nheavy: load_gated\nthreshold: 20000\n", "heavy = 'load_gated'"),
    ("light: load_gated:x\nheavy: reference\nthreshold: 20000\n", "light = 'load_gated:x'"),
    ("light: reference\nheavy: reference_laden\nthreshold: -1\n", "threshold = -1"),
    ("light: 3\nheavy: reference_laden\nthreshold: 20000\n", "light = 3"),
])
def test_a_bad_gate_file_names_the_field(tmp_path, text: str, message: str) -> None:
    path = tmp_path / "gate.yml"
    path.write_text(text)
    with pytest.raises(ValueError, match=message):
        load_gate(path)
    assert (CONFIG_ROOT / "agents" / "load_gate.yml").is_file()


def test_the_shipped_generalist_gates_the_supervised_reference_and_the_laden_policy() -> None:
    from agents.policies import GENERALIST
    from agents.policy_specs import policy_files, policy_name
    from agents.results import trained_policies
    from agents.supervisor import SupervisedPolicy

    assert policy_name(GENERALIST) == "load_gated-generalist"
    assert trained_policies()[0] == GENERALIST  # first in the committed results
    policy = make_policy(GENERALIST)
    light, heavy = policy.policies
    assert isinstance(light, SupervisedPolicy) and light.health.dead_level is not None
    assert not isinstance(heavy, SupervisedPolicy)
    names = {p.name for p in policy_files(GENERALIST)}
    assert {"load_gate_generalist.yml", "supervisor.yml"} <= names  # both key the results
    masses = np.array([6500.0, 22500.0])
    action, _ = policy.predict(_obs(masses), episode_start=np.ones(2, bool))
    want_heavy, _ = make_policy("reference_laden").predict(_obs(masses)[:, :30])
    assert np.array_equal(action[1], want_heavy[1])
