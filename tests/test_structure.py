"""Structure: named layouts, the reward-term and controller registries, one-way imports."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest

from agents.controllers import CONTROLLERS, controller_env_kwargs, make_controller
from agents.policy_specs import policy_env_overrides
from wagon_env.config import ConfigError
from wagon_env.envs.damping import WagonDampingEnv
from wagon_env.envs.layouts import ACTIONS, FULL, SENSORS, SENSORS_LOAD, Block, NamedLayout
from wagon_env.envs.presets import DEFAULTS, load_preset
from wagon_env.envs.rewards import INFO_TERMS, REWARD_TERMS, TERMS, reward_settings, terms_table
from wagon_env.sim import layout as L
from wagon_env.sim import outputs as O

ROOT = Path(__file__).resolve().parents[1]
SHORT = {"episode": {"duration": 0.05}}


@pytest.fixture(scope="module")
def env() -> WagonDampingEnv:
    e = WagonDampingEnv("laden_120", **SHORT)
    e.reset(seed=0)
    return e


def test_named_layout_slices_names_and_errors() -> None:
    lay = NamedLayout([Block("a", 2, "m", 1.0, ""), Block("b", 1, "s", (2.0,), "")])
    assert lay.size == 3 and lay.names == ("a_0", "a_1", "b")
    assert lay.slice("a") == slice(0, 2) and lay.index("b") == 2
    assert lay.structure() == {"a": 2, "b": 1} and lay.units() == ("m", "m", "s")
    np.testing.assert_array_equal(lay.scales(["b", "a"]), [2.0, 1.0, 1.0])
    with pytest.raises(KeyError, match="use slice"):
        lay.index("a")
    with pytest.raises(KeyError, match="no block 'c'"):
        lay.slice("c")
    with pytest.raises(ValueError, match="twice"):
        NamedLayout([Block("a", 1, "", 1.0, ""), Block("a", 1, "", 1.0, "")])


def test_env_exposes_the_layouts(env: WagonDampingEnv) -> None:
    assert env.observation_names == SENSORS.names
    assert sum(env.observation_structure.values()) == env.observation_space.shape[0]
    assert list(env.observation_structure) == [b.name for b in SENSORS.blocks]
    assert env.action_names == ACTIONS.names and len(env.action_names) == env.action_space.shape[0]
    assert ACTIONS.size == L.N_DAMPER
    full = WagonDampingEnv("laden_120", observation="full", **SHORT)
    assert full.observation_names == FULL.names and full.observation_structure["state"] == L.N_STATE
    assert full.observation_space.shape == (FULL.size,)


def test_sensor_blocks_carry_their_named_signals(env: WagonDampingEnv) -> None:
    """Each sensor block is its output signal divided by the block's scale (clipped)."""
    env.reset(seed=0)
    action = np.full(ACTIONS.size, 0.3, dtype=np.float32)
    obs, *_ = env.step(action)
    row = env.last_row
    for block, out in (("cb_acc_y", O.S_ACC_Y), ("damper_stroke", O.S_DAMP_S),
                       ("damper_rate", O.S_DAMP_V)):
        expect = np.clip(row[out] / SENSORS.scales([block]), -5.0, 5.0)
        np.testing.assert_allclose(obs[SENSORS.slice(block)], expect, rtol=1e-6, atol=1e-7)
    np.testing.assert_allclose(obs[SENSORS.slice("action")], action)
    assert obs[SENSORS.index("speed")] == pytest.approx(1.2)


def test_shared_signals_on_a_known_row() -> None:
    row = np.zeros(O.N_OUT)
    row[O.S_RAIL_DY] = [0.001, 0.003, -0.002, -0.004]
    row[O.S_Y] = [10e3, -20e3, -5e3, 5e3]
    row[O.S_Q] = [50e3, 40e3, 0.0, 50e3]
    np.testing.assert_allclose(O.wheelset_lateral(row), [0.002, -0.003])
    np.testing.assert_allclose(O.sum_y(row), [-10e3, 0.0])
    np.testing.assert_allclose(O.y_over_q(row), [0.2, 0.5, -5e3, -0.1])  # Q floored at 1 N
    rows = np.stack([row, 2 * row])
    assert O.wheelset_lateral(rows).shape == (2, L.N_WS)
    np.testing.assert_allclose(O.sum_y(rows)[1], 2 * O.sum_y(row))


def test_reward_terms_declared_once_drive_info_defaults_and_validation(env: WagonDampingEnv
                                                                       ) -> None:
    assert TERMS == tuple(t.name for t in REWARD_TERMS)
    assert DEFAULTS["reward"]["weights"] == {t.name: t.weight for t in REWARD_TERMS}
    for st in reward_settings():
        assert DEFAULTS["reward"][st.key] == st.default
    env.reset(seed=0)
    *_, info = env.step(np.zeros(ACTIONS.size))
    assert [k for k in info if k.startswith("reward_")] == list(INFO_TERMS)
    for st in reward_settings():
        bad = "nope" if st.choices else st.high * 10.0
        with pytest.raises(ConfigError, match=f"reward.{st.key}"):
            load_preset("laden_120", {"reward": {st.key: bad}})
    with pytest.raises(ConfigError, match="reward.weights.hunting"):
        load_preset("laden_120", {"reward": {"weights": {"hunting": -1.0}}})


def test_docs_reward_table_is_the_generated_one() -> None:
    assert terms_table() in (ROOT / "docs" / "model" / "env.md").read_text()


def test_docs_observation_tables_are_the_generated_ones() -> None:
    """Every row of the generated sensor tables is in docs/model/env.md, and the sim-to-real
    noise and bias are those the sensor blocks declare."""
    from wagon_env.envs import realism
    from wagon_env.envs.layouts import OBSERVATION_SETS
    from wagon_env.envs.observations import observation_table

    doc = (ROOT / "docs" / "model" / "env.md").read_text()
    assert observation_table("sensors") in doc
    for obs_set in OBSERVATION_SETS:
        for row in observation_table(obs_set.name).splitlines():
            assert row in doc, row
    for name, std in (("noise_std", realism.NOISE_STD), ("bias_std", realism.BIAS_STD)):
        declared = {b.name: getattr(b, name) for b in SENSORS_LOAD.blocks
                    if getattr(b, name) is not None}
        assert std == declared and set(std) == {b.name for b in SENSORS_LOAD.blocks} - {"action"}


def test_every_controller_declares_an_env_it_runs_on() -> None:
    assert controller_env_kwargs("lqr") == {"observation": "full"}
    assert controller_env_kwargs("kbps") == {"damper_mode": "active+passive"}
    for name in CONTROLLERS:
        kwargs = controller_env_kwargs(name)
        assert policy_env_overrides(name) == kwargs
        load_preset("laden_120", kwargs)  # a valid preset
    assert policy_env_overrides("runs/model.zip") == {}
    pol = make_controller("skyhook", control_period=0.02)
    assert pol.control_period == 0.02
    with pytest.raises(ValueError, match="unknown controller"):
        controller_env_kwargs("nope")


# ------------------------------------------------------------------ import graph
PACKAGES = ("wagon_env", "agents")
def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def source_modules() -> dict[str, Path]:
    """Every module of the packages: dotted name -> file."""
    return {_module_name(f): f for pkg in PACKAGES for f in sorted((ROOT / pkg).rglob("*.py"))}


def imported_modules(name: str, path: Path, modules: Mapping[str, Path]) -> set[str]:
    """The project modules that ``name`` imports anywhere in its source (module level,
    functions, ``if TYPE_CHECKING``): ``from a.b import c`` is ``a.b.c`` when that is a
    module, else ``a.b``; relative imports resolved."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join([*up, *([node.module] if node.module else [])])
            for a in node.names:
                full = f"{base}.{a.name}"
                found.add(full if full in modules else base)
    out = set()
    for target in found:
        while target and target not in modules:
            target = target.rpartition(".")[0]
        if target and target != name:
            out.add(target)
    return out


def import_graph() -> dict[str, set[str]]:
    modules = source_modules()
    return {m: imported_modules(m, f, modules) for m, f in modules.items()}


def documented_layers() -> dict[str, int]:
    """Module or package -> layer number, from the table under "## Layer order" of
    docs/ARCHITECTURE.md."""
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    section = text.split("## Layer order", 1)[1].split("\n## ", 1)[0]
    layers: dict[str, int] = {}
    for line in section.splitlines():
        m = re.match(r"\|\s*(\d+) [^|]*\|(.*)\|\s*$", line)
        if m:
            for mod in re.findall(r"`([\w.]+)`", m[2]):
                assert mod not in layers, f"{mod} placed twice in ARCHITECTURE.md"
                layers[mod] = int(m[1])
    assert layers, "no layer table under '## Layer order' in docs/ARCHITECTURE.md"
    return layers


def layer_of(module: str, layers: Mapping[str, int]) -> int:
    name = module
    while name not in layers:
        if "." not in name:
            raise AssertionError(f"{module}: no row of the layer table in "
                                 "docs/ARCHITECTURE.md places it")
        name = name.rpartition(".")[0]
    return layers[name]


def circles(graph: Mapping[str, set[str]]) -> list[frozenset[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[frozenset[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.add(w)
                if w == v:
                    break
            if len(comp) > 1:
                found.append(frozenset(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_import_reader_sees_function_level_and_relative_imports(tmp_path) -> None:
    src = tmp_path / "m.py"
    src.write_text("import a.b\nfrom . import c\ndef f():\n    from a.b import d, x\n")
    mods = {"p.m": src, "a.b": src, "a.b.d": src, "p.c": src}
    assert imported_modules("p.m", src, mods) == {"a.b", "a.b.d", "p.c"}
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [
        frozenset({"a", "b", "c"})]


def test_imports_run_down_the_documented_layers() -> None:
    """No module imports from a layer above its own (docs/ARCHITECTURE.md), even inside a
    function; ``wagon_env`` never imports ``agents``."""
    layers = documented_layers()
    graph = import_graph()
    upward = sorted(f"{m} (layer {layer_of(m, layers)}) imports {t} (layer {layer_of(t, layers)})"
                    for m, targets in graph.items() for t in targets
                    if layer_of(t, layers) > layer_of(m, layers))
    assert not upward, "imports that run up the layers:\n" + "\n".join(upward)


def test_no_import_circles() -> None:
    found = circles(import_graph())
    assert not found, [sorted(c) for c in found]


def test_importing_the_package_touches_no_file_and_registers_the_envs(tmp_path) -> None:
    """``import wagon_env`` creates no cache folder, leaves numba unimported and its cache
    setting alone, registers the env id; the first kernel module picks the cache folder."""
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env["WAGON_ENV_CACHE"] = str(tmp_path / "cache")
    code = ("import os, sys, gymnasium, wagon_env; from wagon_env.envs import ENV_ID; "
            "print('numba' in sys.modules, 'NUMBA_CACHE_DIR' in os.environ, "
            "ENV_ID in gymnasium.registry, os.path.exists(os.environ['WAGON_ENV_CACHE'])); "
            "import wagon_env.jit as j; "
            "print(os.environ['NUMBA_CACHE_DIR'] == j.numba_cache_dir())")
    out = subprocess.run([sys.executable, "-c", code], env=env, text=True, capture_output=True,
                         cwd=ROOT, timeout=120, check=True)
    assert out.stdout.split() == ["False", "False", "True", "False", "True"], out.stderr
    assert (tmp_path / "cache" / "numba").is_dir()


def test_a_controller_registered_in_one_place_is_evaluable() -> None:
    """A throw-away controller registered with one call (what a new controller module does)
    is a valid ``--policies`` spec, builds, and runs on the env it declares."""
    from agents.controllers import PassivePolicy
    from agents.policies import REGISTRY, register_controller
    from agents.policy_specs import check_policy_spec, make_policy

    register_controller("throwaway", lambda period: PassivePolicy(), "test only",
                        {"observation": "full"})
    try:
        assert check_policy_spec("throwaway") is None
        assert policy_env_overrides("throwaway") == {"observation": "full"}
        pol = make_policy("throwaway")
        e = WagonDampingEnv("laden_120", **SHORT, **policy_env_overrides("throwaway"))
        obs, _ = e.reset(seed=0)
        action, _ = pol.predict(obs)
        assert e.step(action)[0].shape == (FULL.size,)
    finally:
        del REGISTRY["throwaway"]


def _paragraph(doc: str, header: str) -> str:
    return " ".join(p for p in doc.split("\n\n") if p.startswith(header))


def test_every_module_is_named_in_the_architecture() -> None:
    """docs/ARCHITECTURE.md names every module: a package's modules (``name.py``) in its
    paragraph (``**`pkg/`**``, the top-level modules anywhere), every package as ``pkg/``."""
    doc = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    missing = []
    for name, path in source_modules().items():
        parts = name.split(".")
        if path.name == "__init__.py":
            if len(parts) > 1 and f"`{parts[-1]}/`" not in doc:
                missing.append(name)
            continue
        if parts[0] == "agents":
            where = _paragraph(doc, "**`agents/`**")
        elif len(parts) == 2:
            where = doc
        else:
            where = _paragraph(doc, f"**`{parts[1]}/`**")
        if f"`{path.name}`" not in where:
            missing.append(name)
    assert not missing, f"docs/ARCHITECTURE.md does not name {missing}"


_BARE_KMH = re.compile(r"(?<![\w.])3\.6(?![\d\w])\s*[*/]|[*/]\s*3\.6(?![\d\w])")


def test_speed_conversions_use_the_one_km_h_constant() -> None:
    """Every km/h conversion goes through ``units.KMH_PER_M_S`` (docstring examples excepted)."""
    hits = []
    for path in sorted([*(ROOT / "wagon_env").rglob("*.py"), *(ROOT / "agents").rglob("*.py")]):
        if path.name == "units.py":
            continue
        for n, line in enumerate(path.read_text().splitlines(), 1):
            if _BARE_KMH.search(line) and not line.lstrip().startswith(">>>"):
                hits.append(f"{path.relative_to(ROOT)}:{n}: {line.strip()}")
    assert not hits, "bare 3.6 km/h conversions:\n" + "\n".join(hits)


def test_bare_km_h_pattern_catches_a_conversion() -> None:
    assert _BARE_KMH.search("v = speed * 3.6") and _BARE_KMH.search("v / 3.6")
    assert not _BARE_KMH.search("figsize=(6.4, 3.6)") and not _BARE_KMH.search("x * 3.65")
