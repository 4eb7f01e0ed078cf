#!/usr/bin/env python3
"""Fit cost ∝ N^p to bench_scaling's JSON and draw cost per particle-time against N (SVG).

    build/bin/bench_scaling --benchmark_format=json > scaling.json
    bench/scripts/scaling_fit.py scaling.json [--svg bench/results/scaling.svg]

p is the least-squares slope of log(CPU time per unit simulated time) against log N, i.e.
1 + the slope of log(cost per particle-time); p = 1 is linear. Standard library only.
"""
import argparse
import json
import math
import sys


def fit(xs, ys):
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx
    res = [y - my - b * (x - mx) for x, y in zip(xs, ys)]
    se = math.sqrt(sum(r * r for r in res) / (n - 2) / sxx) if n > 2 else float("nan")
    return b, se, my - b * mx


def svg(series, path):
    W, H, L, R, T, B = 560, 360, 70, 150, 20, 50
    allx = [x for s in series.values() for x, _ in s]
    ally = [y for s in series.values() for _, y in s]
    x0, x1 = math.floor(math.log10(min(allx))), math.ceil(math.log10(max(allx)))
    y0, y1 = math.floor(math.log10(min(ally))), math.ceil(math.log10(max(ally)))
    px = lambda x: L + (math.log10(x) - x0) / (x1 - x0) * (W - L - R)
    py = lambda y: H - B - (math.log10(y) - y0) / (y1 - y0) * (H - T - B)
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
         'font-family="sans-serif" font-size="12">',
         f'<rect x="{L}" y="{T}" width="{W - L - R}" height="{H - T - B}" fill="none" '
         'stroke="black"/>']
    for e in range(x0, x1 + 1):
        o.append(f'<text x="{px(10 ** e):.1f}" y="{H - B + 16}" text-anchor="middle">'
                 f'1e{e}</text>')
    for e in range(y0, y1 + 1):
        o.append(f'<text x="{L - 6}" y="{py(10 ** e) + 4:.1f}" text-anchor="end">1e{e}</text>')
    o.append(f'<text x="{(L + W - R) / 2}" y="{H - 10}" text-anchor="middle">N (particles)'
             '</text>')
    o.append(f'<text x="14" y="{(T + H - B) / 2}" text-anchor="middle" '
             f'transform="rotate(-90 14 {(T + H - B) / 2})">CPU ns per particle and unit time'
             '</text>')
    colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"]
    for c, (name, pts) in zip(colours, series.items()):
        pts = sorted(pts)
        o.append('<polyline fill="none" stroke="{}" points="{}"/>'.format(
            c, " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in pts)))
        for x, y in pts:
            o.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{c}"/>')
        o.append(f'<text x="{W - R + 8}" y="{py(pts[-1][1]) + 4:.1f}" fill="{c}">{name}</text>')
    o.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(o) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("json")
    ap.add_argument("--svg")
    a = ap.parse_args()
    with open(a.json) as f:
        data = json.load(f)
    series = {}
    bytes_pp = {}
    for b in data["benchmarks"]:
        if b.get("run_type") == "aggregate":
            continue
        # The series: the benchmark's name and its arguments after N (EdmdRegions: the window
        # in 1/100 time units), without Google Benchmark's min_time:/repeats: suffixes.
        parts = [p for p in b["name"].split("/") if ":" not in p]
        name = "/".join([parts[0].removeprefix("BM_").removesuffix("Scaling").upper()] + parts[2:])
        series.setdefault(name, []).append((b["N"], b["ns_per_particle_time"]))
        bytes_pp.setdefault(name, []).append((b["N"], b["bytes_per_particle"]))
    for name, pts in series.items():
        pts.sort()
        print(f"{name}: N, CPU ns per particle-time, bytes per particle")
        for (n, c), (_, by) in zip(pts, sorted(bytes_pp[name])):
            print(f"  {n:>9.0f}  {c:10.1f}  {by:6.1f}")
        p, se, _ = fit([math.log(n) for n, _ in pts], [math.log(c * n) for n, c in pts])
        print(f"  cost per unit time ∝ N^p: p = {p:.3f} ± {se:.3f} "
              f"(N {pts[0][0]:.0f} … {pts[-1][0]:.0f}, {len(pts)} points)")
    if a.svg:
        svg(series, a.svg)
        print(f"figure: {a.svg}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
