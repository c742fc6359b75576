"""Policy specs: what a ``--policies`` entry names and how it becomes a policy.

A spec is a registered controller name (``agents.policies.REGISTRY``), a viscous setting
``viscous_cl<kN s/m>_cy<kN s/m>``, ``reference`` or another policy shipped as
``agents/<name>/model.zip``, a path to a model zip, an RLlib checkpoint ``rllib:PATH``
(``agents.rllib_train``), a supervised policy ``supervised:SPEC`` (``agents.supervisor``:
SPEC behind the safety envelope of ``configs/agents/supervisor.yml``) or a seed group
``NAME=SPEC,SPEC,...`` or the load-gated pair ``load_gated`` (``agents.load_gate``,
``configs/agents/load_gate.yml``; ``load_gated:NAME`` with the gate file NAME of
``configs/agents`` or a path). This module checks a spec
before any run (:func:`check_policy_spec`), builds its policy (:func:`make_policy`,
:func:`load_model_policy`), names its row (:func:`policy_name`) and gives the env settings it
needs (:func:`policy_env_overrides`). The evaluation, the studies and the task runner import
it; it imports none of them.
"""

from __future__ import annotations

import difflib
import re
from pathlib import Path
from typing import Any

import numpy as np

from agents.controllers import (
    ViscousPolicy,
    controller_env_kwargs,
    controller_files,
    make_controller,
)
from agents.history import stacked_shape
from agents.policies import (
    LOAD_GATED,
    MODEL_ENV_KEYS,
    REGISTRY,
    RLLIB_PREFIX,
    SUPERVISED_PREFIX,
    gate_file,
)
from wagon_env.resources import package_dir
from wagon_env.yaml_load import read_yaml

__all__ = ["MODEL_ENV_KEYS", "REFERENCE_MODEL", "RLLIB_PREFIX", "VISCOUS_GRID",
           "canonical_spec", "check_policy_spec", "load_model_policy", "make_policy",
           "model_env_overrides", "model_path", "package_policies", "policy_digest",
           "policy_env_overrides", "policy_files",
           "policy_members", "policy_name"]

#: the committed reference policy, package data of ``agents`` (with its vecnormalize.pkl)
REFERENCE_MODEL = package_dir("agents") / "reference" / "model.zip"
#: a viscous setting by name: c_lateral and c_yaw in kN s/m (``agents.tradeoff``'s grid)
VISCOUS_GRID = re.compile(r"viscous_cl(?P<cl>\d+(?:\.\d+)?)_cy(?P<cy>\d+(?:\.\d+)?)")
#: a seed group: NAME=SPEC,SPEC,...
_GROUP = re.compile(r"(?P<name>[A-Za-z0-9_.-]+)=(?P<members>.+)")


def package_policies() -> dict[str, Path]:
    """Trained policies shipped in ``agents/`` (folders ``agents/<name>/model.zip``, e.g.
    ``reference_laden``): name -> model path; ``reference`` is ``REFERENCE_MODEL``."""
    root = package_dir("agents")
    found = {d.name: d / "model.zip" for d in sorted(root.iterdir())
             if d.is_dir() and (d / "model.zip").is_file()}
    return {**found, "reference": REFERENCE_MODEL}


def model_path(spec: str) -> Path:
    """The model zip of a policy spec: a package policy (:func:`package_policies`) or a
    path."""
    if spec == "reference":
        return REFERENCE_MODEL
    return package_policies().get(spec, Path(spec))


def policy_members(spec: str) -> tuple[str, tuple[str, ...]]:
    """(row label, member specs): a seed group ``NAME=SPEC,SPEC,...`` has several members,
    any other spec one (itself)."""
    m = _GROUP.fullmatch(spec)
    if m is None:
        return policy_name(spec), (canonical_spec(spec),)
    members = tuple(canonical_spec(x.strip()) for x in m["members"].split(",") if x.strip())
    if not members or any("=" in x for x in members):
        raise ValueError(f"--policies: seed group {spec!r}: expected NAME=SPEC,SPEC,...")
    return m["name"], members


def canonical_spec(spec: str) -> str:
    """A model path of a package policy as that policy's name (so that the selected seed,
    given by path in a seed group, and ``reference`` are the same tasks); else ``spec``."""
    if spec.startswith(SUPERVISED_PREFIX):
        return SUPERVISED_PREFIX + canonical_spec(spec[len(SUPERVISED_PREFIX):])
    if spec.endswith(".zip") and Path(spec).is_file():
        path = Path(spec).resolve()
        for name, p in package_policies().items():
            if p.resolve() == path:
                return name
    return spec


def check_policy_spec(spec: str, normalize: bool = True) -> Path | None:
    """Fail (ValueError naming the path) before any run on a policy that cannot be evaluated
    as asked: unknown name, a folder, a missing zip, or a model without the VecNormalize
    statistics it was trained with (unless ``normalize`` is False). Returns the model path
    (None for a controller or a seed group, whose members are checked)."""
    from agents.train import vecnormalize_path_for

    if spec in REGISTRY or VISCOUS_GRID.fullmatch(spec):
        return None
    if gate_file(spec) is not None:
        from agents.load_gate import load_gate

        gate = load_gate(gate_file(spec))
        for member in (gate.light, gate.heavy):
            check_policy_spec(member, normalize)
        return None
    if spec.startswith(SUPERVISED_PREFIX):
        from agents.supervisor import load_envelope

        load_envelope()
        return check_policy_spec(spec[len(SUPERVISED_PREFIX):], normalize)
    if spec.startswith(RLLIB_PREFIX):
        from agents.rllib_train import checkpoint_module_dir

        return checkpoint_module_dir(spec)
    if _GROUP.fullmatch(spec):
        for member in policy_members(spec)[1]:
            check_policy_spec(member, normalize)
        return None
    named = [n for n in package_policies() if n != "reference"]
    path = model_path(spec)
    if path.is_dir():
        inside = path / "model.zip"
        hint = f"; did you mean {inside}?" if inside.is_file() else ""
        raise ValueError(f"--policies: {spec!r} is a folder, not a model zip{hint}")
    if not spec.endswith(".zip") and spec != "reference" and spec not in named:
        close = difflib.get_close_matches(spec, [*REGISTRY, *named, "reference"], n=1)
        hint = f"; did you mean {close[0]}?" if close else ""
        raise ValueError(f"--policies: {spec!r} is not one of "
                         f"{', '.join([*REGISTRY, *named])}, reference or a model .zip"
                         f"{hint}")
    if not path.is_file():
        raise ValueError(f"--policies: model {str(path)!r} does not exist")
    norm = vecnormalize_path_for(path)
    if normalize and not norm.is_file():
        raise ValueError(f"--policies: {str(path)!r} has no VecNormalize statistics ({norm} "
                         "is missing): it would see raw observations it was not trained on. "
                         "Give --no-normalize to evaluate it on raw observations anyway")
    return path


def policy_files(spec: str) -> list[Path]:
    """Every file the policy of ``spec`` is built from: a model zip with its VecNormalize
    statistics and its run's config.yml, an RLlib checkpoint's files, a gate or envelope
    file with its members' files; a controller's config file
    (``agents.controllers.controller_files``; none for the others and the viscous settings,
    which the code defines)."""
    from agents.train import run_config_for, vecnormalize_path_for

    if spec in REGISTRY:
        return controller_files(spec)
    if VISCOUS_GRID.fullmatch(spec):
        return []
    gate = gate_file(spec)
    if gate is not None:
        from agents.load_gate import gate_path, load_gate

        g = load_gate(gate or None)
        return [gate_path(gate or None), *policy_files(g.light), *policy_files(g.heavy)]
    if spec.startswith(SUPERVISED_PREFIX):
        from agents.supervisor import envelope_path

        return [envelope_path(), *policy_files(spec[len(SUPERVISED_PREFIX):])]
    if spec.startswith(RLLIB_PREFIX):
        root = Path(spec[len(RLLIB_PREFIX):])
        return sorted(p for p in root.rglob("*") if p.is_file()) if root.is_dir() else [root]
    if _GROUP.fullmatch(spec):
        return [f for member in policy_members(spec)[1] for f in policy_files(member)]
    path = model_path(spec)
    norm = vecnormalize_path_for(path)
    run_cfg = run_config_for(path)  # its frame_stack and preset shape the policy too
    return [f for f in (path, norm, run_cfg) if f is not None and f.is_file()]


def policy_digest(spec: str) -> str:
    """SHA-256 over the names and bytes of :func:`policy_files` (a missing file counts by
    its name): what a stored result of ``spec`` was computed with."""
    import hashlib

    h = hashlib.sha256(spec.encode())
    for path in policy_files(spec):
        h.update(path.name.encode())
        h.update(path.read_bytes() if path.is_file() else b"missing")
    return h.hexdigest()


def make_policy(spec: str, control_period: float = 0.01, normalize: bool = True) -> Any:
    """A registered controller name (``agents.policies.REGISTRY``), a viscous setting
    ``viscous_cl<kN s/m>_cy<kN s/m>``, a package policy or a model zip (with its
    VecNormalize statistics; ``normalize=False``: on raw observations)."""
    if spec in REGISTRY:
        return make_controller(spec, control_period=control_period)
    if gate_file(spec) is not None:
        from agents.load_gate import LoadGatedPolicy, load_gate

        gate = load_gate(gate_file(spec))
        return LoadGatedPolicy(make_policy(gate.light, control_period, normalize),
                               make_policy(gate.heavy, control_period, normalize),
                               gate.threshold)
    if spec.startswith(SUPERVISED_PREFIX):
        from agents.supervisor import SupervisedPolicy, load_envelope

        inner = make_policy(spec[len(SUPERVISED_PREFIX):], control_period, normalize)
        return SupervisedPolicy(inner, load_envelope(), control_period)
    grid = VISCOUS_GRID.fullmatch(spec)
    if grid:
        return ViscousPolicy(float(grid["cl"]) * 1e3, float(grid["cy"]) * 1e3)
    if spec.startswith(RLLIB_PREFIX):  # an RLlib checkpoint (agents.rllib_train)
        from agents.rllib_train import load_policy as load_rllib_policy

        return load_rllib_policy(spec)
    return load_model_policy(spec, normalize)


def load_model_policy(spec: str | Path, normalize: bool = True) -> Any:
    """A checked model zip (see :func:`check_policy_spec`) as a policy on raw observations;
    a VecNormalize whose observation shape differs from the model's is an error."""
    from agents.train import load_policy, vecnormalize_path_for

    path = check_policy_spec(str(spec), normalize)
    try:
        policy = load_policy(path)
    except Exception as exc:  # noqa: BLE001 - a broken zip or pickle: name the file
        raise ValueError(f"--policies: cannot load {str(path)!r} or its "
                         f"{vecnormalize_path_for(path).name} ({type(exc).__name__}: {exc})"
                         ) from None
    if not normalize:
        policy.vecnorm = None
    elif policy.vecnorm is not None:
        # the model reads frame_stack normalised frames side by side
        got = stacked_shape(tuple(np.shape(policy.vecnorm.obs_rms.mean)),
                            policy.frame_stack or 1)
        want = tuple(policy.model.observation_space.shape)
        if got != want:
            raise ValueError(f"--policies: {vecnormalize_path_for(path)} normalises observations "
                             f"of shape {got}, but the model {str(path)!r} reads shape {want}: "
                             "statistics of another observation layout")
    return policy


def policy_name(spec: str) -> str:
    """Row label: the controller or package-policy name, the seed group's name, the
    model's file stem (its folder's name for a ``model.zip``), ``rllib-<run folder>``
    for an RLlib checkpoint, ``load_gated-<X>`` for ``load_gated:load_gate_<X>``."""
    gate = gate_file(spec)
    if gate:
        return f"{LOAD_GATED}-{Path(gate).stem.removeprefix('load_gate_')}"
    if spec.startswith(SUPERVISED_PREFIX):
        return f"supervised-{policy_name(spec[len(SUPERVISED_PREFIX):])}"
    if spec.startswith(RLLIB_PREFIX):
        path = Path(spec[len(RLLIB_PREFIX):]).resolve()
        return f"rllib-{(path.parent if path.name == 'checkpoint' else path).name}"
    if _GROUP.fullmatch(spec):
        return spec.split("=", 1)[0]
    spec = canonical_spec(spec)
    if spec.endswith(".zip"):
        path = Path(spec)
        return path.parent.name if path.stem == "model" else path.stem
    return spec


def model_env_overrides(path: str | Path) -> dict[str, Any]:
    """The env settings ``MODEL_ENV_KEYS`` of the preset a model was trained on (its run's
    ``config.yml``, beside the model or above ``checkpoints/``: ``preset`` and
    ``env_kwargs``); without one, the observation set whose size the model's VecNormalize
    statistics have (``layouts.observation_of_size``), else ``{}``."""
    from agents.train import run_config_for
    from wagon_env.envs.presets import load_preset

    path = Path(path)
    cfg = run_config_for(path)
    run_cfg = (read_yaml(cfg, "run config") or {}) if cfg is not None else {}
    if not run_cfg.get("preset"):
        return _observation_of_statistics(path)
    try:
        preset = load_preset(run_cfg["preset"], run_cfg.get("env_kwargs") or {})
    except (OSError, ValueError) as exc:
        raise ValueError(f"--policies: {str(path)!r} was trained on preset "
                         f"{run_cfg['preset']!r} ({cfg}), which cannot be loaded here: {exc}"
                         ) from None
    return {k: preset[k] for k in MODEL_ENV_KEYS}


def _observation_of_statistics(path: Path) -> dict[str, Any]:
    """``{"observation": ...}`` from the size of a model's VecNormalize statistics."""
    import pickle

    from agents.train import vecnormalize_path_for
    from wagon_env.envs.layouts import observation_of_size

    norm = vecnormalize_path_for(path)
    if not norm.is_file():
        return {}
    try:
        with open(norm, "rb") as f:
            size = int(np.shape(pickle.load(f).obs_rms.mean)[0])
    except Exception as exc:  # noqa: BLE001 - not a pickle, or not of a VecNormalize
        raise ValueError(f"--policies: {norm} is not a VecNormalize file saved by training "
                         f"({type(exc).__name__}: {str(exc)[:120]})") from None
    return {"observation": observation_of_size(size)}


def policy_env_overrides(spec: str) -> dict[str, Any]:
    """Env keyword arguments a policy needs: what its controller registered
    (``agents.policies``; e.g. ``kbps`` runs on the ``active+passive`` mode, ``lqr`` reads
    the ``full`` observation), those of ``viscous`` for a viscous setting, a trained model's
    training-preset settings (:func:`model_env_overrides`)."""
    if spec in REGISTRY:
        return controller_env_kwargs(spec)
    if gate_file(spec) is not None:
        from agents.load_gate import OBSERVATION, load_gate

        return {**policy_env_overrides(load_gate(gate_file(spec)).light),
                "observation": OBSERVATION}
    if spec.startswith(SUPERVISED_PREFIX):
        return policy_env_overrides(spec[len(SUPERVISED_PREFIX):])
    if VISCOUS_GRID.fullmatch(spec):
        return controller_env_kwargs("viscous")
    if spec.startswith(RLLIB_PREFIX):
        from agents.rllib_train import training_env_settings

        return training_env_settings(spec)
    return model_env_overrides(model_path(spec))
