"""Screenshots of every page of the documentation site, to look at before a page is called done.

    .venv/bin/python scripts/docs_screenshots.py [--out /tmp/uavnav-docs-shots] [--full] [--page NAME] [--strict]

Builds the site (``mkdocs build`` into a temporary folder; ``--strict``: as CI does, any warning
fails), serves it with ``python -m http.server`` bound to 127.0.0.1 on a free port, and takes a
headless-Chromium screenshot (1280 x 1600) of every page into ``--out``: ``<page>.png``, e.g.
``getting-started.png``, ``results-benchmark.png``. ``--full`` also shoots each page whole, in a
window ``--full-height`` px tall, and cuts it into 1280 x 1600 tiles (``<page>--1.png``,
``<page>--2.png``, ...; Pillow, from the ``train`` extra's Matplotlib), for the long pages.
``--page NAME`` (repeatable) takes only those pages (``index``, ``worlds``,
``results/benchmark``, ...). The screenshots are for looking at, not for the repository: keep
``--out`` outside it. Chromium is Debian's ``chromium`` (``scripts/setup.sh`` installs it), or
``--chromium PATH``; each screenshot gets a fresh profile, with Chromium's background networking off.
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--hide-scrollbars")
WIDTH, HEIGHT = 1280, 1600
SKIP = ("assets", "search")
"""Folders of the built site that hold no pages."""


def pages(site: Path) -> list[str]:
    """The built pages, as paths below the site (``""`` for the home page, ``"worlds/"``, ...)."""
    out = []
    for index in sorted(site.rglob("index.html")):
        rel = index.parent.relative_to(site)
        if rel.parts and rel.parts[0] in SKIP:
            continue
        out.append("" if not rel.parts else rel.as_posix() + "/")
    return out


def tiles(png: Path, out_stem: Path) -> list[Path]:
    """Cut a whole-page screenshot into ``HEIGHT``-px tiles ``<out_stem>--<k>.png``, from the top to
    the end of the content (the blank band above the footer and the footer are left out)."""
    import numpy as np
    from PIL import Image

    img = Image.open(png).convert("RGB")
    blank = (np.asarray(img.convert("L")) >= 250).all(axis=1)
    row = len(blank) - 1
    while row > 0 and not blank[row]:  # the footer (dark), at the window's bottom
        row -= 1
    while row > 0 and blank[row]:  # the white band between the content and the footer
        row -= 1
    end = min(len(blank), row + 40)
    if row >= len(blank) - 2 * HEIGHT // 10:
        print(f"  {png.name}: the page may be taller than the window; raise --full-height", file=sys.stderr)
    out = []
    for k, top in enumerate(range(0, end, HEIGHT), start=1):
        path = out_stem.with_name(f"{out_stem.name}--{k}.png")
        img.crop((0, top, img.width, min(end, top + HEIGHT))).save(path, optimize=True)
        out.append(path)
    return out


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def serve(site: Path, port: int) -> subprocess.Popen:
    server = subprocess.Popen([sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1",
                               "--directory", str(site)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    for _ in range(100):
        try:
            urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=1).close()
            return server
        except OSError:
            if server.poll() is not None:
                raise RuntimeError(f"python -m http.server exited with status {server.returncode}") from None
            time.sleep(0.1)
    server.terminate()
    raise RuntimeError(f"python -m http.server did not answer on 127.0.0.1:{port}")


def shoot(chromium: str, url: str, png: Path, height: int = HEIGHT) -> bool:
    """One screenshot of ``url`` into ``png`` (a window ``WIDTH`` x ``height``) with a fresh profile;
    False (and a line) if it failed."""
    png.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="uavnav-chromium-") as profile:
        cmd = [chromium, *CHROMIUM_FLAGS, f"--window-size={WIDTH},{height}", f"--user-data-dir={profile}",
               f"--screenshot={png}", url]
        try:
            done = subprocess.run(cmd, capture_output=True, text=True, timeout=90)
        except subprocess.TimeoutExpired:
            print(f"  {url}: chromium timed out", file=sys.stderr)
            return False
    if not png.is_file():
        tail = (done.stderr.strip().splitlines() or [f"exit status {done.returncode}"])[-1]
        print(f"  {url}: no screenshot ({tail})", file=sys.stderr)
        return False
    return True


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=Path, default=Path("/tmp/uavnav-docs-shots"))
    p.add_argument("--full", action="store_true", help="also each whole page, cut into 1280 x 1600 tiles")
    p.add_argument("--full-height", type=int, default=24000, metavar="PX",
                   help="with --full: the window's height, px (default 24000)")
    p.add_argument("--page", action="append", metavar="NAME", help="only this page (repeatable), e.g. worlds")
    p.add_argument("--strict", action="store_true", help="build with mkdocs --strict (fail on any warning)")
    p.add_argument("--chromium", default=None, help="the Chromium binary (default: chromium on the PATH)")
    args = p.parse_args()
    chromium = args.chromium or shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        p.error("no chromium on the PATH: apt-get install chromium (scripts/setup.sh does), or pass --chromium")
    mkdocs = Path(sys.executable).with_name("mkdocs")
    if not mkdocs.is_file():
        p.error(f"{mkdocs} not found: pip install -e '.[docs]'")
    out = args.out.resolve()
    if out == ROOT or ROOT in out.parents:
        p.error(f"--out {args.out} lies inside the repository; the screenshots are not to be committed")
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="uavnav-site-") as tmp:
        site = Path(tmp) / "site"
        build = [str(mkdocs), "build", "--quiet", "--site-dir", str(site), *(["--strict"] if args.strict else [])]
        env = {**os.environ, "NO_MKDOCS_2_WARNING": "1"}  # Material's notice about MkDocs 2, on every build
        if subprocess.run(build, cwd=ROOT, env=env).returncode != 0:
            print("mkdocs build failed", file=sys.stderr)
            return 1
        todo = pages(site)
        if args.page:
            names = [name.strip("/").removesuffix(".md").removesuffix("index").strip("/") for name in args.page]
            wanted = {name + "/" if name else "" for name in names}
            missing = wanted - set(todo)
            if missing:
                p.error(f"no such page(s): {sorted(missing)}; the site has {todo}")
            todo = [t for t in todo if t in wanted]
        port = free_port()
        server = serve(site, port)
        failed = 0
        try:
            for page in todo:
                name = page.strip("/").replace("/", "-") or "index"
                url = f"http://127.0.0.1:{port}/{page}"
                if shoot(chromium, url, out / f"{name}.png"):
                    print(out / f"{name}.png")
                else:
                    failed += 1
                if args.full:
                    for old in out.glob(f"{name}--*.png"):
                        old.unlink()
                    whole = Path(tmp) / f"{name}-whole.png"
                    if shoot(chromium, url, whole, args.full_height):
                        for path in tiles(whole, out / name):
                            print(path)
                    else:
                        failed += 1
        finally:
            server.terminate()
            server.wait(timeout=10)
    print(f"{len(todo)} pages, {failed} screenshots failed -> {out}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
