"""Equivalent conicity: EN 15302 Annex E benchmark and basic properties."""

import numpy as np
import pytest

from wagon_env.contact.conicity import (
    equivalent_conicity,
    read_en15302_ben,
    read_en15302_dr,
)


@pytest.mark.parametrize("case", [f"E{i}" for i in range(1, 10)])
def test_en15302_all_answerable_amplitudes_inside_tolerance(data_dir, case):
    y, dr = read_en15302_dr(data_dir / "en15302" / f"dr_{case}.dat")
    ben = read_en15302_ben(data_dir / "en15302" / f"ben_{case}.dat")
    answered = 0
    for amp, ref, upper, lower, *_ in ben:
        try:
            lam = equivalent_conicity(y, dr, amp * 1e-3)
        except ValueError:
            # only amplitudes whose motion needs more than the tabulated range may fail
            assert 2 * amp * 1e-3 > 0.5 * (y[-1] - y[0]) or amp > 5.0
            continue
        answered += 1
        assert lower <= lam <= upper, (case, amp, lam, ref)
    assert answered >= 40


def test_linear_delta_r_gives_its_conicity_at_every_amplitude():
    y = np.linspace(-0.01, 0.01, 201)
    for lam in (0.05, 0.2, 0.4):
        for amp in (0.001, 0.004):
            assert equivalent_conicity(y, 2 * lam * y, amp) == pytest.approx(lam, rel=1e-4)


def test_offset_delta_r_is_handled_by_equal_energy_turning_points():
    y = np.linspace(-0.01, 0.01, 201)
    base = equivalent_conicity(y, 0.3 * y + 20 * y**2 * np.sign(y), 0.003)
    shifted = equivalent_conicity(y + 0.001, 0.3 * y + 20 * y**2 * np.sign(y), 0.003)
    assert shifted == pytest.approx(base, rel=1e-6)


def test_amplitude_outside_range_raises():
    y = np.linspace(-0.005, 0.005, 101)
    with pytest.raises(ValueError, match="leaves the tabulated range|narrower"):
        equivalent_conicity(y, 0.3 * y, 0.006)
    with pytest.raises(ValueError, match="amplitude must be > 0"):
        equivalent_conicity(y, 0.3 * y, 0.0)
    with pytest.raises(ValueError, match="increase strictly"):
        equivalent_conicity(y[::-1], 0.3 * y, 0.001)
