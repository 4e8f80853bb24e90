"""Generated blocks in Markdown files: the report scripts rewrite the text between two markers.

A block in README.md looks like::

    <!-- train-tables -->
    ... generated text ...
    <!-- /train-tables -->

:func:`replace_block` swaps the text between the markers and leaves the rest of the file as it
was. Pure Python: no MuJoCo, no torch.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["markers", "read_block", "replace_block"]


def markers(marker: str) -> tuple[str, str]:
    """The opening and closing comment of block ``marker``: ``<!-- marker -->``, ``<!-- /marker -->``."""
    if not marker or marker != marker.strip() or "--" in marker or marker.startswith("/"):
        raise ValueError(f"bad block marker {marker!r}: a non-empty name without spaces at the ends, "
                         "'--' or a leading '/'")
    return f"<!-- {marker} -->", f"<!-- /{marker} -->"


def _split(src: str, path: Path | str, marker: str) -> tuple[str, str, str]:
    """``(head, body, tail)`` around block ``marker``; the markers themselves are in neither part."""
    start, end = markers(marker)
    n_start, n_end = src.count(start), src.count(end)
    if n_start == 0 or n_end == 0:
        raise ValueError(f"{path} has no {start} ... {end} block")
    if n_start > 1 or n_end > 1:
        raise ValueError(f"{path} has {n_start} {start} and {n_end} {end} markers; expected one of each")
    head, rest = src.split(start, 1)
    if end not in rest:
        raise ValueError(f"{path}: {end} comes before {start}")
    body, tail = rest.split(end, 1)
    return head, body, tail


def read_block(path: Path | str, marker: str) -> str:
    """The text between the markers of block ``marker`` in ``path`` (without its leading newline)."""
    _, body, _ = _split(Path(path).read_text(), path, marker)
    return body[1:] if body.startswith("\n") else body


def replace_block(path: Path | str, marker: str, text: str) -> None:
    """Replace the text between ``<!-- marker -->`` and ``<!-- /marker -->`` in ``path`` by ``text``.

    The result reads ``<!-- marker -->\\n{text}<!-- /marker -->``: end ``text`` with a newline to put
    the closing marker on a line of its own. The file is written to a temporary sibling and renamed
    over the original, so a reader never sees half a file. Raises :class:`ValueError` (naming the
    file and marker) when the block is missing, its markers are doubled or out of order.
    """
    path = Path(path)
    head, _, tail = _split(path.read_text(), path, marker)
    start, end = markers(marker)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        tmp.write_text(f"{head}{start}\n{text}{end}{tail}")
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)
