"""Bad profile files and rail-head arcs are rejected with the file and lines or the field."""

from __future__ import annotations

import numpy as np
import pytest
from contact.test_tables import SMALL

from wagon_env.contact.model import parse_setup
from wagon_env.contact.profiles import make_profile, read_profile_file, s1002_F


def _wheel_file(path, y_mm: np.ndarray, scale: float = 1.0, header: int = 2):
    f, _, _ = s1002_F(y_mm)
    lines = ["# S1002 points, y z"] * header
    lines += [f"{y * scale:.6f} {-fz * scale:.6f}" for y, fz in zip(y_mm, f, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def _setup_with_wheel_file(path, **grid):
    cfg = dict(SMALL, wheel={"left": {"name": "W", "file": str(path)},
                             "right": {"name": "W", "file": str(path)}})
    if grid:
        cfg["grid"] = dict(SMALL["grid"], **grid)
    return parse_setup(cfg)


def test_file_in_metres_is_rejected_with_file_and_lines(tmp_path):
    path = _wheel_file(tmp_path / "wheel_m.dat", np.linspace(-69.0, 59.0, 200), scale=1e-3)
    with pytest.raises(ValueError) as info:
        read_profile_file(path, "wheel")
    msg = str(info.value)
    assert msg.startswith(f"{path}:3-202: the points span only 0.128")
    assert "look like metres" in msg and "millimetres" in msg


def test_same_file_in_millimetres_is_accepted(tmp_path):
    path = _wheel_file(tmp_path / "wheel_mm.dat", np.linspace(-69.0, 59.0, 200))
    prof = read_profile_file(path, "wheel")
    assert prof.meta["lines"] == (3, 202) and prof.y[-1] - prof.y[0] == pytest.approx(0.128)


def test_wheel_narrower_than_the_contact_range(tmp_path):
    path = _wheel_file(tmp_path / "narrow.dat", np.linspace(-20.0, 20.0, 81), header=1)
    with pytest.raises(ValueError) as info:
        _setup_with_wheel_file(path)
    msg = str(info.value)
    assert f"wheel.left ({path}:2-82): the wheel profile is 40.0 mm wide" in msg
    assert "50 mm for grid.dy_max = 25 mm" in msg


def test_wheel_wide_enough_for_one_grid_but_not_a_wider_one(tmp_path):
    path = _wheel_file(tmp_path / "w90.dat", np.linspace(-60.0, 30.0, 181))
    assert _setup_with_wheel_file(path).wheel_left.kind == "wheel"
    with pytest.raises(ValueError, match=r"90\.0 mm wide.*100 mm for grid\.dy_max = 50 mm"):
        _setup_with_wheel_file(path, dy_max=0.05)


def test_rail_file_narrower_than_the_contact_range(tmp_path):
    y = np.linspace(-10.0, 10.0, 41)
    path = tmp_path / "rail.dat"
    path.write_text("\n".join(f"{v:.4f} {-v * v / 600.0:.6f}" for v in y) + "\n")
    cfg = dict(SMALL, rail={"left": {"name": "R", "file": str(path)}, "right": "60E1",
                            "inclination": 0})
    with pytest.raises(ValueError, match=rf"rail\.left \({path}:1-41\): the rail profile is "
                                         r"20\.0 mm wide.*25 mm"):
        parse_setup(cfg)


@pytest.mark.parametrize(("key", "value", "shown"), [
    ("radii", [300.0, -80.0, 13.0], r"radii = \[300\.0, -80\.0, 13\.0\]"),
    ("radii", [300.0, 80.0, 0.0], r"radii = \[300\.0, 80\.0, 0\.0\]"),
    ("radii", [300.0, float("nan"), 13.0], r"radii = \[300\.0, nan, 13\.0\]"),
    ("radii", [300.0, 80.0], r"radii = \[300\.0, 80\.0\]: give 3"),
    ("radii", ["big", 80.0, 13.0], r"radii = \['big', 80\.0, 13\.0\]: give 3 numbers"),
    ("gauge_side_radii", [300.0, 88.0, -13.0], r"gauge_side_radii = \[300\.0, 88\.0, -13\.0\]"),
    ("x_arcs", [0.0, 25.0], r"x_arcs = \[0\.0, 25\.0\]"),
    ("x_arcs", [25.0, 9.0], r"x_arcs = \[25\.0, 9\.0\]: the first arc must end before"),
])
def test_bad_rail_arcs_name_the_field_and_value(key, value, shown):
    with pytest.raises(ValueError, match=rf"^rail\.left\.{shown}"):
        make_profile({"name": "60E1", key: value}, "rail", field="rail.left")


def test_bad_rail_arcs_in_a_contact_config():
    cfg = dict(SMALL, rail={"left": "60E1", "right": {"name": "60E1", "radii": [-300, 80, 13]},
                            "inclination": 40})
    with pytest.raises(ValueError, match=r"^rail\.right\.radii = \[-300, 80, 13\]"):
        parse_setup(cfg)
