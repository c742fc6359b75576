"""configs/suspension.yaml: loader validation and the thesis checks behind the estimates."""

import argparse
import copy

import numpy as np
import pytest

from wagon_env.config import load_yaml
from wagon_env.suspension import (
    axlebox_load,
    hysteresis_loop,
    load_suspension_cases,
    wheelset_params,
)
from wagon_env.suspension.cases import validate_suspension
from wagon_env.suspension.report import cyclic

CFG = load_suspension_cases()
RAW = load_yaml("suspension", folder="suspension")  # as the loader reads it (YAML 1.2 floats)


def test_loader_returns_all_cases_validated():
    lc = CFG["link_cases"]
    assert sorted(lc) == sorted([f"kx{i}" for i in range(1, 6)] + [f"ky{i}" for i in range(1, 6)])
    for c in lc.values():
        assert c["k1"] >= c["k2"] > 0 and 0 < c["fd"] < 1
    assert CFG["pairings"] == {"new": ("kx4", "ky1"), "intermediate": ("kx3", "ky3"),
                               "worn": ("kx1", "ky5")}
    assert CFG["geometry"]["alpha0"] == pytest.approx(np.arcsin(150 / 288))


@pytest.mark.parametrize("path, value, match", [
    (("link_cases", "ky3", "fd"), -0.1, r"link_cases\.ky3\.fd = -0\.1 is outside .*\[0, 1\]"),
    (("link_cases", "kx2", "k1"), 1.0, r"link_cases\.kx2\.k1 = 1\.0 is below"),
    (("geometry", "a_al"), 3.0, r"geometry\.a_al = 3\.0 .*\[0, 1\.5\] m"),
    (("yaw_coupling", "mu_lsa"), "lots", r"yaw_coupling\.mu_lsa = 'lots' is not a number"),
    (("dampers", "yaw", "c_min"), 1e6, r"dampers\.yaw\.c_min = 1000000\.0 exceeds"),
    (("vertical", "default"), "nope", r"vertical\.default = 'nope'"),
])
def test_bad_values_raise_valueerror_naming_field_value_range(path, value, match):
    raw = copy.deepcopy(RAW)
    node = raw
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ValueError, match=match):
        validate_suspension(raw)


def test_missing_case_and_bad_case_name_are_reported():
    raw = copy.deepcopy(RAW)
    del raw["link_cases"]["ky4"]
    with pytest.raises(ValueError, match="link_cases.ky4 is missing"):
        validate_suspension(raw)
    with pytest.raises(ValueError, match="kx = 'kx9'"):
        wheelset_params(CFG, "kx9", "ky3")


def test_lateral_cases_follow_the_wear_data_of_section_2_3():
    ky = CFG["link_cases"]
    # effective pendulum length Fbox/k2: 139 mm new (ky1), 169 mm worn (ky5)
    assert 1e3 / ky["ky1"]["k2"] == pytest.approx(139, rel=0.03)
    assert 1e3 / ky["ky5"]["k2"] == pytest.approx(169, rel=0.03)
    k2 = [ky[f"ky{i}"]["k2"] for i in range(1, 6)]
    fd = [ky[f"ky{i}"]["fd"] for i in range(1, 6)]
    assert all(np.diff(k2) < 0) and all(np.diff(fd) > 0)
    assert 0.80 <= k2[-1] / k2[0] <= 0.85  # k2 -15..-20 % when worn


def _steady_peak(case, amp, scale=1.0):
    n = 400
    x = cyclic(amp, cycles=5, n=n)
    f = hysteresis_loop(x, case["k1"], case["k2"], case["fd"], scale)
    return f[4 * n + n // 4]


def test_ky3_secant_stiffness_matches_the_carbody_yaw_check_of_sec_5_1():
    fbox = axlebox_load(6.5)
    # secant over the steady loop at a few mm: 0.53 MN/m per axlebox (thesis sec. 5.1)
    ks = _steady_peak(CFG["link_cases"]["ky3"], 4.5e-3, fbox) / 4.5e-3
    assert ks == pytest.approx(0.53e6, rel=0.10)
    # the secant decreases with amplitude (non-linear suspension, sec. 5.1)
    assert _steady_peak(CFG["link_cases"]["ky3"], 2e-3) / 2e-3 > ks / fbox


def test_longitudinal_cases_reproduce_the_r400_steering_statement_of_sec_6_1():
    """Radial steering in R400 with mu = 0.4 but not 0.3 for kx3; kx5 fails (Fig. 47/50)."""
    b0, b_l, a = 0.75, CFG["geometry"]["b_l"], 4.5
    q0 = 0.5 * 22.5e3 * 9.81
    fbox = axlebox_load(22.5)
    x_rad = a * b_l / 400.0

    def capacity(mu):  # about 40 % of the friction usable longitudinally (sec. 6.1)
        return 0.4 * mu * q0 * b0 / b_l / fbox

    def fx(name, x):
        c = CFG["link_cases"][name]
        return hysteresis_loop(np.linspace(0, x, 400), c["k1"], c["k2"], c["fd"])[-1]

    assert fx("kx3", x_rad) < capacity(0.4)
    assert fx("kx3", x_rad) > capacity(0.3)
    assert fx("kx1", x_rad) < capacity(0.4)
    assert fx("kx5", x_rad) > capacity(0.4)


def test_report_writes_all_pngs(tmp_path):
    from wagon_env.suspension import report

    parser = argparse.ArgumentParser()
    report.add_arguments(parser)
    args = parser.parse_args(["--out", str(tmp_path)])
    assert report.run(args) == 0
    pngs = sorted(p.name for p in tmp_path.glob("*.png"))
    assert len(pngs) == 8
    for p in tmp_path.glob("*.png"):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(tmp_path.glob(".*.tmp"))  # atomic writes leave no temp files
