"""Alias of :mod:`wagon_env.vehicle.pindex` (the parameter layout lives with its packing).

Kept only until ``wagon_env/analysis`` imports ``wagon_env.vehicle.pindex`` directly; remove it
then. New code imports ``from wagon_env.vehicle import pindex as p``.
"""

from wagon_env.vehicle.pindex import *  # noqa: F403
