"""Episode parameters drawn from a preset, and the Simulator that runs the episode.

``EpisodeFactory.draw(rng, options)`` draws, in a fixed order, the load case, speed,
suspension wear cases, contact (conicity) case, friction coefficient, track, irregularity
seed and the initial disturbance; ``options`` (the ``reset(options=...)`` mapping) can fix
any of them. ``EpisodeFactory.simulator(params)`` returns a reset Simulator for those
parameters with the disturbance applied (from a small cache of Simulators per wagon
configuration: the static equilibrium is computed on ideal track, since kicks and
irregularities start ahead of the leading wheelset, so a cached Simulator gives bit for bit
the trajectory of a fresh one).
"""

from __future__ import annotations

import copy
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import gymnasium
import numpy as np

from wagon_env.config import ConfigError, check_range, load_yaml, set_path
from wagon_env.envs.presets import MIN_TRACK_FEATURE_START, ROUTE_SPEED
from wagon_env.sim import layout as L
from wagon_env.sim.simulator import Simulator
from wagon_env.track.routes import RouteSpec, expand_generator
from wagon_env.track.track import build_track, validate_track_config
from wagon_env.vehicle.params import check_speed, load_config, pack_friction
from wagon_env.vehicle.parts import build_contact

PARAM_KEYS = ("load_case", "speed", "suspension_longitudinal", "suspension_lateral",
              "contact_combination", "mu", "track", "track_seed", "disturbance_kind",
              "disturbance_amplitude", "disturbance_position", "disturbance_length")
_CACHE_SIZE = 32  # Simulators without their own contact tables: about 1 MB each
MAX_REDRAWS = 20


def damper_overrides(mode: str) -> dict[str, Any]:
    """Wagon-config overrides of the damper block for an env damper mode."""
    if mode == "semi-active":
        return {"dampers.mode": "semi-active", "dampers.passive_base": False}
    return {"dampers.mode": "active", "dampers.passive_base": mode == "active+passive"}


class EpisodeFactory:
    """Validates a preset against the wagon/track configs and builds episodes from it."""

    def __init__(self, spec: Mapping[str, Any], record: bool = False) -> None:
        self.spec = spec
        self.record = record
        rnd = spec["randomise"]
        base_over = {**spec["wagon_overrides"], **damper_overrides(spec["damper_mode"])}
        self._wagons: dict[str, dict[str, Any]] = {}
        for name in rnd["load_case"]:
            try:
                self._wagons[name] = load_config(name, base_over)
            except ConfigError as exc:
                raise ConfigError(f"randomise.load_case {name!r}: {exc}") from None
        self.n_substeps: dict[str, int] = {}
        period = spec["control_period"]
        for name, cfg in self._wagons.items():
            dt = float(cfg["simulation"]["dt"])
            n = int(round(period / dt))
            if n < 1 or abs(n * dt - period) > 1e-9 * period:
                raise ConfigError(f"control_period = {period} s must be a whole multiple of the "
                                  f"simulation step dt = {dt} s of load case {name!r}")
            self.n_substeps[name] = n
        if len(set(self.n_substeps.values())) != 1:
            raise ConfigError(f"randomise.load_case: all load cases must share one simulation "
                              f"step dt (got {self.n_substeps})")
        self.substeps = next(iter(self.n_substeps.values()))
        self.dt = period / self.substeps
        self._tracks = {name: load_yaml(name, folder="tracks") for name in rnd["track"]}
        self._contacts: dict[str, Any] = {}  # combination -> ContactArrays (shared tables)
        self._check_cases()
        self._check_tracks()
        self._cache: OrderedDict[tuple, Any] = OrderedDict()
        self._failed: dict[tuple, str] = {}

    # ------------------------------------------------------------------ validation
    def _check_cases(self) -> None:
        """Each listed suspension / contact case and mu bound must resolve for each wagon;
        the contact tables of each combination are loaded once (built and disk-cached on
        first use) and shared by every Simulator of that combination."""
        rnd = self.spec["randomise"]
        fields = {"suspension_longitudinal": "suspension_cases.longitudinal",
                  "suspension_lateral": "suspension_cases.lateral",
                  "contact_combination": "contact.combination"}
        for cfg in self._wagons.values():
            for key, path in fields.items():
                for value in rnd[key] or []:
                    try:
                        load_config(copy.deepcopy(cfg), {path: value})
                    except ConfigError as exc:
                        raise ConfigError(f"randomise.{key} {value!r}: {exc}") from None
            for mu in rnd["mu"] or ():
                load_config(copy.deepcopy(cfg), {"contact.mu": mu})
        names = set(rnd["contact_combination"] or []) | {
            cfg["contact"]["combination"] for cfg in self._wagons.values()}
        for combo in sorted(names):
            try:
                self._contacts[combo] = build_contact({"contact": {"combination": combo}},
                                                      progress=False)
            except ConfigError as exc:
                raise ConfigError(f"contact combination {combo!r}: {exc}") from None

    def route(self, params: Mapping[str, Any]) -> RouteSpec:
        """Speed limits of the episode's track (routes.py ``RouteSpec``: its speed windows and
        the route speed; a random route drawn with the episode's ``track_seed``)."""
        cfg = self.track_config(params)
        if "generator" in cfg:
            cfg = expand_generator(cfg, params["track_seed"])
        return validate_track_config(cfg)["route"]

    def _check_speeds(self, name: str, params: Mapping[str, Any]) -> None:
        """The preset's speeds on a route: ``randomise.speed: route`` needs the route's speed;
        fixed speeds or a speed band on a track with a ``route`` (or ``generator``) block
        must lie in the route's speed window (cant deficiency / excess limits), unless
        ``randomise.speed_on_routes: route`` runs the routes at their own speed."""
        raw = self._tracks[name]
        speed = self.spec["randomise"]["speed"]
        if speed != ROUTE_SPEED and not self._is_route(name):
            return
        if self.spec["randomise"]["speed_on_routes"] == ROUTE_SPEED:
            speed = ROUTE_SPEED  # a route (or random route): its own speed
        route = self.route({**params, "track_seed": None})
        if speed != ROUTE_SPEED and "generator" in raw:
            raise ConfigError(f"randomise.speed = [{speed[0]:g}, {speed[1]:g}] m/s on the "
                              f"random route {name!r}: its curves are drawn for its own "
                              "speed; use randomise.speed: route (or "
                              "randomise.speed_on_routes: route to mix it with tangent tracks)")
        if speed == ROUTE_SPEED:
            if route.speed is None:
                raise ConfigError(f"randomise.speed = 'route': track {name!r} gives no "
                                  "route.speed")
            return
        lo, hi = route.speed_window
        if speed[0] < lo - 1e-9 or speed[1] > hi + 1e-9:
            raise ConfigError(f"randomise.speed = [{speed[0]:g}, {speed[1]:g}] m/s on route "
                              f"{name!r}: outside its speed window [{lo:g}, {hi:g}] m/s (cant "
                              "deficiency / excess and line speed limits); use 'route' for "
                              "the route's own speed")

    def _is_route(self, name: str) -> bool:
        """Whether track ``name`` has a speed rule (a ``route`` or ``generator`` block)."""
        return "route" in self._tracks[name] or "generator" in self._tracks[name]

    def _check_tracks(self) -> None:
        for name in self._tracks:
            dist = self.spec["disturbance"]
            lo, hi = dist["position"]
            for pos in {lo, hi}:
                params = {"track": name, "disturbance_kind": dist["kind"],
                          "disturbance_amplitude": dist["amplitude"][1],
                          "disturbance_position": pos, "disturbance_length": dist["length"]}
                try:
                    validate_track_config(self.track_config(params))
                except ConfigError as exc:
                    raise ConfigError(f"track {name!r} with the disturbance: {exc}") from None
            self._check_speeds(name, params)

    # ------------------------------------------------------------------ drawing
    def draw(self, rng: np.random.Generator, options: Mapping[str, Any] | None = None
             ) -> dict[str, Any]:
        """Episode parameters drawn from the preset ranges, then fixed by ``options``."""
        rnd = self.spec["randomise"]
        dist = self.spec["disturbance"]

        def choice(values: list[str] | None) -> str | None:
            if values is None:
                return None
            return values[int(rng.integers(len(values)))] if len(values) > 1 else values[0]

        def uniform(bounds: tuple[float, float] | None) -> float | None:
            if bounds is None:
                return None
            lo, hi = bounds
            return float(lo + (hi - lo) * rng.random()) if hi > lo else float(lo)

        params: dict[str, Any] = {
            "load_case": choice(rnd["load_case"]),
            "speed": None if rnd["speed"] == ROUTE_SPEED else uniform(rnd["speed"]),
            "suspension_longitudinal": choice(rnd["suspension_longitudinal"]),
            "suspension_lateral": choice(rnd["suspension_lateral"]),
            "contact_combination": choice(rnd["contact_combination"]),
            "mu": uniform(rnd["mu"]),
            "track": choice(rnd["track"]),
        }
        seeds = rnd["track_seed"]
        params["track_seed"] = None if seeds is None else int(
            rng.integers(seeds[0], seeds[1] + 1))
        amp = uniform(dist["amplitude"])
        if dist["random_sign"] and rng.random() < 0.5:
            amp = -amp
        params["disturbance_kind"] = dist["kind"]
        params["disturbance_amplitude"] = amp
        params["disturbance_position"] = uniform(dist["position"])
        params["disturbance_length"] = dist["length"]
        if options:
            self._apply_options(params, options)
        if (rnd["speed_on_routes"] == ROUTE_SPEED and self._is_route(params["track"])
                and "speed" not in (options or {})):
            params["speed"] = None  # the band was drawn all the same: one random stream
        if params["speed"] is None:  # the route's speed, once track and seed are known
            params["speed"] = self.route(params).speed
        return params

    def _apply_options(self, params: dict[str, Any], options: Mapping[str, Any]) -> None:
        unknown = sorted(set(options) - set(PARAM_KEYS))
        if unknown:
            raise ValueError(f"reset options: unknown keys {unknown}; allowed {list(PARAM_KEYS)}")
        for key, value in options.items():
            if key == "speed":
                value = check_speed(value, "options.speed")
            elif key == "mu":
                value = check_range("options.mu", value, 0.05, 0.8, "-")
            elif key == "track_seed":
                if value is not None and (isinstance(value, bool) or not isinstance(value, int)
                                          or value < 0):
                    raise ValueError(f"options.track_seed = {value!r} must be a non-negative "
                                     "integer or None")
            elif key == "load_case" and value not in self._wagons:
                raise ValueError(f"options.load_case = {value!r} is not one of the preset's "
                                 f"load cases {sorted(self._wagons)}")
            elif key == "track" and value not in self._tracks:
                raise ValueError(f"options.track = {value!r} is not one of the preset's tracks "
                                 f"{sorted(self._tracks)}")
            elif key == "disturbance_amplitude":
                value = check_range("options.disturbance_amplitude", value, -0.03, 0.03, "m")
            elif key == "disturbance_position":
                value = check_range("options.disturbance_position", value,
                                    MIN_TRACK_FEATURE_START, 1.0e4, "m")
            params[key] = value
        validate_track_config(self.track_config(params))

    # ------------------------------------------------------------------ building
    def wagon_config(self, params: Mapping[str, Any], validate: bool = True
                     ) -> dict[str, Any]:
        """Wagon config of an episode (a fresh copy), validated unless ``validate=False``
        (the Simulator validates what it is given anyway)."""
        cfg = copy.deepcopy(self._wagons[params["load_case"]])
        for key, path in (("suspension_longitudinal", "suspension_cases.longitudinal"),
                          ("suspension_lateral", "suspension_cases.lateral"),
                          ("contact_combination", "contact.combination"), ("mu", "contact.mu")):
            if params.get(key) is not None:
                set_path(cfg, path, params[key])
        return load_config(cfg) if validate else cfg

    def track_config(self, params: Mapping[str, Any]) -> dict[str, Any]:
        """Track config of an episode: the named track, irregularities moved to start at
        ``track.irregularity_start``, plus the kick when the disturbance is a kick."""
        cfg = copy.deepcopy(self._tracks[params["track"]])
        if cfg.get("irregularities") is not None:
            start = max(float(cfg["irregularities"].get("start", cfg.get("s0", 0.0))),
                        self.spec["track"]["irregularity_start"])
            cfg["irregularities"]["start"] = start
        if params["disturbance_kind"] == "kick" and params["disturbance_amplitude"] != 0.0:
            kicks = list(cfg.get("kicks") or [])
            kicks.append({"position": float(params["disturbance_position"]),
                          "length": float(params["disturbance_length"]),
                          "amplitude": float(params["disturbance_amplitude"]), "shape": "bump"})
            cfg["kicks"] = kicks
        for k in cfg.get("kicks") or []:
            if float(k["position"]) < MIN_TRACK_FEATURE_START:
                raise ConfigError(f"track {params['track']!r}: kick at {k['position']} m starts "
                                  f"before {MIN_TRACK_FEATURE_START} m (inside the wagon at "
                                  "the start; the static equilibrium needs ideal track there)")
        return cfg

    def episode(self, rng: np.random.Generator, options: Mapping[str, Any] | None = None
                ) -> tuple[dict[str, Any], Any, np.ndarray]:
        """Draw an episode and build its Simulator: ``(params, sim, x_static)``.

        Parameters whose static equilibrium does not converge are drawn again (from the same
        generator, so still deterministic), at most ``MAX_REDRAWS`` times, with a warning;
        ``params["redraws"]`` counts them.
        """
        failures: list[str] = []
        for _ in range(MAX_REDRAWS + 1):
            params = self.draw(rng, options)
            try:
                sim, x_static = self.simulator(params)
            except RuntimeError as exc:  # static equilibrium did not converge
                failures.append(f"{params}: {exc}")
                gymnasium.logger.warn(f"episode redrawn, no static equilibrium for {params}: "
                                      f"{exc}")
                continue
            params["redraws"] = len(failures)
            return params, sim, x_static
        raise RuntimeError(f"no static equilibrium in {MAX_REDRAWS + 1} draws; last: "
                           f"{failures[-1]}")

    def simulator(self, params: Mapping[str, Any]) -> tuple[Any, np.ndarray]:
        """A reset Simulator for the episode, with the initial disturbance applied, and the
        static equilibrium state (before the disturbance)."""
        # mu only scales the creep forces (P[MU]); the static equilibrium (creep off) and
        # the contact tables do not depend on it, so one cached Simulator serves every mu
        key = (params["load_case"], params["suspension_longitudinal"],
               params["suspension_lateral"], params["contact_combination"], params["track"])
        if key in self._failed:
            raise RuntimeError(self._failed[key])
        track_cfg = self.track_config(params)
        sim = self._cache.get(key)
        if sim is None:
            cfg = self.wagon_config(params, validate=False)
            combo = cfg["contact"]["combination"]
            sim = Simulator(cfg, speed=params["speed"], track=track_cfg, record=self.record,
                            track_seed=params["track_seed"], contact=self._contacts.get(combo))
            self._contacts.setdefault(combo, sim.contact)  # one copy of the tables per combo
            try:
                sim.reset()
            except RuntimeError as exc:  # no static equilibrium: remembered, not cached
                self._failed[key] = str(exc)
                raise
            self._cache[key] = sim
            while len(self._cache) > _CACHE_SIZE:
                self._cache.popitem(last=False)
        else:
            self._cache.move_to_end(key)
            sim.track = build_track(track_cfg, seed=params["track_seed"])
            sim.speed = params["speed"]
        if params["mu"] is not None:
            sim.config["contact"]["mu"] = params["mu"]
            pack_friction(sim.P, sim.config["contact"])
        x_static = sim.reset()
        if params["disturbance_kind"] == "initial_state":
            sim.set_state(initial_offset(sim.x, params["disturbance_amplitude"]))
        return sim, x_static


def initial_offset(x: np.ndarray, amplitude: float) -> np.ndarray:
    """State with both wheelsets and their leaf springs shifted laterally by ``amplitude``."""
    x = x.copy()
    for w in range(L.N_WS):
        x[L.ws(w, L.WS_Y)] += amplitude
        for side in range(2):
            x[L.ls(2 * w + side, L.LS_Y)] += amplitude
    return x
