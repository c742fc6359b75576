"""Scenario names of the evaluation and the irregularity seeds they run on.

A scenario name ``<preset>_kx<i>ky<j>_<low|high>`` runs the env preset with the Table 3
suspension cases kx<i>/ky<j> and the low- (``s1002_50e3_1in30_1435``, lambda_e ~ 0.12) or
high-conicity (``s1002_bv50i30w_1431``, ~ 0.42) contact combination; ``<preset>`` may also be
``<laden|empty|test>_<km/h>`` (the load case's preset at that speed).
"""

from __future__ import annotations

import re
from typing import Any

from wagon_env.config import config_path
from wagon_env.envs.presets import LOAD_PRESETS
from wagon_env.units import KMH_PER_M_S

CONTACT = {"low": "s1002_50e3_1in30_1435", "high": "s1002_bv50i30w_1431"}
#: the committed evaluation (docs/results): the issue-7 target scenario first, then speed,
#: wear (new kx4/ky1, worn kx1/ky5), conicity and load variations (empty 6.5 t, test 18 t)
DEFAULT_SCENARIOS = ("laden_120_kx3ky3_low", "laden_80_kx3ky3_low", "laden_160_kx3ky3_low",
                     "laden_120_kx4ky1_low", "laden_120_kx1ky5_low", "laden_120_kx3ky3_high",
                     "empty_100_kx3ky3_low", "empty_140_kx3ky3_low", "test_100_kx3ky3_low")
#: the issue-17 target scenario and its rms carbody lateral acceleration target against the
#: passive wagon (``agents.targets``; the line in the charts)
LADEN_TARGET = "laden_120_kx3ky3_low"
LADEN_CHANGE = -0.60
#: ... whose 95 % interval must lie wholly below this change (issue 26 item 2)
LADEN_CI_BOUND = -0.55
#: the comfort quantity these targets are judged on: rms carbody lateral acceleration in the
#: EN 14363 band 0.4-10 Hz (``agents.comfort``, 200 Hz outputs)
COMFORT_METRIC = "rms_carbody_lat_acc_filtered"
_SCENARIO = re.compile(r"(?P<preset>.+)_kx(?P<kx>[1-5])ky(?P<ky>[1-5])_(?P<con>low|high)")
#: first irregularity seed of the evaluation; training presets draw theirs below 500000
HELD_OUT_SEED = 900_000
#: first irregularity seed of the validation set (passive sweep, checkpoint selection):
#: inside the training range, disjoint from the held-out seeds
VALIDATION_SEED = 100_000
_LOAD_SPEED = re.compile(r"(?P<load>laden|empty|test)_(?P<kmh>\d+)")


def parse_scenario(name: str) -> tuple[str, dict[str, Any]]:
    """(preset, reset options) of a scenario name ``<preset>_kx<i>ky<j>_<low|high>``.

    ``<preset>`` is an env preset (``configs/env``) or ``<laden|empty|test>_<km/h>``: the
    preset of that load case (``LOAD_PRESETS``) run at that speed."""
    m = _SCENARIO.fullmatch(name)
    if m is None:
        raise ValueError(f"scenario {name!r}: expected <preset>_kx<1-5>ky<1-5>_<low|high>")
    options: dict[str, Any] = {"suspension_longitudinal": f"kx{m['kx']}",
                               "suspension_lateral": f"ky{m['ky']}",
                               "contact_combination": CONTACT[m["con"]]}
    preset = m["preset"]
    try:
        config_path(preset, folder="env")
    except (FileNotFoundError, ValueError):
        ls = _LOAD_SPEED.fullmatch(preset)
        if ls is None:
            raise ValueError(f"scenario {name!r}: {preset!r} is neither an env preset nor "
                             "<laden|empty|test>_<km/h>") from None
        kmh = float(ls["kmh"])
        if not 10.0 <= kmh <= 250.0:
            raise ValueError(f"scenario {name!r}: speed {kmh:g} km/h outside 10-250 km/h"
                             ) from None
        preset = LOAD_PRESETS[ls["load"]]
        options["speed"] = kmh / KMH_PER_M_S
    return preset, options
