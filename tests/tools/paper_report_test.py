#!/usr/bin/env python3
"""scripts/paper_report.py's Fig. 3 verdict on the paper's "the 1/3 law departs at larger H, more
so for the smaller projectile", on synthetic depths whose slopes are known: log_slope recovers a
power law's exponent, and large_h_departure agrees only when the smaller ball's upper-half slope
falls clearly below 1/3 and below the larger ball's; the hold-out and container tables compute
their ratios from the summaries they read. Exits non-zero on a failure."""

import json
import math
import os
import tempfile

import numpy as np

from script_checks import check, finish
import paper_report as pr  # noqa: E402  (script_checks puts scripts/ on the path)


# log_slope: the exponent of an exact power law, NaN with fewer than two distinct H.
H = np.geomspace(0.05, 10.0, 7)
check(abs(pr.log_slope(H, 0.02 * H ** 0.3) - 0.3) < 1e-12, "log_slope of H^0.3")
check(math.isnan(pr.log_slope([1.0], [0.01])), "log_slope of one point")
check(math.isnan(pr.log_slope([1.0, 1.0], [0.01, 0.02])), "log_slope of one H twice")

# upper_half_fit: the power law over the upper half of H (the line Fig. 3 draws), whatever the
# lower half does; NaN slope with one H there, None with no impacts.
lower, upper = np.geomspace(0.05, 1.0, 4), np.geomspace(1.5, 10.0, 4)
fit = pr.upper_half_fit(np.r_[lower, upper], np.r_[0.02 * lower ** 0.33, 0.03 * upper ** 0.2])
check(fit is not None and abs(fit["slope"] - 0.2) < 1e-12
      and abs(math.exp(fit["intercept"]) - 0.03) < 1e-14
      and fit["range"] == [float(upper[0]), float(upper[-1])], f"upper_half_fit: {fit}")
one = pr.upper_half_fit([1.0, 2.0], [0.01, 0.02])
check(one is not None and math.isnan(one["slope"]) and one["range"] == [2.0, 2.0],
      f"upper_half_fit with one H in the upper half: {one}")
check(pr.upper_half_fit([], []) is None, "upper_half_fit of no impacts")


def size(Hs, d):
    """A size's impacts, all clear of the floor: its 'scaling' entry as fig3_scaling writes it,
    and its (H, d)."""
    return pr.upper_half_slope(Hs, d), (np.asarray(Hs), np.asarray(d))


def bent(Hs, knee, late):
    """H^(1/3) up to the knee, H^late beyond it (continuous)."""
    Hs = np.asarray(Hs)
    return np.where(Hs <= knee, Hs ** (1 / 3), knee ** (1 / 3) * (Hs / knee) ** late) * 0.02


def verdict_of(big, small):
    pr.VERDICTS.clear()
    summary = {"scaling": {"D = 10 d_g": big[0], "D = 5 d_g": small[0]}}
    lines = []
    pr.large_h_departure(summary, {"D = 10 d_g": big[1], "D = 5 d_g": small[1]}, lines)
    rows = [v for v in pr.VERDICTS if v[0].startswith("the 1/3 law departs")]
    return (rows[0][3] if rows else None), summary, lines  # (paper, ours, criterion, verdict, kind)


H10 = np.geomspace(0.07, 2.6, 7)   # the larger ball: clear of the floor only up to 2.6 m
H5 = np.geomspace(0.06, 11.5, 10)  # the smaller one reaches 11.5 m

# The paper's picture: the smaller ball bends to H^0.2 beyond 3 m, the larger keeps 1/3.
v, summary, lines = verdict_of(size(H10, 0.03 * H10 ** (1 / 3)), size(H5, bent(H5, 3.0, 0.2)))
check(v == "agrees", f"bent D5, straight D10: {v}")
lo, hi = summary["large_H_departure"]["shared_H_range"]
check(abs(lo - 0.07) < 1e-12 and abs(hi - H10.max()) < 1e-12, f"shared range {lo}, {hi}")
shared = summary["large_H_departure"]["slope_shared_H"]
check(all(abs(s - 1 / 3) < 1e-12 for s in shared.values()), f"shared slopes {shared}")
check(lines and "0.07–2.60 m" in lines[0], f"text: {lines}")

# No departure: both follow the 1/3 law everywhere.
v, _, _ = verdict_of(size(H10, 0.03 * H10 ** (1 / 3)), size(H5, 0.02 * H5 ** (1 / 3)))
check(v == "differs", f"both straight: {v}")

# The larger ball departs more than the smaller: not the paper's statement.
v, _, _ = verdict_of(size(H10, bent(H10, 0.3, 0.05)), size(H5, bent(H5, 1.0, 0.2)))
check(v == "differs", f"D10 bends more: {v}")

# A size without two impacts in its upper half: no verdict at all, and no crash.
one = size([1.0, 2.0], [0.02, 0.025])
one[0]["slope_large_H"] = math.nan
v, summary, _ = verdict_of(one, size(H5, bent(H5, 3.0, 0.2)))
check(v is None and "large_H_departure" not in summary, f"undetermined slope: {v}")

# holdout_transfer_table: each law's prediction of a hold-out impact against its depth and t_stop,
# the density read back from mass and diameter, a failed hold-out named, not compared.
with tempfile.TemporaryDirectory() as tmp:
    held, out = os.path.join(tmp, "held"), os.path.join(tmp, "out")
    os.makedirs(held), os.makedirs(os.path.join(out, "fit"))
    D, rho = 0.04, 3040.0
    with open(os.path.join(held, "dense.json"), "w") as fh:
        json.dump({"diameter": D, "mass": rho * math.pi / 6 * D ** 3, "v0": 2.0, "depth": 0.05,
                   "t_stop": 0.08}, fh)
    with open(os.path.join(held, "broken.json"), "w") as fh:
        json.dump({"what": "a ball at the floor", "failed": "overlap guard"}, fh)
    with open(os.path.join(out, "fit", "holdout-dense-D10-uehara.csv"), "w") as fh:
        fh.write("v0,depth,t_stop,end,depth_sigma,depth_form_sigma\n2,0.055,0.06,stopped,0.0011,0.0022\n")
    summary, lines = {}, []
    pr.holdout_transfer_table(out, held, summary, lines)
    e = summary["transfer_holdout"]["dense"]["uehara from D10"]
    check(abs(e["depth_error"] - 0.1) < 1e-12 and abs(e["t_stop_error"] + 0.25) < 1e-12,
          f"hold-out errors {e}")
    row = [r for r in lines if r.startswith("| dense |")]
    check(len(row) == 1 and "| 3040 |" in row[0] and "+10.0% (σ 2.0%, 4.0%)" in row[0]
          and "-25.0%" in row[0], f"hold-out row {row}")
    check(any("broken (a ball at the floor: overlap guard)" in r for r in lines), f"failed: {lines}")

# container_table: the same speed on the paper's bed and on another, Δ depth against the same
# ball on the paper's bed, d / Uehara with the ball's own density, the largest change of D10, and
# the size exponent on each bed where both balls ran.
with tempfile.TemporaryDirectory() as tmp:
    rho = 1520.0

    def impact(ball, bed, v0, depth, height, D):
        with open(os.path.join(tmp, f"{ball}-{bed}-v{v0:g}.json"), "w") as fh:
            json.dump({"ball": ball, "bed": bed, "v0": v0, "depth": depth, "t_stop": 0.05,
                       "diameter": D, "mass": rho * math.pi / 6 * D ** 3, "g": 9.81,
                       "bed_height": height, "clearance": height - depth}, fh)

    impact("D10", "paper", 2.0, 0.034, 0.084, 0.04)
    impact("D10", "deep", 2.0, 0.0357, 0.168, 0.04)
    impact("D5", "paper", 2.0, 0.015, 0.084, 0.02)
    impact("D5", "deep", 2.0, 0.0153, 0.168, 0.02)
    with open(os.path.join(tmp, "deep-bed.json"), "w") as fh:
        json.dump({"bed": "deep", "grains": 248000, "box_x": 0.3, "what": "twice as deep"}, fh)
    summary, lines = {}, []
    c = pr.container_table(tmp, rho, 0.45, summary, lines)
    check(abs(c["largest"] - 0.05) < 1e-12 and abs(c["change"]["D5"]["deep"][2.0] - 0.02) < 1e-12,
          f"container: changes {c}")
    ue = pr.uehara_depth(0.45, rho, rho, 0.04, 2.0, 9.81)
    row = [r for r in lines if r.startswith("| D10 | 2 | deep |")]
    check(len(row) == 1 and "| 248 000 | 30 |" in row[0] and "+5.0%" in row[0]
          and f"| {0.0357 / ue:.2f} |" in row[0], f"container row {row}")

    def x_of(d10, d5):
        s10 = d10 / (4 / (2 * 9.81) + d10) ** (1 / 3)
        s5 = d5 / (4 / (2 * 9.81) + d5) ** (1 / 3)
        return math.log(s10 / s5) / math.log(2)

    check(abs(c["x"]["deep"][2.0] - x_of(0.0357, 0.0153)) < 1e-12
          and abs(c["x"]["paper"][2.0] - x_of(0.034, 0.015)) < 1e-12, f"container x {c['x']}")
    check(pr.container_table(os.path.join(tmp, "none"), rho, 0.45, {}, []) is None,
          "container: no runs")

# container_verdict: a container counts as the explanation only when x on its bed (measured with
# both balls, else D10's depths as on it) comes within 0.1 of 2/3.
size2 = [{"v0": 2.0, "x": 1.1}]
for delta, expect in ((0.05, "physics: not the container, which"), (-0.26, "setup: the container"),
                      (0.01, "physics: not the container (")):
    summary, lines = {}, []
    kind = pr.container_verdict({"largest": abs(delta), "change": {"D10": {"deep": {2.0: delta}}},
                                 "x": {}, "text": "t"}, size2, [], summary, lines)
    moved = summary["size_exponent_container"]["deep"]["2"]
    check(kind.startswith(expect) and abs(moved - (1.1 + math.log(1 + delta) / math.log(2))) < 1e-12,
          f"container verdict for {delta:+}: {kind}, x = {moved}")
kind = pr.container_verdict({"largest": 0.2, "change": {"D10": {"deep": {2.0: 0.2}}},
                             "x": {"deep": {2.0: 0.7}}, "text": "t"}, size2, [], {}, [])
check(kind.startswith("setup"), f"measured x near 2/3 on the deep bed: {kind}")
check(pr.container_verdict(None, size2, [], {}, []).startswith("open"), "no container test: open")

finish("paper_report_test")
