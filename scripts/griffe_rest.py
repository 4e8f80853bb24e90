"""A Griffe extension for the documentation site: the docstrings' reST-isms read as Markdown.

The package's docstrings are written for reading in the source and in ``help()``: code in
``double backticks`` (Markdown reads that as code too), cross-references as reST roles
(``:func:`benchmark```), simple tables between ``=====`` rules and literal blocks after ``::``.
mkdocstrings renders docstrings as Markdown, so ``mkdocs.yml`` loads this extension, which rewrites
each docstring's text as it is loaded, before it is parsed (the sources are not touched):

* a role, ``:class:`~uavnav_mj.task.env.UavNavEnv```, becomes code, ```UavNavEnv``` (the ``~``
  form keeps the last name, as Sphinx shows it);
* a simple table becomes a Markdown table (its first rows up to the second rule are the header)
  or, without a header, a list (``* `name`: text`` for two columns);
* a paragraph's closing ``::`` becomes ``:`` (the indented block after it is code in Markdown too);
* a Google-style ``Args:`` section (``name: text`` entries, indented under it) becomes a list.

Pure text processing: ``python scripts/griffe_rest.py FILE`` prints a file's converted docstrings'
text for a look.
"""

from __future__ import annotations

import importlib
import inspect
import re
import sys
from pathlib import Path

import griffe

ROLE = re.compile(r":(?:py:)?(?:func|class|data|mod|meth|attr|exc|obj|const|ref|term):`(~?)([^`]+)`")
RULE = re.compile(r"^(\s*)(=+)(\s+=+)*\s*$")
SECTION = re.compile(r"^(\s*)(Args|Arguments|Parameters|Attributes|Returns|Raises):\s*$")
ENTRY = re.compile(r"^(\s*)([\w*][\w*, ]*):\s*(.*)$")


def _section(lines: list[str], i: int) -> tuple[list[str], int]:
    """The ``Args:``-style section at ``lines[i]`` as a bold title and a list; and the next line."""
    indent, title = SECTION.match(lines[i]).groups()
    out, j, entry_indent = ["", f"{indent}**{title}:**", ""], i + 1, None
    while j < len(lines) and (not lines[j].strip() or len(lines[j]) - len(lines[j].lstrip()) > len(indent)):
        line = lines[j]
        depth = len(line) - len(line.lstrip())
        m = ENTRY.match(line)
        if m and (entry_indent is None or depth == entry_indent):
            entry_indent = depth
            names = ", ".join(f"`{n.strip()}`" for n in m.group(2).split(","))
            out.append(f"{indent}* {names}: {m.group(3)}")
        elif line.strip():
            out.append(f"{indent}  {line.strip()}")
        j += 1
    return out + [""], j


def _role(match: re.Match) -> str:
    tilde, target = match.groups()
    target = target.strip()
    if "<" in target and target.endswith(">"):  # :func:`text <target>`
        target = target[:target.index("<")].strip()
    return f"`{target.rsplit('.', 1)[-1] if tilde else target}`"


def _columns(rule: str) -> list[tuple[int, int]]:
    return [(m.start(), m.end()) for m in re.finditer(r"=+", rule)]


def _cells(line: str, cols: list[tuple[int, int]]) -> list[str]:
    out = []
    for k, (start, _) in enumerate(cols):
        end = cols[k + 1][0] if k + 1 < len(cols) else len(line)
        out.append(line[start:end].strip())
    return out


def _table(lines: list[str], indent: str) -> list[str]:
    """One simple table (its lines, rules included) as Markdown."""
    cols = _columns(lines[0])
    rules = [i for i, line in enumerate(lines) if RULE.match(line)]
    header_end = rules[1] if len(rules) >= 3 else None
    rows: list[list[str]] = []
    for i, line in enumerate(lines):
        if i in rules or not line.strip():
            continue
        cells = _cells(line, cols)
        if rows and not cells[0] and (header_end is None or i > header_end or len(rows) > 1):
            rows[-1] = [f"{a} {b}".strip() for a, b in zip(rows[-1], cells)]  # a continuation line
        else:
            rows.append(cells)
    if header_end is not None:
        n_header = sum(1 for i, line in enumerate(lines[:header_end]) if i not in rules and line.strip())
        header, body = rows[:n_header] or [[""] * len(cols)], rows[n_header:]
        md = [indent + "| " + " | ".join(header[0]) + " |", indent + "|" + "---|" * len(cols)]
        md += [indent + "| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in body]
    elif len(cols) == 2:
        md = [f"{indent}* {name if name.startswith('`') else f'`{name}`'}: {text}" for name, text in rows]
    else:
        md = [indent + "|" + " |" * len(cols), indent + "|" + "---|" * len(cols)]
        md += [indent + "| " + " | ".join(c.replace("|", "\\|") for c in row) + " |" for row in rows]
    return ["", *md, ""]


def rest_to_markdown(text: str) -> str:
    """The docstring ``text`` with its roles, simple tables and ``::`` as Markdown."""
    text = ROLE.sub(_role, text)
    lines = text.split("\n")
    out: list[str] = []
    i = 0
    while i < len(lines):
        m = RULE.match(lines[i])
        if m and m.group(3):  # a rule of two or more columns opens a table; it closes at the first
            j = i + 1            # rule after it that is followed by a blank line or the end
            while j < len(lines) and not (RULE.match(lines[j]) and (j + 1 == len(lines) or not lines[j + 1].strip())):
                j += 1
            if j == len(lines):  # no closing rule: not a table
                out.append(lines[i])
                i += 1
                continue
            out += _table(lines[i:j + 1], m.group(1))
            i = j + 1
            continue
        if SECTION.match(lines[i]):
            section, i = _section(lines, i)
            out += section
            continue
        line = lines[i]
        if line.rstrip().endswith("::") and not line.rstrip().endswith(":::"):
            stripped = line.rstrip()[:-2].rstrip()
            line = "" if not stripped.strip() else stripped + ":"
        out.append(line)
        i += 1
    return "\n".join(out)


class RestToMarkdown(griffe.Extension):
    """Rewrite every loaded object's docstring with :func:`rest_to_markdown`. A module that adds to
    its own docstring when it loads (``__doc__ = __doc__ + ...``: ``uavnav_mj.policies.methods``
    appends the registry's table) is imported for the docstring it ends with."""

    def on_instance(self, *, obj: griffe.Object, **kwargs) -> None:
        if obj.docstring is None:
            return
        text = obj.docstring.value
        path = getattr(obj, "filepath", None)
        if obj.is_module and isinstance(path, Path) and "\n__doc__ = " in path.read_text(encoding="utf-8"):
            try:
                text = inspect.cleandoc(importlib.import_module(obj.path).__doc__ or text)
            except Exception as exc:  # the static docstring then, and say why
                print(f"griffe_rest: {obj.path} not imported ({exc}); its static docstring is shown", file=sys.stderr)
        obj.docstring.value = rest_to_markdown(text)


if __name__ == "__main__":
    import ast

    for node in ast.walk(ast.parse(open(sys.argv[1]).read())):
        doc = ast.get_docstring(node) if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef)) else None
        if doc:
            print(rest_to_markdown(doc), "\n----")
