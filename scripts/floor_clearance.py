#!/usr/bin/env python3
"""Splits impact traces into those that ended clear of the container's floor and those the
floor stopped (paper_report.mark_floor's rule: the ball ended less than FLOOR_GRAINS grain
diameters above the floor, the bed height less its depth). reproduce-paper fits the drag laws
to the first only: no Poncelet form has a floor.

Usage: floor_clearance.py RESULTS [--reference REF] [--left-out FILE] TRACES...
Prints the traces clear of the floor on stdout, one per line; writes the floor-limited ones to
--left-out (one per line, with the clearance) and names them on stderr. The bed height is
RESULTS/bed/bed.h5's, else the committed summary's (REF/summary.json); without either, every
trace is kept. Traces are dem_run HDF5 files or the committed CSV copies (paper_report)."""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import h5py  # noqa: E402

import paper_report as pr  # noqa: E402


def depth_and_scene(path):
    if path.endswith(".h5"):
        with h5py.File(path, "r") as f:
            header = pr.impact_header(f, path)
        return header["depth"], header["scene"], header["v0"]
    meta, data = pr.read_commented_csv(path)  # any poncelet_fit CSV: the depth is its deepest z
    depth = float(meta["depth"]) if "depth" in meta else float(max(data["z"]))
    v0 = float(meta["v0"]) if "v0" in meta else float("nan")
    return depth, "", v0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("results")
    ap.add_argument("traces", nargs="+")
    ap.add_argument("--reference")
    ap.add_argument("--left-out")
    a = ap.parse_args()
    bed = pr.bed_stats(os.path.join(a.results, "bed", "bed.h5"), a.reference)
    height = bed["height"] if bed else None
    if height is None:  # no bed known: nothing to test against, every trace is kept
        print("\n".join(a.traces))
        if a.left_out:
            open(a.left_out, "w").close()
        return
    kept, out = [], []
    for path in a.traces:
        depth, scene, v0 = depth_and_scene(path)
        item = {"depth": depth}
        pr.mark_floor([item], height, pr.grain_diameter(scene or bed.get("scene", "")))
        (out if item["at_floor"] else kept).append((path, v0, item["clearance"]))
    if not kept:  # nothing clear of the floor: fit them all rather than nothing
        print("floor_clearance: every trace ended at the floor; keeping them all", file=sys.stderr)
        kept, out = kept + out, []
    for path, _, _ in kept:
        print(path)
    if a.left_out:
        with open(a.left_out, "w") as fh:
            for path, v0, clear in out:
                fh.write(f"{v0:g},{clear!r},{path}\n")
    if out:
        print("floor_clearance: left out, ended less than "
              f"{pr.FLOOR_GRAINS:g} grain diameters above the floor: "
              + ", ".join(f"{v0:g} m/s ({clear * 1e3:.1f} mm)" for _, v0, clear in out),
              file=sys.stderr)


if __name__ == "__main__":
    try:
        main()
    except (OSError, KeyError, ValueError) as e:
        print(f"floor_clearance: error: {type(e).__name__}: {e}", file=sys.stderr)
        sys.exit(2)
