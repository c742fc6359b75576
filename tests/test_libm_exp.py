"""The inlined exp of the friction elements equals libm's exp bit for bit."""

from __future__ import annotations

import math
import platform
from pathlib import Path

import numpy as np
import pytest
from numba import njit

from wagon_env.suspension.libm_exp import FMA_TARGET
from wagon_env.suspension.libm_exp import _inlined_exp as inlined_exp


def _cpu_has_fma_avx2() -> bool:
    cpuinfo = Path("/proc/cpuinfo")
    if platform.system() != "Linux" or platform.machine() != "x86_64" or not cpuinfo.exists():
        return False
    flags = next((ln for ln in cpuinfo.read_text().splitlines() if ln.startswith("flags")), "")
    return {"fma", "avx2"} <= set(flags.split())


pytestmark = pytest.mark.skipif(
    not (_cpu_has_fma_avx2() and platform.libc_ver()[0] == "glibc"),
    reason="bit-identity holds against glibc's FMA variant of exp (x86-64 with FMA and AVX2)")


@njit(cache=True, error_model="numpy")
def _mismatches(a: np.ndarray) -> int:
    bad = 0
    for i in range(a.shape[0]):
        u = math.exp(a[i])
        v = inlined_exp(a[i])
        if u != v and not (u != u and v != v):
            bad += 1
    return bad


def test_inlined_exp_equals_libm_exp_bit_for_bit() -> None:
    rng = np.random.default_rng(20261215)
    n = 2_000_000
    cases = {
        "friction range [-40, 0]": -40.0 * rng.random(n),
        "small |x|": -np.exp(rng.uniform(-60.0, 0.0, n)),
        "whole range": rng.uniform(-800.0, 800.0, n),
        "edges": np.array([0.0, -0.0, 1e-300, -1e-300, 2.0**-54, -(2.0**-54), 2.0**-53,
                           -40.0, 511.9999, 512.0, -512.0, 709.78, 709.79, -745.1, -745.2,
                           1024.0, np.inf, -np.inf, np.nan]),
    }
    for name, a in cases.items():
        assert _mismatches(a) == 0, name
    # and it is exp: e^1, e^-1 to the last bit
    assert inlined_exp(1.0) == math.e and inlined_exp(-1.0) == 1.0 / math.e


def test_the_friction_elements_use_the_inlined_exp_on_this_cpu() -> None:
    from wagon_env.suspension import libm_exp

    assert FMA_TARGET and libm_exp.exp is libm_exp._inlined_exp
