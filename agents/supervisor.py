"""Safety supervisor: a trained policy that falls back to passive (zero action) while its
measured signals are outside a declared envelope (``configs/agents/supervisor.yml``).

The supervised policy is one policy (spec ``supervised:<policy spec>``, e.g.
``supervised:reference``, built by ``agents.policy_specs.make_policy``), evaluated as such.
Per wagon it keeps, in ``predict``'s ``state`` (a cached policy carries nothing from one
episode to the next; ``episode_start`` resets it), per supervised observation entry the
state of a band-pass filter (Butterworth, order 2 per edge, second-order sections at the
control rate; no band: the raw signal) and
the running mean square ``m`` of its output ``y`` (first-order lag of time constant ``tau``:
``m += (y^2 - m) dt / tau``, ``dt`` the control period), and whether it is on the fallback:

* trip: any entry's running rms ``sqrt(m)`` above its ``trip`` limit -> zero action for
  ``hold`` seconds (``hold x hold_growth^k`` after the k-th earlier trip of the episode);
* release: once the hold has passed and every running rms is below ``release x trip``.

An optional ``actuator_health`` block watches each actuator's force tracking: the
band-passed running rms of the command the supervisor gave (in units of F_max, one control
period earlier) and of the measured damper force (the ``damper_force`` observation, a load
cell's force / F_max); when an actuator is commanded (command rms above ``min_command``) but
its measured force's rms stays below ``ratio`` x the command's for ``persist`` seconds, the
actuator no longer follows its command. With ``dead_level`` set, that counts as a fault only
while the running rms of the unfiltered measured force (time constant ``tau``) is below
``dead_level`` (x F_max): a dead actuator (no force). An actuator stuck at a held force above
it is left to the policy, since the fallback cannot remove a held force. With
``dead_command`` set as well, a second, faster test needs no band-pass: an actuator whose
unfiltered command's running rms is above ``dead_command`` while its unfiltered measured
force's stays below ``dead_level`` for ``persist`` seconds is dead too (the band-passed test
takes about a second to see a force drop). A fault makes the
wagon fall back to zero action for the rest of the episode (latched: a failed actuator does
not heal).

The signals are the policy's own observation (the same sensors, noise, bias and latency),
in physical units through the observation layout's block scales (``wagon_env.envs.layouts``);
blocks whose scale is set per episode cannot be supervised.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from agents.policies import SUPERVISED_PREFIX, batch_obs
from wagon_env.config import config_path
from wagon_env.yaml_load import read_yaml

__all__ = ["SUPERVISED_PREFIX", "ActuatorHealth", "Envelope", "Signal", "SupervisedPolicy",
           "envelope_path", "filter_step", "force_slice", "load_envelope"]
#: the default envelope file (``configs/agents/supervisor.yml``)
DEFAULT_CONFIG = "supervisor"
#: Butterworth order per band edge of the supervised bands
BAND_ORDER = 2


@dataclass(frozen=True)
class Signal:
    """One supervised observation block: trip limit of the running rms [its unit] and the
    band [Hz] (None: unfiltered)."""

    trip: float
    band: tuple[float, float] | None = None


@dataclass(frozen=True)
class ActuatorHealth:
    """Force-tracking test of the actuators: ``band`` [Hz] of both signals, running-rms
    time constant ``tau`` [s], ``min_command`` (command rms, x F_max) below which an actuator
    is not tested, ``ratio``: trip when the measured force's rms stays below it x the
    command's for ``persist`` [s]; ``dead_level`` (x F_max, None: no such condition): only
    while the unfiltered measured force's running rms is below it (a dead actuator, not a
    stuck one); ``dead_command`` (x F_max, None: no such test, needs ``dead_level``): the
    fast test, an unfiltered command rms above it with the measured force's below
    ``dead_level``."""

    band: tuple[float, float]
    tau: float
    min_command: float
    ratio: float
    persist: float
    dead_level: float | None = None
    dead_command: float | None = None


@dataclass(frozen=True)
class Envelope:
    """Signals (observation block -> :class:`Signal`), running-rms time constant ``tau``
    [s], fallback ``hold`` [s] and its growth per further trip, release fraction, and the
    optional actuator-health test (latched for the episode)."""

    signals: Mapping[str, Signal]
    tau: float
    hold: float
    hold_growth: float
    release: float
    health: ActuatorHealth | None = None


def _number(where: str, key: str, v: Any, ok: bool, allowed: str) -> float:
    if not isinstance(v, int | float) or isinstance(v, bool) or not ok:
        raise ValueError(f"{where}: {key} = {v!r}, allowed {allowed}")
    return float(v)


def envelope_path(path: str | Path | None = None) -> Path:
    """The envelope file: ``path``, else ``configs/agents/supervisor.yml``."""
    return Path(path) if path else config_path(DEFAULT_CONFIG, "agents")


def load_envelope(path: str | Path | None = None) -> Envelope:
    """The envelope file (default ``configs/agents/supervisor.yml``), checked: ValueError
    naming the field, its value and the allowed range."""
    path = envelope_path(path)
    doc = read_yaml(path, "supervisor config")
    where = f"supervisor config {path}"
    if not isinstance(doc, Mapping) or not isinstance(doc.get("signals"), Mapping):
        raise ValueError(f"{where}: needs tau, hold, hold_growth, release and a signals mapping")
    num = {k: doc.get(k) for k in ("tau", "hold", "hold_growth", "release")}
    tau = _number(where, "tau", num["tau"], isinstance(num["tau"], int | float)
                  and num["tau"] > 0, "> 0 s")
    hold = _number(where, "hold", num["hold"], isinstance(num["hold"], int | float)
                   and num["hold"] >= 0, ">= 0 s")
    growth = _number(where, "hold_growth", num["hold_growth"],
                     isinstance(num["hold_growth"], int | float) and num["hold_growth"] >= 1,
                     ">= 1")
    release = _number(where, "release", num["release"], isinstance(num["release"], int | float)
                      and 0 < num["release"] <= 1, "in (0, 1]")
    signals = {}
    for name, spec in doc["signals"].items():
        spec = spec if isinstance(spec, Mapping) else {}
        trip = _number(where, f"signals.{name}.trip", spec.get("trip"),
                       isinstance(spec.get("trip"), int | float) and spec.get("trip", 0) > 0,
                       "> 0")
        band = spec.get("band")
        if band is not None:
            band = _band(where, f"signals.{name}.band", band)
        signals[str(name)] = Signal(trip, band)
    if not signals:
        raise ValueError(f"{where}: signals is empty; name at least one observation block")
    return Envelope(signals, tau, hold, growth, release,
                    _health(where, doc.get("actuator_health")))


def _band(where: str, key: str, band: Any) -> tuple[float, float]:
    if (not isinstance(band, list | tuple) or len(band) != 2
            or not all(isinstance(b, int | float) and not isinstance(b, bool) for b in band)
            or not 0 < band[0] < band[1]):
        raise ValueError(f"{where}: {key} = {band!r}, allowed [low, high] Hz with "
                         "0 < low < high")
    return float(band[0]), float(band[1])


def _health(where: str, spec: Any) -> ActuatorHealth | None:
    """The ``actuator_health`` block (None: no such test), checked."""
    if spec is None:
        return None
    if not isinstance(spec, Mapping):
        raise ValueError(f"{where}: actuator_health = {spec!r}, allowed a mapping of band, "
                         "tau, min_command, ratio, persist, dead_level and dead_command")
    fields = {"band", "tau", "min_command", "ratio", "persist", "dead_level", "dead_command"}
    unknown = set(spec) - fields
    if unknown:
        raise ValueError(f"{where}: actuator_health.{sorted(unknown)[0]} is not a field; "
                         f"allowed {', '.join(sorted(fields))}")
    band = _band(where, "actuator_health.band", spec.get("band"))
    num = {k: spec.get(k) for k in ("tau", "min_command", "ratio", "persist")}
    tau = _number(where, "actuator_health.tau", num["tau"],
                  isinstance(num["tau"], int | float) and num["tau"] > 0, "> 0 s")
    floor = _number(where, "actuator_health.min_command", num["min_command"],
                    isinstance(num["min_command"], int | float) and 0 < num["min_command"] <= 1,
                    "in (0, 1] (x F_max)")
    ratio = _number(where, "actuator_health.ratio", num["ratio"],
                    isinstance(num["ratio"], int | float) and 0 < num["ratio"] < 1, "in (0, 1)")
    persist = _number(where, "actuator_health.persist", num["persist"],
                      isinstance(num["persist"], int | float) and num["persist"] >= 0, ">= 0 s")
    dead = spec.get("dead_level")
    if dead is not None:
        dead = _number(where, "actuator_health.dead_level", dead,
                       isinstance(dead, int | float) and 0 < dead <= 1,
                       "in (0, 1] (x F_max) or null")
    fast = spec.get("dead_command")
    if fast is not None:
        fast = _number(where, "actuator_health.dead_command", fast,
                       isinstance(fast, int | float) and dead is not None
                       and dead < fast <= 1, "in (dead_level, 1] (x F_max) with dead_level set, "
                       "or null")
    return ActuatorHealth(band, tau, floor, ratio, persist, dead, fast)


def entries(observation: str, envelope: Envelope) -> list[tuple[int, float, Signal]]:
    """(observation index, scale to physical units, signal) of every supervised entry of
    the observation set ``observation``."""
    from wagon_env.envs.layouts import observation_layout

    layout = observation_layout(observation)
    missing = set(envelope.signals) - {b.name for b in layout.blocks}
    if missing:
        raise KeyError(f"supervisor: {sorted(missing)} not in observation {observation!r} "
                       f"(blocks {[b.name for b in layout.blocks]})")
    out = []
    for block in layout.blocks:
        if block.name not in envelope.signals:
            continue
        if block.scale is None:
            raise ValueError(f"supervisor: block {block.name!r} is scaled per episode; "
                             "supervise a block with a fixed scale")
        s = layout.slice(block.name)
        scales = np.broadcast_to(np.asarray(block.scale, dtype=float), (block.count,))
        out += [(i, float(c), envelope.signals[block.name])
                for i, c in zip(range(s.start, s.stop), scales)]
    return out


def band_sos(band: tuple[float, float] | None, control_period: float) -> np.ndarray:
    """Second-order sections of the band-pass at the control rate ((0, 6): no band);
    ValueError when the band's upper edge is not below the Nyquist frequency."""
    if band is None:
        return np.zeros((0, 6))
    from scipy.signal import butter

    nyquist = 0.5 / control_period
    if band[1] >= nyquist:
        raise ValueError(f"supervisor band {band} Hz: the upper edge must be below the "
                         f"Nyquist frequency {nyquist:g} Hz of the control period "
                         f"{control_period:g} s")
    return butter(BAND_ORDER, band, btype="bandpass", fs=1.0 / control_period, output="sos")


def filter_step(sos: Sequence[np.ndarray], x: np.ndarray, zi: np.ndarray) -> np.ndarray:
    """One sample of a band-pass per column of ``x`` (n, k): ``sos[j]`` the sections of
    column j (transposed direct form II per section), ``zi`` (n, k, sections, 2) their
    states, updated in place."""
    y = x.copy()
    for j, sections in enumerate(sos):
        for k, (b0, b1, b2, _, a1, a2) in enumerate(sections):
            u = y[:, j]
            out = b0 * u + zi[:, j, k, 0]
            zi[:, j, k, 0] = b1 * u - a1 * out + zi[:, j, k, 1]
            zi[:, j, k, 1] = b2 * u - a2 * out
            y[:, j] = out
    return y


class SupervisedPolicy:
    """``policy`` behind the ``envelope``; ``control_period`` [s]; ``observation``: the
    observation set it reads (default: the policy's layout's, else ``sensors``)."""

    def __init__(self, policy: Any, envelope: Envelope, control_period: float,
                 observation: str | None = None) -> None:
        layout = getattr(policy, "layout", None)
        observation = observation or (layout or {}).get("observation", "sensors")
        self.policy = policy
        self.layout = layout
        self.source = f"supervised {getattr(policy, 'source', 'policy')}"
        self.envelope = envelope
        ent = entries(observation, envelope)
        self.idx = np.array([i for i, _, _ in ent])
        self.scale = np.array([c for _, c, _ in ent])
        self.trip = np.array([s.trip for _, _, s in ent])
        self.sos = [band_sos(s.band, control_period) for _, _, s in ent]
        self.n_sections = max(len(s) for s in self.sos)
        self.alpha = min(control_period / envelope.tau, 1.0)
        self.control_period = control_period
        self.health = envelope.health
        if self.health is not None:
            self.force = force_slice(observation)
            n_act = self.force.stop - self.force.start
            self.health_sos = [band_sos(self.health.band, control_period)] * (2 * n_act)
            self.health_alpha = min(control_period / self.health.tau, 1.0)
            self.persist_steps = max(int(round(self.health.persist / control_period)), 1)

    def initial_state(self, n: int) -> dict[str, np.ndarray]:
        """Per wagon: filter states, running mean squares, fallback flag, steps left on the
        fallback, trips so far; with the health test also its filter states and running
        mean squares (commands, then measured forces), the same signals' unfiltered running
        mean squares, the last command, the steps each actuator has failed the test in a row
        and the latched actuator fault."""
        state = {"zi": np.zeros((n, self.idx.size, self.n_sections, 2)),
                 "ms": np.zeros((n, self.idx.size)), "fallback": np.zeros(n, dtype=bool),
                 "left": np.zeros(n, dtype=int), "trips": np.zeros(n, dtype=int)}
        if self.health is not None:
            k = len(self.health_sos)
            state.update({"health_zi": np.zeros((n, k, len(self.health_sos[0]), 2)),
                          "health_ms": np.zeros((n, k)),
                          "raw_ms": np.zeros((n, k)),
                          "command": np.zeros((n, k // 2)),
                          "below": np.zeros((n, k // 2), dtype=int),
                          "actuator_fault": np.zeros(n, dtype=bool)})
        return state

    def _actuator_fault(self, batch: np.ndarray, sup: dict[str, np.ndarray]) -> np.ndarray:
        """Per wagon: whether an actuator has been commanded but not followed (and, with
        ``dead_level``, gives no force) for the last ``persist`` seconds."""
        h = self.health
        x = np.concatenate([sup["command"], batch[:, self.force]], axis=1)
        sup["raw_ms"] += self.health_alpha * (x * x - sup["raw_ms"])
        y = filter_step(self.health_sos, x, sup["health_zi"])
        sup["health_ms"] += self.health_alpha * (y * y - sup["health_ms"])
        k = x.shape[1] // 2
        rms, raw = np.sqrt(sup["health_ms"]), np.sqrt(sup["raw_ms"])
        cmd, measured = rms[:, :k], rms[:, k:]
        failing = (cmd > h.min_command) & (measured < h.ratio * cmd)
        if h.dead_level is not None:
            silent = raw[:, k:] < h.dead_level
            failing &= silent
            if h.dead_command is not None:
                failing |= silent & (raw[:, :k] > h.dead_command)
        sup["below"] = np.where(failing, sup["below"] + 1, 0)
        return (sup["below"] >= self.persist_steps).any(axis=1)

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        batch, single = batch_obs(obs)
        n = batch.shape[0]
        inner_state, sup = state if state is not None else (None, None)
        if sup is None:
            sup = self.initial_state(n)
        if episode_start is not None:
            start = np.asarray(episode_start, dtype=bool).reshape(n)
            fresh = self.initial_state(n)
            for k in sup:
                sup[k][start] = fresh[k][start]
        action, inner_state = self.policy.predict(obs, state=inner_state,
                                                  episode_start=episode_start,
                                                  deterministic=deterministic)
        y = filter_step(self.sos, batch[:, self.idx] * self.scale, sup["zi"])
        sup["ms"] += self.alpha * (y * y - sup["ms"])
        rms = np.sqrt(sup["ms"])
        trip = ~sup["fallback"] & (rms > self.trip).any(axis=1)
        hold = self.envelope.hold * self.envelope.hold_growth ** sup["trips"]
        sup["left"] = np.where(trip, np.round(hold / self.control_period).astype(int),
                               np.maximum(sup["left"] - 1, 0))
        sup["trips"] += trip
        inside = (rms < self.envelope.release * self.trip).all(axis=1)
        sup["fallback"] = (sup["fallback"] | trip) & ~((sup["left"] == 0) & inside)
        act = np.array(action, dtype=np.float32, copy=True).reshape(n, -1)
        off = sup["fallback"]
        if self.health is not None:
            sup["actuator_fault"] |= self._actuator_fault(batch, sup)
            off = off | sup["actuator_fault"]
        act[off] = 0.0
        if self.health is not None:
            sup["command"] = np.clip(act, -1.0, 1.0).astype(float)
        return (act[0] if single else act), (inner_state, sup)


def force_slice(observation: str) -> slice:
    """The ``damper_force`` entries (measured force / F_max per actuator) of the
    observation set ``observation``; KeyError when it has none."""
    from wagon_env.envs.layouts import observation_layout

    layout = observation_layout(observation)
    if "damper_force" not in {b.name for b in layout.blocks}:
        raise KeyError(f"supervisor: actuator_health needs the damper_force block, not in "
                       f"observation {observation!r}")
    return layout.slice("damper_force")
