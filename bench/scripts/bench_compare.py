#!/usr/bin/env python3
"""Compare two Google Benchmark JSON files (bench/README in bench/RESULTS.md, "Recorded JSON").

    bench/scripts/bench_compare.py bench/results/bench_edmd.json new.json [--threshold 0.05]

For every benchmark present in both files it prints the throughput figures (user counters
ending in "/s", "_per_cpu_s" or "_per_wall_s": higher is better), the costs (CPU time per
iteration, "bytes_per_particle", "ns_per_…": lower is better) and the other "per" counters
(for information, never flagged), old → new and the ratio, and flags a change beyond the threshold (default 5%, the
run-to-run spread of interleaved runs on the 2-core machine, bench/RESULTS.md). Exit 1 if any
figure got worse beyond the threshold, so a slowdown shows in review; 0 otherwise. The two
files' machine contexts (host, CPUs, load average, build type) are printed first: a comparison
across machines or at load is not a measurement.
"""
import argparse
import json
import sys


def load(path):
    with open(path) as f:
        d = json.load(f)
    runs = {}
    for b in d.get("benchmarks", []):
        if b.get("run_type", "iteration") != "iteration":
            continue  # aggregates (mean, median) are recomputed from repetitions if wanted
        runs.setdefault(b["name"], []).append(b)
    return d.get("context", {}), runs


def better(k):
    """+1: higher is better, −1: lower is better, 0: neither (information)."""
    if k.endswith(("/s", "_per_cpu_s", "_per_wall_s")):
        return 1
    if k.startswith(("bytes_per_", "ns_per_")):
        return -1
    return 0


def figures(b):
    """(name, value, better) of one benchmark run."""
    out = [("cpu_time/" + b.get("time_unit", "ns"), b["cpu_time"], -1)]
    skip = {"name", "run_name", "run_type", "repetitions", "repetition_index", "threads",
            "iterations", "real_time", "cpu_time", "time_unit", "family_index",
            "per_family_instance_index", "aggregate_name", "aggregate_unit", "label"}
    for k, v in b.items():
        if k in skip or not isinstance(v, (int, float)):
            continue
        if "per" in k or k.endswith("/s"):
            out.append((k, float(v), better(k)))
    return out


def collect(runs):
    """figure name → (median over the repetitions, better)."""
    d = {}
    for r in runs:
        for k, v, hb in figures(r):
            d.setdefault(k, ([], hb))[0].append(v)
    return {k: (median(vs), hb) for k, (vs, hb) in d.items()}


def median(xs):
    s = sorted(xs)
    n = len(s)
    return s[n // 2] if n % 2 else 0.5 * (s[n // 2 - 1] + s[n // 2])


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    ap.add_argument("--threshold", type=float, default=0.05)
    a = ap.parse_args()
    (c_old, old), (c_new, new) = load(a.old), load(a.new)
    for tag, c in (("old", c_old), ("new", c_new)):
        print(f"{tag}: {c.get('date', '?')} host {c.get('host_name', '?')}, "
              f"{c.get('num_cpus', '?')} CPUs, load {c.get('load_avg', '?')}, "
              f"benchmark library {c.get('library_build_type', '?')} build")
    worse = 0
    for name in sorted(set(old) & set(new)):
        fo, fn = collect(old[name]), collect(new[name])
        print(name)
        for k, (vo, hb) in fo.items():
            if k not in fn or vo == 0:
                continue
            r = fn[k][0] / vo
            flag = ""
            if hb != 0:
                gain = r if hb > 0 else 1.0 / r
                if gain < 1.0 - a.threshold:
                    flag, worse = "  WORSE", worse + 1
                elif gain > 1.0 + a.threshold:
                    flag = "  better"
            print(f"  {k:32s} {vo:12.4g} → {fn[k][0]:12.4g}  ×{r:.3f}{flag}")
    for name in sorted(set(old) - set(new)):
        print(f"{name}: only in {a.old}")
    for name in sorted(set(new) - set(old)):
        print(f"{name}: only in {a.new}")
    return 1 if worse else 0


if __name__ == "__main__":
    sys.exit(main())
