#!/usr/bin/env python3
"""Each tool against an output it cannot write: a read-only folder, and a full filesystem.

usage: output_faults_test.py --bin build/bin {unwritable|full}

It asserts a clean error (exit 2, one line naming the file or folder) and no file left under a
final name. Both need a filesystem of their own: a tmpfs that this test mounts (read-only, or
of 300 KiB and filled), which takes root. Without it the test exits 77, which CTest reports as
skipped (never as passed), and says why.
"""

import argparse
import os
import subprocess
import sys
import tempfile

from fuzz_inputs import TINY_SCENE as SCENE  # the fuzz suite's 40-grain scene
from script_checks import ROOT, check, finish


def mount_tmpfs(where, options):
    if os.geteuid() != 0:
        return "not root"
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", where],
                       capture_output=True, text=True)
    return None if p.returncode == 0 else f"mount failed: {p.stderr.strip()}"


def run(args, cwd):
    return subprocess.run(args, cwd=cwd, capture_output=True, text=True, timeout=300,
                          stdin=subprocess.DEVNULL)


def expect_clean_error(label, p, tool, names, folder):
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    check(p.returncode == 2, f"{label}: exit {p.returncode} (expected 2): {p.stderr.strip()}")
    check(len(lines) == 1 and lines[0].startswith(tool + ": error: "),
          f"{label}: expected one error line, got {lines}")
    check(any(n in p.stderr for n in names), f"{label}: the error names none of {names}")
    left = [f for _, _, files in os.walk(folder) for f in files if f != "fill"]
    check(not left, f"{label}: files left in {folder}: {left}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True)
    ap.add_argument("fault", choices=["unwritable", "full"])
    a = ap.parse_args()
    a.bin = os.path.abspath(a.bin)
    tool = lambda name: os.path.join(a.bin, name)
    with tempfile.TemporaryDirectory(prefix="gi-faults-") as work:
        mnt = os.path.join(work, "mnt")
        os.makedirs(mnt)
        why = mount_tmpfs(mnt, "ro,size=1m" if a.fault == "unwritable" else "size=300k")
        if why:
            print(f"output_faults_test {a.fault}: skipped: needs its own tmpfs ({why})")
            return 77
        try:
            if a.fault == "full":  # every block taken: room for a name, not for its data
                with open(os.path.join(mnt, "fill"), "wb", buffering=0) as fh:
                    try:
                        while True:
                            fh.write(b"\0" * 1024)
                    except OSError:
                        pass
            scene = os.path.join(work, "scene.toml")
            with open(scene, "w") as fh:
                fh.write(SCENE)
            trace = os.path.join(work, "trace.csv")
            model = os.path.join(ROOT, "data", "models", "example-two-regime.json")
            subprocess.run([tool("predict_depth"), model, "--v0", "2", "--trajectory", trace,
                            "--samples", "400"], check=True, capture_output=True)
            out = os.path.join(mnt, "out")
            # predict_depth: a table and a trajectory.
            p = run([tool("predict_depth"), model, "--v0-range", "1:10:20000", "-o",
                     os.path.join(mnt, "table.csv")], work)
            expect_clean_error("predict_depth -o", p, "predict_depth", ["table.csv"], mnt)
            p = run([tool("predict_depth"), model, "--v0", "2", "--trajectory",
                     os.path.join(mnt, "traj.csv"), "--samples", "100000"], work)
            expect_clean_error("predict_depth --trajectory", p, "predict_depth", ["traj.csv"],
                               mnt)
            # poncelet_fit: the model file and the figures.
            p = run([tool("poncelet_fit"), trace, "-q", "--h", "constant", "--f", "linear",
                     "--each", "-o", os.path.join(mnt, "model.json")], work)
            expect_clean_error("poncelet_fit -o", p, "poncelet_fit", ["model.json"], mnt)
            p = run([tool("poncelet_fit"), trace, "-q", "--h", "constant", "--f", "linear",
                     "--plot", os.path.join(mnt, "figures")], work)
            expect_clean_error("poncelet_fit --plot", p, "poncelet_fit", ["figures"], mnt)
            # dem_run: the bed alone, and the bed with an impact.
            for extra in (["--prepare-only"], []):
                p = run([tool("dem_run"), scene, "-q", "-j", "1", "-o", out, "--set",
                         "run.t_max=5e-4"] + extra, work)
                expect_clean_error(f"dem_run -o {' '.join(extra)}", p, "dem_run",
                                   ["bed.h5", out], mnt)
        finally:
            subprocess.run(["umount", mnt], capture_output=True)
    finish(f"output_faults_test {a.fault}")


if __name__ == "__main__":
    sys.exit(main())
