"""Speed-ramp limit-cycle method of thesis ch. 5 (Fig. 24-25).

Start at ``v_start`` on ideal tangent track with one lateral disturbance (track
``tangent_kick``), integrate until the oscillation has a constant amplitude (or has decayed),
then change the speed by one step and continue from the last state and friction memory,
down to ``v_end``. The reverse ramp (50 -> 160 km/h) starts from a kicked state too.

Per speed the converged window gives (thesis Fig. 25 a-d): the lateral amplitude of the
leading wheelset, the carbody lateral acceleration amplitude above it, the 99.85 % percentile
of the lateral track force Y11r of the leading wheelset's right wheel (positive outward), and
the dominating frequency of the carbody lateral acceleration.

>>> case = RampCase("empty", "kbps_empty", direction="down")
>>> res = run_ramp(case)            # RampResult: arrays per speed, SI
>>> res.critical_speed * 3.6        # km/h
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.analysis import attractors
from wagon_env.analysis.signals import (
    PERCENTILE,
    dominant_frequency,
    half_peak_to_peak,
    harmonic,
    outward_percentile,
)
from wagon_env.config import config_roots
from wagon_env.io import atomic_write_text
from wagon_env.units import KMH, KMH_PER_M_S

FLANGE_CONTACT_FORCE = 500.0  # N, flange-point normal force that counts as flange contact
FREQ_MIN_ACC = 0.02  # m/s^2, carbody acc. amplitude below which no frequency is reported
FREQ_MIN_WS = 1e-5   # m, wheelset amplitude below which no wheelset frequency is reported


# --------------------------------------------------------------------------- criterion
@dataclass(frozen=True)
class ConvergenceCriterion:
    """When is the motion at one speed settled?

    The record after a speed change is cut into windows of ``window`` seconds; the amplitude
    (half peak-to-peak) of the leading wheelset's lateral displacement is taken per window.
    Settled ("constant") when the last ``n_compare`` window amplitudes lie within ``rel_tol``
    of each other (max/min - 1), or "decayed" when the last one is below ``decayed``; never
    before ``t_min`` and at the latest at ``t_max`` (status "t_max", not converged).
    """

    window: float = 2.0     # s
    rel_tol: float = 0.02   # -
    n_compare: int = 3      # windows
    decayed: float = 1e-4   # m
    t_min: float = 6.0      # s
    t_max: float = 30.0     # s

    def __post_init__(self) -> None:
        if self.window <= 0 or self.t_min < 0 or self.t_max < self.t_min:
            raise ValueError(f"invalid convergence times: window {self.window} s, t_min "
                             f"{self.t_min} s, t_max {self.t_max} s (need 0 < window, "
                             "0 <= t_min <= t_max)")
        if self.n_compare < 2 or self.rel_tol <= 0 or self.decayed <= 0:
            raise ValueError("n_compare must be >= 2, rel_tol and decayed > 0")

    def check(self, amplitudes: Sequence[float], elapsed: float) -> tuple[bool, str]:
        """(done, status) for window amplitudes [m] after ``elapsed`` seconds at this speed.

        status: "running", "decayed", "constant" or "t_max".
        """
        amps = np.asarray(amplitudes, dtype=float)
        if elapsed + 1e-9 >= self.t_min and amps.size:
            if amps[-1] < self.decayed:
                return True, "decayed"
            if amps.size >= self.n_compare:
                last = amps[-self.n_compare:]
                lo = float(last.min())
                if lo > 0 and float(last.max()) / lo - 1.0 <= self.rel_tol:
                    return True, "constant"
        if elapsed + 1e-9 >= self.t_max:
            return True, "t_max"
        return False, "running"


# --------------------------------------------------------------------------- settings
@dataclass(frozen=True)
class RampSettings:
    """Speeds and per-speed integration of one ramp (speeds in m/s).

    ``speeds`` (explicit list) overrides ``v_start``/``v_end``/``step``. ``perturbation`` [m]
    is added to the leading wheelset's lateral position at every new speed after the first
    (0: the thesis method, state carried unchanged). ``measure_windows`` windows at the end
    of each speed are the "converged window" the measures are taken from.
    """

    v_start: float = 160.0 * KMH
    v_end: float = 50.0 * KMH
    step: float = 1.0 * KMH
    speeds: tuple[float, ...] | None = None
    convergence: ConvergenceCriterion = field(default_factory=ConvergenceCriterion)
    measure_windows: int = 2
    perturbation: float = 0.0
    dt: float | None = None  # s, overrides simulation.dt when set

    def speed_list(self) -> np.ndarray:
        """Speeds of the ramp in order [m/s]."""
        if self.speeds is not None:
            v = np.asarray(self.speeds, dtype=float)
            if v.size == 0 or np.any(v <= 0):
                raise ValueError("speeds must be a non-empty list of positive speeds")
            return v
        if self.step <= 0:
            raise ValueError(f"step = {self.step} m/s must be > 0")
        sign = -1.0 if self.v_end < self.v_start else 1.0
        n = int(math.floor(abs(self.v_end - self.v_start) / self.step + 1e-6))
        v = self.v_start + sign * self.step * np.arange(n + 1)
        return np.round(v / KMH, 6) * KMH


def ramp_settings(direction: str, vmin_kmh: float = 50.0, vmax_kmh: float = 160.0,
                  step_kmh: float = 1.0, up_perturbation: float = 2e-4,
                  **kw: Any) -> RampSettings:
    """Settings of a down (vmax -> vmin) or up (vmin -> vmax) ramp; edge units in, SI out.

    The up-ramp adds ``up_perturbation`` [m] at every speed: on an exactly centred wagon the
    zero solution is otherwise never disturbed again after the first kick has decayed.
    """
    if vmin_kmh >= vmax_kmh:
        raise ValueError(f"vmin = {vmin_kmh} km/h must be below vmax = {vmax_kmh} km/h")
    if direction == "down":
        return RampSettings(vmax_kmh * KMH, vmin_kmh * KMH, step_kmh * KMH, **kw)
    if direction == "up":
        kw.setdefault("perturbation", up_perturbation)
        return RampSettings(vmin_kmh * KMH, vmax_kmh * KMH, step_kmh * KMH, **kw)
    raise ValueError(f"direction {direction!r} must be 'down' or 'up'")


@dataclass(frozen=True)
class RampCase:
    """One ramp: wagon config + overrides on a kick track, in one direction."""

    name: str
    config: str = "kbps_empty"
    overrides: Mapping[str, Any] = field(default_factory=dict)
    direction: str = "down"
    track: str = "tangent_kick"
    settings: RampSettings | None = None

    def resolved_settings(self) -> RampSettings:
        return self.settings if self.settings is not None else ramp_settings(self.direction)

    def spec(self) -> dict[str, Any]:
        """JSON-able description (cache key input)."""
        s = asdict(self.resolved_settings())
        return {"name": self.name, "config": self.config, "overrides": dict(self.overrides),
                "direction": self.direction, "track": self.track, "settings": s}


# --------------------------------------------------------------------------- results
COLUMNS: list[tuple[str, str, float]] = [  # (attribute, CSV header, factor SI -> CSV)
    ("speed", "speed_kmh", KMH_PER_M_S),
    ("ws_amp", "ws_amp_mm", 1e3),
    ("ws_amp_trailing", "ws_amp_trailing_mm", 1e3),
    ("acc_amp", "acc_amp_m_s2", 1.0),
    ("acc_amp_trailing", "acc_amp_trailing_m_s2", 1.0),
    ("y11r", f"y11r_p{PERCENTILE:g}_kN", 1e-3),
    ("freq", "freq_Hz", 1.0),
    ("ws_freq", "ws_freq_Hz", 1.0),
    ("flange_share", "flange_share", 1.0),
    ("t_sim", "t_sim_s", 1.0),
]
#: the limit cycle's first harmonics at the leading wheelset's dominating frequency ws_freq
#: (``signals.harmonic``): amplitudes, and phases relative to the leading wheelset's
#: lateral displacement (radians inside, degrees in the CSV); NaN without an oscillation.
#: Optional in a CSV (ramps written before they existed read as NaN).
PHASE_COLUMNS: list[tuple[str, str, float]] = [
    ("ws_h1", "ws_h1_mm", 1e3),
    ("ws_h1_trailing", "ws_h1_trailing_mm", 1e3),
    ("ws_phase_trailing", "ws_phase_trailing_deg", 180.0 / math.pi),
    ("cb_y_h1", "cb_y_h1_mm", 1e3),
    ("cb_y_phase", "cb_y_phase_deg", 180.0 / math.pi),
    ("cb_yaw_h1", "cb_yaw_h1_mrad", 1e3),
    ("cb_yaw_phase", "cb_yaw_phase_deg", 180.0 / math.pi),
    ("cb_roll_h1", "cb_roll_h1_mrad", 1e3),
    ("cb_roll_phase", "cb_roll_phase_deg", 180.0 / math.pi),
]
PHASES = tuple(a for a, _, _ in PHASE_COLUMNS)


@dataclass
class RampResult:
    """Measures per speed of one ramp (SI arrays) and its classification."""

    name: str
    direction: str
    config: str
    overrides: dict[str, Any]
    speed: np.ndarray
    ws_amp: np.ndarray
    ws_amp_trailing: np.ndarray
    acc_amp: np.ndarray
    acc_amp_trailing: np.ndarray
    y11r: np.ndarray
    freq: np.ndarray
    ws_freq: np.ndarray
    flange_share: np.ndarray
    t_sim: np.ndarray
    status: list[str]
    attractor: list[str] = field(default_factory=list)
    failure: str = ""
    key: str = ""
    wall_time: float = 0.0
    phases: dict[str, np.ndarray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        nan = np.full(self.speed.shape, math.nan)
        self.phases = {k: np.asarray(self.phases.get(k, nan), dtype=float) for k in PHASES}
        if not self.attractor:
            self.reclassify()

    def reclassify(self, thresholds: attractors.Thresholds = attractors.DEFAULT) -> None:
        """Classify every point again (e.g. with other thresholds)."""
        cls = attractors.classify_all(self.ws_amp, self.freq, self.flange_share, thresholds)
        self.attractor = ["failed" if s == "failed" else c for c, s in zip(cls, self.status)]

    def __len__(self) -> int:
        return int(self.speed.size)

    @property
    def critical_speed(self) -> float:
        """Non-linear critical speed [m/s] (meaningful for a down-ramp), NaN if none."""
        return attractors.nonlinear_critical_speed(self.speed, self.attractor)

    def where(self, cls: str) -> np.ndarray:
        """Boolean mask of the points classified ``cls``."""
        return np.array([c == cls for c in self.attractor], dtype=bool)

    # ---------------------------------------------------------------- CSV
    def to_csv(self) -> str:
        """CSV text: '#' header lines with the case, then one row per speed (km/h, mm, kN)."""
        buf = io.StringIO()
        buf.write("# wagon_env speed-ramp limit cycles (thesis ch. 5, Fig. 25)\n")
        meta = {"name": self.name, "direction": self.direction, "config": self.config,
                "overrides": self.overrides, "key": self.key, "failure": self.failure,
                "wall_time": round(self.wall_time, 2), "percentile": PERCENTILE}
        buf.write("# meta: " + json.dumps(meta, sort_keys=True) + "\n")
        heads = [h for _, h, _ in COLUMNS + PHASE_COLUMNS]
        buf.write(",".join(heads + ["status", "attractor"]) + "\n")
        for i in range(len(self)):
            vals = [f"{getattr(self, a)[i] * f:.6g}" for a, _, f in COLUMNS]
            vals += [f"{self.phases[a][i] * f:.6g}" for a, _, f in PHASE_COLUMNS]
            buf.write(",".join(vals + [self.status[i], self.attractor[i]]) + "\n")
        return buf.getvalue()

    def save_csv(self, path: str | Path) -> Path:
        """Write :meth:`to_csv` atomically."""
        return atomic_write_text(path, self.to_csv())

    @classmethod
    def from_csv(cls, text: str) -> RampResult:
        """Parse the text written by :meth:`to_csv`."""
        meta: dict[str, Any] = {}
        rows: list[list[str]] = []
        header: list[str] | None = None
        for line in text.splitlines():
            if line.startswith("# meta: "):
                meta = json.loads(line[len("# meta: "):])
            elif line.startswith("#") or not line.strip():
                continue
            elif header is None:
                header = line.split(",")
            else:
                rows.append(line.split(","))
        if header is None:
            raise ValueError("not a ramp CSV: no header line")
        cols = {h: i for i, h in enumerate(header)}
        arrays: dict[str, np.ndarray] = {}
        for attr, head, fac in COLUMNS:
            if head not in cols:
                raise ValueError(f"ramp CSV lacks column {head!r}")
            arrays[attr] = np.array([float(r[cols[head]]) for r in rows]) / fac
        phases = {attr: np.array([float(r[cols[head]]) for r in rows]) / fac
                  for attr, head, fac in PHASE_COLUMNS if head in cols}
        return cls(phases=phases, name=meta.get("name", "?"), direction=meta.get("direction", "?"),
                   config=meta.get("config", "?"), overrides=meta.get("overrides", {}),
                   status=[r[cols["status"]] for r in rows],
                   attractor=[r[cols["attractor"]] for r in rows],
                   failure=meta.get("failure", ""), key=meta.get("key", ""),
                   wall_time=float(meta.get("wall_time", 0.0)), **arrays)

    @classmethod
    def load_csv(cls, path: str | Path) -> RampResult:
        return cls.from_csv(Path(path).read_text(encoding="utf-8"))


@dataclass
class SpeedPoint:
    """Measures of one converged speed (SI)."""

    speed: float
    ws_amp: float
    ws_amp_trailing: float
    acc_amp: float
    acc_amp_trailing: float
    y11r: float
    freq: float
    ws_freq: float
    flange_share: float
    t_sim: float
    status: str
    phases: dict[str, float] = field(default_factory=dict)


def limit_cycle_phases(rows: Any, fs: float, freq: float) -> dict[str, float]:
    """First harmonics at ``freq`` [Hz] of the wheelsets' and the carbody's lateral motion
    (``PHASE_COLUMNS``): amplitudes and phases relative to the leading wheelset."""
    ws_y = rows["ws_y"]
    ref = harmonic(ws_y[:, 0], fs, freq)
    out = {"ws_h1": abs(ref)}
    for name, x in (("ws", ws_y[:, 1]), ("cb_y", rows["cb_y"]), ("cb_yaw", rows["cb_yaw"]),
                    ("cb_roll", rows["cb_roll"])):
        h = harmonic(np.ravel(x), fs, freq)
        amp = "ws_h1_trailing" if name == "ws" else f"{name}_h1"
        out[amp] = abs(h)
        ok = abs(ref) > 0.0 and math.isfinite(abs(h))
        out["ws_phase_trailing" if name == "ws" else f"{name}_phase"] = (
            float(np.angle(h / ref)) if ok else math.nan)
    return {k: float(v) for k, v in out.items()}


def measure_window(rows: Any, speed: float, fs: float, t_sim: float, status: str) -> SpeedPoint:
    """Measures of Fig. 25 a-d (and a few more) over a recorded window (SimulationResult)."""
    ws_y = rows["ws_y"]
    acc = rows["cb_acc_y"]
    y_out = -rows["Y"][:, 1]  # wheel 1 right (leading wheelset): outward = -y
    flange = rows["flange_normal"][:, :2]
    in_flange = np.any(flange > FLANGE_CONTACT_FORCE, axis=1)
    share = float(np.mean(in_flange)) if in_flange.size else 0.0
    acc_amp = half_peak_to_peak(acc[:, 0])
    ws_amp = half_peak_to_peak(ws_y[:, 0])
    ws_freq = dominant_frequency(ws_y[:, 0], fs) if ws_amp > FREQ_MIN_WS else math.nan
    return SpeedPoint(
        speed=speed, ws_amp=ws_amp, ws_amp_trailing=half_peak_to_peak(ws_y[:, 1]),
        acc_amp=acc_amp, acc_amp_trailing=half_peak_to_peak(acc[:, 1]),
        y11r=outward_percentile(y_out),
        freq=dominant_frequency(acc[:, 0], fs) if acc_amp > FREQ_MIN_ACC else math.nan,
        ws_freq=ws_freq, flange_share=share, t_sim=t_sim, status=status,
        phases=limit_cycle_phases(rows, fs, ws_freq))


def _take_record(sim: Any) -> Any:
    """Recorded rows since the last call, and forget them (keeps long ramps small)."""
    res = sim.result()
    if hasattr(sim, "clear_record"):
        sim.clear_record()
    else:  # until Simulator.clear_record() lands in main
        sim._chunks.clear()
    return res


def _kick_end(sim: Any) -> float:
    """Carbody-centre distance [m] at which the trailing wheelset has left every kick."""
    kicks = sim.track.spec.get("kicks") or []
    if not kicks:
        return 0.0
    end = max(float(k["position"]) + float(k["length"]) for k in kicks)
    return end + float(sim.config["geometry"]["semi_wheelbase"])


def settle(sim: Any, criterion: ConvergenceCriterion, measure_windows: int = 2
           ) -> SpeedPoint:
    """Integrate ``sim`` at its current speed until ``criterion`` holds; measure the end.

    Time before the kick has passed both wheelsets is not counted. Raises SimulationError
    from the simulator on divergence.
    """
    from wagon_env.sim.result import SimulationResult

    v = sim.speed
    n_win = max(1, int(round(criterion.window / sim.dt)))
    skip = max(0.0, (_kick_end(sim) - sim.distance) / v)
    if skip > 0:
        sim.step(int(math.ceil(skip / sim.dt)))
        _take_record(sim)
    windows: list[Any] = []
    amps: list[float] = []
    elapsed = 0.0
    while True:
        sim.step(n_win)
        elapsed += n_win * sim.dt
        rec = _take_record(sim)
        windows.append(rec.data)
        windows = windows[-max(measure_windows, criterion.n_compare):]
        amps.append(half_peak_to_peak(rec["ws_y"][:, 0]))
        done, status = criterion.check(amps, elapsed)
        if done:
            break
    # a decayed motion is measured on its last window only (the attractor it settled on)
    data = windows[-1] if status == "decayed" else np.concatenate(windows[-measure_windows:])
    fs = 1.0 / float(sim.config["simulation"]["output_interval"])
    return measure_window(SimulationResult(data), v, fs, elapsed, status)


#: a config folder that is no model input (the identification's declaration and parameter
#: provenance: documents, editing them must not make every cached ramp stale)
NOT_MODEL_INPUTS = "identification"


def model_fingerprint() -> str:
    """Hash of the model sources and configs: a cached ramp is stale when they change."""
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    files = sorted(p for sub in ("sim", "vehicle", "contact", "suspension", "track")
                   for p in (root / sub).rglob("*.py"))
    files += sorted(p for folder in config_roots() for p in folder.rglob("*.yaml")
                    if NOT_MODEL_INPUTS not in p.relative_to(folder).parts[:1])
    for p in files:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def case_key(case: RampCase) -> str:
    """Cache key of a ramp: its spec and the model fingerprint."""
    blob = json.dumps(case.spec(), sort_keys=True, default=str) + model_fingerprint()
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def run_ramp(case: RampCase, progress: Callable[[float], None] | None = None) -> RampResult:
    """Run one speed ramp (thesis ch. 5) and return the measures per speed.

    ``progress(speed)`` is called after each speed. A SimulationError ends the ramp: the
    failing speed is recorded with status "failed" and NaN measures. A RuntimeError while
    setting up (static equilibrium) gives an empty result with ``failure`` set.
    """
    from wagon_env.sim.simulator import SimulationError, Simulator

    t0 = time.perf_counter()
    settings = case.resolved_settings()
    speeds = settings.speed_list()
    overrides = dict(case.overrides)
    if settings.dt is not None:
        overrides["simulation.dt"] = settings.dt
    points: list[SpeedPoint] = []
    failure = ""
    try:
        sim = Simulator(case.config, speed=float(speeds[0]), track=case.track,
                        overrides=overrides, record=True)
        sim.reset()
    except RuntimeError as exc:  # e.g. the static equilibrium does not converge
        failure = f"set-up: {exc}"
        speeds = speeds[:0]
        if progress is not None:
            for v in settings.speed_list():
                progress(float(v))
    from wagon_env.sim import layout as L

    for i, v in enumerate(speeds):
        sim.speed = float(v)
        if i > 0 and settings.perturbation:
            x = sim.state
            x[L.ws(0, L.WS_Y)] += settings.perturbation
            sim.set_state(x)
        try:
            points.append(settle(sim, settings.convergence, settings.measure_windows))
        except SimulationError as exc:
            failure = f"{v * KMH_PER_M_S:.1f} km/h: {exc}"
            nan = math.nan
            points.append(SpeedPoint(float(v), nan, nan, nan, nan, nan, nan, nan, nan, nan,
                                     "failed"))
            if progress is not None:
                for _ in speeds[i:]:
                    progress(float(v))
            break
        if progress is not None:
            progress(float(v))
    arr = {k: np.array([getattr(p, k) for p in points], dtype=float)
           for k, _, _ in COLUMNS}
    phases = {k: np.array([p.phases.get(k, math.nan) for p in points], dtype=float)
              for k in PHASES}
    return RampResult(name=case.name, direction=case.direction, config=case.config,
                      overrides=dict(case.overrides), status=[p.status for p in points],
                      phases=phases,
                      failure=failure, key=case_key(case),
                      wall_time=time.perf_counter() - t0, **arr)


# --------------------------------------------------------------------------- parallel
def run_ramps(cases: Sequence[RampCase], workers: int = 2, progress: bool = True,
              desc: str = "ramps", executor: Any = None,
              on_result: Callable[[int, RampResult], None] | None = None
              ) -> list[RampResult]:
    """Run independent ramps on ``executor`` (:mod:`wagon_env.executor`; default a local
    pool of ``workers`` processes, each loading the numba cache once); one tqdm bar counts
    speeds over all ramps, on either executor. Results in the order of ``cases``;
    ``on_result(i, result)`` as each ramp finishes."""
    from tqdm import tqdm

    from wagon_env.executor import LocalExecutor

    if executor is None:
        executor = LocalExecutor(workers)
    total = sum(len(c.resolved_settings().speed_list()) for c in cases)
    bar = tqdm(total=total, unit="speed", desc=desc, disable=not progress, smoothing=0.05)

    def speed_done(i: int, v: float) -> None:
        bar.update(1)
        bar.set_postfix_str(f"{cases[i].name} {v * KMH_PER_M_S:.0f} km/h")

    try:
        return executor.map(run_ramp, cases, on_result=on_result, on_progress=speed_done)
    finally:
        bar.close()


def run_cached(cases: Sequence[RampCase], folder: str | Path, reuse: bool = True,
               workers: int = 2, progress: bool = True, desc: str = "ramps",
               stats: dict[str, int] | None = None, executor: Any = None
               ) -> list[RampResult]:
    """:func:`run_ramps` with a CSV cache per case in ``folder`` (``<name>.csv``): with
    ``reuse`` a cached file whose key matches (same case spec and model sources) is read
    instead of recomputed. Fresh results are written atomically. ``stats`` (if given) gets
    the counts ``cached`` and ``computed`` added."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    if not (folder / ".gitignore").exists():  # a cache, not a source: keep it out of git
        atomic_write_text(folder / ".gitignore", "*\n")
    out: dict[int, RampResult] = {}
    todo: list[int] = []
    for i, c in enumerate(cases):
        path = folder / f"{c.name}.csv"
        if reuse and path.exists():
            try:
                cached = RampResult.load_csv(path)
            except (ValueError, KeyError, IndexError):
                cached = None
            if cached is not None and cached.key == case_key(c):
                out[i] = cached
                continue
        todo.append(i)
    if stats is not None:
        stats["cached"] = stats.get("cached", 0) + len(out)
        stats["computed"] = stats.get("computed", 0) + len(todo)

    def save(j: int, res: RampResult) -> None:  # as each ramp finishes: a stop keeps them
        i = todo[j]
        res.save_csv(folder / f"{cases[i].name}.csv")
        out[i] = res

    run_ramps([cases[i] for i in todo], workers=workers, progress=progress, desc=desc,
              executor=executor, on_result=save)
    return [out[i] for i in range(len(cases))]


