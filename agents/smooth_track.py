"""Smooth-track check of a policy: no oscillation on ideal tangent track where passive has none.

The checkpoint selection's guard against a policy's own limit cycle (issue 26 item 2, "no
worse than passive on any criterion"; docs/model/agents.md "Smooth-track stage"). Every
``LOADS`` scenario runs at every ``SPEEDS_KMH`` speed from rest on the ideal tangent track with
one ``KICK`` lateral kick, for ``HOLD`` s (``wagon_env.analysis.controlled_ramp`` with fixed
speeds, ``restart``); the amplitude is half the peak to peak of the leading wheelset's lateral
displacement over the last third (4 s). A policy passes a (load, speed) when its amplitude is
at most ``max(SURVIVAL_AMPLITUDE, passive's)``, or when passive stops there; it passes the
check when it passes every one, and a stop of its own fails. The conditions differ from the
evaluation's critical-speed ramps (kx3/ky3, a 6 mm kick, speeds held from the last state):
suspension kx2/ky2, a 4 mm kick and fixed-speed runs, so the ramps stay held out.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from agents.controllers import PassivePolicy
from agents.scenarios import parse_scenario
from wagon_env.analysis.controlled_ramp import SURVIVAL_AMPLITUDE, controlled_ramp

#: one scenario per load case; the speed in the name is replaced by ``SPEEDS_KMH``
LOADS = ("laden_120_kx2ky2_low", "empty_100_kx2ky2_low", "test_100_kx2ky2_low")
#: fixed speeds [km/h]: the training band, below and above each load's passive critical speed
SPEEDS_KMH = (60.0, 80.0, 100.0, 120.0, 140.0, 160.0)
KICK = 0.004   # m, lateral kick at 15 m
HOLD = 12.0    # s per speed; the amplitude is taken over the last third


def amplitudes(policy: Any, env_kwargs: Mapping[str, Any] | None = None,
               loads: Sequence[str] = LOADS,
               speeds_kmh: Sequence[float] = SPEEDS_KMH) -> dict[str, np.ndarray]:
    """Leading-wheelset amplitude [m] per load scenario (one entry per speed, ``inf`` where
    the run stopped)."""
    out = {}
    for name in loads:
        preset, options = parse_scenario(name)
        result = controlled_ramp(policy, preset, options, env_kwargs=env_kwargs, hold=HOLD,
                                 kick=KICK, speeds_kmh=speeds_kmh, restart=True)
        out[name] = result["amplitude"]
    return out


def passive_amplitudes(env_kwargs: Mapping[str, Any] | None = None,
                       loads: Sequence[str] = LOADS,
                       speeds_kmh: Sequence[float] = SPEEDS_KMH) -> dict[str, np.ndarray]:
    """:func:`amplitudes` of the passive wagon (zero action)."""
    return amplitudes(PassivePolicy(), env_kwargs, loads, speeds_kmh)


def verdict(policy_amp: Mapping[str, np.ndarray], passive_amp: Mapping[str, np.ndarray],
            speeds_kmh: Sequence[float] = SPEEDS_KMH) -> dict[str, Any]:
    """``passed`` (every load and speed within ``max(SURVIVAL_AMPLITUDE, passive)``, or
    passive stopped there), ``excess`` (the largest amplitude above that bound [m], 0 when
    passed; ``inf`` for a stop of the policy's own) and ``worst`` (its ``load@km/h``)."""
    excess, worst = 0.0, ""
    for name, amp in policy_amp.items():
        bound = np.maximum(SURVIVAL_AMPLITUDE, passive_amp[name])
        over = np.where(np.isinf(passive_amp[name]), 0.0, np.asarray(amp) - bound)
        k = int(np.argmax(over))
        if over[k] > excess:
            excess, worst = float(over[k]), f"{name}@{speeds_kmh[k]:g}"
    return {"passed": excess <= 0.0, "excess": excess, "worst": worst}
