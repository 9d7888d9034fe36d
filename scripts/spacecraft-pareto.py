#!/usr/bin/env python3
"""The trade-off of seed 000 beyond its Table 2: maneuver time against fault index.

Runs `fmusyn design` on models/spacecraft/problems/case3.toml with the weights
w1 = 0, 0.25, 0.5, 0.75, 0.9 on the maneuver time and w2 = 1 - w1 on the scaled fault index
(s = 1e3), each from Case 1's start (a uniform 10 cm flange depth), then re-evaluates every design
through `fmusyn simulate`: the maneuver time of the design and the degradation bound at
its worst fault (the fault index). Prints a Markdown table and writes the front as an SVG,
where designs that another one dominates (each run is a local minimax) are hollow.

    python3 scripts/spacecraft-pareto.py [OUT_DIR]      (default out/spacecraft-pareto)

Needs the release build and the FMUs: `cargo build --release && cargo run --release -p fmu-pack`
(or the binary and the FMU named by the environment variables FMUSYN and SPACECRAFT_FMU).
"""

import csv
import json
import os
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMUSYN = pathlib.Path(os.environ.get("FMUSYN", ROOT / "target/release/fmusyn"))
FMU = pathlib.Path(os.environ.get("SPACECRAFT_FMU", ROOT / "target/fmu/Spacecraft.fmu"))
WEIGHTS = [0.0, 0.25, 0.5, 0.75, 0.9]
SCALE = 1e3


def evaluate(out, values):
    """maneuver_time and degradation of the FMU at `values` (name -> value)."""
    starts = [f"{k}={v!r}" for k, v in values.items()]
    result = out / "point.csv"
    subprocess.run(
        [FMUSYN, "simulate", FMU, "--stop-time", "0.01", "--step", "0.01",
         "--output", result, "--start-values", *starts],
        check=True, stdout=subprocess.DEVNULL,
    )
    with open(result) as f:
        row = next(csv.DictReader(f))
    return float(row["maneuver_time"]), float(row["degradation"])


def dominated(points, i):
    """Whether another design has neither a longer slew nor a larger fault index than
    design i, and one of the two smaller (the local designs need not lie on the front)."""
    _, t, fi = points[i]
    return any(
        tj <= t and fj <= fi and (tj < t or fj < fi)
        for j, (_, tj, fj) in enumerate(points)
        if j != i
    )


def svg(points, path):
    """The front: fault index (x, 1e-2 rad) against maneuver time (y, s), labelled by w1;
    the non-dominated designs joined and filled, the dominated ones hollow."""
    w, h, m = 600, 380, 70
    xs = [p[2] * 100 for p in points]
    ys = [p[1] for p in points]
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    pad_x, pad_y = 0.1 * (x1 - x0 or 1), 0.1 * (y1 - y0 or 1)
    x0, x1, y0, y1 = x0 - pad_x, x1 + pad_x, y0 - pad_y, y1 + pad_y
    px = lambda x: 1.3 * m + (x - x0) / (x1 - x0) * (w - 1.8 * m)
    py = lambda y: h - m - (y - y0) / (y1 - y0) * (h - 1.5 * m)
    order = sorted((i for i in range(len(points)) if not dominated(points, i)), key=lambda i: xs[i])
    line = " ".join(f"{px(xs[i]):.1f},{py(ys[i]):.1f}" for i in order)
    parts = [
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
        f'<rect width="{w}" height="{h}" fill="white"/>',
        f'<text x="{w / 2}" y="20" text-anchor="middle" font-size="14">Spacecraft: maneuver time against fault index (seed 000)</text>',
        f'<line x1="{1.3 * m}" y1="{h - m}" x2="{w - m / 2}" y2="{h - m}" stroke="black"/>',
        f'<line x1="{1.3 * m}" y1="{h - m}" x2="{1.3 * m}" y2="{m / 2}" stroke="black"/>',
        f'<text x="{w / 2}" y="{h - 15}" text-anchor="middle">fault index (1e-2 rad)</text>',
        f'<text x="15" y="{h / 2}" text-anchor="middle" transform="rotate(-90 15 {h / 2})">maneuver time (s)</text>',
        f'<polyline points="{line}" fill="none" stroke="steelblue" stroke-width="1.5"/>',
        f'<circle cx="{w - 2.6 * m}" cy="{m / 2}" r="4" fill="white" stroke="steelblue"/>',
        f'<text x="{w - 2.6 * m + 8}" y="{m / 2 + 4}">dominated</text>',
    ]
    for k in range(5):
        xv = x0 + (x1 - x0) * k / 4
        yv = y0 + (y1 - y0) * k / 4
        parts.append(f'<text x="{px(xv):.1f}" y="{h - m + 16}" text-anchor="middle">{xv:.3f}</text>')
        parts.append(f'<text x="{1.3 * m - 6}" y="{py(yv) + 4:.1f}" text-anchor="end">{yv:.4f}</text>')
    # One label per cluster of points that coincide on the plot.
    labels = []
    for i, (w1, t, fi) in enumerate(points):
        x, y = px(fi * 100), py(t)
        fill = 'fill="white" stroke="steelblue"' if dominated(points, i) else 'fill="steelblue"'
        parts.append(f'<circle cx="{x:.1f}" cy="{y:.1f}" r="4" {fill}/>')
        near = next((l for l in labels if abs(l[0] - x) < 30 and abs(l[1] - y) < 12), None)
        if near:
            near[2].append(w1)
        else:
            labels.append((x, y, [w1]))
    for (x, y, ws) in labels:
        text = "w1 = " + ", ".join(str(v) for v in ws)
        anchor = "end" if x > w / 2 else "start"
        dx = -7 if anchor == "end" else 7
        parts.append(f'<text x="{x + dx:.1f}" y="{y - 8:.1f}" text-anchor="{anchor}">{text}</text>')
    parts.append("</svg>")
    path.write_text("\n".join(parts) + "\n")


def main():
    out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ROOT / "out/spacecraft-pareto").resolve()
    out.mkdir(parents=True, exist_ok=True)
    template = (ROOT / "models/spacecraft/problems/case3.toml").read_text()
    template = template.replace('fmu = "../../../target/fmu/Spacecraft.fmu"', f'fmu = "{FMU}"')
    problems = ROOT / "models/spacecraft/problems"
    template = re.sub(r'^table = "([^"]*)"$', lambda m: f'table = "{problems / m.group(1)}"', template, flags=re.M)
    start = re.search(r"^start_values = .*$", (ROOT / "models/spacecraft/problems/case1.toml").read_text(), re.M)
    template = re.sub(r"^start_values = .*$", start.group(0), template, count=1, flags=re.M)
    points = []
    for w1 in WEIGHTS:
        text, n = re.subn(
            r"^output = \{[^}]*\}$",
            f"output = {{ maneuver_time = {w1!r}, degradation = {(1 - w1) * SCALE!r} }}",
            template,
            flags=re.M,
        )
        assert n == 1, "case3.toml has one output objective"
        problem = out / f"w1-{w1}.toml"
        problem.write_text(text)
        run = out / f"w1-{w1}"
        subprocess.run([FMUSYN, "design", problem, "--out", run, "--quiet"], check=True)
        result = json.loads((run / "result.json").read_text())
        design = result["design"]
        worst = result["worst_case"]["worst"]
        t, _ = evaluate(out, design)
        _, fi = evaluate(out, {**design, **worst})
        points.append((w1, t, fi))
        print(f"w1 = {w1}: maneuver time {t:.5f} s, fault index {fi:.5e} rad", file=sys.stderr)
    print("| w1 | maneuver time (s) | fault index (rad) | on the front |")
    print("|---|---|---|---|")
    for i, (w1, t, fi) in enumerate(points):
        front = "dominated" if dominated(points, i) else "yes"
        print(f"| {w1} | {t:.5f} | {fi:.5e} | {front} |")
    svg(points, out / "pareto.svg")
    print(f"\nfront: {out / 'pareto.svg'}", file=sys.stderr)


if __name__ == "__main__":
    main()
