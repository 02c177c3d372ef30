#!/usr/bin/env python3
"""scripts/floor_clearance.py and paper_report.mark_floor, the rule that keeps floor-limited
impacts out of the fits: a ball that ends less than FLOOR_GRAINS grain diameters above the floor
(the bed height less its depth) is set aside, the rest are fitted. Exits non-zero on a failure."""

import json
import os
import subprocess
import sys
import tempfile

from script_checks import ROOT as root, check, finish
import paper_report as pr  # noqa: E402  (script_checks puts scripts/ on the path)


# mark_floor itself: clearance = height - depth; at_floor below FLOOR_GRAINS diameters.
d_g, height = 4e-3, 0.085
limit = pr.FLOOR_GRAINS * d_g
items = [{"depth": height - 3.0 * limit}, {"depth": height - 0.5 * limit}, {"depth": height + 1e-3}]
pr.mark_floor(items, height, d_g)
check(abs(items[0]["clearance"] - 3.0 * limit) < 1e-15 and not items[0]["at_floor"],
      f"clear ball: {items[0]}")
check(items[1]["at_floor"], f"ball half the limit above the floor: {items[1]}")
check(items[2]["at_floor"] and items[2]["clearance"] < 0.0, f"ball below the floor: {items[2]}")
unknown = [{"depth": 0.08}]
pr.mark_floor(unknown, None, d_g)
check(unknown[0]["clearance"] is None and not unknown[0]["at_floor"], f"no bed height: {unknown}")

# The grain diameter from the scene: the mean of the bed's range, a default without one.
check(abs(pr.grain_diameter('[bed]\ndiameter_min = 0.002\ndiameter_max = 0.004\n') - 3e-3) < 1e-15,
      "grain_diameter of a scene")
check(pr.grain_diameter("not toml [") == 4e-3, "grain_diameter of a broken scene")

# floor_clearance.py on committed-style CSV traces, the bed from a reference summary.
script = os.path.join(root, "scripts", "floor_clearance.py")
with tempfile.TemporaryDirectory() as tmp:
    ref, results = os.path.join(tmp, "ref"), os.path.join(tmp, "results")
    os.makedirs(ref)
    os.makedirs(results)
    with open(os.path.join(ref, "summary.json"), "w") as fh:
        json.dump({"bed": {"coordination_histogram": [0, 1], "height": height}}, fh)

    def trace(name, depth, v0):
        path = os.path.join(tmp, name)
        with open(path, "w") as fh:
            fh.write(f"# v0={v0}\n# depth={depth}\nt,z,v\n0,0,{v0}\n0.05,{depth},0\n")
        return path

    clear = trace("clear.csv", height - 3.0 * limit, 5)      # 24 mm above the floor
    floored = trace("floored.csv", height - 0.5 * limit, 12)  # 4 mm above it

    def run(*args):
        return subprocess.run([sys.executable, script, *args], capture_output=True, text=True)

    left_out = os.path.join(tmp, "left-out.txt")
    r = run(results, "--reference", ref, "--left-out", left_out, clear, floored)
    check(r.returncode == 0, f"floor_clearance exit {r.returncode}: {r.stderr}")
    check(r.stdout.split() == [clear], f"kept {r.stdout.split()}, expected only {clear}")
    with open(left_out) as fh:
        left = fh.read()
    check(floored in left and clear not in left, f"left out: {left!r}")
    check("12 m/s (4.0 mm)" in r.stderr,
          f"the floor-limited speed and clearance are not on stderr: {r.stderr!r}")

    # Every trace at the floor: all are kept (fitting nothing would be worse), and it says so.
    r = run(results, "--reference", ref, floored)
    check(r.returncode == 0 and r.stdout.split() == [floored], f"all at the floor: {r.stdout!r}")
    check("every trace ended at the floor" in r.stderr, f"no message: {r.stderr!r}")

    # No bed known (no bed.h5, no reference): nothing to test against, every trace is kept.
    r = run(results, clear, floored)
    check(r.returncode == 0 and r.stdout.split() == [clear, floored], f"no bed: {r.stdout!r}")

finish("floor_clearance_test")
