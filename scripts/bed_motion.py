#!/usr/bin/env python3
"""How much of a bed moves during an impact, and how far from the projectile.

Reads the snapshots of one impact file written by dem_run (output.snapshots) and prints, for
each snapshot, the grains' speeds and net forces (contacts + gravity, over the grain's weight)
in shells of distance from the impact point (the projectile's axis at the bed surface), with
the share of grains that meet given sleeping thresholds. It answers "could these grains
sleep?" before paying for a sleeping run (docs/benchmarks.md, "DEM engine", on sleeping).

    scripts/bed_motion.py dem-output/paper-D10/impact-v5.h5
    scripts/bed_motion.py FILE --speed 1e-3 --force-ratio 0.5 --shells 0.03,0.05,0.08,0.11,0.15
"""
import argparse
import sys
import tomllib

import h5py
import numpy as np

import paper_report as pr  # the scene's bed material and attribute decoding, shared


def fail(msg):
    print(f"bed_motion: {msg}", file=sys.stderr)
    sys.exit(2)


def shell_edges(text):
    try:
        edges = [float(s) for s in text.split(",") if s.strip()]
    except ValueError:
        fail(f"--shells {text!r}: expected increasing distances in metres, e.g. 0.03,0.05,0.1")
    if not edges or any(e <= 0 for e in edges) or edges != sorted(set(edges)):
        fail(f"--shells {text!r}: expected increasing positive distances in metres")
    return [0.0] + edges + [np.inf]


def bed_density(scene_toml, path):
    try:
        return float(pr.bed_material(scene_toml)["density"])
    except (tomllib.TOMLDecodeError, KeyError, TypeError, ValueError):
        fail(f"{path}: attribute 'scene' names no bed material with a density; "
             "expected an impact file written by dem_run from a bed scene")


def shell_rows(x, v, F, r, centre, rho, g, edges, speed_limit, force_ratio):
    """One row per non-empty shell [lo, hi) of distance from centre: the grain count, the median
    and 90th percentile of the speed and of |contact force + gravity| / weight, and the share of
    grains below both sleeping thresholds. x, v, F are N x 3 (m, m/s, N), r the radii (m)."""
    weight = rho * 4.0 / 3.0 * np.pi * r**3 * g
    net = np.array(F, dtype=float)
    net[:, 2] -= weight
    speed = np.linalg.norm(v, axis=1)
    ratio = np.linalg.norm(net, axis=1) / weight
    dist = np.linalg.norm(x - centre, axis=1)
    quiet = (speed < speed_limit) & (ratio < force_ratio)
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        sel = (dist >= lo) & (dist < hi)
        if sel.any():
            rows.append({"shell": (lo, hi), "grains": int(sel.sum()),
                         "speed_median": float(np.median(speed[sel])),
                         "speed_p90": float(np.percentile(speed[sel], 90)),
                         "ratio_median": float(np.median(ratio[sel])),
                         "ratio_p90": float(np.percentile(ratio[sel], 90)),
                         "quiet": float(quiet[sel].mean())})
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file", help="impact file (DIR/impact-v<v0>.h5) with /snapshots")
    ap.add_argument("--speed", type=float, default=1e-3,
                    help="sleeping speed threshold, m/s (dem_run's sleep.speed; default 1e-3)")
    ap.add_argument("--force-ratio", type=float, default=0.5,
                    help="sleeping net-force threshold over the weight (sleep.force_ratio; 0.5)")
    ap.add_argument("--shells", default="0.03,0.05,0.08,0.11,0.15",
                    help="outer radii of the distance shells, m (default 0.03,0.05,0.08,0.11,0.15)")
    a = ap.parse_args()
    if not a.speed > 0 or not a.force_ratio > 0:
        fail("--speed and --force-ratio must be positive")
    edges = shell_edges(a.shells)
    try:
        f = h5py.File(a.file, "r")
    except OSError as e:
        fail(f"{a.file}: cannot open as HDF5 ({e})")
    with f:
        if "snapshots" not in f or len(f["snapshots"]) == 0:
            fail(f"{a.file}: no /snapshots; run the impact with --set 'output.snapshots=[t1,t2]'")
        g = float(f.attrs.get("g", 9.81))
        rho = bed_density(str(pr.attr(f, "scene", "")), a.file)
        surface = float(f.attrs.get("bed_height", np.nan))
        if not np.isfinite(surface):
            fail(f"{a.file}: no attribute 'bed_height'; expected an impact into a bed")
        keys = sorted(f["snapshots"].keys(), key=int)
        axis = f["snapshots"][keys[0]]["position"][-1, :2]  # the projectile is the last particle
        print(f"# {a.file}: impact point ({axis[0]:.4f}, {axis[1]:.4f}, {surface:.4f}) m; "
              f"sleep thresholds: speed {a.speed:g} m/s, net force {a.force_ratio:g} weight")
        print("| t (ms) | shell (m) | grains | speed median (m/s) | speed p90 | "
              "net force / weight median | p90 | quiet (both below) |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        centre = np.array([axis[0], axis[1], surface])
        for k in keys:
            s = f["snapshots"][k]
            x, v, F, r = (s[n][:-1] for n in ("position", "velocity", "force", "radius"))
            for row in shell_rows(x, v, F, r, centre, rho, g, edges, a.speed, a.force_ratio):
                lo, hi = row["shell"]
                shell = f"{lo:.3g}–{hi:.3g}" if np.isfinite(hi) else f"> {lo:.3g}"
                print(f"| {1e3 * s.attrs['time']:.2f} | {shell} | {row['grains']} | "
                      f"{row['speed_median']:.2e} | {row['speed_p90']:.2e} | "
                      f"{row['ratio_median']:.2g} | {row['ratio_p90']:.2g} | "
                      f"{100 * row['quiet']:.0f} % |")


if __name__ == "__main__":
    main()
