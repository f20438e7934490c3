#!/usr/bin/env python3
"""Renders the peer benchmark results (JSON lines from citylod_peers) into Markdown tables and SVG
plots. Generated, never hand-edited: docs/benchmarks.md gets the summary between its peers
markers, docs/benchmarks-peers.md the full tables, docs/img/peers-*.svg the error curves."""
import json
import math
import re
import sys
from collections import OrderedDict, defaultdict
from pathlib import Path
from typing import NamedTuple, Optional

METHODS = ["citylod", "citylod --no-filter", "citylod --metric gh", "CGAL GH", "CGAL LT", "meshoptimizer"]
PEERS = ["CGAL GH", "CGAL LT", "meshoptimizer"]
COLOURS = {"citylod": "#d62728", "citylod --no-filter": "#ff9896", "citylod --metric gh": "#9467bd",
           "CGAL GH": "#7f7f7f", "CGAL LT": "#1f77b4", "meshoptimizer": "#2ca02c"}
BEGIN, END = "<!-- peers:begin -->", "<!-- peers:end -->"


def pct(record, key, sub="mean"):
    value = record.get(key, {}).get(sub)
    if value is None or not record.get("diagonal"):
        return None
    return 100.0 * value / record["diagonal"]


def fmt(value, digits=3):
    return "-" if value is None else f"{value:.{digits}f}"


def planes_kept(record):
    planes = record.get("planes")
    if not planes:
        return None
    return 100.0 * planes["share"]


def over_budget(record):
    """A result with more vertices than its budget is not compared at that budget."""
    target = record.get("target_vertices")
    return bool(target) and record.get("vertices", 0) > target


class Verdict(NamedTuple):
    """citylod against the best peer on one case at one budget."""
    case: str
    noise: float
    ratio: float  # citylod's mean error vs truth over the best peer's
    planes_kept: Optional[float]  # % of the true planes citylod kept; None without a planes file
    over_budget: bool

    def considered(self):
        """The bar covers noise up to 30%."""
        return self.noise <= 0.3 + 1e-9

    def holds(self):
        return (self.considered() and self.ratio <= 0.5
                and (self.planes_kept is None or self.planes_kept >= 95) and not self.over_budget)


def summary_table(records, budget):
    rows = [r for r in records if r["series"] == "synthetic" and r["budget"] == budget and r["ok"]]
    cases = OrderedDict()
    for r in rows:
        cases.setdefault((r["case"], r["noise"]), {})[r["method"]] = r
    lines = [f"Mean error vs the clean truth (% of the bbox diagonal) and true planes kept, at {budget} "
             "([N v]: the method ended above the budget, at N vertices):", "",
             "| case | noise | " + " | ".join(METHODS) + " | citylod / best peer |",
             "|---|---:|" + "---:|" * len(METHODS) + "---:|"]
    verdicts = []
    for (case, noise), by_method in cases.items():
        cells = []
        for m in METHODS:
            r = by_method.get(m)
            if r is None:
                cells.append("-")
                continue
            kept = planes_kept(r)
            cells.append(fmt(pct(r, "error_truth")) + ("" if kept is None else f" ({kept:.0f}%)")
                         + (f" [{r['vertices']} v]" if over_budget(r) else ""))
        ours = pct(by_method.get("citylod", {}), "error_truth")
        peers = [pct(by_method[m], "error_truth") for m in PEERS if m in by_method]
        peers = [p for p in peers if p is not None]
        # Where a peer is exact (noise-free input, error ~ 0) a ratio means nothing.
        ratio = ours / min(peers) if ours is not None and peers and min(peers) > 1e-4 else None
        if ratio is not None:
            verdicts.append(Verdict(case, noise, ratio, planes_kept(by_method.get("citylod", {})),
                                    over_budget(by_method.get("citylod", {}))))
        lines.append(f"| {case} | {100 * noise:.0f}% | " + " | ".join(cells) + f" | {fmt(ratio, 2)} |")
    return lines, verdicts


def detail_tables(records):
    lines = []
    groups = OrderedDict()
    for r in records:
        if r["series"] == "curve":
            continue
        groups.setdefault((r["series"], r["case"]), []).append(r)
    for (series, case), rows in groups.items():
        first = rows[0]
        lines += [f"### {case} ({series}, {first['input_vertices']} vertices, {first['input_faces']} faces)", "",
                  "| noise | budget | method | time s | vertices | vs input mean / RMS / max % | Hausdorff % "
                  "| vs truth mean % | planes kept | normal dev. deg |",
                  "|---:|---|---|---:|---:|---|---:|---:|---:|---:|"]
        for r in rows:
            if not r["ok"]:
                lines.append(f"| {100 * r['noise']:.0f}% | {r['budget']} | {r['method']} | failed: "
                             f"{r.get('error', '')} | | | | | | |")
                continue
            planes = r.get("planes")
            kept = f"{planes['kept']}/{planes['truth']}" if planes else "-"
            dev = fmt(planes["normal_deviation_deg"], 2) if planes else "-"
            lines.append(
                f"| {100 * r['noise']:.0f}% | {r['budget']} | {r['method']} | {r['seconds']:.3f} | {r['vertices']} | "
                f"{fmt(pct(r, 'error_input'))} / {fmt(pct(r, 'error_input', 'rms'))} / "
                f"{fmt(pct(r, 'error_input', 'max'))} | {fmt(pct(r, 'error_input', 'hausdorff'))} | "
                f"{fmt(pct(r, 'error_truth'))} | {kept} | {dev} |")
        lines.append("")
    return lines


def svg_plot(case, rows, path):
    """Error vs vertex count (log x), one polyline per method, like the paper's Fig. 11."""
    width, height, margin = 560, 360, 60
    series = defaultdict(list)
    for r in rows:
        y = pct(r, "error_truth") if r.get("error_truth") else pct(r, "error_input")
        if r["ok"] and y is not None and r["vertices"] > 0:
            series[r["method"]].append((r["vertices"], y))
    points = [p for s in series.values() for p in s]
    if not points:
        return False
    xmin, xmax = min(p[0] for p in points), max(p[0] for p in points)
    ymax = max(p[1] for p in points) * 1.1 or 1.0
    lx0, lx1 = math.log10(xmin), math.log10(max(xmax, xmin * 1.01))

    def sx(x):
        return margin + (math.log10(x) - lx0) / (lx1 - lx0) * (width - 2 * margin)

    def sy(y):
        return height - margin + 10 - y / ymax * (height - 2 * margin)

    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" '
           f'font-family="sans-serif" font-size="11">',
           f'<rect width="{width}" height="{height}" fill="white"/>',
           f'<text x="{width / 2}" y="18" text-anchor="middle" font-size="13">{case}: mean error vs truth '
           f'(% of bbox diagonal) by vertex count</text>',
           f'<line x1="{margin}" y1="{sy(0)}" x2="{width - margin}" y2="{sy(0)}" stroke="black"/>',
           f'<line x1="{margin}" y1="{sy(0)}" x2="{margin}" y2="{sy(ymax)}" stroke="black"/>']
    for k in range(6):
        y = ymax * k / 5
        out.append(f'<text x="{margin - 6}" y="{sy(y) + 4}" text-anchor="end">{y:.2f}</text>')
    for x in sorted({p[0] for p in points}):
        out.append(f'<text x="{sx(x)}" y="{sy(0) + 16}" text-anchor="middle">{x}</text>')
    out.append(f'<text x="{width / 2}" y="{height - 12}" text-anchor="middle">vertices (log scale)</text>')
    for i, method in enumerate(METHODS):
        pts = sorted(series.get(method, []))
        if not pts:
            continue
        colour = COLOURS[method]
        out.append(f'<polyline fill="none" stroke="{colour}" stroke-width="2" points="' +
                   " ".join(f"{sx(x):.1f},{sy(y):.1f}" for x, y in pts) + '"/>')
        out += [f'<circle cx="{sx(x):.1f}" cy="{sy(y):.1f}" r="3" fill="{colour}"/>' for x, y in pts]
        out.append(f'<rect x="{width - margin - 150}" y="{30 + 14 * i}" width="10" height="10" fill="{colour}"/>')
        out.append(f'<text x="{width - margin - 135}" y="{39 + 14 * i}">{method}</text>')
    out.append("</svg>")
    path.write_text("\n".join(out) + "\n")
    return True


def main():
    results, docs = Path(sys.argv[1]), Path(sys.argv[2])
    machine = sys.argv[3] if len(sys.argv) > 3 else ""
    records = [json.loads(line) for line in results.read_text().splitlines() if line.strip()]
    summary = [BEGIN, "", "Generated by `make bench-peers` (scripts/render-peers.py); do not edit by hand.",
               "", machine, ""]
    all_verdicts = []
    for budget in ("2x planes", "4x planes"):
        lines, verdicts = summary_table(records, budget)
        summary += lines + [""]
        if budget == "2x planes":
            all_verdicts = verdicts
    if all_verdicts:
        met = [v for v in all_verdicts if v.holds()]
        considered = [v for v in all_verdicts if v.considered()]
        summary += [f"The bar (2x planes, noise up to 30%: citylod's mean error vs truth at most half the best "
                    f"peer's and at least 95% of the planes kept) holds on {len(met)} of {len(considered)} cases.",
                    ""]
        failed = [v for v in considered if v not in met]
        if failed:
            summary.append("Cases where it does not hold: " + ", ".join(
                f"{v.case} {100 * v.noise:.0f}% (ratio {v.ratio:.2f}, planes {fmt(v.planes_kept, 0)}%"
                f"{', over the budget' if v.over_budget else ''})"
                for v in failed) + ".")
            summary.append("")
    torus = [r for r in records if r["series"] == "torus" and r["ok"] and r["budget"] == "50 vertices"]
    if torus:
        summary += ["Paper's noisy torus (Table 3: 2,686 vertices, noise 30%, 50 vertices out; mean error vs truth "
                    "in % of the bbox diagonal):", "", "| method | vertices | time s | mean error vs truth % |",
                    "|---|---:|---:|---:|"]
        summary += [f"| {r['method']} | {r['vertices']} | {r['seconds']:.3f} | {fmt(pct(r, 'error_truth'))} |"
                    for r in torus] + [""]
    curves = defaultdict(list)
    for r in records:
        if r["series"] == "curve" or r["series"] == "real":
            curves[r["case"]].append(r)
    for case, rows in curves.items():
        name = re.sub(r"[^a-z0-9_]+", "_", case.lower())
        if svg_plot(case, rows, docs / "img" / f"peers-{name}.svg"):
            summary += [f"![{case}: error vs vertex count](img/peers-{name}.svg)", ""]
    summary += ["Every run in full: [benchmarks-peers.md](benchmarks-peers.md).", "", END]
    bench = docs / "benchmarks.md"
    text = bench.read_text() if bench.exists() else "# Benchmarks\n"
    block = "\n".join(summary)
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        text = text.rstrip() + "\n\n## Peer comparison\n\n" + block + "\n"
    bench.write_text(text)
    detail = ["# Peer benchmark: every run", "", "Generated by `make bench-peers`; do not edit by hand.", "",
              machine, ""] + detail_tables(records)
    (docs / "benchmarks-peers.md").write_text("\n".join(detail) + "\n")


if __name__ == "__main__":
    main()
