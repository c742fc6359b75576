"""Checks of agent hyperparameters and of the JSON options of ``train``/``tune``, before SB3
or torch see them: each error names the option or file, the field, the value and the
allowed range.

The ranges are those where the algorithm is defined (a discount in [0, 1], a positive
learning rate, whole numbers of steps); they are not tuning advice. SB3 accepts a few
fields in other forms (rl-zoo3's ``lin_3e-4`` schedules, SAC's ``ent_coef: auto``): those
forms are let through as they are.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

from wagon_env.cli import LONG_RUN_LIMITS
from wagon_env.config import ConfigError, check_flag, check_int, check_range, did_you_mean

#: longest training a command starts without ``--allow-long`` [environment steps]
MAX_TIMESTEPS = int(LONG_RUN_LIMITS["timesteps"][0])

#: field -> (kind, low, high): "float" in [low, high] (low open when the name is listed in
#: ``_OPEN``), "int" in [low, high], "flag"
RANGES: dict[str, tuple[str, float | None, float | None]] = {
    "learning_rate": ("float", 0.0, 1.0),
    "gamma": ("float", 0.0, 1.0),
    "gae_lambda": ("float", 0.0, 1.0),
    "clip_range": ("float", 0.0, 1.0),
    "clip_range_vf": ("float", 0.0, 10.0),
    "ent_coef": ("float", 0.0, 1.0),
    "vf_coef": ("float", 0.0, 100.0),
    "max_grad_norm": ("float", 0.0, 1.0e3),
    "target_kl": ("float", 0.0, 10.0),
    "tau": ("float", 0.0, 1.0),
    "target_policy_noise": ("float", 0.0, 10.0),
    "target_noise_clip": ("float", 0.0, 10.0),
    "n_steps": ("int", 1, 1_000_000),
    "batch_size": ("int", 1, 10_000_000),
    "n_epochs": ("int", 1, 1_000),
    "buffer_size": ("int", 1, 100_000_000),
    "learning_starts": ("int", 0, 100_000_000),
    "gradient_steps": ("int", -1, 10_000),
    "policy_delay": ("int", 1, 1_000),
    "sde_sample_freq": ("int", -1, 1_000_000),
    "stats_window_size": ("int", 1, 1_000_000),
    "target_update_interval": ("int", 1, 1_000_000),
    "top_quantiles_to_drop_per_net": ("int", 0, 1_000),
    # RLlib's names (PPOConfig.training)
    "lr": ("float", 0.0, 1.0),
    "lambda_": ("float", 0.0, 1.0),
    "clip_param": ("float", 0.0, 1.0),
    "vf_clip_param": ("float", 0.0, 1.0e6),
    "entropy_coeff": ("float", 0.0, 1.0),
    "vf_loss_coeff": ("float", 0.0, 100.0),
    "kl_coeff": ("float", 0.0, 100.0),
    "grad_clip": ("float", 0.0, 1.0e3),
    "train_batch_size_per_learner": ("int", 1, 10_000_000),
    "train_batch_size": ("int", 1, 10_000_000),
    "minibatch_size": ("int", 1, 10_000_000),
    "num_epochs": ("int", 1, 1_000),
    "use_sde": ("flag", None, None),
    "normalize_advantage": ("flag", None, None),
    "optimize_memory_usage": ("flag", None, None),
    "use_sde_at_warmup": ("flag", None, None),
}
#: fields whose lower bound is excluded (0 is not allowed)
_OPEN = {"learning_rate", "clip_range", "clip_range_vf", "max_grad_norm", "target_kl", "tau",
         "lr", "clip_param", "grad_clip"}
#: fields that may be None (SB3: the feature is off)
_NULLABLE = {"clip_range_vf", "target_kl", "max_grad_norm", "grad_clip"}

#: keys of ``policy_kwargs`` that the SB3 policies of this project take
POLICY_KWARGS = ("net_arch", "activation_fn", "ortho_init", "log_std_init", "squash_output",
                 "full_std", "use_expln", "optimizer_class", "optimizer_kwargs",
                 "normalize_images", "share_features_extractor", "features_extractor_class",
                 "features_extractor_kwargs", "n_critics", "n_quantiles", "clip_mean",
                 "use_sde", "lstm_hidden_size", "n_lstm_layers", "shared_lstm",
                 "enable_critic_lstm", "lstm_kwargs")
#: keys of ``normalize`` (VecNormalize's arguments)
NORMALIZE_KWARGS = ("norm_obs", "norm_reward", "clip_obs", "clip_reward", "gamma", "epsilon",
                    "norm_obs_keys", "training", "reward_groups")


def _schedule(value: Any) -> bool:
    """rl-zoo3's schedule strings (``lin_3e-4``) and SAC's ``auto``/``auto_0.1``."""
    return isinstance(value, str) and (value.startswith("lin_") or value.startswith("auto"))


def check_value(where: str, name: str, value: Any) -> Any:
    """One hyperparameter against :data:`RANGES` (unknown names pass: SB3 checks them)."""
    spec = RANGES.get(name)
    if spec is None or (value is None and name in _NULLABLE):
        return value
    kind, lo, hi = spec
    field = f"{where}: {name}"
    if kind == "flag":
        return check_flag(field, value)
    if kind == "int":
        if name == "gradient_steps" and value == 0:
            raise ConfigError(f"{field} = 0: give -1 (as many as environment steps) or >= 1")
        return check_int(field, value, int(lo), int(hi))
    if _schedule(value) and name in ("learning_rate", "clip_range", "ent_coef"):
        return value
    return check_range(field, value, lo, hi, lo_open=name in _OPEN)


def check_hyperparameter_values(where: str, hyper: Mapping[str, Any]) -> None:
    """Every entry of ``hyper`` (a model's constructor arguments) within :data:`RANGES`;
    ``train_freq`` an integer >= 1 or ``[n, "step"|"episode"]``."""
    for name, value in hyper.items():
        check_value(where, name, value)
    if "train_freq" in hyper:
        freq = hyper["train_freq"]
        unit_ok = (isinstance(freq, list | tuple) and len(freq) == 2
                   and freq[1] in ("step", "episode"))
        check_int(f"{where}: train_freq", freq[0] if unit_ok else freq, 1, 1_000_000)


def check_mapping_keys(where: str, field: str, value: Mapping[str, Any],
                       allowed: tuple[str, ...]) -> None:
    """Keys of ``policy_kwargs``/``normalize`` against those SB3 takes (did-you-mean)."""
    for key in value:
        if key not in allowed:
            raise ConfigError(f"{where}: {field}.{key} is not a known key"
                              f"{did_you_mean(key, allowed)}; allowed: {sorted(allowed)}")


def parse_json_option(option: str, text: str | None) -> dict[str, Any] | None:
    """A JSON object given on the command line (``--hyperparams``, ``--env-kwargs``); a
    ConfigError naming the option, the position and the text otherwise."""
    if text is None:
        return None
    try:
        value = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{option} {text!r} is not valid JSON: {exc.msg} at character "
                          f"{exc.pos} (give an object, e.g. '{{\"gamma\": 0.99}}')") from None
    if not isinstance(value, dict):
        raise ConfigError(f"{option} {text!r}: give a JSON object ({{...}}), not "
                          f"{type(value).__name__}")
    return value


def check_timesteps(option: str, value: int | None, allow_long: bool = False,
                    limit: int = MAX_TIMESTEPS) -> int | None:
    """``--timesteps``: None (the config's) or an integer >= 1, at most ``limit`` unless
    ``allow_long`` (a typo with three more zeros would train for days)."""
    if value is None:
        return None
    if isinstance(value, float) and not math.isfinite(value):
        raise ConfigError(f"{option} = {value}: must be a whole number of steps >= 1")
    if value < 1:
        raise ConfigError(f"{option} = {value}: must be >= 1 environment step (leave it out "
                          f"to train the config's n_timesteps)")
    if value > limit and not allow_long:
        raise ConfigError(f"{option} = {value} exceeds {limit:,} steps (days of training); "
                          f"add --allow-long to run it anyway")
    return value


__all__ = ["MAX_TIMESTEPS", "NORMALIZE_KWARGS", "POLICY_KWARGS", "RANGES",
           "check_hyperparameter_values", "check_mapping_keys", "check_timesteps",
           "check_value", "parse_json_option"]
