"""Train PPO with RLlib (new API stack) on the batched damping env, locally or on a Ray cluster.

    wagon-env train --framework rllib --algo ppo --preset train_laden --timesteps 200000 \
        --out runs/rllib_ppo [--env-runners 2] [--n-envs 8] [--ray-address auto]

The env is registered for the runners (``ray.tune.register_env``) with a creator that maps
``env_config`` to the env's keyword arguments (``preset``, ``episode``, ``overrides``, ...);
each env runner builds the native batched vector env through Gymnasium's
``vector_entry_point`` (``gym_env_vectorize_mode="vector_entry_point"``: RLlib calls the
creator with ``num_envs``), runs numba single-threaded (``NUMBA_NUM_THREADS=1`` in the job's
runtime env) and, before the runners start, every node warms the env's tables and kernels
(:func:`wagon_env.warm.warm_cache`). Hyperparameters: ``configs/agents/ppo_rllib.yml``.

Writes under ``--out``: ``checkpoint/`` (the final algorithm checkpoint),
``checkpoints/step_<n>/`` (every ``--checkpoint-freq`` env steps), ``progress.csv`` (per
iteration: env steps, mean episode return, wall time), ``training_curve.png`` and
``config.yml`` (the resolved settings). :class:`RLlibPolicy` plays a checkpoint with the
project's ``predict`` convention (``agents.policies``), so ``wagon-env evaluate --policies
rllib:runs/rllib_ppo`` scores it like any other policy.

RLlib trains on the env's scaled observations as they are (no observation filter), so the
checkpoint's RLModule alone is the policy. Of ``wagon-env train``'s options, ``--eval-freq``,
``--eval-episodes``, ``--tensorboard``, ``--device`` and ``--verbose`` are SB3's (RLlib logs
its own results); ``--resume`` is refused.
"""

from __future__ import annotations

import argparse
import csv
import functools
import inspect
import io
import time
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from agents.hyperparams import check_hyperparameter_values, parse_json_option
from agents.model_layout import preset_layout, write_layout
from wagon_env.config import config_path, deep_merge
from wagon_env.io import atomic_savefig, atomic_write_text
from wagon_env.yaml_load import read_yaml

ALGOS = ("ppo",)
#: the env's name in RLlib's registry (the runners look the creator up by it)
RLLIB_ENV = "wagon_env_damping"
#: where the RLModule of the single policy sits inside an algorithm checkpoint
MODULE_DIR = Path("learner_group", "learner", "rl_module", "default_policy")
CONFIG_BLOCKS = ("timesteps", "env_kwargs", "env_runners", "training", "model")
PROGRESS_COLUMNS = ("iteration", "env_steps", "episode_return_mean", "episodes", "wall_time_s")
RLLIB_INSTALL = ("--framework rllib needs the optional RLlib extra: pip install -e "
                 "\".[rllib]\" (it pins ray's gymnasium version, see the README)")


def import_rllib() -> Any:
    """``ray.rllib`` or a ModuleNotFoundError saying how to install it."""
    try:
        import ray.rllib  # noqa: F401
        from ray.rllib.algorithms import ppo
    except ImportError as exc:
        raise ModuleNotFoundError(RLLIB_INSTALL) from exc
    return ppo


def make_env(env_config: Mapping[str, Any]) -> Any:
    """RLlib's env creator: ``env_config`` are the env's keyword arguments; with
    ``num_envs`` (RLlib's vector entry point) the batched vector env of that many wagons,
    else one single env."""
    kwargs = dict(env_config)
    num_envs = kwargs.pop("num_envs", None)
    if num_envs is None:
        from wagon_env.envs.damping import WagonDampingEnv

        return WagonDampingEnv(**kwargs)
    from wagon_env.envs.vector import WagonDampingVectorEnv

    return WagonDampingVectorEnv(num_envs=int(num_envs), **kwargs)


def load_config(path: str | Path | None = None) -> dict[str, Any]:
    """The RLlib hyperparameter file (default ``configs/agents/ppo_rllib.yml``), its blocks
    checked; :func:`resolve` checks the values, then each key against RLlib (needs ray)."""
    path = Path(path or config_path("ppo_rllib", "agents"))
    doc = read_yaml(path, "RLlib config") or {}
    if not isinstance(doc, Mapping):
        raise ValueError(f"RLlib config {path}: expected a mapping of {CONFIG_BLOCKS}")
    for key in doc:
        if key not in CONFIG_BLOCKS:
            raise ValueError(f"RLlib config {path}: unknown block {key!r}; allowed: "
                             f"{', '.join(CONFIG_BLOCKS)}")
    cfg = {"timesteps": int(float(doc.get("timesteps", 200_000))),
           **{k: dict(doc.get(k) or {}) for k in CONFIG_BLOCKS[1:]}}
    return cfg


def check_keys(cfg: Mapping[str, Any], path: str | Path) -> None:
    """Reject a key that ``PPOConfig.env_runners`` / ``.training`` or ``DefaultModelConfig``
    does not take, with the closest valid name."""
    import dataclasses
    import difflib

    ppo = import_rllib()
    from ray.rllib.algorithms.algorithm_config import AlgorithmConfig
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    valid = {
        "env_runners": set(inspect.signature(AlgorithmConfig.env_runners).parameters),
        "training": set(inspect.signature(ppo.PPOConfig.training).parameters)
        | set(inspect.signature(AlgorithmConfig.training).parameters),
        "model": {f.name for f in dataclasses.fields(DefaultModelConfig)},
    }
    for block, names in valid.items():
        names -= {"self", "kwargs"}
        for key in cfg.get(block, {}):
            if key not in names:
                close = difflib.get_close_matches(key, sorted(names), n=1)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                raise ValueError(f"RLlib config {path}: {block}.{key} is not an RLlib "
                                 f"setting{hint}")


def algo_config(cfg: Mapping[str, Any], seed: int = 0) -> Any:
    """The PPOConfig of a resolved config (the env registered under :data:`RLLIB_ENV`)."""
    ppo = import_rllib()
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    runners = {"num_cpus_per_env_runner": 1, **cfg["env_runners"],
               "gym_env_vectorize_mode": "vector_entry_point"}
    return (ppo.PPOConfig()
            .environment(RLLIB_ENV, env_config=dict(cfg["env_kwargs"]))
            .env_runners(**runners)
            .learners(num_learners=0)
            .training(**cfg["training"])
            .rl_module(model_config=DefaultModelConfig(**cfg["model"]))
            .debugging(seed=seed))


def resolve(config: str | Path | None = None, *, preset: str | None = None,
            env_kwargs: Mapping[str, Any] | None = None, timesteps: int | None = None,
            n_envs: int | None = None, env_runners: int | None = None,
            hyperparams: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The config file with the command line's overrides applied and checked."""
    cfg = load_config(config)
    cfg["env_kwargs"] = deep_merge(cfg["env_kwargs"], dict(env_kwargs or {}))
    if preset is not None:
        cfg["env_kwargs"]["preset"] = preset
    cfg["env_kwargs"].setdefault("preset", "train_laden")
    if timesteps is not None:
        cfg["timesteps"] = int(timesteps)
    if n_envs is not None:
        cfg["env_runners"]["num_envs_per_env_runner"] = int(n_envs)
    if env_runners is not None:
        cfg["env_runners"]["num_env_runners"] = int(env_runners)
    cfg["training"].update(hyperparams or {})
    check_hyperparameter_values(f"RLlib config {config or 'ppo_rllib'}: training",
                                cfg["training"])
    for name, val in (("--timesteps", cfg["timesteps"]),
                      ("num_envs_per_env_runner",
                       cfg["env_runners"].get("num_envs_per_env_runner", 1))):
        if not isinstance(val, int) or val < 1:
            raise ValueError(f"{name} = {val!r}: must be an integer >= 1")
    if int(cfg["env_runners"].get("num_env_runners", 0)) < 0:
        raise ValueError(f"num_env_runners = {cfg['env_runners']['num_env_runners']}: "
                         "must be >= 0")
    check_keys(cfg, f"{config or config_path('ppo_rllib', 'agents')} + --hyperparams")
    from wagon_env.envs.presets import load_preset

    kwargs = dict(cfg["env_kwargs"])  # a bad preset or env key fails here, before Ray starts
    name, dotted = kwargs.pop("preset"), kwargs.pop("overrides", None)
    load_preset(name, kwargs, dotted)
    return cfg


def warm_env(preset: str) -> dict[str, float]:
    """The warm-up each node runs before the runners: the preset's tables and kernels."""
    from wagon_env.warm import warm_cache

    return warm_cache(presets=[preset])


def train_rllib(algo: str = "ppo", *, out: str | Path = "runs/rllib", seed: int = 0,
                config: str | Path | None = None, preset: str | None = None,
                env_kwargs: Mapping[str, Any] | None = None, timesteps: int | None = None,
                n_envs: int | None = None, env_runners: int | None = None,
                hyperparams: Mapping[str, Any] | None = None, address: str | None = None,
                num_cpus: int | None = None, checkpoint_freq: int = 50_000,
                progress: bool = True) -> Path:
    """Train until ``timesteps`` env steps; returns the final checkpoint folder. ``address``
    None starts a private local Ray instance of ``num_cpus`` CPUs (stopped at the end),
    ``"auto"`` / ``"host:port"`` joins a cluster."""
    if algo not in ALGOS:
        raise ValueError(f"--framework rllib: algo {algo!r} is not supported; choose one of "
                         f"{', '.join(ALGOS)}")
    cfg = resolve(config, preset=preset, env_kwargs=env_kwargs, timesteps=timesteps,
                  n_envs=n_envs, env_runners=env_runners, hyperparams=hyperparams)
    from tqdm.auto import tqdm

    from wagon_env.executor import RayExecutor

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    executor = RayExecutor(address, num_cpus=num_cpus,
                           warm=functools.partial(warm_env, cfg["env_kwargs"]["preset"]))
    rows: list[dict[str, Any]] = []
    algorithm = None
    with executor:
        try:
            executor.start()
            nodes = executor.warm_nodes()
            from ray.tune.registry import register_env

            register_env(RLLIB_ENV, make_env)
            algorithm = algo_config(cfg, seed).build_algo()
            resolved = {"framework": "rllib", "algo": algo, "seed": seed, "ray_nodes": nodes,
                        "warm_and_build_s": round(time.perf_counter() - t0, 3), **cfg}
            atomic_write_text(out / "config.yml", yaml.safe_dump(resolved, sort_keys=False))
            write_layout(out, preset_layout(cfg["env_kwargs"]["preset"], {
                k: v for k, v in cfg["env_kwargs"].items() if k != "preset"}))
            bar = tqdm(total=cfg["timesteps"], unit="step", disable=not progress)
            steps, next_ckpt = 0, checkpoint_freq
            while steps < cfg["timesteps"]:
                result = algorithm.train()
                steps = int(result.get("num_env_steps_sampled_lifetime", steps))
                runners = result.get("env_runners", {})
                rows.append({"iteration": len(rows) + 1, "env_steps": steps,
                             "episode_return_mean": float(runners.get("episode_return_mean",
                                                                      np.nan)),
                             "episodes": int(runners.get("num_episodes_lifetime", 0)),
                             "wall_time_s": round(time.perf_counter() - t0, 3)})
                write_progress(out, rows)
                bar.update(steps - bar.n)
                bar.set_postfix_str(f"return {rows[-1]['episode_return_mean']:.3g}")
                if checkpoint_freq > 0 and steps >= next_ckpt:
                    algorithm.save_to_path(str((out / "checkpoints" / f"step_{steps}").resolve()))
                    next_ckpt = steps + checkpoint_freq
            bar.close()
            final = Path(algorithm.save_to_path(str((out / "checkpoint").resolve())))
        finally:
            if algorithm is not None:
                algorithm.stop()
            if rows:
                write_progress(out, rows)
                training_curve(out)
    return final


def write_progress(out: Path, rows: list[dict[str, Any]]) -> Path:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=PROGRESS_COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return atomic_write_text(out / "progress.csv", buf.getvalue())


def read_progress(run_dir: str | Path) -> dict[str, np.ndarray]:
    """Columns of a run's ``progress.csv`` as float arrays."""
    with open(Path(run_dir) / "progress.csv", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    return {c: np.array([float(r[c]) for r in rows]) for c in PROGRESS_COLUMNS}


def training_curve(run_dir: str | Path) -> Path:
    """PNG of the mean training-episode return per iteration against env steps."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    p = read_progress(run_dir)
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    ax.plot(p["env_steps"], p["episode_return_mean"], "o-", ms=3,
            label="mean return of the iteration's training episodes")
    ax.set_xlabel("env steps (10 ms each)")
    ax.set_ylabel("episode return")
    ax.set_title(f"RLlib PPO learning curve: {Path(run_dir).name}", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    path = atomic_savefig(fig, Path(run_dir) / "training_curve.png", dpi=90)
    plt.close(fig)
    return path


# --------------------------------------------------------------------- policy adapter
def checkpoint_module_dir(spec: str | Path) -> Path:
    """The RLModule folder of ``rllib:PATH`` (PATH: a checkpoint, or a run folder with
    ``checkpoint/``); ValueError naming the path if there is none."""
    from agents.policies import RLLIB_PREFIX

    text = str(spec)
    path = Path(text.removeprefix(RLLIB_PREFIX))
    for ckpt in (path, path / "checkpoint"):
        if (ckpt / MODULE_DIR).is_dir():
            return ckpt / MODULE_DIR
    raise ValueError(f"--policies: {str(path)!r} is not an RLlib checkpoint (no "
                     f"{MODULE_DIR} in it or in its checkpoint/)")


def training_env_settings(spec: str | Path) -> dict[str, Any]:
    """The env settings (``agents.policies.MODEL_ENV_KEYS``: observation set, control
    period, damper mode) of the preset the run of checkpoint ``spec`` trained on (its
    ``config.yml``), so an evaluation feeds the policy what it was trained on; ``{}``
    without a run config."""
    from agents.policies import MODEL_ENV_KEYS
    from wagon_env.envs.presets import load_preset

    ckpt = checkpoint_module_dir(spec).parents[len(MODULE_DIR.parts) - 1]
    cfg = next((d / "config.yml" for d in (ckpt.parent, ckpt.parent.parent)
                if (d / "config.yml").is_file()), None)
    if cfg is None:
        return {}
    kwargs = dict((read_yaml(cfg, "run config") or {}).get("env_kwargs") or {})
    name, dotted = kwargs.pop("preset", "train_laden"), kwargs.pop("overrides", None)
    preset = load_preset(name, kwargs, dotted)
    return {k: preset[k] for k in MODEL_ENV_KEYS}


class RLlibPolicy:
    """An RLlib checkpoint's RLModule with ``predict(obs) -> (action, state)`` (the
    project's policy convention): the mean action when deterministic, a sample of the
    action distribution otherwise, clipped to [-1, 1]."""

    def __init__(self, module: Any, layout: Mapping[str, Any] | None = None,
                 source: str = "the RLlib checkpoint") -> None:
        self.module = module
        #: the env layout the run trained on (``agents.model_layout``; None: no layout.json)
        self.layout = None if layout is None else dict(layout)
        self.source = source

    @classmethod
    def load(cls, spec: str | Path) -> RLlibPolicy:
        from agents.model_layout import layout_above

        folder = checkpoint_module_dir(spec)
        import_rllib()
        from ray.rllib.core.rl_module.rl_module import RLModule

        run = Path(str(spec).removeprefix("rllib:"))
        return cls(RLModule.from_checkpoint(str(folder.resolve())), layout_above(run),
                   str(spec))

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        import torch

        from agents.policies import batch_obs

        batch, single = batch_obs(obs)
        with torch.no_grad():
            out = self.module.forward_inference(
                {"obs": torch.from_numpy(batch.astype(np.float32))})
            dist = self.module.get_inference_action_dist_cls().from_logits(
                out["action_dist_inputs"])
            act = (dist.to_deterministic() if deterministic else dist).sample().numpy()
        act = np.clip(act, -1.0, 1.0).astype(np.float32)
        return (act[0] if single else act), state


def load_policy(spec: str | Path) -> RLlibPolicy:
    """``rllib:PATH`` as a policy (:class:`RLlibPolicy`)."""
    try:
        return RLlibPolicy.load(spec)
    except ModuleNotFoundError as exc:
        raise ValueError(str(exc)) from None


# --------------------------------------------------------------------- command line
def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The RLlib options of ``wagon-env train`` (beside its common ones)."""
    group = parser.add_argument_group("--framework rllib")
    group.add_argument("--env-runners", type=int, default=None,
                       help="RLlib env-runner actors (default: the config's)")
    group.add_argument("--ray-address", default=None, metavar="auto|ADDRESS",
                       help="Ray cluster to join; default: a private local instance")
    group.add_argument("--num-cpus", type=int, default=None,
                       help="CPUs of the private local instance (default: every core)")


def run(args: argparse.Namespace) -> int:
    """``wagon-env train --framework rllib``."""
    if args.resume is not None:
        raise ValueError("--resume is for the SB3 framework; an RLlib run restarts from "
                         "its checkpoint with ray.rllib's Algorithm.from_checkpoint")
    path = train_rllib(args.algo, out=args.out, seed=args.seed, config=args.config,
                       preset=args.preset,
                       env_kwargs=parse_json_option("--env-kwargs", args.env_kwargs),
                       timesteps=args.timesteps, n_envs=args.n_envs,
                       env_runners=args.env_runners,
                       hyperparams=parse_json_option("--hyperparams", args.hyperparams),
                       address=args.ray_address, num_cpus=args.num_cpus,
                       checkpoint_freq=args.checkpoint_freq, progress=not args.no_progress)
    print(f"saved {path}")
    return 0
