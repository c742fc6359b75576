"""Routes in the env (issue 18 items 1, 5): route presets run at their route's speed (a
random route's drawn speed), fixed speeds must fit the route's speed window, and set_speed
works on routes."""

from __future__ import annotations

import gymnasium
import numpy as np
import pytest

from wagon_env.config import ConfigError
from wagon_env.envs import ENV_ID
from wagon_env.track.track import build_track


@pytest.mark.parametrize("preset", ["route_mainline", "route_small_radius"])
def test_route_presets_run_at_the_route_speed_with_the_wear_term_on(preset: str) -> None:
    env = gymnasium.make(ENV_ID, preset=preset)
    _, info = env.reset(seed=0)
    route = env.unwrapped.sim.track.route
    assert info["speed"] == pytest.approx(route.speed)
    lo, hi = route.speed_window
    assert lo <= info["speed"] <= hi
    assert env.unwrapped.reward_weights["wear"] > 0.0
    # the episode covers the route: distance budget / speed
    assert info["max_steps"] * info["speed"] * 0.01 >= env.unwrapped.preset["episode"][
        "distance"] - 1e-6
    env.close()


def test_training_routes_draw_route_and_speed_from_the_seed() -> None:
    env = gymnasium.make(ENV_ID, preset="train_routes")
    speeds, lengths = [], []
    for seed in (0, 1, 0):
        _, info = env.reset(seed=seed)
        track = env.unwrapped.sim.track
        lo, hi = track.route.speed_window
        assert lo - 1e-9 <= info["speed"] <= hi + 1e-9  # every curve's window holds it
        assert 60 / 3.6 - 1e-3 <= info["speed"] <= 100 / 3.6 + 1e-3
        ts = info["episode_params"]["track_seed"]
        again = build_track("route_random", seed=ts)
        assert again.spec["sections"] == track.spec["sections"]  # same route (kick aside)
        assert again.route.speed == pytest.approx(info["speed"])
        speeds.append(info["speed"])
        lengths.append(track.s[-1])
    assert speeds[0] == speeds[2] and lengths[0] == lengths[2]
    assert speeds[0] != speeds[1]
    env.close()


def test_fixed_speed_outside_the_route_window_is_refused() -> None:
    with pytest.raises(ConfigError, match="speed window"):
        gymnasium.make(ENV_ID, preset="route_small_radius",
                       randomise={"speed": [20.0, 30.0]})  # 108 km/h > 99 km/h (R450)
    gymnasium.make(ENV_ID, preset="route_small_radius", randomise={"speed": 20.0}).close()
    with pytest.raises(ConfigError, match="use randomise.speed: route"):
        gymnasium.make(ENV_ID, preset="train_routes", randomise={"speed": 20.0})
    with pytest.raises(ConfigError, match="gives no route.speed"):
        gymnasium.make(ENV_ID, preset="laden_120", randomise={"speed": "route"})


def test_set_speed_on_a_route_changes_the_distance_run_per_step() -> None:
    env = gymnasium.make(ENV_ID, preset="route_mainline", disturbance={"kind": "none"})
    _, info = env.reset(seed=2, options={"load_case": "kbps_laden"})
    assert info["episode_params"]["load_case"] == "kbps_laden"
    d0 = env.step(np.zeros(6))[4]["distance"]
    env.unwrapped.set_speed(15.0)
    d1 = env.step(np.zeros(6))[4]["distance"]
    assert d1 - d0 == pytest.approx(15.0 * 0.01, rel=1e-9)
    env.close()
