"""The package's layers (the table in ``uavnav_mj.__doc__``): imports run only downward, and the
core and control layers never import MuJoCo, torch or Stable-Baselines3."""

import ast
import re
import subprocess
import sys
from pathlib import Path

import uavnav_mj

PACKAGE = Path(uavnav_mj.__file__).parent


def layers() -> dict[str, int]:
    """module -> layer index (0 = top of the table), parsed from the package docstring."""
    lines = uavnav_mj.__doc__.split("Layers.", 1)[1].splitlines()
    rules = [i for i, line in enumerate(lines) if line.startswith("=====")]
    rank: dict[str, int] = {}
    level = -1
    for line in lines[rules[1] + 1:rules[2]]:  # the rows between the header rule and the closing one
        words = line.split()
        if not line.startswith(" "):
            level += 1
            words = words[1:]
        for w in words:
            rank[w] = level
    return rank


def imported(path: Path) -> set[str]:
    """Every uavnav_mj module ``path`` imports, at the top or inside functions."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.split(".")[0] == "uavnav_mj":
            if node.module == "uavnav_mj":
                out |= {a.name for a in node.names}
            else:
                out.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            out |= {a.name.split(".")[1] for a in node.names if a.name.startswith("uavnav_mj.")}
    return out


def test_the_table_lists_every_module_once():
    rank = layers()
    modules = {p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    assert set(rank) == modules, (sorted(modules - set(rank)), sorted(set(rank) - modules))


def test_imports_run_only_downward():
    rank = layers()
    bad = []
    for path in sorted(PACKAGE.glob("*.py")):
        if path.stem == "__init__":
            continue
        for dep in imported(path) & set(rank):
            if rank[dep] > rank[path.stem]:
                bad.append(f"{path.stem} (layer {rank[path.stem]}) imports {dep} (layer {rank[dep]})")
    assert not bad, bad


def test_core_and_control_never_import_mujoco_torch_or_sb3():
    rank = layers()
    pure = sorted(m for m, r in rank.items() if r in (0, 3))
    code = ("import sys\n" + "".join(f"import uavnav_mj.{m}\n" for m in pure)
            + "print(sorted(k for k in ('mujoco', 'torch', 'stable_baselines3', 'dm_control') if k in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", (pure, out.stdout)
    assert re.search(r"\bcbf\b", " ".join(pure)) and "config" in pure
