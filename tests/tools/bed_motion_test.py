#!/usr/bin/env python3
"""scripts/bed_motion.py on a synthetic impact file of known motion: grains near the impact
point move, far ones rest on contacts that carry exactly their weight; the shells, counts,
medians and quiet shares must come out as built, and bad input must end with one line and
status 2. Exits non-zero on a failure."""

import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

from script_checks import ROOT as root, check, finish
import bed_motion as bm  # noqa: E402  (script_checks puts scripts/ on the path)

rho, g, radius, surface = 1500.0, 9.81, 2e-3, 0.08
weight = rho * 4.0 / 3.0 * np.pi * radius**3 * g
centre = np.array([0.15, 0.15, surface])
# Four grains 1 cm from the impact point at 1 m/s with no contact force (net force = weight);
# four 10 cm away at 1e-4 m/s with no contact force either (slow, but falling); four 20 cm away
# at 1e-4 m/s, their contacts holding their weight (net force 0).
x = np.array([centre + [0.01, 0, 0]] * 4 + [centre + [0, 0.1, 0]] * 4 + [centre + [0.2, 0, 0]] * 4)
v = np.array([[0, 0, 1.0]] * 4 + [[1e-4, 0, 0]] * 8)
F = np.array([[0, 0, 0.0]] * 8 + [[0, 0, weight]] * 4)
r = np.full(12, radius)
edges = [0.0, 0.05, 0.15, np.inf]

rows = bm.shell_rows(x, v, F, r, centre, rho, g, edges, 1e-3, 0.5)
check(len(rows) == 3, f"three shells: {rows}")
near, mid, far = rows + [{}] * (3 - len(rows))
check(all(row.get("grains") == 4 for row in rows), f"counts: {rows}")
check(abs(near["speed_median"] - 1.0) < 1e-12 and abs(far["speed_median"] - 1e-4) < 1e-16,
      f"speed medians: {rows}")
check(abs(near["ratio_median"] - 1.0) < 1e-12 and abs(mid["ratio_median"] - 1.0) < 1e-12
      and far["ratio_median"] < 1e-12, f"net force over weight: {rows}")
check(near["quiet"] == 0.0 and mid["quiet"] == 0.0 and far["quiet"] == 1.0, f"quiet shares: {rows}")
loose = bm.shell_rows(x, v, F, r, centre, rho, g, edges, 1e-3, 2.0)
check(loose[1]["quiet"] == 1.0, f"a force threshold above the falling grains' weight: {loose}")
slow = bm.shell_rows(x, v, F, r, centre, rho, g, edges, 5e-5, 0.5)
check(slow[2]["quiet"] == 0.0, f"a speed threshold below the far grains' speed: {slow}")
empty = bm.shell_rows(x, v, F, r, centre, rho, g, [0.0, 0.005, 0.009, np.inf], 1e-3, 0.5)
check([row["shell"][0] for row in empty] == [0.009], f"empty shells are left out: {empty}")

script = os.path.join(root, "scripts", "bed_motion.py")


def run(*args):
    return subprocess.run([sys.executable, script, *args], capture_output=True, text=True)


with tempfile.TemporaryDirectory() as tmp:
    good = os.path.join(tmp, "impact-v5.h5")
    with h5py.File(good, "w") as f:
        f.attrs["g"] = g
        f.attrs["bed_height"] = surface
        f.attrs["scene"] = np.bytes_(
            f"[bed]\nmaterial = 'sand'\n[materials.sand]\ndensity = {rho}\n")
        s = f.create_group("snapshots/0")
        s.attrs["time"] = 1e-3
        # The projectile (last) sits on the axis: it sets the impact point and is not counted.
        s["position"] = np.vstack([x, centre + [0, 0, 0.02]])
        s["velocity"] = np.vstack([v, [0, 0, 3.0]])
        s["force"] = np.vstack([F, [0, 0, 10.0]])
        s["radius"] = np.append(r, 0.02)
    out = run(good, "--shells", "0.05,0.15")
    check(out.returncode == 0, f"run on a good file: {out.stderr}")
    table = [line for line in out.stdout.splitlines() if line.startswith("| 1.00 ")]
    check(len(table) == 3, f"one row per shell: {out.stdout}")
    if len(table) == 3:
        check("| 0–0.05 | 4 |" in table[0] and table[0].endswith("| 0 % |"), f"near row: {table[0]}")
        check("| 0.05–0.15 | 4 |" in table[1] and table[1].endswith("| 0 % |"), f"mid row: {table[1]}")
        check("| > 0.15 | 4 |" in table[2] and table[2].endswith("| 100 % |"), f"far row: {table[2]}")

    bare = os.path.join(tmp, "bare.h5")
    with h5py.File(bare, "w") as f:
        f.attrs["bed_height"] = surface
    for args, what in [((bare,), "/snapshots"), ((good, "--shells", "0.1,0.05"), "--shells"),
                       ((os.path.join(tmp, "missing.h5"),), "cannot open"),
                       ((good, "--speed", "-1"), "--speed")]:
        out = run(*args)
        lines = out.stderr.strip().splitlines()
        check(out.returncode == 2 and len(lines) == 1 and what in lines[0] and not out.stdout,
              f"bad input {args}: status {out.returncode}, stderr {out.stderr!r}")

finish("bed_motion_test")
