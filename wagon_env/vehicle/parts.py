"""Resolve the named parts of a wagon config that live in other modules' tables."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from wagon_env.config import load_yaml
from wagon_env.contact import load_contact_model
from wagon_env.contact.geometry import (
    G_ANGLE,
    G_KHERTZ,
    N_FIELDS,
    N_POINTS,
    wheel_contact_geometry,
)
from wagon_env.contact.model import parse_setup
from wagon_env.vehicle.pindex import N_MEMORY


@dataclass
class ContactArrays:
    """The contact tables of a wagon config and the nominal values the simulator needs."""

    geo: np.ndarray
    creep: np.ndarray
    r0: float
    b0: float
    nominal_hertz_constant: float
    nominal_contact_angle: float
    model: Any


def build_contact(cfg: Mapping[str, Any], progress: bool = True) -> ContactArrays:
    """Load (or build and cache) the contact tables of ``contact.combination``."""
    model = load_contact_model(cfg["contact"]["combination"], progress=progress)
    out = np.zeros((N_POINTS, N_FIELDS))
    wheel_contact_geometry(model.geo, 1.0, 0.0, 0.0, out)
    return ContactArrays(model.geo, model.creep, model.r0, model.b0, float(out[0, G_KHERTZ]),
                         float(out[0, G_ANGLE]), model)


def contact_constants(cfg: Mapping[str, Any], contact: ContactArrays | None = None
                      ) -> tuple[float, float]:
    """(nominal rolling radius r0 [m], shear modulus G [Pa]) of the wagon's contact
    combination: the one source of both for the parameter vector. From the built tables when
    given, else from the validated contact setup (profiles read, no tables built)."""
    if contact is not None:
        return float(contact.r0), float(contact.model.G)
    setup = parse_setup(load_yaml(cfg["contact"]["combination"], folder="contact"))
    return 0.5 * (setup.radius_left + setup.radius_right), float(setup.G)


def memory_size() -> int:
    """Length of the friction-memory array of the whole wagon."""
    return N_MEMORY
