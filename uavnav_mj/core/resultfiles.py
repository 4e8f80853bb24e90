"""Result files stored plain or gzip-compressed: ``X.json`` may be kept as ``X.json.gz`` (and ``X.jsonl`` as
``X.jsonl.gz``), and every reader that goes through here opens either.

Large raw result sets in ``docs/results/`` are committed compressed (``docs/results/index.md`` says which);
a command or a page that names ``X.json`` still works on them. Where both exist, the plain file wins (a
run written since the compressed one was committed). Compression is deterministic (no name or time in
the gzip header), so compressing the same file twice gives the same bytes.

Pure standard library: report tools can use it anywhere.
"""

from __future__ import annotations

import gzip
import json
from pathlib import Path
from typing import Any

GZ = ".gz"


def stored(path: str | Path) -> Path | None:
    """The file that holds ``path``: ``path`` itself if it is a file, else ``path.gz`` if that is one
    (``path`` may also name the ``.gz`` itself), else ``None``."""
    path = Path(path)
    if path.is_file():
        return path
    packed = path.with_name(path.name + GZ)
    return packed if path.suffix != GZ and packed.is_file() else None


def exists(path: str | Path) -> bool:
    """Whether ``path`` is stored, plain or as ``path.gz``."""
    return stored(path) is not None


def read_text(path: str | Path) -> str:
    """The text of ``path`` or of ``path.gz`` (UTF-8); ``FileNotFoundError`` naming ``path`` if neither is a file."""
    found = stored(path)
    if found is None:
        raise FileNotFoundError(f"{path}: no such file (nor {Path(path).name}{GZ})")
    if found.suffix == GZ:
        return gzip.decompress(found.read_bytes()).decode("utf-8")
    return found.read_text(encoding="utf-8")


def read_json(path: str | Path) -> Any:
    """The JSON document in ``path`` or ``path.gz``."""
    return json.loads(read_text(path))


def files(folder: str | Path, pattern: str = "*.json") -> list[Path]:
    """The files in ``folder`` matching ``pattern``, each named as if plain (``X.json`` for a stored
    ``X.json.gz``), once each, sorted by name: pass them to :func:`read_json` and the others here."""
    folder = Path(folder)
    names = {p.name for p in folder.glob(pattern) if p.is_file()}
    names |= {p.name[: -len(GZ)] for p in folder.glob(pattern + GZ) if p.is_file()}
    return [folder / name for name in sorted(names)]


def compress(path: str | Path, level: int = 9) -> Path:
    """Replace the plain file ``path`` by ``path.gz`` (deterministic bytes: no name, time 0); returns the
    new path. The plain file is removed only after the compressed one is written and reads back equal."""
    path = Path(path)
    data = path.read_bytes()
    packed = path.with_name(path.name + GZ)
    tmp = packed.with_name(packed.name + ".tmp")
    tmp.write_bytes(gzip.compress(data, compresslevel=level, mtime=0))
    if gzip.decompress(tmp.read_bytes()) != data:
        tmp.unlink()
        raise OSError(f"{packed}: the compressed file does not read back as {path}")
    tmp.replace(packed)
    path.unlink()
    return packed
