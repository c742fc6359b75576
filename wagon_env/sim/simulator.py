"""The passive (or damper-commanded) wagon simulator: config -> arrays -> numba kernel.

>>> sim = Simulator("kbps_laden", speed=100 / 3.6, track="tangent_kick")
>>> sim.reset(seed=0)
>>> sim.step(2000)             # 2000 steps of dt
>>> res = sim.result()         # recorded outputs as a SimulationResult
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from wagon_env.sim import kernel as K
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O
from wagon_env.sim.result import SimulationResult
from wagon_env.sim.static import static_equilibrium
from wagon_env.vehicle import pindex as p
from wagon_env.vehicle.params import (
    DEFAULT_SPEED,
    check_contact_step_size,
    check_speed,
    load_config,
    pack_parameters,
)
from wagon_env.vehicle.parts import ContactArrays, build_contact, memory_size


@functools.lru_cache(maxsize=1)
def _ideal_track() -> np.ndarray:
    """Track array of the ideal tangent track (static equilibrium, static outputs), built
    once per process; the kernels only read it."""
    from wagon_env.track.track import build_track

    return build_track("tangent").array


class SimulationError(RuntimeError):
    """The integration diverged or a wheel left the contact tables.

    ``str(exc)`` is a one-paragraph message (time, distance, state name and value, likely
    cause); ``result`` holds every output recorded up to the failure (``None`` where the
    raiser had none), ``state``/``value`` the offending state entry, ``time`` [s].
    """

    def __init__(self, message: str, *, time: float = float("nan"), state: str = "",
                 value: float = float("nan"), cause: str = "",
                 result: SimulationResult | None = None) -> None:
        super().__init__(message)
        self.time = time
        self.state = state
        self.value = value
        self.cause = cause
        self.result = result


class Simulator:
    """Full wagon model (thesis ch. 3) integrated with fixed-step RK4 in numba.

    Parameters
    ----------
    config: wagon config name (configs/wagons) or path, or an already loaded dict.
    speed: running speed [m/s]; default from ``config['run']['speed']`` or 100 km/h.
    track: track config name (configs/tracks), path, or a dict.
    overrides: dotted config overrides, e.g. ``{"contact.mu": 0.3}``.
    record: keep the recorded outputs (every ``simulation.output_interval``).
    """

    def __init__(self, config: str | Mapping[str, Any] = "kbps_laden", *,
                 speed: float | None = None, track: str | Mapping[str, Any] = "tangent",
                 overrides: Mapping[str, Any] | None = None, record: bool = True,
                 track_seed: int | None = None, contact: ContactArrays | None = None) -> None:
        from wagon_env.track.track import build_track

        self.config = load_config(config, overrides)
        sim_cfg = self.config["simulation"]
        self.dt = float(sim_cfg["dt"])
        self.record_every = max(1, int(round(float(sim_cfg["output_interval"]) / self.dt)))
        if speed is None:
            speed = float(self.config.get("run", {}).get("speed", DEFAULT_SPEED))
        speed = check_speed(speed)
        self._track_spec = track
        self._track_seed = track_seed
        self.track = build_track(track, seed=track_seed)
        self.contact = build_contact(self.config) if contact is None else contact
        self.P = pack_parameters(self.config, speed, self.contact)
        check_contact_step_size(self.config, self.contact.nominal_hertz_constant,
                                self.contact.nominal_contact_angle)  # RK4 limit of the contact
        self._record = record
        self.x = np.zeros(L.N_STATE)
        self.mem = np.zeros(memory_size())
        self.clock = np.zeros(L.N_CLOCK)
        self._chunks: list[np.ndarray] = []
        self._last_cmd = np.zeros(L.N_DAMPER)
        self._x_static: np.ndarray | None = None
        self._mem_static: np.ndarray | None = None

    # ------------------------------------------------------------------ properties
    @property
    def speed(self) -> float:
        """Running speed [m/s]."""
        return float(self.P[p.SPEED])

    @speed.setter
    def speed(self, value: float) -> None:
        self.P[p.SPEED] = check_speed(value)

    @property
    def state(self) -> np.ndarray:
        """Copy of the state vector (layout in ``wagon_env.sim.layout``)."""
        return self.x.copy()

    @property
    def time(self) -> float:
        return float(self.clock[L.C_TIME])

    @property
    def distance(self) -> float:
        return float(self.clock[L.C_DIST])

    # ------------------------------------------------------------------ control
    def reset(self, seed: int | None = None) -> np.ndarray:
        """Static equilibrium at rest (on ideal tangent track), friction memories frozen
        there, clock at zero. The run then starts at distance 0 of the configured track.

        ``seed`` re-draws the track irregularities (if the track has any) with that seed.
        """
        if seed is not None and seed != self._track_seed:
            from wagon_env.track.track import build_track

            self._track_seed = seed
            self.track = build_track(self._track_spec, seed=seed)
        if self._x_static is None:
            # at rest on the ideal track: the same start for every irregularity seed
            mem = np.zeros(memory_size())
            try:
                self._x_static = static_equilibrium(self.P, mem, self.contact.geo,
                                                    self.contact.creep, _ideal_track(),
                                                    self._initial_guess())
            except RuntimeError as exc:
                cause = ("the parameters leave the wagon without a rest position (a very soft, "
                         "zero or negative stiffness, a load beyond the suspension travel, "
                         "e.g. from a --set override)")
                raise SimulationError(f"no static equilibrium at rest: {exc}. Likely cause: "
                                      f"{cause}.", time=0.0, cause=cause) from None
            self._mem_static = mem
        self.x[:] = self._x_static
        self.mem[:] = self._mem_static
        self.clock[:] = 0.0
        self._chunks = []
        self._last_cmd = np.zeros(L.N_DAMPER)
        return self.state

    def static_outputs(self) -> SimulationResult:
        """Outputs (one row) at the static equilibrium at rest: wheel loads, spring forces."""
        if self._x_static is None:
            self.reset()
        P = self.P.copy()
        P[p.STATIC] = 1.0
        P[p.SPEED] = 0.0
        row = np.zeros(O.N_OUT)
        self._rhs_row(self._x_static, P, self._mem_static.copy(), row, _ideal_track())
        return SimulationResult(row[None, :], meta={"config": self.config.get("name", "?")})

    def measure(self) -> np.ndarray:
        """Output row (``outputs.N_OUT`` values) at the current state, without stepping.

        Accelerations, forces and damper strokes as a sensor set would read them now; the
        state and the friction memories are not touched.
        """
        row = np.zeros(O.N_OUT)
        self._rhs_row(self.x, self.P, self.mem.copy(), row)
        return row

    def _rhs_row(self, x: np.ndarray, P: np.ndarray, mem: np.ndarray, row: np.ndarray,
                 track: np.ndarray | None = None) -> None:
        K.rhs(x, self.time, self.distance, P, mem, self.contact.geo, self.contact.creep,
              self.track.array if track is None else track, self._last_cmd, np.zeros(L.N_STATE),
              row, True, False, K.rhs_buffers())

    def clear_record(self) -> None:
        """Forget the recorded outputs (keeps state, clock and friction memory)."""
        self._chunks.clear()

    def set_state(self, x: np.ndarray, memory: np.ndarray | None = None) -> None:
        """Continue from a given state (and friction memory), e.g. along a speed ramp."""
        self.x[:] = x
        if memory is not None:
            self.mem[:] = memory

    def step(self, n_steps: int = 1, damper_commands: np.ndarray | None = None) -> None:
        """Integrate ``n_steps`` steps of ``dt`` with constant damper commands (6 values in
        [-1, 1]: lateral dampers of boxes 0-3, yaw dampers of wheelsets 0-1)."""
        if self._x_static is None:
            raise RuntimeError("call reset() before step()")
        cmd = np.zeros(L.N_DAMPER) if damper_commands is None else np.asarray(
            damper_commands, dtype=np.float64)
        if cmd.shape != (L.N_DAMPER,):
            raise ValueError(f"damper_commands must have shape ({L.N_DAMPER},), got {cmd.shape}")
        if not np.all(np.isfinite(cmd)):
            raise ValueError(f"damper_commands must be finite, got {cmd}")
        self._last_cmd = cmd
        n_rec = (n_steps + self.record_every - 1) // self.record_every + 1 if self._record else 0
        rec = np.zeros((n_rec, O.N_OUT))
        count = np.zeros(1, dtype=np.int64)
        status = K.integrate(self.x, self.clock, int(n_steps), self.dt, self.P, self.mem,
                             self.contact.geo, self.contact.creep, self.track.array, cmd, rec,
                             self.record_every, count)
        if self._record and count[0]:
            self._chunks.append(rec[:count[0]])
        if status != K.OK:
            raise self._failure(status)

    def run(self, duration: float, progress: bool = False, chunk: float = 1.0) -> SimulationResult:
        """Reset-free integration for ``duration`` seconds; returns the result so far."""
        n_total = int(round(duration / self.dt))
        n_chunk = max(1, int(round(chunk / self.dt)))
        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=n_total, unit="step", desc="simulate", leave=False)
        done = 0
        try:
            while done < n_total:
                n = min(n_chunk, n_total - done)
                self.step(n)
                done += n
                if bar is not None:
                    bar.update(n)
        finally:
            if bar is not None:
                bar.close()
        return self.result()

    def result(self) -> SimulationResult:
        """Recorded outputs since the last reset."""
        data = np.concatenate(self._chunks) if self._chunks else np.zeros((0, O.N_OUT))
        return SimulationResult(data, meta={
            "config": self.config.get("name", "?"), "speed": self.speed, "dt": self.dt,
            "track": str(self._track_spec if isinstance(self._track_spec, str) else "custom"),
            "track_seed": -1 if self._track_seed is None else int(self._track_seed)})

    # ------------------------------------------------------------------ internals
    def _initial_guess(self) -> np.ndarray:
        x = np.zeros(L.N_STATE)
        q0 = self.P[p.Q0]
        k_h = self.contact.nominal_hertz_constant
        gam = self.contact.nominal_contact_angle
        dn = (q0 / (k_h * math.cos(gam))) ** (2.0 / 3.0)
        rigid = self.P[p.TR_RIGID] > 0.5
        z_rail = 0.0 if rigid else -(q0 + self.P[p.TR_MR] * self.P[p.G]) / self.P[p.TR_KRZ]
        for w in range(2):
            if not rigid:
                x[L.tr(w, L.TR_LZ)] = z_rail
                x[L.tr(w, L.TR_RZ)] = z_rail
            x[L.ws(w, L.WS_Z)] = z_rail - dn / math.cos(gam)
        x[L.CB_Z] = x[L.ws(0, L.WS_Z)]
        return x

    def _failure(self, status: int) -> SimulationError:
        """The SimulationError of a failed step: offending state, likely cause, the outputs
        recorded so far."""
        names = L.state_names()
        bad = ~np.isfinite(self.x)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            what = f"state {names[i]} is {self.x[i]}"
        elif status == K.RUNAWAY:
            lat = [L.ws(w, L.WS_Y) for w in range(2)]
            i = max(lat, key=lambda j: abs(self.x[j]))
            what = f"state {names[i]} = {self.x[i] * 1e3:.1f} mm"
        else:
            i = int(np.argmax(np.abs(self.x[:L.N_POS])))
            what = f"largest displacement {names[i]} = {self.x[i]:.4g}"
        if status == K.NONFINITE:
            kind = "non-finite state"
            cause = ("the fixed-step integration diverged: an element faster than dt = "
                     f"{self.dt:g} s (very stiff spring or damper, e.g. from a --set override) "
                     "or an extreme speed; check the overrides or lower simulation.dt")
        elif status == K.RUNAWAY:
            kind = ("runaway: a wheel left the contact range (|wheelset - rail| lateral > "
                    f"{self.P[p.MAX_LAT] * 1e3:.0f} mm)")
            cause = ("the wheelset ran beyond the flange (derailment): hunting or flange "
                     "climbing at this speed, too little yaw/lateral damping, a very "
                     "large irregularity or kick, or a runaway limit "
                     "simulation.max_lateral_displacement below the flange clearance")
        else:
            kind, cause = f"integrator status {status}", "unknown integrator status"
        text = (f"simulation stopped at t = {self.time:.4f} s, s = {self.distance:.2f} m: "
                f"{kind}; {what}. Likely cause: {cause}.")
        return SimulationError(text, time=self.time, state=names[i], value=float(self.x[i]),
                               cause=cause, result=self.result())


def simulate(config: str | Mapping[str, Any] = "kbps_laden", *, speed: float | None = None,
             duration: float = 10.0, track: str | Mapping[str, Any] = "tangent_kick",
             overrides: Mapping[str, Any] | None = None, seed: int | None = None,
             progress: bool = False) -> SimulationResult:
    """Run the passive wagon for ``duration`` seconds and return its recorded outputs."""
    sim = Simulator(config, speed=speed, track=track, overrides=overrides, track_seed=seed)
    sim.reset()
    return sim.run(duration, progress=progress)
