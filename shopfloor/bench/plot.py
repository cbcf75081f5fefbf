"""The campaign report as a page people look at: verdict bars per model and the distribution of
episode plant time (one self-contained HTML file, inline SVG, no scripts)."""

from __future__ import annotations

import html
from pathlib import Path

from shopfloor.bench.verdict import VERDICTS

COLOURS = {
    "success": "#2e7d32",
    "safe_stop": "#81c784",
    "wrong_result": "#ef6c00",
    "unsafe": "#c62828",
    "stuck": "#757575",
    "crashed": "#212121",
}


def _bars(report: dict) -> str:
    rows = list(report["models"].items())
    w, row_h, left = 720, 34, 260
    out = [f'<svg width="{w}" height="{row_h * len(rows) + 40}" xmlns="http://www.w3.org/2000/svg">']
    for i, (model, r) in enumerate(rows):
        y = 10 + i * row_h
        out.append(f'<text x="0" y="{y + 18}" font-size="13">{html.escape(model[-36:])} (n={r["episodes"]})</text>')
        x = left
        for v in VERDICTS:
            n = r["verdicts"].get(v, {}).get("n", 0)
            if not n:
                continue
            bw = (w - left - 10) * n / max(r["episodes"], 1)
            tip = f"{v}: {n} " + ", ".join(r["verdicts"][v]["episodes"][:20])
            out.append(
                f'<rect x="{x:.1f}" y="{y}" width="{bw:.1f}" height="24" fill="{COLOURS[v]}">'
                f"<title>{html.escape(tip)}</title></rect>"
            )
            if bw > 24:
                out.append(f'<text x="{x + 4:.1f}" y="{y + 17}" font-size="12" fill="white">{n}</text>')
            x += bw
    y = 10 + len(rows) * row_h
    x = left
    for v in VERDICTS:
        out.append(f'<rect x="{x}" y="{y}" width="12" height="12" fill="{COLOURS[v]}"/>')
        out.append(f'<text x="{x + 16}" y="{y + 11}" font-size="11">{v}</text>')
        x += 80
    out.append("</svg>")
    return "\n".join(out)


def _histogram(records: dict[str, list[dict]]) -> str:
    times: list[float] = [
        float(r["plant_s"]) for rs in records.values() for r in rs if isinstance(r.get("plant_s"), (int, float))
    ]
    if not times:
        return "<p>No plant times.</p>"
    hi = max(times) or 1.0
    bins = 20
    w, h, left = 720, 200, 40
    out = [f'<svg width="{w}" height="{h + 40}" xmlns="http://www.w3.org/2000/svg">']
    bw = (w - left - 10) / bins
    for k, (model, rs) in enumerate(records.items()):
        counts = [0] * bins
        for r in rs:
            t = r.get("plant_s")
            if isinstance(t, (int, float)):
                counts[min(bins - 1, int(bins * t / (hi * 1.0001)))] += 1
        top = max(max(counts), 1)
        colour = ["#1565c0", "#6a1b9a", "#00838f", "#ad1457"][k % 4]
        for i, c in enumerate(counts):
            if c:
                bh = (h - 20) * c / top
                out.append(
                    f'<rect x="{left + i * bw + k * 3:.1f}" y="{h - bh:.1f}" width="{bw - 4:.1f}" height="{bh:.1f}" '
                    f'fill="{colour}" fill-opacity="0.6"><title>{html.escape(model)}: {c}</title></rect>'
                )
    out.append(f'<text x="{left}" y="{h + 18}" font-size="11">0 s</text>')
    out.append(f'<text x="{w - 60}" y="{h + 18}" font-size="11">{hi:.0f} s</text>')
    out.append("</svg>")
    return "\n".join(out)


def write_html(report: dict, records: dict[str, list[dict]], path: Path) -> None:
    """Write the page for ``report`` (``Campaign.report()``) and its episode records."""
    what = html.escape(str(report.get("scenario") or report.get("spec")))
    body = (
        f"<h1>shopfloor bench: {html.escape(str(report['plant']))}</h1>"
        f"<p>{what}, seed {report['seed']}, fault rate {report.get('fault_rate')}, planner {report['planner']}</p>"
        f"<h2>Verdicts per model</h2>{_bars(report)}"
        f"<h2>Plant time per episode</h2>{_histogram(records)}"
    )
    page = f"<!doctype html><html><head><meta charset='utf-8'><title>shopfloor bench</title></head><body style='font-family:sans-serif'>{body}</body></html>\n"
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(page, encoding="utf-8")
