"""Held-out checks of identified points: the thesis' ramps (sec. 5 protocol) at a few points.

For the chosen point, a spread sample of the consistent set and today's default, the empty
wagon runs the down-ramp from 160 km/h and the up-ramp from 50 km/h (1 km/h steps, the
thesis' protocol); the chosen point and the default also run the laden down-ramp. Each
point gets the held-out measures of ``configs/identification/calibration.yaml`` that these
ramps, the point's contact and its linear model give (``measures``). A point's link
characteristics reach the ramps as a suspension file written beside the results and named
by its content (``suspension_variant``), so the ramp cache key changes with the values.
"""

from __future__ import annotations

import hashlib
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from wagon_env.analysis.identification import contact_for_gauge, suspension_variant
from wagon_env.analysis.limit_cycle import KMH, RampCase, RampResult, ramp_settings
from wagon_env.analysis.validation.helpers import select
from wagon_env.units import KMH_PER_M_S

#: ramp protocol of the thesis (sec. 5 introduction) [km/h]
VMIN_KMH, VMAX_KMH, STEP_KMH = 50.0, 160.0, 1.0
DEFAULT_POINT = "default"
#: speeds of the carbody-hunting measures [km/h] (Fig. 25: "80 to 160 km/h")
CARBODY_WINDOW_KMH = (80.0, 160.0)


def point_overrides(point: Mapping[str, float] | None, folder: Path) -> dict[str, Any]:
    """Config overrides that put ``point`` (None: today's default) into a wagon config."""
    if point is None:
        return {}
    import yaml

    from wagon_env.io import atomic_write_text

    text = yaml.safe_dump(suspension_variant(point), sort_keys=False)
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"suspension_{digest}.yaml"
    if not path.exists():
        atomic_write_text(path, text)
    return {"suspension_cases.file": str(path.resolve()),
            "contact.combination": contact_for_gauge(float(point["gauge"]))}


#: the rigid-carbody twin of the laden down-ramp (sec. 5.4; configs/identification/
#: refinement.yaml, rigid_in_phase: only the carbody is made rigid)
RIGID = {"carbody.flexible": False}
#: speeds of the lower-sway statement [km/h] (sec. 5.1: "between 73 and 78 km/h")
LOWER_SWAY_KMH = (73.0, 78.0)


def point_cases(label: str, point: Mapping[str, float] | None, folder: Path,
                laden: bool = False) -> list[RampCase]:
    """The ramps of one point: empty down from 160 and up from 50 km/h (+ laden down with
    the flexible and the rigid carbody)."""
    over = point_overrides(point, folder / "suspension")
    down = ramp_settings("down", VMIN_KMH, VMAX_KMH, STEP_KMH)
    up = ramp_settings("up", VMIN_KMH, VMAX_KMH, STEP_KMH)
    cases = [RampCase(f"{label}_empty_down", "kbps_empty", over, "down", "tangent_kick", down),
             RampCase(f"{label}_empty_up", "kbps_empty", over, "up", "tangent_kick", up)]
    if laden:
        cases.append(RampCase(f"{label}_laden_down", "kbps_laden", over, "down",
                              "tangent_kick", down))
        cases.append(RampCase(f"{label}_laden_rigid_down", "kbps_laden", {**over, **RIGID},
                              "down", "tangent_kick", down))
    return cases


def run_cases(cases: Sequence[RampCase], folder: Path, workers: int = 2,
              progress: bool = True) -> dict[str, RampResult]:
    """Run (or read from ``folder``) every case; each result is saved as it finishes, so an
    interrupted run keeps what it computed."""
    from tqdm import tqdm

    from wagon_env.analysis.limit_cycle import case_key
    from wagon_env.executor import LocalExecutor

    folder.mkdir(parents=True, exist_ok=True)
    out: dict[str, RampResult] = {}
    todo = []
    for c in cases:
        path = folder / f"{c.name}.csv"
        if path.exists():
            try:
                r = RampResult.load_csv(path)
            except (ValueError, KeyError, IndexError):
                r = None
            if r is not None and r.key == case_key(c):
                out[c.name] = r
                continue
        todo.append(c)
    total = sum(len(c.resolved_settings().speed_list()) for c in todo)
    bar = tqdm(total=total, unit="speed", desc="ramps", disable=not progress)

    def speed_done(i: int, v: float) -> None:
        bar.update(1)
        bar.set_postfix_str(f"{todo[i].name} {v * KMH_PER_M_S:.0f} km/h")

    def finished(i: int, r: RampResult) -> None:
        r.save_csv(folder / f"{todo[i].name}.csv")
        out[todo[i].name] = r

    try:
        LocalExecutor(workers).map(_run, todo, on_result=finished, on_progress=speed_done)
    finally:
        bar.close()
    return out


def _run(case: RampCase, report: Any) -> RampResult:
    from wagon_env.analysis.limit_cycle import run_ramp

    return run_ramp(case, report)


def runs(classes: Sequence[str]) -> list[str]:
    """Run-length sequence of the attractor classes along a ramp (``flange, carbody,
    none``), 'other'/'failed' kept as they come."""
    out: list[str] = []
    for c in classes:
        if not out or out[-1] != c:
            out.append(c)
    return out


def _top_branch_low(r: RampResult, cls: str) -> float:
    """Lowest speed [km/h] of the ``cls`` branch that starts at the top of a down-ramp."""
    low = math.nan
    for v, c in zip(r.speed, r.attractor, strict=True):
        if c != cls:
            break
        low = float(v) / KMH
    return low


def _span(x: np.ndarray) -> tuple[float, float]:
    x = x[np.isfinite(x)]
    return (float(x.min()), float(x.max())) if x.size else (math.nan, math.nan)


def measures(ramps: Mapping[str, RampResult], label: str, gauge: float,
             vlin_empty_kmh: float) -> dict[str, Any]:
    """Held-out measures of one point from its ramps (see the declaration's ids)."""
    from wagon_env.analysis.validation.targets_linear import klingel_ratios
    from wagon_env.contact import load_contact_model
    from wagon_env.vehicle.params import load_config

    contact = load_contact_model(contact_for_gauge(gauge), progress=False)

    def lam(a: float) -> float:
        return float(contact.equivalent_conicity(max(float(a), 1e-4)))

    m: dict[str, Any] = {"lambda_e_3mm": lam(3e-3), "lambda_e_1mm": lam(1e-3),
                         "vlin_empty": vlin_empty_kmh}
    down = ramps.get(f"{label}_empty_down")
    if down is not None:
        seq = [c for c in runs(down.attractor)]
        m["down_sequence"] = " > ".join(seq)
        m["ramp160_sequence"] = _is_thesis_sequence(seq)
        m["vnlin_empty"] = down.critical_speed / KMH
        m["flange_lower_end"] = _top_branch_low(down, "flange")
        # the carbody-hunting branch over 80-160 km/h, as the declared targets of Fig. 25
        # (validation.targets_ramps: "carbody-hunting frequency over 80-160 km/h")
        cb = select(down, "carbody", *CARBODY_WINDOW_KMH)
        m["carbody_frequency"] = _span(down.freq[cb])
        m["carbody_amplitude"] = tuple(x * 1e3 for x in _span(down.ws_amp[cb]))
        every = down.where("carbody")
        m["max_amplitude_speed"] = m["f80_f160"] = math.nan  # no carbody branch: not met
        if every.any():
            v = np.round(down.speed[every] / KMH, 3)
            f = down.freq[every]
            m["max_amplitude_speed"] = float(v[int(np.nanargmax(down.ws_amp[every]))])
            at80, at160 = np.isclose(v, 80.0), np.isclose(v, 160.0)
            m["f80_f160"] = (float(f[at80][0] / f[at160][0]) if at80.any() and at160.any()
                             else math.nan)  # the quotient needs carbody points at both
            m["carbody_top_kmh"] = float(v.max())
        cfg = load_config("kbps_empty")
        a, r0 = float(cfg["geometry"]["semi_wheelbase"]), float(cfg["geometry"]["wheel_radius"])
        m["lower_sway_73_78"] = lower_sway_share(down, a)
        _, _, q = klingel_ratios(down, lam, a, r0)
        m["klingel_empty"] = float(np.mean(q)) * 100 if q.size else math.nan
    up = ramps.get(f"{label}_empty_up")
    if up is not None:
        v = np.round(up.speed / KMH, 3)  # a cached ramp holds 6 significant digits in m/s
        sel = (v >= 130.0) & (v <= 160.0)
        m["up_ramp_flange"] = (100.0 * float(np.mean(up.where("flange")[sel]))
                               if sel.any() else math.nan)
        osc = np.array([c not in ("none", "failed") for c in up.attractor])
        m["up_ramp_zero_kept"] = float(v[osc].min()) if osc.any() else math.inf
        m["up_sequence"] = " > ".join(runs(up.attractor))
    laden = ramps.get(f"{label}_laden_down")
    if laden is not None:
        m["vnlin_laden"] = laden.critical_speed / KMH
        cfg = load_config("kbps_laden")
        _, _, q = klingel_ratios(laden, lam, float(cfg["geometry"]["semi_wheelbase"]),
                                 float(cfg["geometry"]["wheel_radius"]))
        m["klingel_laden"] = float(np.mean(q)) * 100 if q.size else math.nan
        m["laden_no_flange"] = not laden.where("flange").any()
        m["laden_sequence"] = " > ".join(runs(laden.attractor))
    rigid = ramps.get(f"{label}_laden_rigid_down")
    if laden is not None and rigid is not None:
        m["rigid_in_phase"] = (wheelset_phase_deg(rigid), wheelset_phase_deg(laden))
    return m


def _oscillating(r: RampResult) -> np.ndarray:
    return np.array([c not in ("none", "failed") for c in r.attractor], dtype=bool)


def _h1(r: RampResult, amp: str, phase: str | None) -> np.ndarray:
    """Complex first harmonic per speed (phase relative to the leading wheelset)."""
    a = r.phases[amp]
    return a * np.exp(1j * r.phases[phase]) if phase else a.astype(complex)


def sway_modes(r: RampResult, semi_wheelbase: float) -> dict[str, np.ndarray]:
    """Per speed of ``r``: the carbody's modal content in its limit cycle
    (configs/identification/refinement.yaml, lower_sway_73_78): sway over yaw |Yc| / (a
    |Psi|), the roll centre's height above the carbody mass centre z_rc = Re(Yc conj(Phi))
    / |Phi|^2 [m] (lateral displacement at height z: y_c - z phi), the phase of the carbody
    lateral displacement against the wheelsets' mean arg(Yc / (Y1 + Y2)) [rad], and the
    mode: 'lower sway', 'upper sway', 'yaw' or '' (no oscillation);
    'lower sway, against the wheelsets' when its lateral phase is not the wheelsets'."""
    y1 = _h1(r, "ws_h1", None)
    y2 = _h1(r, "ws_h1_trailing", "ws_phase_trailing")
    yc = _h1(r, "cb_y_h1", "cb_y_phase")
    psi = _h1(r, "cb_yaw_h1", "cb_yaw_phase")
    phi = _h1(r, "cb_roll_h1", "cb_roll_phase")
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.abs(yc) / (semi_wheelbase * np.abs(psi))
        z_rc = np.real(yc * np.conj(phi)) / np.abs(phi) ** 2
        phase = np.angle(yc / (y1 + y2))
    osc = _oscillating(r) & np.isfinite(ratio) & np.isfinite(z_rc)
    mode = np.array([_mode(o, q, z, p) for o, q, z, p in zip(osc, ratio, z_rc, phase,
                                                             strict=True)])
    return {"sway_over_yaw": ratio, "z_rc": z_rc, "cb_phase": phase, "mode": mode}


def _mode(oscillating: bool, sway_over_yaw: float, z_rc: float, phase: float) -> str:
    if not oscillating:
        return ""
    if not sway_over_yaw > 1.0:
        return "yaw"
    if z_rc <= 0.0:
        return "upper sway"
    return "lower sway" if abs(phase) < math.pi / 2 else "lower sway, against the wheelsets"


def lower_sway_share(r: RampResult, semi_wheelbase: float,
                     window_kmh: tuple[float, float] = LOWER_SWAY_KMH) -> float:
    """Share [%] of the oscillating speeds of ``window_kmh`` whose carbody motion is lower
    sway (``sway_modes``); NaN when none oscillates there."""
    v = np.round(r.speed / KMH, 3)
    sel = (v >= window_kmh[0]) & (v <= window_kmh[1]) & _oscillating(r)
    if not sel.any():
        return math.nan
    return 100.0 * float(np.mean(sway_modes(r, semi_wheelbase)["mode"][sel] == "lower sway"))


def wheelset_phase_deg(r: RampResult) -> float:
    """Median over the oscillating speeds of |arg(Y2 / Y1)| [deg], the phase between the
    trailing and the leading wheelset's lateral displacement; NaN without oscillation."""
    ph = np.abs(r.phases["ws_phase_trailing"][_oscillating(r)])
    ph = ph[np.isfinite(ph)]
    return float(np.degrees(np.median(ph))) if ph.size else math.nan


def _is_thesis_sequence(seq: Sequence[str]) -> bool:
    """Down from 160 km/h: flange-to-flange first, then carbody hunting, then rest."""
    core = [c for c in seq if c not in ("other", "failed")]
    return core[:3] == ["flange", "carbody", "none"] and all(c == "none" for c in core[2:])


#: held-out statements judged by a flag
HELD_OUT_FLAGS = ("ramp160_sequence", "laden_no_flange", "curve_q_outer", "curve_mu_direction",
                  "curve_ediss")


def curving_measures(point: Mapping[str, float] | None, folder: Path) -> dict[str, Any]:
    """The R400 held-out statements (sec. 6.1-6.2, laden, 92 km/h) at ``point`` (None:
    today's default): the declared curving targets of ``validation.targets_curving`` (met or
    not; the radial-steering target is calibrated and left out) and the kx5/ky1 measures of
    the identification's declaration (longitudinal primary displacement of the leading
    wheelset, energy dissipation of its outer wheel on ideal and QN1 track)."""
    from wagon_env.analysis.curving import run_curve, thesis_cases
    from wagon_env.analysis.validation import catalogue as C

    over = point_overrides(point, folder / "suspension")
    curves = {r.case.name: r.summary for r in (run_curve(c) for c in
                                               thesis_cases("kbps_laden", overrides=over))}
    m: dict[str, Any] = {}
    for t in C.evaluate({}, curves):
        if t.kind == "independent" and t.key.startswith("curve_"):
            m[t.key] = bool(t.met)
            m[f"{t.key}_text"] = t.simulated
    ideal, qn1 = curves["kx5ky1_ideal"].row(), curves["kx5ky1_qn1"].row()
    m["r400_longitudinal_displacement"] = float(max(abs(float(ideal["lon_stroke0_mm"])),
                                                    abs(float(ideal["lon_stroke1_mm"]))))
    m["r400_energy_ideal"] = float(ideal["e_diss1_Nm_m"])
    m["r400_energy_qn1"] = float(qn1["e_diss1_Nm_m"])
    return m


def held_out_bands(held_out: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Declared numeric bands of the held-out statements (id -> (low, high)); a statement
    of two measures (rigid_in_phase) -> ((low, high), (low, high)) of its two bands."""
    out: dict[str, Any] = {}
    for h in held_out:
        band = h.get("band")
        if isinstance(band, list) and len(band) == 2:
            out[str(h["id"])] = (float(band[0]), float(band[1]))
        elif "band_rigid" in h and "band_flexible" in h:
            out[str(h["id"])] = tuple((float(b[0]), float(b[1]))
                                      for b in (h["band_rigid"], h["band_flexible"]))
    return out


def merged_held_out(held_out: Sequence[Mapping[str, Any]],
                    later: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The held-out declarations with ``later`` entries (refinement.yaml) replacing those
    of the same id and adding new ones."""
    by = {str(h["id"]): h for h in later}
    out = [by.pop(str(h["id"]), h) for h in held_out]
    return out + list(by.values())


def verdicts(m: Mapping[str, Any], bands: Mapping[str, tuple[float, float]]
             ) -> dict[str, bool | None]:
    """Met / not met / None (not measured) per held-out measure of ``measures``; a range
    measure is met when both its ends lie inside the band. ``up_ramp_zero_kept`` repeats
    the calibration statement vlin_empty and is not judged."""
    out: dict[str, bool | None] = {}
    for k, band in bands.items():
        if k == "up_ramp_zero_kept":
            continue
        v = m.get(k)
        if v is not None and isinstance(band[0], tuple):  # one band per measure
            out[k] = all(math.isfinite(x) and lo <= x <= hi
                         for x, (lo, hi) in zip(v, band, strict=True))
            continue
        lo, hi = band if not isinstance(band[0], tuple) else (math.nan, math.nan)
        if v is None:
            out[k] = None
        elif isinstance(v, tuple):
            out[k] = all(math.isfinite(x) and lo <= x <= hi for x in v)
        else:
            out[k] = bool(math.isfinite(v) and lo <= v <= hi)
    for k in HELD_OUT_FLAGS:
        out[k] = None if k not in m else bool(m[k])
    return out
