"""The leaderboard: ``uavnav-leaderboard CARDS... --out DIR`` builds one static HTML page from result
cards (:mod:`uavnav_mj.eval.cards`) of one protocol version.

The page holds a table that sorts by any column, with every rate's 95 % Wilson interval (3/n at
zero) and every mean's bootstrap interval; a scatter of nominal success against time over the
straight-line bound, with interval bars; and the collision rate under each stress condition of the
protocol, per submission. A submission whose nominal success interval overlaps the leader's is
marked as not distinguishable from it. The page needs no network: its script and data are inline.
"""

from __future__ import annotations

import argparse
import html
import json
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from uavnav_mj.eval.cards import POOLED, CardError, read_card

COLUMNS = ("success", "collision", "time_over_bound", "mission_time_s", "min_clearance_m")


def rows(cards: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per card: its metrics over all the protocol's worlds pooled (``world == "all"``:
    intervals from the pooled episodes), nominal, and the collision rate of every condition."""
    out = []
    for card in cards:
        pooled = {r["condition"]: r["metrics"] for r in card["results"] if r["world"] == POOLED}
        if "nominal" not in pooled:
            raise CardError(f"card of {card['submission']['name']!r}: field results: no pooled nominal result")
        m = pooled["nominal"]
        out.append({
            "name": card["submission"]["name"], "kind": card["submission"]["kind"],
            "digest": card["submission"]["digest"][:12], "run": card["run"],
            "commit": (card["code"]["commit"] or "")[:10],
            "success": m["success"], "collision": m["collision"], "time_over_bound": m["time_over_bound"],
            "mission_time_s": m["mission_time_s"], "min_clearance_m": m["min_clearance_m"],
            "conditions": {c: v["collision"] for c, v in pooled.items()},
        })
    if out:
        leader = max(out, key=lambda r: (r["success"]["rate"], -(r["time_over_bound"] or {"mean": 1e9})["mean"]))
        lo = leader["success"]["ci95"][0]
        for r in out:
            r["leader"] = r is leader
            r["distinguishable"] = r is leader or r["success"]["ci95"][1] < lo
    return out


def _svg_scatter(data: list[dict[str, Any]]) -> str:
    """Nominal success (%) against time over the bound, interval bars on both."""
    pts = [r for r in data if r["time_over_bound"]]
    if not pts:
        return "<p>No submission reached a target: no scatter.</p>"
    w, h, pad = 640, 360, 50
    xs = [v for r in pts for v in r["time_over_bound"]["ci95"]]
    x0, x1 = min(1.0, min(xs)) - 0.05, max(xs) + 0.05
    ys = [100 * v for r in pts for v in r["success"]["ci95"]]
    y0, y1 = max(0.0, min(ys) - 2), 100.5

    def X(v):
        return pad + (v - x0) / (x1 - x0) * (w - 2 * pad)

    def Y(v):
        return h - pad - (v - y0) / (y1 - y0) * (h - 2 * pad)

    parts = [f'<svg viewBox="0 0 {w} {h}" width="{w}" height="{h}" role="img" aria-label="success against time">',
             f'<line x1="{pad}" y1="{h - pad}" x2="{w - pad}" y2="{h - pad}" stroke="#555"/>',
             f'<line x1="{pad}" y1="{pad}" x2="{pad}" y2="{h - pad}" stroke="#555"/>',
             f'<text x="{w / 2}" y="{h - 12}" text-anchor="middle" font-size="12">time over the straight-line bound '
             '(mean of successes, 95 % bootstrap)</text>',
             f'<text x="14" y="{h / 2}" transform="rotate(-90 14 {h / 2})" text-anchor="middle" font-size="12">'
             'success, % (95 % Wilson)</text>']
    for tick in range(5):
        xv = x0 + (x1 - x0) * tick / 4
        yv = y0 + (y1 - y0) * tick / 4
        parts.append(f'<text x="{X(xv):.1f}" y="{h - pad + 16}" text-anchor="middle" font-size="10">{xv:.2f}</text>')
        parts.append(f'<text x="{pad - 6}" y="{Y(yv) + 3:.1f}" text-anchor="end" font-size="10">{yv:.0f}</text>')
    for i, r in enumerate(pts):
        colour = f"hsl({(i * 67) % 360}, 65%, 42%)"
        t, s = r["time_over_bound"], r["success"]
        cx, cy = X(t["mean"]), Y(100 * s["rate"])
        parts.append(f'<line x1="{X(t["ci95"][0]):.1f}" y1="{cy:.1f}" x2="{X(t["ci95"][1]):.1f}" y2="{cy:.1f}" '
                     f'stroke="{colour}"/>')
        parts.append(f'<line x1="{cx:.1f}" y1="{Y(100 * s["ci95"][0]):.1f}" x2="{cx:.1f}" '
                     f'y2="{Y(100 * s["ci95"][1]):.1f}" stroke="{colour}"/>')
        parts.append(f'<circle cx="{cx:.1f}" cy="{cy:.1f}" r="4" fill="{colour}"><title>{html.escape(r["name"])}'
                     '</title></circle>')
        parts.append(f'<text x="{cx + 6:.1f}" y="{cy - 6 - 11 * (i % 3):.1f}" font-size="10" fill="{colour}">'
                     f'{html.escape(r["name"])}</text>')
    parts.append("</svg>")
    return "\n".join(parts)


PAGE = """<!doctype html>
<html lang="en"><head><meta charset="utf-8"><title>uavnav_mj leaderboard ({version})</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 1.5em; color: #222; }}
table {{ border-collapse: collapse; font-size: 13px; }}
th, td {{ border-bottom: 1px solid #ddd; padding: 4px 8px; text-align: right; white-space: nowrap; }}
th {{ cursor: pointer; background: #f4f4f4; }} th:first-child, td:first-child {{ text-align: left; }}
tr.nd td {{ color: #777; }} .ci {{ color: #888; font-size: 11px; }} .mark {{ font-weight: bold; color: #a33; }}
</style></head><body>
<h1>Leaderboard: {version}</h1>
<p>{n} submissions. Nominal sensing, both dense worlds pooled. Rates: 95 % Wilson interval (at zero, the
rule-of-three bound 3/n). Means: 95 % percentile-bootstrap interval. <span class="mark">=</span> marks a
submission whose success interval overlaps the leader's: it cannot be told apart from it. Click a header to sort.</p>
<table id="board"><thead><tr>
<th data-key="name">submission</th><th data-key="success">success</th><th data-key="collision">collisions</th>
<th data-key="time_over_bound">time / bound</th><th data-key="mission_time_s">mission time s</th>
<th data-key="min_clearance_m">min clearance m</th>{condition_headers}<th data-key="run">run</th>
<th data-key="digest">digest</th><th data-key="commit">commit</th></tr></thead><tbody></tbody></table>
<h2>Success against time</h2>
{scatter}
<h2>Safety under stress</h2>
<p>Collision rate under each stress condition of the protocol (both dense worlds pooled), in the table's columns
after the nominal ones.</p>
<script id="data" type="application/json">{data}</script>
<script>
const data = JSON.parse(document.getElementById("data").textContent);
const conditions = {conditions};
function esc(s) {{
  const codes = {{"&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;", "'": "&#39;"}};
  return String(s).replace(/[&<>"']/g, c => codes[c]);
}}
function rateText(r) {{
  if (!r) return "-";
  const pct = (100 * r.rate).toFixed(1) + " %";
  const ci = r.k === 0 ? "&le; " + (100 * r.upper95).toFixed(1) + " %"
                       : (100 * r.ci95[0]).toFixed(1) + "-" + (100 * r.ci95[1]).toFixed(1);
  return pct + ' <span class="ci">(' + ci + ')</span>';
}}
function meanText(m, digits) {{
  if (!m) return "-";
  return m.mean.toFixed(digits) + ' <span class="ci">(' + m.ci95[0].toFixed(digits) + "-" + m.ci95[1].toFixed(digits)
    + ")</span>";
}}
function sortValue(r, key) {{
  const v = key in r ? r[key] : r.conditions[key];
  if (v === null || v === undefined) return Infinity;
  if (typeof v === "object") return "rate" in v ? -v.rate * (key === "success" ? 1 : -1) : v.mean;
  if (key === "min_clearance_m") return -v;  // the largest clearance first
  return v;
}}
function render(key) {{
  const body = document.querySelector("#board tbody");
  body.innerHTML = "";
  const sorted = data.slice().sort((a, b) => {{
    const x = sortValue(a, key), y = sortValue(b, key);
    return x < y ? -1 : x > y ? 1 : 0;
  }});
  for (const r of sorted) {{
    const tr = document.createElement("tr");
    tr.className = "row" + (r.distinguishable ? "" : " nd");
    const mark = r.leader ? ' <span class="mark">leader</span>'
                          : (r.distinguishable ? "" : ' <span class="mark">=</span>');
    let cells = "<td>" + esc(r.name) + mark + "</td><td>" + rateText(r.success) + "</td><td>" + rateText(r.collision)
      + "</td><td>" + meanText(r.time_over_bound, 2) + "</td><td>" + meanText(r.mission_time_s, 1) + "</td><td>"
      + (r.min_clearance_m === null ? "-" : r.min_clearance_m.toFixed(2)) + "</td>";
    for (const c of conditions) cells += "<td>" + rateText(r.conditions[c]) + "</td>";
    cells += "<td>" + esc(r.run) + "</td><td><code>" + esc(r.digest) + "</code></td><td><code>" + esc(r.commit)
      + "</code></td>";
    tr.innerHTML = cells;
    body.appendChild(tr);
  }}
}}
document.querySelectorAll("#board th").forEach(th => th.addEventListener("click", () => render(th.dataset.key)));
render("success");
</script>
</body></html>
"""


def build(cards: Sequence[dict[str, Any]], out: Path) -> Path:
    """Write ``out/index.html`` from cards of one protocol version; ``CardError`` for mixed versions."""
    versions = sorted({c["protocol"] for c in cards})
    if len(versions) != 1:
        raise CardError(f"cards of different protocol versions ({', '.join(versions)}) are never put on one page")
    data = rows(cards)
    conditions = [c for c in dict.fromkeys(r["condition"] for card in cards for r in card["results"])
                  if c != "nominal"]
    headers = "".join(f'<th data-key="{html.escape(c)}">collisions, {html.escape(c)}</th>' for c in conditions)
    page = PAGE.format(version=html.escape(versions[0]), n=len(data), condition_headers=headers,
                       scatter=_svg_scatter(data), data=json.dumps(data).replace("</", "<\\/"),
                       conditions=json.dumps(conditions).replace("</", "<\\/"))
    out.mkdir(parents=True, exist_ok=True)
    path = out / "index.html"
    path.write_text(page)
    return path


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="uavnav-leaderboard", description=__doc__.split("\n\n")[0])
    p.add_argument("cards", nargs="+", type=Path, help="result cards (python -m uavnav_mj.eval --protocol ... --card)")
    p.add_argument("--out", type=Path, required=True, help="the folder of the page (index.html)")
    args = p.parse_args(argv)
    try:
        cards = [read_card(path) for path in args.cards]
        path = build(cards, args.out)
    except CardError as exc:
        p.error(str(exc))
    print(f"{len(cards)} cards -> {path}")
    return 0


__all__ = ["build", "main", "rows"]

if __name__ == "__main__":
    sys.exit(main())
