"""The safety supervisor (agents/supervisor.py): trips to zero action on a band-limited
envelope, holds with growing hysteresis, releases, resets per episode, and is a policy spec."""

from __future__ import annotations

import numpy as np
import pytest

from agents.policy_specs import policy_env_overrides, policy_name
from agents.supervisor import ActuatorHealth, Envelope, Signal, SupervisedPolicy, load_envelope
from wagon_env.envs.layouts import observation_layout

DT = 0.01
LAYOUT = observation_layout("sensors")
ACC = LAYOUT.slice("cb_acc_y")
SCALE = 1.5  # m/s^2 of one observation unit of cb_acc_y (layouts.SENSORS)


class Constant:
    """A policy that always commands +1 on every actuator."""

    layout = None

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        obs = np.asarray(obs)
        return np.ones(obs.shape[:-1] + (6,), dtype=np.float32), state


def _obs(acc_m_s2: float) -> np.ndarray:
    o = np.zeros(LAYOUT.size, dtype=np.float32)
    o[ACC] = acc_m_s2 / SCALE
    return o


def _run(policy, signal, state=None, start=True):
    """Actions (first actuator) over the samples of ``signal`` [m/s^2]."""
    out = []
    for k, a in enumerate(signal):
        act, state = policy.predict(_obs(a), state=state,
                                    episode_start=np.array([start and k == 0]))
        out.append(float(act[0]))
    return np.array(out), state


ENV = Envelope({"cb_acc_y": Signal(0.25, (10.0, 20.0))}, tau=0.5, hold=2.0, hold_growth=2.0,
               release=0.5)


def test_trips_on_the_band_not_on_low_frequency_motion() -> None:
    sup = SupervisedPolicy(Constant(), ENV, DT, observation="sensors")
    t = np.arange(0, 4.0, DT)
    slow, _ = _run(sup, 2.0 * np.sin(2 * np.pi * 2.0 * t))     # 2 m/s^2 at 2 Hz: inside
    assert np.all(slow == 1.0)
    fast, _ = _run(sup, 1.0 * np.sin(2 * np.pi * 15.0 * t))    # 1 m/s^2 at 15 Hz: trips
    first = int(np.argmax(fast == 0.0))
    assert 0 < first < 100 and np.all(fast[first:] == 0.0)     # within 1 s, then held


def test_hold_release_growth_and_episode_reset() -> None:
    sup = SupervisedPolicy(Constant(), ENV, DT, observation="sensors")
    t = np.arange(0, 1.0, DT)
    burst = np.sin(2 * np.pi * 15.0 * t)
    a1, state = _run(sup, burst)
    trip1 = int(np.argmax(a1 == 0.0))
    quiet, state = _run(sup, np.zeros(600), state, start=False)
    back = int(np.argmax(quiet == 1.0))
    # the hold (2 s) counts from the trip; then the band's rms has decayed below release
    assert (100 - trip1) + back >= 200 and np.all(quiet[back:] == 1.0)
    a2, state = _run(sup, burst, state, start=False)
    trip2 = int(np.argmax(a2 == 0.0))
    quiet2, state = _run(sup, np.zeros(800), state, start=False)
    back2 = int(np.argmax(quiet2 == 1.0))
    assert (100 - trip2) + back2 >= 400  # the second trip holds twice as long
    # a new episode starts active with a fresh hold
    a3, _ = _run(sup, np.zeros(10), state, start=True)
    assert np.all(a3 == 1.0)


def test_batch_members_are_supervised_independently() -> None:
    sup = SupervisedPolicy(Constant(), ENV, DT, observation="sensors")
    state = None
    for k in range(100):
        obs = np.stack([_obs(np.sin(2 * np.pi * 15.0 * k * DT)), _obs(0.0)])
        act, state = sup.predict(obs, state=state, episode_start=np.array([k == 0] * 2))
    assert act.shape == (2, 6) and np.all(act[0] == 0.0) and np.all(act[1] == 1.0)


def test_envelope_file_and_errors(tmp_path) -> None:
    env = load_envelope()  # the committed configs/agents/supervisor.yml
    assert env.signals["cb_acc_y"].band == (10.0, 20.0) and env.hold > 0
    bad = tmp_path / "s.yml"
    bad.write_text("tau: 0.5\nhold: 1\nhold_growth: 1\nrelease: 1.5\nsignals: {cb_acc_y: "
                   "{trip: 1}}\n")
    with pytest.raises(ValueError, match=r"release = 1.5, allowed in \(0, 1\]"):
        load_envelope(bad)
    bad.write_text("tau: 0.5\nhold: 1\nhold_growth: 1\nrelease: 1\nsignals: {cb_acc_y: "
                   "{trip: 1, band: [10, 60]}}\n")
    with pytest.raises(ValueError, match="Nyquist"):
        SupervisedPolicy(Constant(), load_envelope(bad), DT, observation="sensors")
    with pytest.raises(KeyError, match="not in observation"):
        SupervisedPolicy(Constant(), Envelope({"nope": Signal(1.0)}, 1.0, 1.0, 1.0, 1.0), DT,
                         observation="sensors")


def test_policy_spec_names_and_env_of_the_inner_policy() -> None:
    assert policy_name("supervised:reference") == "supervised-reference"
    assert policy_env_overrides("supervised:reference") == policy_env_overrides("reference")


FORCE = LAYOUT.slice("damper_force")
HEALTH = Envelope({"cb_acc_y": Signal(0.25, (10.0, 20.0))}, tau=0.5, hold=2.0, hold_growth=2.0,
                  release=0.5, health=ActuatorHealth((1.0, 8.0), 0.05, 0.05, 0.03, 0.1))


class Sine:
    """A policy commanding ``amplitude`` sin(2 pi 3 Hz t) on every actuator (t from its step
    count)."""

    layout = None

    def __init__(self, amplitude: float = 0.4) -> None:
        self.k = 0
        self.amplitude = amplitude

    def predict(self, obs, state=None, episode_start=None, deterministic=True):
        self.k += 1
        u = self.amplitude * np.sin(2 * np.pi * 3.0 * self.k * DT)
        return np.full(6, u, dtype=np.float32), state


def _track(sup, steps, dead=None, dead_from=0, gain=1.0, state=None, start=True,
           held=0.0):
    """Run ``sup``; the measured force follows the last command (x ``gain``), except the
    actuator ``dead`` from step ``dead_from`` on (force ``held``: 0 a dead actuator, else a
    stuck one). Actions of actuator 0."""
    out, last = [], np.zeros(6)
    for k in range(steps):
        o = np.zeros(LAYOUT.size, dtype=np.float32)
        force = gain * last
        if dead is not None and k >= dead_from:
            force[dead] = held
        o[FORCE] = force
        act, state = sup.predict(o, state=state, episode_start=np.array([start and k == 0]))
        last = np.asarray(act, dtype=float)
        out.append(float(act[0]))
    return np.array(out), state


def test_actuator_health_latches_a_dead_actuator_and_spares_a_healthy_one() -> None:
    healthy, _ = _track(SupervisedPolicy(Sine(), HEALTH, DT, observation="sensors"), 600)
    assert np.count_nonzero(healthy) > 550  # never falls back (zeros: the sine's crossings)
    slow, _ = _track(SupervisedPolicy(Sine(), HEALTH, DT, observation="sensors"), 600,
                     gain=0.1)  # a weak but live actuator (10 % of its command) passes
    assert np.count_nonzero(slow) > 550
    sup = SupervisedPolicy(Sine(), HEALTH, DT, observation="sensors")
    acts, state = _track(sup, 600, dead=2, dead_from=200)
    first = int(np.argmax((acts == 0.0) & (np.arange(600) > 200)))
    assert 200 < first < 300                     # within 1 s of the failure
    assert np.all(acts[first:] == 0.0) and state[1]["actuator_fault"][0]  # latched
    fresh, _ = _track(sup, 100, state=state, start=True)  # a new episode starts healthy
    assert np.count_nonzero(fresh) > 90


def test_actuator_health_needs_a_command_and_the_force_block(tmp_path) -> None:
    # commanded below min_command (rms 0.028 x F_max), a dead actuator is not tested
    sup = SupervisedPolicy(Sine(0.04), HEALTH, DT, observation="sensors")
    acts, state = _track(sup, 300, dead=0)
    assert np.count_nonzero(acts) > 280 and not state[1]["actuator_fault"][0]
    # a step command the actuator does not follow is a dead actuator
    acts, state = _track(SupervisedPolicy(Constant(), HEALTH, DT, observation="sensors"), 100,
                         dead=0)
    assert np.all(acts[30:] == 0.0) and state[1]["actuator_fault"][0]
    with pytest.raises(KeyError, match="damper_force"):
        SupervisedPolicy(Constant(), Envelope({"action": Signal(10.0)}, 0.5, 2.0, 2.0, 0.5,
                                              HEALTH.health), DT, observation="full")
    env = load_envelope()  # the committed envelope has the test
    assert env.health is not None and 0 < env.health.ratio < 1
    bad = tmp_path / "s.yml"
    base = "tau: 0.5\nhold: 1\nhold_growth: 1\nrelease: 1\nsignals: {cb_acc_y: {trip: 1}}\n"
    bad.write_text(base + "actuator_health: {band: [1, 8], tau: 0.05, min_command: 0.05, "
                   "ratio: 1.5, persist: 0.1}\n")
    with pytest.raises(ValueError, match=r"actuator_health.ratio = 1.5, allowed in \(0, 1\)"):
        load_envelope(bad)
    bad.write_text(base + "actuator_health: {band: [1, 8], tau: 0.05, min_command: 0.05, "
                   "ratio: 0.03, persist: 0.1, level: 2}\n")
    with pytest.raises(ValueError, match="actuator_health.level is not a field"):
        load_envelope(bad)


def test_dead_level_tells_a_dead_actuator_from_a_stuck_one() -> None:
    h = HEALTH.health
    guard = Envelope(HEALTH.signals, 0.5, 2.0, 2.0, 0.5,
                     ActuatorHealth(h.band, h.tau, h.min_command, h.ratio, h.persist, 0.15))
    # stuck at 0.4 F_max: the band-passed force is flat (the old test latches) ...
    acts, state = _track(SupervisedPolicy(Sine(), HEALTH, DT, observation="sensors"), 400,
                         dead=2, dead_from=100, held=0.4)
    assert state[1]["actuator_fault"][0] and np.all(acts[250:] == 0.0)
    # ... but the held force is above dead_level: the policy keeps acting
    acts, state = _track(SupervisedPolicy(Sine(), guard, DT, observation="sensors"), 400,
                         dead=2, dead_from=100, held=0.4)
    assert not state[1]["actuator_fault"][0] and np.count_nonzero(acts[100:]) > 280
    # a dead one (0.05 F_max of load-cell offset, below dead_level) still latches
    acts, state = _track(SupervisedPolicy(Sine(), guard, DT, observation="sensors"), 400,
                         dead=2, dead_from=100, held=0.05)
    first = int(np.argmax((acts == 0.0) & (np.arange(400) > 100)))
    assert 100 < first < 200 and np.all(acts[first:] == 0.0) and state[1]["actuator_fault"][0]
    assert load_envelope().health.dead_level == 0.15  # the committed envelope has it


def test_dead_level_is_checked(tmp_path) -> None:
    bad = tmp_path / "s.yml"
    bad.write_text("tau: 0.5\nhold: 1\nhold_growth: 1\nrelease: 1\nsignals: {cb_acc_y: {trip: 1}}\n"
                   "actuator_health: {band: [1, 8], tau: 0.05, min_command: 0.05, "
                   "ratio: 0.03, persist: 0.1, dead_level: 0}\n")
    with pytest.raises(ValueError, match=r"actuator_health.dead_level = 0, allowed in \(0, 1\]"):
        load_envelope(bad)


def test_dead_command_latches_a_dead_actuator_within_a_fraction_of_a_second(tmp_path) -> None:
    h = HEALTH.health
    slow = Envelope(HEALTH.signals, 0.5, 2.0, 2.0, 0.5,
                    ActuatorHealth(h.band, h.tau, h.min_command, h.ratio, h.persist, 0.15))
    fast = Envelope(HEALTH.signals, 0.5, 2.0, 2.0, 0.5,
                    ActuatorHealth(h.band, h.tau, h.min_command, h.ratio, h.persist, 0.15, 0.4))

    def first_zero(env):
        acts, state = _track(SupervisedPolicy(Sine(0.8), env, DT, observation="sensors"), 400,
                             dead=2, dead_from=100)
        assert state[1]["actuator_fault"][0]
        return int(np.argmax((acts == 0.0) & (np.arange(400) > 100)))
    assert first_zero(fast) < first_zero(slow) and first_zero(fast) <= 100 + 40  # 0.4 s
    # a healthy actuator and a stuck one holding 0.4 F_max never trip the fast test
    for held, dead in ((0.0, None), (0.4, 2)):
        acts, state = _track(SupervisedPolicy(Sine(0.8), fast, DT, observation="sensors"), 400,
                             dead=dead, dead_from=100, held=held)
        assert not state[1]["actuator_fault"][0]
    assert load_envelope().health.dead_command is None  # tried at 0.4, off (supervisor.yml)
    bad = tmp_path / "s.yml"  # the fast test needs dead_level
    bad.write_text("tau: 0.5\nhold: 1\nhold_growth: 1\nrelease: 1\nsignals: {cb_acc_y: {trip: 1}}\n"
                   "actuator_health: {band: [1, 8], tau: 0.05, min_command: 0.05, ratio: 0.03, "
                   "persist: 0.1, dead_command: 0.4}\n")
    with pytest.raises(ValueError, match="dead_command"):
        load_envelope(bad)
