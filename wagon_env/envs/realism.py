"""Sim-to-real options of the env: sensor noise and bias, measurement latency, actuator
bandwidth and rate limit, actuator faults. All off by default (``DEFAULTS``); with every
option off the env never builds a :class:`Realism` and runs bit for bit as without it.

Preset block ``realism`` (validated by :func:`validate`, ranges drawn per episode where a
``[low, high]`` pair is given, see ``docs/model/env.md`` for the reasoning of the values):

- ``sensor_noise``: multiple of ``NOISE_STD`` (white noise per sample and channel, in the
  units of the ``SENSORS`` blocks); ``sensor_bias``: multiple of ``BIAS_STD`` (one constant
  offset per channel and episode, drawn N(0, std)). Observation sets whose blocks declare a
  noise (``sensors``, ``sensors_load``; ``layouts.OBSERVATION_SETS``) only.
- ``latency`` [s]: the observation the agent gets is the one measured ``latency`` earlier:
  ``m`` whole control periods and a fractional remainder ``f``, linearly interpolated
  between the samples ``m`` and ``m + 1`` back. The ``action`` block (the agent's own last
  command, a sensor with ``measured=False``) is not delayed.
- ``actuator_rate_limit`` [1/s]: the command may change by at most ``rate * T`` per control
  period ``T`` (in units of F_max); ``actuator_bandwidth`` [Hz]: a first-order low-pass of
  corner frequency f_c on the command, ``u += (1 - exp(-2 pi f_c T)) (u_cmd - u)``, both on
  top of the actuator lag of the wagon config (``configs/suspension.yaml``).
- ``fault``: with ``probability`` per episode, ``count`` actuators drawn at random (out of
  ``actuators``, action indices; null: all six) fail at a
  time drawn from ``time`` [s after the start], all in one mode drawn from ``modes``:
  ``zero`` (no force: command 0), ``stuck`` (the command applied at the fault, held) or
  ``passive`` (the actuator reverts to a passive viscous damper: F = c v of its measured
  stroke rate, ``passive_c_lateral`` / ``passive_c_yaw`` [N s/m], clipped at F_max).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from wagon_env.config import ConfigError, check_keys, check_range
from wagon_env.envs.layouts import ACTIONS, LATERAL, OBSERVATION_SETS, YAW, observation_set

FAULT_MODES = ("zero", "stuck", "passive")

#: white-noise std of one sample per sensor block, in the block's unit (x ``sensor_noise``;
#: declared with the block, ``layouts.OBSERVATION_SETS``); what the env uses is read from
#: the blocks of the episode's set (:func:`_per_entry`), these are the tables of the docs
NOISE_STD: dict[str, float] = {s.block.name: s.block.noise_std for o in OBSERVATION_SETS
                               for s in o.sensors if s.block.noise_std is not None}
#: std of the per-episode offset per sensor block, in the block's unit (x ``sensor_bias``)
BIAS_STD: dict[str, float] = {s.block.name: s.block.bias_std for o in OBSERVATION_SETS
                              for s in o.sensors if s.block.bias_std is not None}

DEFAULTS: dict[str, Any] = {
    "sensor_noise": 0.0,
    "sensor_bias": 0.0,
    "latency": 0.0,
    "actuator_bandwidth": None,
    "actuator_rate_limit": None,
    "fault": {"probability": 0.0, "count": 1, "modes": list(FAULT_MODES), "actuators": None,
              "time": [0.0, 20.0], "passive_c_lateral": 30.0e3, "passive_c_yaw": 100.0e3},
}
#: validated ranges (low, high, unit) of the scalar-or-pair entries
RANGES = {"sensor_noise": (0.0, 100.0, "x NOISE_STD"), "sensor_bias": (0.0, 100.0, "x BIAS_STD"),
          "latency": (0.0, 0.1, "s"), "actuator_bandwidth": (0.1, 1000.0, "Hz"),
          "actuator_rate_limit": (0.1, 1.0e4, "1/s")}


def _unknown(field: str, given: Mapping[str, Any], allowed: Mapping[str, Any]) -> None:
    check_keys(field, given, allowed)  # names the key and the closest valid one


def _pair(field: str, value: Any, lo: float, hi: float, unit: str) -> tuple[float, float]:
    if isinstance(value, list | tuple):
        if len(value) != 2:
            raise ConfigError(f"{field} = {value!r} must be a number or a [low, high] pair")
        a = check_range(f"{field}[0]", value[0], lo, hi, unit)
        b = check_range(f"{field}[1]", value[1], lo, hi, unit)
        if a > b:
            raise ConfigError(f"{field} = {value!r}: low must not exceed high")
        return (a, b)
    x = check_range(field, value, lo, hi, unit)
    return (x, x)


def validate(cfg: Mapping[str, Any] | None, observation: str) -> dict[str, Any]:
    """The normalised ``realism`` block (pairs for every drawn value); ``ConfigError``
    naming the field on an unknown key (with a did-you-mean), a value out of range or an
    option the ``observation`` set cannot carry (noise and bias need ``sensors``)."""
    cfg = cfg or {}
    _unknown("realism", cfg, DEFAULTS)
    out: dict[str, Any] = {}
    for key, (lo, hi, unit) in RANGES.items():
        v = cfg.get(key, DEFAULTS[key])
        out[key] = None if v is None else _pair(f"realism.{key}", v, lo, hi, unit)
    fa = cfg.get("fault") or {}
    _unknown("realism.fault", fa, DEFAULTS["fault"])
    fa = {**DEFAULTS["fault"], **fa}
    modes = fa["modes"]
    if isinstance(modes, str):
        modes = [modes]
    if not isinstance(modes, list | tuple) or not modes or any(m not in FAULT_MODES
                                                               for m in modes):
        raise ConfigError(f"realism.fault.modes = {fa['modes']!r}: a non-empty list of "
                          f"{list(FAULT_MODES)}")
    pool = fa["actuators"]
    if pool is None:
        pool = list(range(ACTIONS.size))
    if (not isinstance(pool, list | tuple) or not pool or len(set(pool)) != len(pool)
            or any(isinstance(k, bool) or not isinstance(k, int) or not 0 <= k < ACTIONS.size
                   for k in pool)):
        raise ConfigError(f"realism.fault.actuators = {fa['actuators']!r}: null (all) or "
                          f"distinct action indices 0-{ACTIONS.size - 1} "
                          f"({', '.join(ACTIONS.names)})")
    count = fa["count"]
    if isinstance(count, bool) or not isinstance(count, int) or not 1 <= count <= len(pool):
        raise ConfigError(f"realism.fault.count = {count!r}: an integer 1-{len(pool)} (the "
                          "actuators it draws from)")
    out["fault"] = {
        "probability": check_range("realism.fault.probability", fa["probability"], 0.0, 1.0,
                                   "-"),
        "count": count, "modes": list(modes), "actuators": [int(k) for k in pool],
        "time": _pair("realism.fault.time", fa["time"], 0.0, 3600.0, "s"),
        "passive_c_lateral": check_range("realism.fault.passive_c_lateral",
                                         fa["passive_c_lateral"], 0.0, 1.0e6, "N s/m"),
        "passive_c_yaw": check_range("realism.fault.passive_c_yaw", fa["passive_c_yaw"], 0.0,
                                     1.0e7, "N s/m"),
    }
    if not observation_set(observation).noisy and (out["sensor_noise"][1] > 0
                                                   or out["sensor_bias"][1] > 0):
        noisy = [o.name for o in OBSERVATION_SETS if o.noisy]
        raise ConfigError("realism.sensor_noise / sensor_bias apply to the sensor "
                          f"observations ({', '.join(map(repr, noisy))}), not {observation!r}")
    return out


def enabled(spec: Mapping[str, Any]) -> bool:
    """Whether any option of a validated block is on."""
    return (spec["sensor_noise"][1] > 0.0 or spec["sensor_bias"][1] > 0.0
            or spec["latency"][1] > 0.0 or spec["actuator_bandwidth"] is not None
            or spec["actuator_rate_limit"] is not None or spec["fault"]["probability"] > 0.0)


def _per_entry(field: str, observation: str) -> np.ndarray:
    """The ``noise_std`` or ``bias_std`` every block of set ``observation`` declares, per
    entry (0 where a block declares none)."""
    layout = observation_set(observation).layout
    out = np.zeros(layout.size)
    for b in layout.blocks:
        if getattr(b, field) is not None:
            out[layout.slice(b.name)] = getattr(b, field)
    return out


#: control steps of sensor noise drawn at once per wagon (:meth:`Realism.observe`)
NOISE_BLOCK = 64


def _draw(rng: np.random.Generator, pair: tuple[float, float] | None) -> float:
    if pair is None:
        return math.nan
    return float(pair[0] if pair[0] == pair[1] else rng.uniform(*pair))


class Realism:
    """The sim-to-real layer of ``n`` wagons (the single env uses n = 1): per-episode draws
    in :meth:`reset_slot`, the delayed noisy observation in :meth:`observe`, the command the
    actuators get in :meth:`command`."""

    def __init__(self, spec: Mapping[str, Any], n: int, n_obs: int, control_period: float,
                 observation: str, low: np.ndarray, high: np.ndarray) -> None:
        self.spec = spec
        self.T = float(control_period)
        obs_set = observation_set(observation)
        self.noisy = obs_set.noisy
        self.low, self.high = low.astype(np.float64), high.astype(np.float64)
        self.keep = np.zeros(n_obs, dtype=bool)  # entries never delayed nor noisy
        for s in obs_set.sensors:
            if not s.measured:  # the own command
                self.keep[obs_set.layout.slice(s.block.name)] = True
        lat_max = spec["latency"][1]
        self.depth = int(math.floor(lat_max / self.T + 1e-9)) + 2
        self.hist = np.zeros((n, self.depth, n_obs))
        self.count = np.zeros(n, dtype=np.int64)
        self.m = np.zeros(n, dtype=np.int64)
        self.frac = np.zeros(n)
        self.noise_std = np.zeros((n, n_obs))  # scaled units
        self.bias = np.zeros((n, n_obs))
        self.rngs: list[np.random.Generator] = [np.random.default_rng(0)] * n
        # each wagon's noise draws NOISE_BLOCK steps at a time from its own stream: the same
        # values, in the same order, as one draw per step (the stream serves nothing else)
        self.noise_draws = np.zeros((n, NOISE_BLOCK, n_obs))
        self.noise_next = np.full(n, NOISE_BLOCK)
        self.alpha = np.ones(n)
        self.rate = np.full(n, np.inf)
        self.u = np.zeros((n, ACTIONS.size))
        self.fault_step = np.full(n, np.iinfo(np.int64).max)
        self.fault_mask = np.zeros((n, ACTIONS.size), dtype=bool)
        self.fault_mode = np.array([""] * n, dtype=object)
        self.stuck = np.zeros((n, ACTIONS.size))
        self.c = np.zeros(ACTIONS.size)
        self.c[LATERAL] = spec["fault"]["passive_c_lateral"]
        self.c[YAW] = spec["fault"]["passive_c_yaw"]
        if self.noisy:
            self.noise_entry = _per_entry("noise_std", observation)
            self.bias_entry = _per_entry("bias_std", observation)

    def reset_slot(self, i: int, rng: np.random.Generator, inv_scale: np.ndarray
                   ) -> dict[str, Any]:
        """Draw wagon ``i``'s episode (from the episode generator ``rng``); returns the drawn
        values for ``info["episode_params"]["realism"]``."""
        s = self.spec
        r = np.random.default_rng(int(rng.integers(2**63 - 1)))
        self.rngs[i] = r
        self.noise_next[i] = NOISE_BLOCK  # the new stream's first draws at the first step
        noise, bias = _draw(r, s["sensor_noise"]), _draw(r, s["sensor_bias"])
        latency = _draw(r, s["latency"])
        if self.noisy:
            self.noise_std[i] = noise * self.noise_entry * inv_scale
            self.bias[i] = bias * r.standard_normal(inv_scale.size) * self.bias_entry * inv_scale
        delay = latency / self.T
        self.m[i] = int(math.floor(delay + 1e-9))
        self.frac[i] = delay - self.m[i]
        self.count[i] = 0
        bw = _draw(r, s["actuator_bandwidth"])
        self.alpha[i] = 1.0 if math.isnan(bw) else 1.0 - math.exp(-2.0 * math.pi * bw * self.T)
        rate = _draw(r, s["actuator_rate_limit"])
        self.rate[i] = np.inf if math.isnan(rate) else rate * self.T
        self.u[i] = 0.0
        fa = s["fault"]
        self.fault_step[i] = np.iinfo(np.int64).max
        self.fault_mask[i] = False
        self.fault_mode[i] = ""
        # the same keys and types with or without a fault: the vector env stacks the infos
        # of its wagons key by key (gymnasium cannot stack None beside a dict)
        fault: dict[str, Any] = {"time": math.nan, "actuators": [], "mode": "none"}
        if fa["probability"] > 0.0 and r.random() < fa["probability"]:
            t = _draw(r, fa["time"])
            which = r.choice(np.array(fa["actuators"]), size=fa["count"], replace=False)
            mode = str(fa["modes"][int(r.integers(len(fa["modes"])))])
            self.fault_step[i] = max(1, int(math.ceil(t / self.T - 1e-9)))
            self.fault_mask[i, which] = True
            self.fault_mode[i] = mode
            fault = {"time": t, "actuators": sorted(int(k) for k in which), "mode": mode}
        return {"sensor_noise": noise, "sensor_bias": bias, "latency": latency,
                "actuator_bandwidth": None if math.isnan(bw) else bw,
                "actuator_rate_limit": None if math.isnan(rate) else rate, "fault": fault}

    def observe(self, ids: np.ndarray, obs: np.ndarray) -> np.ndarray:
        """The observation the agents of wagons ``ids`` get: ``obs`` (measured now, one row
        per wagon) into the history, the delayed one interpolated, noise and bias added,
        clipped to the bounds (float32, a new array)."""
        ids = np.asarray(ids)
        h = self.hist[ids]  # (k, depth, n_obs) copy, written back below
        h[:, 1:] = h[:, :-1]
        h[:, 0] = obs
        first = self.count[ids] == 0
        h[first, 1:] = obs[first][:, None, :]  # before the first sample: the first sample
        self.count[ids] += 1
        self.hist[ids] = h
        rows = np.arange(ids.size)
        m, f = self.m[ids], self.frac[ids][:, None]
        now = h[rows, m]
        out = np.where(f > 0.0, (1.0 - f) * now + f * h[rows, m + 1], now)
        noisy = np.flatnonzero(self.noise_std[ids].any(axis=1))
        if noisy.size:
            wagons = ids[noisy]
            for i in wagons[self.noise_next[wagons] == NOISE_BLOCK]:
                self.noise_draws[i] = self.rngs[i].standard_normal(self.noise_draws.shape[1:])
                self.noise_next[i] = 0
            out[noisy] += self.noise_std[wagons] * self.noise_draws[wagons,
                                                                    self.noise_next[wagons]]
            self.noise_next[wagons] += 1
        out += self.bias[ids]
        out[:, self.keep] = obs[:, self.keep]
        np.clip(out, self.low, self.high, out=out)
        return out.astype(np.float32)

    def command(self, ids: np.ndarray, a: np.ndarray, steps: np.ndarray, stroke_rate: np.ndarray,
                f_max: np.ndarray) -> np.ndarray:
        """Commands the actuators of wagons ``ids`` get at their control step ``steps`` (1
        for the first) for the agent's ``a``: rate limit, bandwidth, faults; ``stroke_rate``
        [m/s] and ``f_max`` [N] (one row per wagon, per damper) feed the passive fallback."""
        ids = np.asarray(ids)
        u = self.u[ids]
        rate = self.rate[ids][:, None]
        target = u + np.clip(a - u, -rate, rate)
        u = u + self.alpha[ids][:, None] * (target - u)
        for j in np.flatnonzero(steps >= self.fault_step[ids]):
            i = ids[j]
            mask = self.fault_mask[i]
            if steps[j] == self.fault_step[i]:
                self.stuck[i] = self.u[i]  # the command applied when it failed
            mode = self.fault_mode[i]
            if mode == "zero":
                u[j] = np.where(mask, 0.0, u[j])
            elif mode == "stuck":
                u[j] = np.where(mask, self.stuck[i], u[j])
            else:
                u[j] = np.where(mask, np.clip(self.c * stroke_rate[j] / f_max[j], -1.0, 1.0),
                                u[j])
        self.u[ids] = u
        return u.astype(a.dtype)


def make(spec: Mapping[str, Any], n: int, n_obs: int, control_period: float,
         observation: str, bounds: Sequence[np.ndarray]) -> Realism | None:
    """A :class:`Realism` for ``n`` wagons observing set ``observation`` (``sensors``,
    ``sensors_load``, ``full``), or None when every option is off."""
    if not enabled(spec):
        return None
    return Realism(spec, n, n_obs, control_period, observation, bounds[0], bounds[1])
