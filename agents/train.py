"""Train PPO, SAC, TD3 (Stable-Baselines3) or TQC (sb3-contrib) on the batched damping env.

    wagon-env train --algo ppo --preset train_random --timesteps 200000 --out runs/ppo
    python -m agents.train --algo sac --n-envs 8 --seed 1 --out runs/sac
    wagon-env train --framework rllib --algo ppo --preset train_laden --out runs/rllib_ppo

``--framework rllib`` trains with RLlib instead (``agents.rllib_train``, the Ray extras).

The env is the native batched one (``WagonDampingVectorEnv``: all ``n_envs`` wagons in one
numba call) behind the thin SB3 adapter ``wagon_env.envs.sb3.WagonDampingSB3VecEnv`` (no
SubprocVecEnv / DummyVecEnv of single envs). ``--torch-threads`` (default 1) sets
``torch.set_num_threads``: on a shared 2-core machine two torch threads contend with the
numba threads and with each other, and each gradient step runs tens of times slower
(docs/model/agents.md, "Training throughput").

Hyperparameters: ``configs/agents/<algo>.yml`` in rl-zoo3's format (one top-level key per
env id, flat hyperparameters; :func:`load_config`), so the same file drives

    python -m rl_zoo3.train --algo ppo --env wagon_env/WagonDamping-v1 \
        --gym-packages wagon_env -conf configs/agents/ppo.yml

``--tensorboard DIR`` logs SB3's curves plus, per rollout, every reward term and the
physical metrics (``agents.rollout_log``). Writes under ``--out``: ``model.zip``,
``vecnormalize.pkl``, ``monitor.csv`` (training episodes; ``resume_<n>.monitor.csv`` after
``--resume`` of checkpoint ``<n>``: the step count, the VecNormalize statistics and the
checkpoint numbering continue, ``--timesteps`` counts the steps to add),
``eval/evaluations.npz`` and ``best_model.zip`` (EvalCallback), ``checkpoints/`` (model +
VecNormalize every ``--checkpoint-freq`` steps), ``config.yml`` (the resolved settings),
``layout.json`` (the env layout the model reads; ``agents.model_layout``).
"""

from __future__ import annotations

import argparse
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml
from tqdm.auto import tqdm

import wagon_env  # noqa: F401  (registers the env ids)
from agents.history import stack_frames, stacked_shape
from agents.hyperparams import (
    NORMALIZE_KWARGS,
    POLICY_KWARGS,
    check_hyperparameter_values,
    check_mapping_keys,
    check_timesteps,
    parse_json_option,
)
from wagon_env.cli import run_module
from wagon_env.config import check_int, config_path
from wagon_env.io import atomic_savefig, atomic_write_text
from wagon_env.yaml_load import read_yaml

ALGOS = ("ppo", "sac", "td3", "tqc", "recurrentppo")
#: the algorithms of sb3-contrib (the train extra) and their class names; the others are
#: Stable-Baselines3's (class name: the algo upper-cased)
CONTRIB_ALGOS = {"tqc": "TQC", "recurrentppo": "RecurrentPPO"}
#: the algorithms that learn from whole rollouts of ``n_steps`` per env
ON_POLICY_ALGOS = ("ppo", "recurrentppo")


def algo_class(algo: str) -> Any:
    """The Stable-Baselines3 (or sb3-contrib) class of ``algo`` (imports SB3 and torch)."""
    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}: {', '.join(ALGOS)}")
    if algo in CONTRIB_ALGOS:
        import sb3_contrib

        return getattr(sb3_contrib, CONTRIB_ALGOS[algo])
    import stable_baselines3

    return getattr(stable_baselines3, algo.upper())


#: keys of an rl-zoo3 hyperparameter block that are not model constructor arguments
ZOO_KEYS = ("policy", "n_envs", "n_timesteps", "normalize", "env_kwargs", "noise_type",
            "noise_std", "policy_kwargs", "env_wrapper", "callback", "frame_stack")
NOISE_TYPES = ("normal", "ornstein-uhlenbeck")
#: the longest observation history (rl-zoo3's ``frame_stack``) a config may ask for
MAX_FRAME_STACK = 64


def zoo_mapping(field: str, value: Any) -> dict[str, Any]:
    """A mapping, or rl-zoo3's string form of one (``"dict(a=1)"`` / ``"{'a': 1}"``),
    parsed without eval (literals only)."""
    import ast

    if isinstance(value, Mapping):
        return dict(value)
    if isinstance(value, str):
        try:
            node = ast.parse(value, mode="eval").body
            if (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                    and node.func.id == "dict" and not node.args):
                return {kw.arg: ast.literal_eval(kw.value) for kw in node.keywords}
            out = ast.literal_eval(node)
            if isinstance(out, dict):
                return out
        except (SyntaxError, ValueError):
            pass
    raise ValueError(f"agent config: {field} = {value!r} must be a mapping, 'dict(k=v, ...)' "
                     "or a dict literal")


def check_hyperparameters(algo: str, hyper: Mapping[str, Any], path: str | Path) -> None:
    """Reject a hyperparameter the SB3 class of ``algo`` does not take (a misspelt key would
    otherwise fail only when the model is built), with the closest valid name."""
    import difflib
    import inspect

    try:
        valid = set(inspect.signature(algo_class(algo).__init__).parameters) - {"self"}
    except ImportError:  # no train extra: the model cannot be built here anyway
        return
    for key in hyper:
        if key not in valid:
            close = difflib.get_close_matches(key, sorted(valid | set(ZOO_KEYS)), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            raise ValueError(f"agent config {path}: {key!r} is not a {algo.upper()} "
                             f"hyperparameter nor an rl-zoo3 key{hint}")


def load_config(algo: str, path: str | Path | None = None) -> dict[str, Any]:
    """The hyperparameter file of ``algo`` (or ``path``), rl-zoo3 format: the block under the
    env id (``wagon_env.envs.ENV_ID``), or ``default``. Returns ``policy``, ``n_envs``,
    ``n_timesteps``, ``normalize`` (VecNormalize kwargs or None; ``gamma`` from the
    hyperparameters as rl-zoo3 does), ``env_kwargs``, ``action_noise`` (``type``, ``sigma``
    or None), ``policy_kwargs`` and ``hyperparams`` (the model constructor arguments)."""
    from wagon_env.envs import ENV_ID

    if algo not in ALGOS:
        raise ValueError(f"unknown algo {algo!r}: {', '.join(ALGOS)}")
    path = Path(path or config_path(algo, "agents"))
    doc = read_yaml(path, "agent config")
    if not isinstance(doc, Mapping) or not ({ENV_ID, "default"} & set(doc)):
        keys = sorted(doc) if isinstance(doc, Mapping) else doc
        raise ValueError(f"agent config {path}: needs a top-level {ENV_ID!r} (or 'default') "
                         f"block in rl-zoo3 format; has {keys!r}")
    block = dict(doc.get(ENV_ID, doc.get("default")))
    for key in ("policy", "n_timesteps"):
        if key not in block:
            raise ValueError(f"agent config {path}: {ENV_ID} lacks {key!r}")
    if "env_wrapper" in block:
        raise ValueError(f"agent config {path}: env_wrapper is read by rl_zoo3.train only; "
                         "agents.train steps the batched env unwrapped")
    hyper = {k: v for k, v in block.items() if k not in ZOO_KEYS}
    check_hyperparameters(algo, hyper, path)
    where = f"agent config {path}"
    check_hyperparameter_values(where, hyper)
    check_int(f"{where}: n_envs", block.get("n_envs", 1), 1, 4096)
    n_timesteps = block["n_timesteps"]
    if isinstance(n_timesteps, float) and n_timesteps.is_integer():
        n_timesteps = int(n_timesteps)  # rl-zoo3 writes 2.0e6
    check_int(f"{where}: n_timesteps", n_timesteps, 1, None)
    for key, allowed in (("policy_kwargs", POLICY_KWARGS), ("normalize", NORMALIZE_KWARGS)):
        if isinstance(block.get(key), Mapping | str):
            check_mapping_keys(where, key, zoo_mapping(key, block[key]), allowed)
    norm = block.get("normalize", False)
    if norm is True:
        norm = {}
    norm = None if norm is False or norm is None else zoo_mapping("normalize", norm)
    if norm is not None and norm.get("reward_groups") is not None:
        from agents.reward_groups import GROUP_KEYS

        if norm["reward_groups"] not in GROUP_KEYS:
            raise ValueError(f"{where}: normalize.reward_groups = {norm['reward_groups']!r}; "
                             f"allowed: {', '.join(GROUP_KEYS)} (or null: one scale)")
        if norm.get("norm_reward", True) is not True:
            raise ValueError(f"{where}: normalize.reward_groups scales the rewards per group; "
                             "it needs norm_reward: true")
    if norm is not None and "gamma" in hyper:
        norm["gamma"] = hyper["gamma"]
    noise = None
    if block.get("noise_type") is not None:
        kind = str(block["noise_type"]).strip()
        if kind not in NOISE_TYPES or "noise_std" not in block:
            raise ValueError(f"agent config {path}: noise_type = {kind!r} needs one of "
                             f"{NOISE_TYPES} and a noise_std")
        noise = {"type": kind, "sigma": float(block["noise_std"])}
    frame_stack = block.get("frame_stack")
    if frame_stack is not None:
        check_int(f"{where}: frame_stack", frame_stack, 1, MAX_FRAME_STACK)
    return {"policy": block["policy"], "n_envs": int(block.get("n_envs", 1)),
            "n_timesteps": int(float(block["n_timesteps"])), "normalize": norm,
            "env_kwargs": zoo_mapping("env_kwargs", block.get("env_kwargs") or {}),
            "action_noise": noise,
            "policy_kwargs": (None if block.get("policy_kwargs") is None else
                              zoo_mapping("policy_kwargs", block["policy_kwargs"])),
            "frame_stack": None if frame_stack in (None, 1) else int(frame_stack),
            "hyperparams": hyper}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Arguments of ``wagon-env train``."""
    from agents import rllib_train

    parser.add_argument("--framework", choices=("sb3", "rllib"), default="sb3",
                        help="Stable-Baselines3 (default) or RLlib (PPO; agents.rllib_train)")
    parser.add_argument("--algo", choices=ALGOS, default="ppo")
    parser.add_argument("--config", default=None, help="hyperparameter YAML (default: "
                        "configs/agents/<algo>.yml)")
    parser.add_argument("--preset", default=None, help="env preset (configs/env; default: "
                        "the config's env_kwargs.preset, else train_random)")
    parser.add_argument("--env-kwargs", default=None,
                        help='JSON of env keyword overrides, e.g. \'{"episode": {"duration": 5}}\'')
    parser.add_argument("--hyperparams", default=None,
                        help='JSON overriding the config\'s hyperparams, e.g. \'{"n_steps": 64}\'')
    parser.add_argument("--n-envs", type=int, default=None, help="batched envs (default: config)")
    parser.add_argument("--timesteps", type=int, default=None,
                        help="env steps to train, a multiple of --n-envs; PPO stops after "
                        "exactly this many, the last partial rollout collected without an "
                        "update (default: the config's n_timesteps)")
    parser.add_argument("--round-to-rollout", action="store_true",
                        help="round --timesteps up to whole PPO rollouts (n_steps x n_envs), "
                        "as rl-zoo3 does")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="runs/agent", help="output directory")
    parser.add_argument("--resume", default=None, help="model .zip to continue from "
                        "(its VecNormalize is looked up next to it)")
    parser.add_argument("--eval-freq", type=int, default=20000,
                        help="env steps between evaluations (0: none)")
    parser.add_argument("--eval-episodes", type=int, default=4)
    parser.add_argument("--checkpoint-freq", type=int, default=50000,
                        help="env steps between checkpoints (0: none)")
    parser.add_argument("--tensorboard", default=None,
                        help="TensorBoard log directory (SB3 curves, reward terms, physics)")
    parser.add_argument("--no-progress", action="store_true", help="no progress bar")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--torch-threads", type=int, default=1,
                        help="torch.set_num_threads for the learner (default 1: on a busy "
                        "2-core machine more threads slow each gradient step down; 0: "
                        "torch's own default)")
    parser.add_argument("--verbose", type=int, default=0)
    rllib_train.add_arguments(parser)


def _budget_callback(total: int, progress: bool) -> Any:
    """SB3 callback that stops the training after ``total`` env steps of this run (PPO would
    otherwise finish its rollout) and, with ``progress``, shows them on a tqdm bar of fixed
    total (SB3's own bar needs rich)."""
    from stable_baselines3.common.callbacks import BaseCallback

    class BudgetCallback(BaseCallback):
        def _on_training_start(self) -> None:
            self.start = self.model.num_timesteps  # a resumed run counts the steps it adds
            self.bar = (tqdm(total=total, unit="step", dynamic_ncols=True) if progress
                        else None)

        def _on_step(self) -> bool:
            done = self.model.num_timesteps - self.start
            if self.bar is not None:
                self.bar.update(min(done, total) - self.bar.n)
            return done < total

        def _on_training_end(self) -> None:
            if self.bar is not None:
                self.bar.close()

    return BudgetCallback()


def _threads_callback(n: int) -> Any:
    """SB3 callback that re-applies ``torch.set_num_threads(n)`` when the training starts and
    around each rollout: numba's OpenMP threading layer sets the process's OpenMP thread
    count when its pool starts (the first parallel env kernel, e.g. in the reset), and
    torch's OpenMP backend reads that count; two torch threads beside numba's spinning
    workers made each policy forward pass ~35 times slower on 2 cores."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback

    class TorchThreadsCallback(BaseCallback):
        def _on_training_start(self) -> None:
            torch.set_num_threads(n)

        def _on_rollout_start(self) -> None:
            torch.set_num_threads(n)

        def _on_rollout_end(self) -> None:
            torch.set_num_threads(n)

        def _on_step(self) -> bool:
            return True

    return TorchThreadsCallback()


def training_steps(requested: int, n_envs: int, n_steps: int | None = None,
                   round_to_rollout: bool = False) -> tuple[int, str]:
    """(env steps to train, a note for the user or ""). ``requested`` must be a positive
    multiple of ``n_envs`` (each step of the batched env adds ``n_envs``). PPO (``n_steps``
    per env and rollout; None for the off-policy algorithms, which learn step by step) learns
    from whole rollouts of ``n_steps x n_envs``: with ``round_to_rollout`` the count is
    rounded up to whole rollouts, else the training stops at ``requested`` and the last
    partial rollout is collected without an update."""
    if requested <= 0 or requested % n_envs:
        low = max(n_envs, requested // n_envs * n_envs)
        raise ValueError(f"--timesteps = {requested}: must be a positive multiple of n_envs = "
                         f"{n_envs}, e.g. {low} or {low + n_envs}")
    if n_steps is None:
        return requested, ""
    rollout = int(n_steps) * n_envs
    whole = -(-requested // rollout) * rollout
    if whole == requested:
        return requested, ""
    if round_to_rollout:
        return whole, (f"--timesteps {requested} rounded up to {whole}: "
                       f"{whole // rollout} rollouts of {rollout} steps")
    return requested, (f"--timesteps {requested}: {requested // rollout * rollout} steps "
                       f"learned from in whole rollouts of {rollout}, the last "
                       f"{requested % rollout} collected without an update "
                       f"(--round-to-rollout trains {whole})")


def vecnormalize_path_for(model_path: str | Path) -> Path:
    """VecNormalize file belonging to a model zip: ``<x>_vecnormalize_<n>_steps.pkl`` for a
    CheckpointCallback file ``<x>_<n>_steps.zip``, else ``vecnormalize.pkl`` beside it."""
    path = Path(model_path)
    m = re.fullmatch(r"(.*)_(\d+)_steps\.zip", path.name)
    if m:
        cand = path.with_name(f"{m.group(1)}_vecnormalize_{m.group(2)}_steps.pkl")
        if cand.exists():
            return cand
    return path.with_name("vecnormalize.pkl")


def make_vec_env(preset: str, n_envs: int, seed: int, env_kwargs: Mapping[str, Any] | None,
                 monitor: str | Path | None = None) -> Any:
    """Seeded SB3 VecEnv adapter of the batched env, with a VecMonitor."""
    from stable_baselines3.common.vec_env import VecMonitor

    from wagon_env.envs.sb3 import WagonDampingSB3VecEnv

    venv = WagonDampingSB3VecEnv(num_envs=n_envs, preset=preset, **dict(env_kwargs or {}))
    venv.seed(seed)
    return VecMonitor(venv, filename=None if monitor is None else str(monitor),
                      info_keywords=("termination_reason",))


def _action_noise(cfg: Mapping[str, Any] | None, n_actions: int) -> Any:
    if not cfg:
        return None
    from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

    sigma = float(cfg["sigma"]) * np.ones(n_actions)
    kind = cfg.get("type", "normal")
    if kind == "normal":
        return NormalActionNoise(np.zeros(n_actions), sigma)
    if kind == "ornstein-uhlenbeck":
        return OrnsteinUhlenbeckActionNoise(np.zeros(n_actions), sigma)
    raise ValueError(f"unknown action noise {kind!r}")


def check_env_keywords(preset: Any, env_kwargs: Mapping[str, Any]) -> None:
    """The env preset and keyword arguments, validated as the env will read them, before
    any env is built (``--env-kwargs``, the config's ``env_kwargs``)."""
    from wagon_env.config import ConfigError
    from wagon_env.envs.presets import load_preset

    if not isinstance(preset, str) or not preset.strip():
        raise ConfigError(f"preset = {preset!r} must be the name of an env preset "
                          f"(configs/env) or a YAML path")
    load_preset(preset, {k: v for k, v in env_kwargs.items()
                         if k not in ("overrides", "record", "render_mode")},
                env_kwargs.get("overrides"))


def check_training_inputs(algo: str, hyperparams: Mapping[str, Any] | None,
                          timesteps: int | None, n_envs: int | None) -> None:
    """The caller's overrides (``--hyperparams``, ``--timesteps``, ``--n-envs``) before any
    env or model is built."""
    if hyperparams:
        check_hyperparameters(algo, hyperparams, "--hyperparams")
        check_hyperparameter_values("--hyperparams", hyperparams)
    if timesteps is not None:
        check_int("timesteps", timesteps, 1, None)
    if n_envs is not None:
        check_int("--n-envs", n_envs, 1, 4096)


def train(algo: str = "ppo", *, preset: str | None = None, out: str | Path = "runs/agent",
          timesteps: int | None = None, n_envs: int | None = None, seed: int = 0,
          config: str | Path | None = None, env_kwargs: Mapping[str, Any] | None = None,
          resume: str | Path | None = None, eval_freq: int = 20000, eval_episodes: int = 4,
          checkpoint_freq: int = 50000, tensorboard: str | None = None,
          progress: bool = True, device: str = "cpu", verbose: int = 0,
          hyperparams: Mapping[str, Any] | None = None, round_to_rollout: bool = False,
          torch_threads: int | None = 1) -> Path:
    """Train and save ``out/model.zip`` + ``out/vecnormalize.pkl``; returns the model path.
    ``hyperparams`` overrides entries of the config's hyperparameters (of the checkpoint's on
    ``resume``, e.g. a lower ``learning_rate`` to fine-tune), ``env_kwargs`` (deep)
    those of its ``env_kwargs``; ``preset`` (default: the config's, else ``train_random``).
    ``timesteps``: see :func:`training_steps`. Writes ``layout.json`` (the env layout the
    model reads, ``agents.model_layout``) beside the model. ``torch_threads``: the learner's
    ``torch.set_num_threads`` (None or 0: torch's default). Set before torch runs anything:
    once torch has run with several threads, fewer later do not undo the contention."""
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback, EvalCallback
    from stable_baselines3.common.vec_env import VecFrameStack, VecNormalize

    from agents.model_layout import env_layout, mismatch, read_layout, write_layout
    from agents.rollout_log import RolloutLogCallback
    from wagon_env.config import deep_merge

    cfg = load_config(algo, config)
    check_training_inputs(algo, hyperparams, timesteps, n_envs)
    if torch_threads:
        check_int("--torch-threads", torch_threads, 1, 1024)
        import torch

        torch.set_num_threads(int(torch_threads))
    n_envs = int(n_envs or cfg["n_envs"])
    timesteps = int(cfg["n_timesteps"] if timesteps is None else timesteps)
    training_steps(timesteps, n_envs)  # a bad count fails before the envs are built
    env_kwargs = deep_merge(cfg["env_kwargs"], dict(env_kwargs or {}))
    preset = preset or env_kwargs.pop("preset", "train_random")
    env_kwargs.pop("preset", None)
    check_env_keywords(preset, env_kwargs)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    norm = dict(cfg["normalize"] or {})
    # a resumed run keeps the episodes logged before it: resume_<n>.monitor.csv beside them
    monitor = "monitor.csv" if resume is None else "resume_{}.monitor.csv".format(
        "_".join(re.findall(r"\d+", Path(resume).stem)) or "model")
    venv = make_vec_env(preset, n_envs, seed, env_kwargs, monitor=out / monitor)
    groups = norm.pop("reward_groups", None)
    if groups is not None:  # per-group reward scale inside, VecNormalize keeps the obs part
        from agents.reward_groups import wrap

        venv = wrap(venv, groups, gamma=norm.get("gamma", 0.99),
                    clip_reward=norm.get("clip_reward", 10.0),
                    epsilon=norm.get("epsilon", 1.0e-8))
        norm["norm_reward"] = False
    cls = algo_class(algo)
    if resume is not None:
        expected = read_layout(resume)
        problems = [] if expected is None else mismatch(expected, env_layout(venv))
        if problems:
            raise ValueError(f"--resume {resume}: the model was trained on another env layout: "
                             + "; ".join(problems))
        try:
            venv = VecNormalize.load(str(vecnormalize_path_for(resume)), venv)
            venv.training = True
            if cfg["frame_stack"]:
                venv = VecFrameStack(venv, cfg["frame_stack"])
            # --hyperparams replace the checkpoint's (SB3 rebuilds the schedules from them)
            model = cls.load(str(resume), env=venv, device=device, tensorboard_log=tensorboard,
                             custom_objects=dict(hyperparams or {}))
        except Exception as exc:  # noqa: BLE001 - a broken zip or pickle: name the files
            raise ValueError(f"--resume {resume}: cannot load it or its "
                             f"{vecnormalize_path_for(resume).name} ({type(exc).__name__}: "
                             f"{str(exc)[:200]})") from None
    else:
        if cfg["normalize"] is not None:
            venv = VecNormalize(venv, **norm)
        if cfg["frame_stack"]:  # the history of normalised observations (as rl-zoo3 stacks)
            venv = VecFrameStack(venv, cfg["frame_stack"])
        kwargs = dict(cfg["hyperparams"])
        kwargs.update(hyperparams or {})
        noise = _action_noise(cfg.get("action_noise"), venv.action_space.shape[0])
        if noise is not None:
            kwargs["action_noise"] = noise
        model = cls(cfg["policy"], venv, seed=seed, device=device, verbose=verbose,
                    tensorboard_log=tensorboard, policy_kwargs=cfg.get("policy_kwargs"),
                    **kwargs)
    # PPO learns from rollouts of n_steps per env (the off-policy n_steps is n-step returns)
    rollout = model.n_steps if algo in ON_POLICY_ALGOS else None
    timesteps, note = training_steps(timesteps, n_envs, rollout, round_to_rollout)
    if note:
        print(note)
    resolved = {"algo": algo, "preset": preset, "n_envs": n_envs, "timesteps": timesteps,
                "round_to_rollout": round_to_rollout, "seed": seed, "env_kwargs": env_kwargs,
                "resume": str(resume) if resume else None,
                "hyperparams": dict(hyperparams or {}),  # --hyperparams, over the config's
                "config": cfg}

    atomic_write_text(out / "config.yml", yaml.safe_dump(resolved, sort_keys=False))
    write_layout(out, env_layout(venv))
    callbacks: list[Any] = [RolloutLogCallback()]
    if torch_threads:
        callbacks.append(_threads_callback(int(torch_threads)))
    eval_env = None
    if eval_freq > 0:
        eval_env = make_vec_env(preset, 1, seed + 10_000, env_kwargs)
        if model.get_vec_normalize_env() is not None:
            eval_env = VecNormalize(eval_env, training=False, norm_reward=False,
                                    **{k: v for k, v in norm.items()
                                       if k not in ("norm_reward", "gamma")})
        if cfg["frame_stack"]:
            eval_env = VecFrameStack(eval_env, cfg["frame_stack"])
        callbacks.append(EvalCallback(eval_env, n_eval_episodes=eval_episodes,
                                      eval_freq=max(eval_freq // n_envs, 1),
                                      log_path=str(out / "eval"), best_model_save_path=str(out),
                                      deterministic=True, verbose=verbose))
    if checkpoint_freq > 0:
        callbacks.append(CheckpointCallback(max(checkpoint_freq // n_envs, 1),
                                            str(out / "checkpoints"),
                                            save_vecnormalize=True))
    callbacks.append(_budget_callback(timesteps, progress))
    try:
        model.learn(total_timesteps=timesteps, callback=CallbackList(callbacks),
                    reset_num_timesteps=resume is None, tb_log_name=algo)
    except KeyboardInterrupt:  # keep what was trained: a checkpoint --resume takes
        save_interrupted(model, out)
        raise
    model_path = out / "model.zip"
    model.save(str(model_path))
    if model.get_vec_normalize_env() is not None:
        model.get_vec_normalize_env().save(str(out / "vecnormalize.pkl"))
    venv.close()
    if eval_env is not None:
        eval_env.close()
    training_curve(out)
    return model_path


def save_interrupted(model: Any, out: Path) -> Path:
    """Save a stopped training as the checkpoint ``checkpoints/interrupted_<n>_steps.zip``
    (with its VecNormalize statistics, named as CheckpointCallback names them)."""
    steps = int(model.num_timesteps)
    path = out / "checkpoints" / f"interrupted_{steps}_steps.zip"
    path.parent.mkdir(parents=True, exist_ok=True)
    model.save(str(path))
    norm = model.get_vec_normalize_env()  # through a VecFrameStack
    if norm is not None:
        norm.save(str(path.with_name(f"interrupted_vecnormalize_{steps}_steps.pkl")))
    return path


def training_curve(run_dir: str | Path, png: str | Path | None = None) -> Path | None:
    """PNG of a run's learning curve: training episode returns (``monitor.csv`` and, after
    a ``--resume`` of checkpoint ``<n>``, ``resume_<n>.monitor.csv`` from step n on; rolling
    mean) and the deterministic evaluation returns (``eval/evaluations.npz``) against env
    steps. Written atomically to ``run_dir/training_curve.png`` unless ``png`` is given;
    None when the run has no monitor file."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run_dir = Path(run_dir)
    files = {0: run_dir / "monitor.csv"} if (run_dir / "monitor.csv").exists() else {}
    for mon in run_dir.glob("resume_*.monitor.csv"):
        if (m := re.fullmatch(r"resume_(\d+)\.monitor\.csv", mon.name)):
            files[int(m[1])] = mon
    if not files:
        return None
    parts = []  # (first step, episodes: return, length), in step order
    for start, mon in sorted(files.items()):
        rows = [ln.split(",")[:2] for ln in mon.read_text().splitlines()[2:] if ln.strip()]
        parts.append((start, np.array(rows, dtype=float).reshape(-1, 2)))
    data = np.concatenate([d for _, d in parts])
    steps = np.concatenate([s + np.cumsum(d[:, 1]) for s, d in parts])
    fig, ax = plt.subplots(figsize=(6.4, 3.6))
    if data.size:
        n = data.shape[0]
        # a rolling mean over 5 % of the episodes (2 to 100); none for fewer than 40
        k = min(100, n // 20)
        ax.plot(steps, data[:, 0], ".", ms=1 if k >= 2 else 4, color="0.6",
                label=f"training episodes ({n})")
        if k >= 2:
            roll = np.convolve(data[:, 0], np.ones(k) / k, mode="valid")
            ax.plot(steps[k - 1:], roll, color="C0",
                    label=f"training, rolling mean of {k} episodes")
    ev = run_dir / "eval" / "evaluations.npz"
    if ev.exists():
        with np.load(ev) as d:
            n_eval = d["results"].shape[1]
            ax.errorbar(d["timesteps"], d["results"].mean(axis=1), yerr=d["results"].std(axis=1),
                        fmt="o-", ms=3, color="C3", capsize=2,
                        label=f"evaluation, deterministic: mean of {n_eval} episodes, bars: std")
    ax.set_xlabel("env steps (10 ms each)")
    ax.set_ylabel("episode return")
    ax.set_title(f"learning curve: {run_dir.name}", fontsize=9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=7)
    else:
        ax.text(0.5, 0.5, "no finished episode yet", ha="center", transform=ax.transAxes)
    fig.tight_layout()
    path = atomic_savefig(fig, Path(png) if png else run_dir / "training_curve.png", dpi=90)
    plt.close(fig)
    return path


#: module of a saved model's policy class -> its algo (a zip without its run's config.yml)
_POLICY_MODULES = (("sb3_contrib.common.recurrent", "recurrentppo"), ("sb3_contrib.tqc", "tqc"),
                   ("stable_baselines3.sac", "sac"), ("stable_baselines3.td3", "td3"))


def algo_of_zip(model_path: str | Path) -> str:
    """The algo of a model zip from the module of its saved policy class (SB3's ``data``
    entry); ``ppo`` for SB3's actor-critic policies and for a zip that does not say."""
    import json
    import zipfile

    try:
        with zipfile.ZipFile(model_path) as z:
            module = json.loads(z.read("data"))["policy_class"]["__module__"]
    except (OSError, KeyError, TypeError, ValueError, zipfile.BadZipFile):
        return "ppo"   # loading it names what is wrong with the file
    return next((algo for prefix, algo in _POLICY_MODULES if module.startswith(prefix)), "ppo")


def run_config_for(model_path: str | Path) -> Path | None:
    """The ``config.yml`` of the run that wrote a model zip: beside it, or above its
    ``checkpoints/`` folder; None without one."""
    path = Path(model_path)
    return next((d / "config.yml" for d in (path.parent, path.parent.parent)
                 if (d / "config.yml").is_file()), None)


def load_policy(model_path: str | Path, algo: str | None = None, device: str = "cpu") -> Any:
    """Trained model + its VecNormalize statistics as a policy with ``predict(obs)`` on raw
    observations (the normalisation applied inside), carrying the layout it was trained on
    (``layout.json``, None for a model without one) and the run's observation history
    (``frame_stack`` of its config)."""
    import pickle

    from agents.model_layout import read_layout

    path = Path(model_path)
    cfg = run_config_for(path)
    run_cfg = (read_yaml(cfg, "run config") or {}) if cfg is not None else {}
    if algo is None:
        algo = run_cfg.get("algo") or algo_of_zip(path)
    frame_stack = (run_cfg.get("config") or {}).get("frame_stack")
    model = algo_class(algo).load(str(path), device=device)
    norm_path = vecnormalize_path_for(path)
    vecnorm = None
    if norm_path.exists():
        with open(norm_path, "rb") as f:
            vecnorm = pickle.load(f)
    return NormalizedPolicy(model, vecnorm, read_layout(path), str(path), frame_stack)


def check_observation_layout(model: Any, obs: np.ndarray, frames: int = 1) -> None:
    """A ValueError naming both layouts when the env's observations (single or batched),
    ``frames`` of them side by side, are not of the size the model was trained on (instead
    of SB3's shape error)."""
    want = tuple(model.observation_space.shape)
    got = tuple(obs.shape[-len(want):]) if want and obs.ndim >= len(want) else obs.shape
    got = stacked_shape(got, frames)
    if got != want:
        raise ValueError(
            f"policy layout mismatch: the model reads observations of shape {want} "
            f"({want[0] if want else 0} values), the env gives {got} "
            f"({got[-1] if got else 0} values): it was trained on another observation set. "
            f"Evaluate it on the env it was trained on (its run's config.yml names the preset "
            f"and env_kwargs; keep it beside the model) or pass that observation set "
            f"explicitly (env keyword 'observation')")


class NormalizedPolicy:
    """SB3 model behind its saved VecNormalize statistics (observations only); ``layout``:
    the env layout it was trained on (``agents.model_layout``), ``source``: its file;
    ``frame_stack``: the number of normalised observations the model reads side by side
    (``agents.history``; None: one), kept as the ``predict`` state."""

    def __init__(self, model: Any, vecnorm: Any = None, layout: Mapping[str, Any] | None = None,
                 source: str = "the model", frame_stack: int | None = None) -> None:
        self.model = model
        self.vecnorm = vecnorm
        self.layout = None if layout is None else dict(layout)
        self.source = source
        self.frame_stack = int(frame_stack) if frame_stack and frame_stack > 1 else None

    def predict(self, obs: np.ndarray, state: Any = None, episode_start: Any = None,
                deterministic: bool = True) -> tuple[np.ndarray, Any]:
        obs = np.asarray(obs, dtype=np.float32)
        check_observation_layout(self.model, obs, self.frame_stack or 1)
        if self.vecnorm is not None and self.vecnorm.norm_obs:
            obs = self.vecnorm.normalize_obs(obs)
        if self.frame_stack is None:
            return self.model.predict(obs, state=state, episode_start=episode_start,
                                      deterministic=deterministic)
        history = stack_frames(state, obs, episode_start, self.frame_stack)
        action, _ = self.model.predict(history[0] if obs.ndim == 1 else history,
                                       deterministic=deterministic)
        return action, history


def run(args: argparse.Namespace) -> int:
    """``wagon-env train``."""
    check_timesteps("--timesteps", args.timesteps, args.allow_long)  # also for rllib
    if args.framework == "rllib":
        from agents import rllib_train

        return rllib_train.run(args)
    env_kwargs = parse_json_option("--env-kwargs", args.env_kwargs)
    hyperparams = parse_json_option("--hyperparams", args.hyperparams)
    check_training_inputs(args.algo, hyperparams, args.timesteps, args.n_envs)
    path = train(args.algo, preset=args.preset, out=args.out, timesteps=args.timesteps,
                 n_envs=args.n_envs, seed=args.seed, config=args.config, env_kwargs=env_kwargs,
                 resume=args.resume, eval_freq=args.eval_freq, eval_episodes=args.eval_episodes,
                 checkpoint_freq=args.checkpoint_freq, tensorboard=args.tensorboard,
                 progress=not args.no_progress, device=args.device, verbose=args.verbose,
                 hyperparams=hyperparams, round_to_rollout=args.round_to_rollout,
                 torch_threads=args.torch_threads)
    print(f"saved {path}")
    return 0


def main(argv: list[str] | None = None) -> int:
    return run_module("python -m agents.train", __doc__, add_arguments, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
