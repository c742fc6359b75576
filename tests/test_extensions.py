"""The "Where to put a new ..." table of docs/ARCHITECTURE.md matches the code: every row's
files are derived here from where the registries, the command table, the controller
registrations, the validation catalogue and an existing element live, and every test the
table names exists."""

from __future__ import annotations

import ast
import inspect
import re
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TOP = ("agents/", "configs/", "docs/", "tests/")


def _path(token: str) -> str:
    """A path of the table as a path from the repository root."""
    return token if token.startswith(TOP) else f"wagon_env/{token}"


def extension_rows() -> dict[str, tuple[set[str], list[str]]]:
    """Row name -> (files it touches, tests that check it), from docs/ARCHITECTURE.md."""
    text = (ROOT / "docs" / "ARCHITECTURE.md").read_text(encoding="utf-8")
    section = text.split("## Where to put a new ...", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 3 or cells[0] in ("new ...", "---"):
            continue
        files = {_path(t) for t in re.findall(r"`([^`\s]+\.(?:py|yaml|md))`", cells[1])
                 if not t.startswith("tests/")}
        tests, last = [], ""
        for t in re.findall(r"`([^`\s]*::\w+|tests/[^`\s]+\.py)`", cells[2]):
            file, _, name = t.partition("::")
            last = file or last
            tests.append(f"{last}::{name}" if name else last)
        rows[cells[0]] = (files, tests)
    assert len(rows) >= 10, rows
    return rows


ROWS = extension_rows()


def _rel(path: str | Path) -> str:
    return Path(path).resolve().relative_to(ROOT).as_posix()


def _docs_holding(text: str) -> set[str]:
    return {_rel(f) for f in (ROOT / "docs").rglob("*.md") if text in f.read_text()}


def _source(fn) -> str:
    return _rel(inspect.getsourcefile(getattr(fn, "py_func", fn)))


def test_every_named_file_and_test_exists() -> None:
    for name, (files, tests) in ROWS.items():
        for f in files:
            assert "<" in f or (ROOT / f).is_file(), f"{name}: {f} does not exist"
        for t in tests:
            file, _, func = t.partition("::")
            src = (ROOT / file).read_text()
            assert not func or re.search(rf"^def {func}\(", src, re.M), f"{name}: no {t}"


@pytest.mark.parametrize("row", ["reward term", "sensor", "observation set", "termination",
                                 "info figure"])
def test_task_piece_rows_list_the_files_their_registries_live_in(row: str) -> None:
    from wagon_env.envs import fused, layouts, rewards
    from wagon_env.envs.info import info_table
    from wagon_env.envs.observations import observation_table

    if row == "reward term":
        derived = ({_rel(rewards.__file__)} | _docs_holding(rewards.terms_table())
                   | {_source(t.compute) for t in rewards.REWARD_TERMS if t.compute})
    elif row in ("sensor", "observation set"):
        derived = ({_rel(layouts.__file__)} | _docs_holding(observation_table("sensors"))
                   | {_source(s.fill) for o in layouts.OBSERVATION_SETS for s in o.sensors})
    elif row == "termination":
        checks = [t.check for t in rewards.TERMINATIONS if t.check is not None]
        counters = {a for c in checks for a in inspect.signature(c.py_func).parameters
                    if a in fused.Tally._fields}
        resets = {_rel(f) for f in (ROOT / "wagon_env" / "envs").glob("*.py")
                  if any(f"tally.{c}[i] = 0" in f.read_text() for c in counters)}
        derived = ({_rel(rewards.__file__)} | _docs_holding(rewards.termination_table())
                   | {_source(c) for c in checks} | {_source(fused.Tally)} | resets)
    else:
        fills = {_source(prod.fill) for prod in fused.INFO_PRODUCERS if prod.fill}
        derived = {_rel(fused.__file__)} | _docs_holding(info_table(fused.INFO_PRODUCERS))
        assert ROWS[row][0] - derived and ROWS[row][0] - derived <= fills, ROWS[row][0]
        derived |= ROWS[row][0] & fills  # the example module the row names
    assert ROWS[row][0] == derived


def _top_level_defs(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    return ({n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
            | {t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets
               if isinstance(t, ast.Name)})


def test_controllers_register_where_the_row_says() -> None:
    """Every module that calls ``register_controller`` is ``agents/controllers.py`` or a
    module it imports; the row names exactly those."""
    calls = set()
    for f in (ROOT / "agents").glob("*.py"):
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "register_controller":
                calls.add(_rel(f))
    tree = ast.parse((ROOT / "agents" / "controllers.py").read_text())
    names = {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    names |= {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    imported = {f"{m.replace('.', '/')}.py" for m in names}
    assert calls <= {"agents/controllers.py"} | imported, calls
    assert ROWS["controller"][0] == calls


def test_every_command_module_has_the_two_entry_points() -> None:
    tree = ast.parse((ROOT / "wagon_env" / "cli.py").read_text())
    table = next(n for n in tree.body if isinstance(n, ast.AnnAssign)
                 and getattr(n.target, "id", "") == "COMMANDS")
    commands = ast.literal_eval(table.value)
    assert len(commands) >= 10
    for name, (module, _) in commands.items():
        path = ROOT / (module.replace(".", "/") + ".py")
        assert {"add_arguments", "run"} <= _top_level_defs(path), f"{name}: {module}"
    assert ROWS["CLI command"][0] == {"wagon_env/cli.py"}


def test_a_track_case_is_one_yaml_file(tmp_path: Path) -> None:
    """A copy of a track config under a new name builds without any code change."""
    from wagon_env.track.track import build_track

    new = tmp_path / "throwaway.yaml"
    shutil.copy(ROOT / "configs" / "tracks" / "tangent_kick.yaml", new)
    assert build_track(str(new)).array.size == build_track("tangent_kick").array.size
    assert ROWS["track case"][0] == {"configs/tracks/<name>.yaml"}


def test_every_target_group_is_in_the_catalogue() -> None:
    folder = ROOT / "wagon_env" / "analysis" / "validation"
    groups = {f.stem for f in folder.glob("targets_*.py") if "TARGETS" in f.read_text()}
    catalogue = (folder / "catalogue.py").read_text()
    assert groups and all(re.search(rf"\b{g}\.TARGETS\b", catalogue) for g in groups), groups
    assert ROWS["validation target"][0] == {
        "wagon_env/analysis/validation/targets_<group>.py",
        "wagon_env/analysis/validation/catalogue.py"}


def _files_matching(pattern: str, skip: tuple[str, ...] = ()) -> set[str]:
    regex = re.compile(pattern, re.M)
    sources = [*(ROOT / "wagon_env").rglob("*.py"), *(ROOT / "configs").rglob("*.yaml")]
    return {_rel(f) for f in sources if regex.search(f.read_text())
            and not _rel(f).startswith(skip)}


def test_element_rows_list_the_files_of_an_existing_element() -> None:
    """The files that hold the bump stops (their force law ``bumpstop_force``, their config
    block ``stops``) and the dampers (the functions of ``suspension/dampers.py``, their
    blocks ``DLA0``/``DYA0`` of ``P``, their config blocks and outputs; the env and the
    studies, which read the actuators, aside) are the element rows'."""
    stops = _files_matching(r"bumpstop_force|[\"']stops[\"']|^stops:")
    row = next(k for k in ROWS if k.startswith("suspension element (in"))
    assert ROWS[row][0] == stops
    src = (ROOT / "wagon_env" / "suspension" / "dampers.py").read_text()
    calls = "|".join(re.findall(r"^def (\w+)", src, re.M))
    dampers = _files_matching(rf"\b(?:{calls})\(|\bDLA0\b|\bDYA0\b|[\"']dampers[\"']|"
                              r"^dampers:|\(\"damper_force\"",
                              skip=("wagon_env/envs/", "wagon_env/analysis/"))
    row = next(k for k in ROWS if k.startswith("suspension element with"))
    files = {f.replace("<module>", "dampers") for f in ROWS[row][0]}
    assert files - {"wagon_env/envs/layouts.py", "wagon_env/envs/presets.py"} == dampers
