"""The package's architecture, read from its folders: each subpackage imports only from itself and
the subpackages below it in :data:`ORDER`, no two modules import each other (directly or around a
cycle, lazy imports inside functions included), and the pure subpackages never import MuJoCo, torch
or Stable-Baselines3."""

import ast
import subprocess
import sys
from pathlib import Path

import uavnav_mj

PACKAGE = Path(uavnav_mj.__file__).parent

ORDER = ("core", "worlds", "sim", "task", "safety", "policies", "scaleout", "train", "eval", "studies")
"""The subpackages, lowest first (the table in ``uavnav_mj.__doc__`` and the development page)."""
PURE = ("core", "worlds", "safety", "policies")
"""Subpackages that import neither MuJoCo nor torch nor Stable-Baselines3 (nor dm_control)."""
TOP_LEVEL = ("__init__",)
"""The only modules beside the subpackages."""


def modules() -> dict[str, Path]:
    """Dotted module name below ``uavnav_mj`` (``"task.env"``) -> file."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        if rel.parts[0] == "assets":
            continue
        out[".".join(p for p in rel.parts if p != "__init__") or "__init__"] = path
    return out


def imported(path: Path, known: set[str]) -> set[str]:
    """Every uavnav_mj module ``path`` imports (``"task.env"``), at the top or inside functions.
    ``from uavnav_mj.task import env`` counts as ``task.env``; ``from uavnav_mj.task.env import X`` too."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "uavnav_mj":
            base = node.module.split(".", 1)[1] if "." in node.module else ""
            for alias in node.names:
                sub = f"{base}.{alias.name}" if base else alias.name
                out.add(sub if sub in known else base)
        elif isinstance(node, ast.Import):
            out |= {a.name.split(".", 1)[1] for a in node.names if a.name.startswith("uavnav_mj.")}
    return {m for m in out if m}


def graph() -> dict[str, set[str]]:
    mods = modules()
    known = set(mods)
    return {name: imported(path, known) - {name} for name, path in mods.items()}


def package_of(module: str) -> str:
    return module.split(".")[0]


def test_every_module_lives_in_a_known_subpackage():
    stray = sorted(m for m in modules() if m not in TOP_LEVEL and package_of(m) not in ORDER)
    assert not stray, f"modules outside the subpackages {ORDER}: {stray}"
    folders = sorted(p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists())
    assert folders == sorted(ORDER), folders


def test_imports_run_only_downward():
    rank = {p: i for i, p in enumerate(ORDER)}
    bad = []
    for mod, deps in graph().items():
        if mod in TOP_LEVEL:
            continue
        for dep in deps:
            if dep in TOP_LEVEL:
                continue
            if rank[package_of(dep)] > rank[package_of(mod)]:
                bad.append(f"uavnav_mj.{mod} ({package_of(mod)}) imports uavnav_mj.{dep} ({package_of(dep)})")
    assert not bad, bad


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``edges`` as a list of nodes (first == last), or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(node: str) -> list[str] | None:
        state[node] = 1
        stack.append(node)
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == 1:
                return stack[stack.index(nxt):] + [nxt]
            if nxt not in state and (found := visit(nxt)):
                return found
        stack.pop()
        state[node] = 2
        return None

    for node in sorted(edges):
        if node not in state and (found := visit(node)):
            return found
    return None


def test_no_import_cycle_between_modules():
    # a subpackage's __init__ re-exports its modules; it is not a module of its own for cycles
    edges = {m: {d for d in deps if d not in ORDER} for m, deps in graph().items() if m not in ORDER}
    cycle = find_cycle(edges)
    assert cycle is None, " -> ".join(cycle)


def test_find_cycle_finds_one():
    assert find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert find_cycle({"a": {"b"}, "b": set()}) is None


def test_pure_subpackages_never_import_mujoco_torch_or_sb3():
    pure = sorted(f"uavnav_mj.{m}" for m in modules() if m not in TOP_LEVEL and package_of(m) in PURE)
    code = ("import sys\n" + "".join(f"import {m}\n" for m in pure)
            + "print(sorted(k for k in ('mujoco', 'torch', 'stable_baselines3', 'dm_control') if k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", (pure, out.stdout)
    assert "uavnav_mj.safety.cbf" in pure and "uavnav_mj.core.config" in pure


def test_the_package_docstring_lists_the_subpackages_in_order():
    rows = [line.split()[0] for line in uavnav_mj.__doc__.splitlines() if line.split() and line.split()[0] in ORDER]
    assert tuple(rows) == ORDER, rows
