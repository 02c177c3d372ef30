#!/usr/bin/python3
"""The report of scripts/reproduce-paper: figures read from the HDF5 outputs beside the paper's
statements (Tiwari, Krishna Mohan & Sen, PRE 90, 062202, 2014), a summary of the numbers
(summary.json) and report.md. Uses Debian's python3-h5py, python3-numpy, python3-matplotlib.

    paper_report.py OUT [--scale paper|small] [--reference DIR]

With --reference, the results that matter are also copied, small, to DIR (for data/reference/):
summary.json, report.md, the figures, and each impact's trace as means over --blocks (400) blocks of samples
(CSV t,z,v,F,F_avg,duration with '# key=value' metadata lines; poncelet_fit reads them).

OUT holds bed/bed.h5, D10/impact-v*.h5, D5/impact-v*.h5, fit/*.json, fit/*-predicted.csv and
timings.csv as reproduce-paper writes them; missing parts are reported as missing.
"""
import argparse
import csv
import datetime
import glob
import json
import math
import os
import re
import sys
import tomllib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

PAPER = {
    "packing_fraction": 0.5644,
    "coordination_mean": 4.6,
    "coordination_mean_second_bed": 4.3,
    "grains": 123758,
    "height": 0.085,
    "h_early": 9.1,
    "h_late": 3.3,
    "snapshot_times": [3.06e-5, 1.01e-3, 1.20e-3, 4.87e-3],
}


CHAINS_KEPT = 4000  # contacts per snapshot in the committed force chains (the visible ones)
CHAINS_SUFFIX = "-chains.csv"  # LABEL-vV.csv is a trace, LABEL-vV-chains.csv its force chains


def attr(f, name, default=None):
    if name not in f.attrs:
        return default
    v = f.attrs[name]
    if isinstance(v, bytes):
        return v.decode()
    if isinstance(v, np.ndarray) and v.size == 1:
        return v.item()
    return v


def speed_of(path):
    m = re.search(r"impact-v([0-9p]+)\.h5$", path)
    return float(m.group(1).replace("p", ".")) if m else math.nan


def read_commented_csv(path):
    """A CSV as write_reference writes it: '# key=value' (or plain '#') lines, a header, rows.
    Returns the metadata and the columns by name."""
    meta, header = {}, 0
    with open(path) as fh:
        for line in fh:
            if not line.startswith("#"):
                break
            header += 1
            key, _, value = line[1:].partition("=")
            meta[key.strip()] = value.strip()
    return meta, np.genfromtxt(path, delimiter=",", names=True, skip_header=header, ndmin=1)


def load_reference_trace(path):
    """An impact from a committed block-mean trace (write_reference's CSV): the runs of earlier
    runs, whose HDF5 files are gone, still enter the figures, the fits and the summary."""
    meta, data = read_commented_csv(path)
    number = lambda key, default=math.nan: float(meta.get(key, default))  # noqa: E731
    item = {"path": path, "v0": number("v0"), "mass": number("mass"),
            "diameter": number("diameter"), "g": number("g", 9.81), "depth": number("depth"),
            "t_stop": number("t_stop"), "ended": meta.get("ended", "unknown"),
            "wall": number("wall_seconds"), "scene": "", "from_reference": True,
            "stop_ratio": number("stop_ratio", 1e-3), "snapshots": [],
            "t_halt": number("t_halt") if "t_halt" in meta else None,
            "depth_halt": number("depth_halt") if "depth_halt" in meta else None}
    for key in ("t", "z", "v", "F", "F_avg"):
        item[key] = data[key]
    add_halt(item)
    chains = path[:-len(".csv")] + CHAINS_SUFFIX
    if os.path.exists(chains):
        _, c = read_commented_csv(chains)
        for time in np.unique(c["time"]):
            r = c[c["time"] == time]
            xz = lambda x, z: np.stack([x, np.zeros(len(x)), z], axis=1)  # noqa: E731
            item["snapshots"].append({"time": float(time), "a": xz(r["ax"], r["az"]),
                                      "b": xz(r["bx"], r["bz"]), "fn": r["normal_force"]})
    return item


def impact_header(f, path):
    """The root attributes of one dem_run impact file (open h5py File f), without its traces."""
    return {
        "path": path,
        "v0": float(attr(f, "v0")),
        "mass": float(attr(f, "mass")),
        "diameter": float(attr(f, "diameter")),
        "g": float(attr(f, "g", 9.81)),
        "depth": float(attr(f, "depth")),
        "t_stop": float(attr(f, "t_stop")),
        "ended": attr(f, "ended"),
        "wall": float(attr(f, "wall_seconds", math.nan)),
        "scene": attr(f, "scene", ""),
        # dem_run's halt, when it wrote one (files from before it did: add_halt)
        "t_halt": float(attr(f, "t_halt")) if "t_halt" in f.attrs else None,
        "depth_halt": float(attr(f, "depth_halt")) if "depth_halt" in f.attrs else None,
    }


def load_impacts(folder, reference=None, label=None):
    """The impacts in folder (HDF5), then those of reference/traces/LABEL-v*.csv not in it."""
    out = []
    for path in sorted(glob.glob(os.path.join(folder, "impact-v*.h5")), key=speed_of):
        if "-lammps" in path:
            continue
        with h5py.File(path, "r") as f:
            tr = f["trace"]
            item = impact_header(f, path) | {
                "t": tr["t"][:],
                "z": tr["z"][:],
                "v": tr["v"][:],
                "F": tr["F"][:],
                "F_avg": tr["F_avg"][:] if "F_avg" in tr else tr["F"][:],
                "snapshots": [],
            }
            if "snapshots" in f:
                for key in sorted(f["snapshots"], key=int):
                    s = f["snapshots"][key]
                    if "contacts" not in s:
                        continue
                    item["snapshots"].append(
                        {
                            "time": float(attr(s, "time")),
                            "a": s["contacts/a"][:],
                            "b": s["contacts/b"][:],
                            "fn": s["contacts/normal_force"][:],
                        }
                    )
        item["stop_ratio"] = stop_ratio_of(item["scene"])
        out.append(add_halt(item))
    have = {i["v0"] for i in out}
    if reference and label:
        for path in glob.glob(os.path.join(reference, "traces", f"{label}-v*.csv")):
            if path.endswith(CHAINS_SUFFIX):
                continue
            item = load_reference_trace(path)
            if item["v0"] not in have:
                out.append(item)
    return sorted(out, key=lambda i: i["v0"])


def stop_ratio_of(scene_text, default=1e-3):
    """run.stop_ratio of the scene TOML stored in the files (the paper's 1e-3 if absent)."""
    try:
        return float(tomllib.loads(scene_text)["run"]["stop_ratio"])
    except (KeyError, tomllib.TOMLDecodeError, TypeError, ValueError):
        return default


def add_halt(item):
    """The stopping time and depth the figures use. An impact at rest has dem_run's t_stop (the
    speed fell below stop_ratio v0 and stayed there). One that reached t_max may still have halted:
    its speed fell below the threshold, and then the bed, relaxing, lifted the ball slowly (on the
    paper bed at 4-6 m/s, by up to ~0.2 mm at 5-13 mm/s). dem_run writes that halt (t_halt,
    depth_halt: the first sample below the threshold while touching); for files written before it
    did, it is taken from the trace here (the first sample below the threshold). With none, t_max
    stays a lower bound (t_halt None)."""
    if item["ended"] in ("rest", "unknown"):
        item["t_halt"], item["depth_halt"] = item["t_stop"], item["depth"]
    elif item.get("t_halt") is None:
        below = np.flatnonzero(np.abs(item["v"]) < item["stop_ratio"] * item["v0"])
        k = int(below[0]) if below.size else None
        item["t_halt"] = float(item["t"][k]) if k is not None else None
        item["depth_halt"] = float(item["z"][k]) if k is not None else None
    return item


def stop_time(i):
    """The stopping time of an impact (add_halt): its halt, or t_max, a lower bound, without one."""
    return i["t_halt"] if i["t_halt"] is not None else i["t_stop"]


def lifted(i):
    """Halted but never at rest: the bed lifted the halted ball faster than the threshold, and the
    run went on to t_max or ended "halted" (run.after_halt) some time after the halt."""
    return i["ended"] not in ("rest", "unknown") and i["t_halt"] is not None


def run_end(i):
    """Time and depth where the run ended: t_max and the final depth, or for one that ended
    "halted" (its t_stop and depth are the halt's) the last sample of its trace."""
    if i["ended"] == "halted":
        return float(i["t"][-1]), float(i["z"][-1])
    return i["t_stop"], i["depth"]


FLOOR_GRAINS = 2.0  # a ball that ends closer than this many grain diameters to the floor is floor-limited


def grain_diameter(scene_text, default=4e-3):
    """Mean diameter of the bed's grains (uniform in [min, max]) from the scene TOML."""
    try:
        bed = tomllib.loads(scene_text)["bed"]
        return 0.5 * (float(bed["diameter_min"]) + float(bed["diameter_max"]))
    except (KeyError, tomllib.TOMLDecodeError, TypeError, ValueError):
        return default


def bulk_packing(scene_text, grains, height):
    """The grains' volume over the floor area times the bed's height (the paper's definition of
    the packing fraction), for grains uniform in diameter in [min, max]: <d³> = (b⁴ - a⁴) /
    (4 (b - a)). NaN when the scene lacks the box or the sizes."""
    try:
        scene = tomllib.loads(scene_text)
        a, b = float(scene["bed"]["diameter_min"]), float(scene["bed"]["diameter_max"])
        lx, ly = (float(x) for x in scene["container"]["size"])
    except (KeyError, tomllib.TOMLDecodeError, TypeError, ValueError):
        return math.nan
    d3 = a ** 3 if b == a else (b ** 4 - a ** 4) / (4 * (b - a))
    return grains * math.pi / 6 * d3 / (lx * ly * height)


def mark_floor(impacts, bed_height, d_g):
    """How far each ball ended above the container floor: its lowest point starts at the bed's
    surface (z = 0 at first contact), so the clearance is the bed height less the depth. Under
    FLOOR_GRAINS grain diameters the grains left under the ball rest on the floor, which then
    stops it as much as the drag does: such an impact is floor-limited (`at_floor`)."""
    for i in impacts:
        i["clearance"] = bed_height - i["depth"] if bed_height else None
        i["at_floor"] = i["clearance"] is not None and i["clearance"] < FLOOR_GRAINS * d_g


def bed_material(scene_text):
    """The bed's material table from the scene TOML stored in the files; raises KeyError,
    TypeError or tomllib.TOMLDecodeError when the scene names no such material."""
    scene = tomllib.loads(scene_text)
    return scene["materials"][scene["bed"]["material"]]


def grain_material(scene_text):
    """Density and friction of the bed's grains, or the paper's glass (1520 kg/m³, μ = 0.45)
    when the scene has none."""
    try:
        m = bed_material(scene_text)
        return float(m["density"]), float(m["friction"])
    except (KeyError, tomllib.TOMLDecodeError, TypeError):
        return 1520.0, 0.45



VERDICTS = []  # (the paper's statement, ours, criterion, agrees or differs, what a difference is)


def verdict(statement, ours, agrees, criterion, kind="physics"):
    """One row of the comparison with the paper: both numbers, the criterion of agreement, the
    verdict, and what a difference is (a definition, a difference of setup, or physics)."""
    VERDICTS.append((statement, ours, criterion, "agrees" if agrees else "differs",
                     "—" if agrees else kind))


def ball_density(i):
    """The projectile's density from an impact's mass and diameter (a sphere), kg/m³."""
    return i["mass"] / (math.pi / 6 * i["diameter"] ** 3)


def drop_height(i):
    """The total drop height H = v0²/2g + d of one impact (Fig. 3's abscissa), m."""
    return i["v0"] ** 2 / (2 * i["g"]) + i["depth"]


def uehara(mu, rho_p, rho_g, D, H):
    return 0.14 / mu * math.sqrt(rho_p / rho_g) * D ** (2 / 3) * np.asarray(H) ** (1 / 3)


def uehara_depth(mu, rho_p, rho_g, D, v0, g):
    """Uehara's depth for an impact at v0: d = A (v0²/2g + d)^(1/3), solved by iteration."""
    d = 0.0
    for _ in range(60):
        d = float(uehara(mu, rho_p, rho_g, D, v0 ** 2 / (2 * g) + d))
    return d


def num(x, spec=".3g"):
    """x formatted, or an en dash when it is missing, null (a JSON inf) or NaN."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    return format(x, spec)


def rel(a, b):
    return a / b - 1.0


def save(fig, out, name):
    path = os.path.join(out, "figures", name)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return os.path.join("figures", name)


def bed_stats(bed_path, reference=None):
    """The bed's statistics: from its HDF5 file, else from the committed summary's bed (a
    results folder of an earlier run); None when neither has them."""
    if os.path.exists(bed_path):
        with h5py.File(bed_path, "r") as f:
            return {"coordination_histogram": f["coordination_histogram"][:].tolist(),
                    "packing_fraction": float(attr(f, "packing_fraction")),
                    "packing_fraction_error": float(attr(f, "packing_fraction_error", 0.0)),
                    "coordination_mean": float(attr(f, "coordination_mean")),
                    "height": float(attr(f, "height")), "grains": int(attr(f, "grains")),
                    "settle_time": float(attr(f, "settle_time", math.nan)),
                    "note": attr(f, "softening_note", ""), "scene": attr(f, "scene", "")}
    if not reference:
        return None
    try:
        with open(os.path.join(reference, "summary.json")) as fh:
            kept = json.load(fh).get("bed")
    except (OSError, ValueError):
        return None
    return kept if kept and "coordination_histogram" in kept else None


def fig1_bed(bed_path, out, summary, lines, reference=None, scene_hint=""):
    lines.append("## Fig. 1: the bed\n")
    stats = bed_stats(bed_path, reference)
    if stats is None:
        lines.append("*(no bed yet: run `scripts/reproduce-paper --parts bed`)*\n")
        return None
    hist = np.asarray(stats["coordination_histogram"], dtype=float)
    packing, packing_err = stats["packing_fraction"], stats.get("packing_fraction_error", 0.0)
    mean, height, grains = stats["coordination_mean"], stats["height"], stats["grains"]
    settle, note = stats.get("settle_time", math.nan), stats.get("note", "")
    scene = stats.get("scene", "") or scene_hint
    n = np.arange(len(hist))
    p = hist / hist.sum()
    sd = math.sqrt(float((p * (n - mean) ** 2).sum()))
    fig, ax = plt.subplots(figsize=(5, 3.4))
    ax.bar(n, p, color="#7aa6c2", label="this bed")
    xs = np.linspace(0, n[-1], 200)
    ax.plot(xs, np.exp(-0.5 * ((xs - mean) / sd) ** 2) / (sd * math.sqrt(2 * math.pi)), "k-",
            label=f"Gaussian, mean {mean:.2f}, sd {sd:.2f}")
    ax.axvline(PAPER["coordination_mean"], color="r", ls="--", label="paper: mean 4.6")
    ax.set_xlabel("coordination number $n_c$")
    ax.set_ylabel("$f(n_c)$")
    ax.legend(fontsize=8)
    figure = save(fig, out, "fig1-coordination.png")
    verdict("bed height 8.5 cm", f"{height * 100:.2f} cm", abs(rel(height, PAPER["height"])) <= 0.05,
            "within 5 %")
    bulk = bulk_packing(scene, grains, height)
    paper_bulk = bulk_packing(scene, PAPER["grains"], PAPER["height"])
    if math.isfinite(bulk):
        verdict("packing fraction 56.44 % (by its own numbers the grains' volume over the floor "
                f"area times the height: {paper_bulk:.1%})",
                f"{bulk:.2%} by that definition ({packing:.2%} measured in the core)",
                abs(bulk - PAPER["packing_fraction"]) <= 0.01, "within 1 point, same definition",
                "definition")
    else:
        verdict("packing fraction 56.44 %", f"{packing:.2%} (core)",
                abs(packing - PAPER["packing_fraction"]) <= 0.01, "within 1 point", "definition")
    near = min((PAPER["coordination_mean"], PAPER["coordination_mean_second_bed"]),
               key=lambda c: abs(rel(mean, c)))
    verdict("f(n_c) Gaussian with mean ≈ 4.6 (its second bed, 119 584 grains at 56 %: 4.3)",
            f"mean {mean:.2f}, sd {sd:.2f} (core grains, grain–grain contacts)",
            abs(rel(mean, near)) <= 0.05, "within 5 % of either bed's mean", "setup")
    summary["bed"] = {"grains": grains, "height": height, "packing_fraction": packing,
                      "packing_fraction_error": packing_err, "coordination_mean": mean,
                      "coordination_sd": sd, "settle_time": settle,
                      "coordination_histogram": [int(c) for c in hist], "note": note}
    lines += [
        f"![coordination]({figure})\n",
        "| quantity | this bed | paper | difference |",
        "| --- | --- | --- | --- |",
        f"| grains | {grains} | 123 758 | {rel(grains, 123758):+.1%} |",
        f"| bed height | {height * 100:.2f} cm | 8.5 cm | {rel(height, PAPER['height']):+.1%} |",
        f"| packing fraction, grains' volume / (floor area × height) | {bulk:.2%} | 56.44 % "
        f"({paper_bulk:.2%} from its own numbers) | "
        f"{(bulk - PAPER['packing_fraction']) * 100:+.2f} points |",
        f"| packing fraction in the core | {packing:.2%} ± {packing_err:.2%} | not given | |",
        f"| mean coordination | {mean:.2f} (sd {sd:.2f}) | ≈ 4.6, Gaussian (second bed: 4.3) | "
        f"{rel(mean, PAPER['coordination_mean']):+.1%} ({rel(mean, PAPER['coordination_mean_second_bed']):+.1%}) |",
        "",
        "Two definitions of the packing fraction: the paper's 56.44 % is, by its own numbers "
        "(123 758 grains uniform in 3.2–4.8 mm in a 30 cm box, 8.5 cm high), the grains' volume "
        "over the floor area times the bed's height, which counts the loose layers at the walls, "
        "the floor and the rough surface; ours in the core (a box 2 grain diameters inside every "
        "face, by Monte Carlo) leaves them out and is denser. By the paper's definition this bed "
        f"is {bulk:.1%}. The coordination counts the grain–grain contacts (overlap > 0) of the "
        "grains in that core, rattlers (0 contacts) included and walls not counted; the paper "
        "does not say how it counts, and its second bed (119 584 grains, 56 %) has 4.3.\n",
        f"Deposition: {note or 'see the bed file'}; simulated settling time {settle:.3f} s"
        + (" (from the committed summary: the bed file is not in this results folder)" if not os.path.exists(bed_path)
           else "") + ".\n",
    ]
    return scene


def fig2_dynamics(d10, d5, out, summary, lines):
    lines.append("## Fig. 2: z(t), v(t), t_stop(v0) and the averaged force\n")
    if not d10:
        lines.append("*(no D = 10 d_g impacts yet)*\n")
        return
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    shown = [i for i in d10 if i["v0"] in (1.0, 3.0, 6.0, 8.0)] or d10[:4]
    for i in shown:
        axes[0].plot(i["t"], i["z"] * 1e3, label=f"{i['v0']:g} m/s")
        axes[1].plot(i["t"], i["v"], label=f"{i['v0']:g} m/s")
    axes[0].set(xlabel="t (s)", ylabel="z (mm)", title="(a) depth")
    axes[1].set(xlabel="t (s)", ylabel="v (m/s)", title="(b) speed")
    axes[0].legend(fontsize=8)
    for group, label, mark in ((d10, "D = 10 d_g", "o"), (d5, "D = 5 d_g", "D")):
        if group:
            line, = axes[2].plot([i["v0"] for i in group], [stop_time(i) * 1e3 for i in group],
                                 mark + "-", label=label)
            halted_late = [i for i in group if lifted(i)]
            bound = [i for i in group if i["t_halt"] is None]
            floor = [i for i in group if i["at_floor"]]
            if floor:
                axes[2].plot([i["v0"] for i in floor], [stop_time(i) * 1e3 for i in floor], "x",
                             color=line.get_color(), ms=10,
                             label=f"{label}: at the floor (< {FLOOR_GRAINS:g} d_g above it)")
            if halted_late:
                axes[2].plot([i["v0"] for i in halted_late], [stop_time(i) * 1e3 for i in halted_late],
                             mark,
                             mfc="white", mec=line.get_color(), ms=9,
                             label=f"{label}: halted, then lifted")
            if bound:
                axes[2].plot([i["v0"] for i in bound], [i["t_stop"] * 1e3 for i in bound], "^",
                             mfc="white", mec=line.get_color(), ms=9,
                             label=f"{label}: not halted (t_max, bound)")
    axes[2].set(xlabel="$v_0$ (m/s)", ylabel="$t_{stop}$ (ms)", title="(b, inset) stopping time")
    axes[2].legend(fontsize=7, loc="upper right")
    figure = save(fig, out, "fig2-dynamics.png")
    lines.append(f"![dynamics]({figure})\n")
    # Only impacts that halted have a stopping time; those that never did are left out of the
    # spread and named (their t_max is a lower bound).
    # Floor-limited impacts (mark_floor) are stopped by the container's floor as much as by the
    # drag: the paper's statement is about the bed's drag, so they are named apart.
    at_floor = [i for i in d10 if i["v0"] >= 2 and i["at_floor"] and i["t_halt"] is not None]
    fast = [stop_time(i) for i in d10
            if i["v0"] >= 2 and i["t_halt"] is not None and not i["at_floor"]]
    bounds = [i for i in d10 if i["v0"] >= 2 and i["t_halt"] is None]
    halted_late = [i for i in d10 + d5 if lifted(i)]
    left_out = ("; left out, never below the threshold by t_max: " + ", ".join(
        f"{i['v0']:g} m/s (t_stop ≥ {i['t_stop'] * 1e3:.1f} ms)" for i in bounds)) if bounds else ""
    floor_text = ("; " + ", ".join(
        f"{i['v0']:g} m/s ended {i['clearance'] * 1e3:.1f} mm above the floor and stopped at "
        f"{stop_time(i) * 1e3:.1f} ms" for i in at_floor) + " (floor-limited, left out)") if at_floor else ""
    if len(fast) >= 2:
        spread = float(np.std(fast) / np.mean(fast))
        summary["t_stop_spread_v0_ge_2"] = spread
        if at_floor:
            every = fast + [stop_time(i) for i in at_floor]
            summary["t_stop_spread_v0_ge_2_with_floor"] = float(np.std(every) / np.mean(every))
        verdict("t_stop nearly independent of v0 for v0 ≥ 2 m/s (D = 10 d_g)",
                f"relative spread {spread:.1%} over {len(fast)} speeds"
                + (f" clear of the floor ({len(at_floor)} floor-limited, spread with them "
                   f"{summary['t_stop_spread_v0_ge_2_with_floor']:.1%})" if at_floor else "")
                + (f" ({len(bounds)} more never halted by t_max)" if bounds else ""), spread <= 0.1,
                "relative spread ≤ 10 %")
        lines.append(
            f"Paper: t_stop is nearly independent of v0 for v0 ≥ 2 m/s. Here, D = 10 d_g: t_stop "
            f"from {min(fast) * 1e3:.1f} to {max(fast) * 1e3:.1f} ms for v0 ≥ 2 m/s (relative spread "
            f"{spread:.1%}{left_out}{floor_text}); at 1 m/s "
            + (f"{stop_time(d10[0]) * 1e3:.1f} ms." if d10[0]["v0"] < 2 else "not run.") + "\n")
    if halted_late:
        lines.append(
            "Halted, then lifted: " + "; ".join(
                f"{i['v0']:g} m/s ({'D = 10' if i in d10 else 'D = 5'} d_g) fell below "
                f"{i['stop_ratio']:g} v0 at {i['t_halt'] * 1e3:.1f} ms at {i['depth_halt'] * 1e3:.2f} mm, "
                f"then rose by {(i['depth_halt'] - run_end(i)[1]) * 1e6:.0f} µm by the run's end "
                f"at {run_end(i)[0] * 1e3:.1f} ms ({i['ended']})"
                for i in halted_late)
            + ". The bed, compressed under the ball, relaxes and lifts it slowly (a few mm/s), "
            "so the rest test (below the threshold for the scene's hold time) is not met; the "
            "halt is its stopping time here. Its depth is the final one when the run went on to "
            "t_max, the halt's when it ended \"halted\" (run.after_halt); the two differ by the "
            "lift, a few tenths of a per cent.\n")
    ended = [f"{i['v0']:g} m/s ({i['ended']})" for i in d10 + d5 if i["t_halt"] is None]
    if ended:
        lines.append("Impacts that reached t_max without halting: " + ", ".join(ended) + ".\n")
    five = [i for i in d10 if i["v0"] == 5.0] or d10[len(d10) // 2:len(d10) // 2 + 1]
    if five:
        i = five[0]
        fig, ax = plt.subplots(figsize=(6, 3.4))
        ax.plot(i["t"], i["F_avg"] / np.max(i["F_avg"]), "k-", lw=1)
        ax.set(xlabel="t (s)", ylabel=r"$\langle F'_n \rangle$",
               title=f"(c) averaged force / its maximum, v0 = {i['v0']:g} m/s")
        inset = ax.inset_axes([0.45, 0.4, 0.5, 0.5])
        late = (i["t"] > 0.005) & (i["t"] < 0.03)
        inset.plot(i["t"][late], (i["F_avg"] / np.max(i["F_avg"]))[late], "k-", lw=0.8)
        inset.tick_params(labelsize=7)
        figure = save(fig, out, "fig2c-force.png")
        lines.append(f"![force]({figure})\n")
        lines.append("Paper: a large force right after impact, then a slowly decaying plateau "
                     "(5–25 ms), then a small force.\n")


def fig3_scaling(d10, d5, rho_g, mu, out, summary, lines, container_dir=None, holdout_dir=None):
    lines.append("## Fig. 3: depth against the total drop height H = v0²/2g + d\n")
    if not (d10 or d5):
        lines.append("*(no impacts yet)*\n")
        return
    fig, ax = plt.subplots(figsize=(5.5, 4))
    rows, clear_of_floor = [], {}  # label -> (H, d) of the impacts clear of the floor
    for group, label, mark in ((d10, "D = 10 d_g", "o"), (d5, "D = 5 d_g", "D")):
        if not group:
            continue
        D = group[0]["diameter"]
        rho_p = ball_density(group[0])
        H = np.array([drop_height(i) for i in group])
        d = np.array([i["depth"] for i in group])
        line = ax.loglog(H, d * 1e3, mark, mfc="none", label=label)[0]
        floor = np.array([i["at_floor"] for i in group])
        if floor.any():
            ax.loglog(H[floor], d[floor] * 1e3, "x", color=line.get_color(), ms=9,
                      label=f"{label}: at the floor (< {FLOOR_GRAINS:g} d_g above it)")
        Hs = np.geomspace(H.min() * 0.8, H.max() * 1.2, 50)
        ax.loglog(Hs, uehara(mu, rho_p, rho_g, D, Hs) * 1e3, "--", color=line.get_color(),
                  label=f"Uehara, {label}")
        slope = log_slope(H, d)
        low = H <= np.median(H)
        slope_low = log_slope(H[low], d[low])
        for i, h_ in zip(group, H):
            rows.append((label, i["v0"], h_, i["depth"], float(uehara(mu, rho_p, rho_g, D, h_)),
                         i["clearance"], i["at_floor"]))
        if math.isfinite(slope_low):
            verdict(f"1/3 law at small H ({label})", f"slope {slope_low:.3f} over the lower half of H",
                    abs(slope_low - 1 / 3) <= 0.05, "slope within 0.05 of 1/3")
        # The large-H end, from the impacts clear of the floor only (a floor-limited depth is
        # the bed's, not the drag's).
        clear_of_floor[label] = (H[~floor], d[~floor])
        upper = upper_half_fit(*clear_of_floor[label])
        if upper and math.isfinite(upper["slope"]):  # the large-H verdict's fit, over its H
            Hf = np.geomspace(*upper["range"], 20)
            ax.loglog(Hf, np.exp(upper["intercept"]) * Hf ** upper["slope"] * 1e3, "-",
                      color=line.get_color(), lw=1,
                      label=f"{label}: upper-half fit, slope {upper['slope']:.3f}")
        summary.setdefault("scaling", {})[label] = {
            "slope": slope, "slope_small_H": slope_low, **large_h_fields(upper),
            "rho_p": rho_p, "D": D}
    ax.set(xlabel="H (m)", ylabel="d (mm)")
    ax.legend(fontsize=8)
    figure = save(fig, out, "fig3-scaling.png")
    lines.append(f"![scaling]({figure})\n")
    lines += ["| size | v0 (m/s) | H (m) | d (mm) | Uehara (mm) | d / Uehara | above the floor (mm) |",
              "| --- | --- | --- | --- | --- | --- | --- |"]
    for label, v0, h_, d, u, clear, floor in rows:
        above = "–" if clear is None else f"{clear * 1e3:.1f}" + (" (at the floor)" if floor else "")
        lines.append(f"| {label} | {v0:g} | {h_:.4f} | {d * 1e3:.2f} | {u * 1e3:.2f} | {d / u:.2f} "
                     f"| {above} |")
    lines.append("")
    floored = [r for r in rows if r[6]]
    clear_rows = [r for r in rows if not r[6]]
    if floored and clear_rows:
        lines.append(
            "At the floor: " + ", ".join(f"{r[0]} at {r[1]:g} m/s ({r[5] * 1e3:.1f} mm above it)"
                                        for r in floored)
            + f". The ball ended less than {FLOOR_GRAINS:g} grain diameters above the container's "
            "floor (bed height less depth; the ball's lowest point starts at the surface): the "
            "few grains left under it rest on the floor, which stops it as much as the bed's "
            "drag does. These depths are bounded by the bed's depth, so their departure from "
            "the 1/3 law is the floor's, not the drag's. Our balls go "
            f"{np.median([r[3] / r[4] for r in rows if not r[6]]):.2f} times Uehara's depth "
            "(median of the others), so they reach the floor where a ball at Uehara's depth "
            "would still be " + ", ".join(f"{(r[5] + r[3] - r[4]) * 1e3:.0f}" for r in floored)
            + " mm above it.\n")
        summary.setdefault("floor_limited", [{"size": r[0], "v0": r[1], "clearance": r[5]}
                                             for r in floored])
    for label, s in summary.get("scaling", {}).items():
        lines.append(f"{label}: log–log slope of d(H) {num(s['slope'], '.3f')} over all H, "
                     f"{num(s['slope_small_H'], '.3f')} over the lower half, "
                     f"{num(s['slope_large_H'], '.3f')} over the upper half of the impacts clear "
                     "of the floor (Uehara: 1/3; – where fewer than two impacts).")
    large_h_departure(summary, clear_of_floor, lines)
    size = size_exponents(d10, d5)
    if size:
        summary["size_exponent"] = size
        lines.append("Between the two sizes, at the speeds both have clear of the floor: d / H^(1/3) "
                     "scales as D^x with x = " + ", ".join(
                         f"{e['x']:.2f} at {e['v0']:g} m/s" for e in size) +
                     " (Uehara: x = 2/3).")
        between = size_exponents_between(d10, d5, holdout_dir) if holdout_dir else []
        if between:
            summary["size_exponent_between"] = between
            lines.append("With the hold-out ball between them (D = 7.5 d_g, `dem_run --profile "
                         "fast`): x = " + "; ".join(
                             f"{e['x_small']:.2f} from 5 to 7.5 d_g and {e['x_large']:.2f} from "
                             f"7.5 to 10 d_g at {e['v0']:g} m/s" for e in between) + ".")
        lines.append("")
        container = container_table(container_dir, rho_g, mu, summary, lines) if container_dir \
            else None
        kind = container_verdict(container, size, between, summary, lines)
        verdict("Uehara's D^(2/3) between the two projectile sizes",
                "x = " + ", ".join(f"{e['x']:.2f}" for e in size) + " (d / H^(1/3) ∝ D^x)",
                all(abs(e["x"] - 2 / 3) <= 0.1 for e in size), "every x within 0.1 of 2/3", kind)
    lines.append("\nPaper: the 1/3 law holds at small H and departs from it at larger H, more so "
                 "for the smaller projectile.\n")


def container_verdict(container, size, between, summary, lines):
    """What the container test says of Uehara's D^(2/3): whether some container brings the size
    exponent within 0.1 of 2/3 (setup: the container) or not (physics). Where both balls ran on a
    bed, its x is measured like for like (container_table); where only D10 did, x is the paper
    bed's with D10's depths as on that bed (x + ln(1 + δ) / ln 2, the D5 depths as they are)."""
    if container is None:
        return ("open: setup or physics (the container test, a deeper and a narrower bed, is not "
                "run yet: scripts/container_experiment.py)")
    x = {e["v0"]: e["x"] for e in size}
    moved = {bed: m for bed, m in container["x"].items() if bed != "paper"}
    for bed, c in container["change"].get("D10", {}).items():
        if bed not in moved:
            shifted = {v: x[v] + math.log(1 + d) / math.log(2) for v, d in c.items() if v in x}
            if shifted:
                moved[bed] = shifted
                summary.setdefault("size_exponent_container", {})[bed] = {
                    f"{v:g}": xv for v, xv in shifted.items()}
                lines += [f"With D10's depths as on the {bed} bed (the D5 depths as they are): "
                          "x = " + ", ".join(f"{xv:.2f} at {v:g} m/s"
                                             for v, xv in sorted(shifted.items())) + ".", ""]
    shrinks = "; x falls with the ball's size" if between and all(
        e["x_large"] < e["x_small"] for e in between) else ""
    if container["largest"] < CONTAINER_EFFECT:
        return f"physics: not the container ({container['text']}){shrinks}"
    explained = [bed for bed, m in moved.items() if all(abs(xv - 2 / 3) <= 0.1 for xv in m.values())]
    if explained:
        return (f"setup: the container ({container['text']}; on the {explained[0]} bed x is "
                "within 0.1 of 2/3)")
    return (f"physics: not the container, which moves D10's depths ({container['text']}) but "
            f"leaves x as far from 2/3 or farther" + (" (" + "; ".join(
                f"{bed} bed x = " + ", ".join(f"{xv:.2f}" for _, xv in sorted(m.items()))
                for bed, m in moved.items()) + ")" if moved else "") + shrinks)


def size_exponents_between(d10, d5, holdout_dir):
    """x of d / H^(1/3) ∝ D^x from the D5 ball to a hold-out ball of the same density between the
    two sizes (HOLDOUT_DIR/*.json) and from it to the D10 ball, at each speed all three have
    clear of the floor: does the exponent change with the ball's size?"""
    big = {round(i["v0"], 6): i for i in d10 if not i["at_floor"]}
    small = {round(i["v0"], 6): i for i in d5 if not i["at_floor"]}
    out = []
    for path in sorted(glob.glob(os.path.join(holdout_dir, "*.json"))):
        with open(path) as fh:
            h = json.load(fh)
        v = round(h.get("v0", -1.0), 6)
        if "depth" not in h or v not in big or v not in small:
            continue
        b, s = big[v], small[v]
        rho = [ball_density(i) for i in (s, h, b)]
        if max(rho) / min(rho) - 1 > 1e-6 or not s["diameter"] < h["diameter"] < b["diameter"]:
            continue
        scaled = [scaled_depth(i) for i in (s, dict(h, g=b["g"]), b)]
        out.append({"v0": h["v0"], "diameter": h["diameter"],
                    "x_small": math.log(scaled[1] / scaled[0]) / math.log(h["diameter"] / s["diameter"]),
                    "x_large": math.log(scaled[2] / scaled[1]) / math.log(b["diameter"] / h["diameter"])})
    return out


CONTAINER_EFFECT = 0.05  # a change of the container that moves a depth by more matters


def scaled_depth(i):
    """d / H^(1/3): the depth with the 1/3 law's dependence on the drop height taken out."""
    return i["depth"] / drop_height(i) ** (1 / 3)


def container_table(data_dir, rho_g, mu, summary, lines):
    """The container test (scripts/container_experiment.py; DATA_DIR/BALL-BED-vV.json and
    BED-bed.json): the same impacts on the paper's bed and on beds that differ in the container
    alone. Returns, for each ball and other bed, each speed's depth change against the paper's bed
    (`change`, the largest |Δ| of the D10 ball as `largest`, a sentence as `text`) and the size
    exponent x of d / H^(1/3) ∝ D^x on each bed where both balls ran (`x`), or None without the
    D10 ball's impacts on the paper's bed. Depths are compared below each bed's mean surface
    (`depth_below_surface`): the depth from first contact also holds the loose top the ball
    first meets, which differs from bed to bed under the ball."""
    beds, runs = {}, {}
    for path in sorted(glob.glob(os.path.join(data_dir, "*.json"))):
        with open(path) as fh:
            j = json.load(fh)
        if path.endswith("-bed.json"):
            beds[j["bed"]] = j
        else:
            if "depth" in j:  # the depth below the bed's mean surface, where it is known
                j = dict(j, depth_from_contact=j["depth"],
                         depth=j.get("depth_below_surface", j["depth"]))
            runs[(j.get("ball", "D10"), j["bed"], float(j["v0"]))] = j
    done = {k: r for k, r in runs.items() if "depth" in r}
    if not any(ball == "D10" and bed == "paper" for ball, bed, _ in done):
        return None
    balls = [b for b in ("D10", "D5") if any(k[0] == b for k in runs)]
    order = ["paper"] + sorted({bed for _, bed, _ in runs} - {"paper"})
    rows, change, failed = [], {}, []
    for ball in balls:
        for v0 in sorted({v for b, bed, v in done if b == ball and bed == "paper"}):
            ref = done[(ball, "paper", v0)]
            for bed in order:
                r = runs.get((ball, bed, v0))
                if r is None:
                    continue
                if "depth" not in r:
                    failed.append(f"{ball} on the {bed} bed at {v0:g} m/s "
                                  f"({'; '.join(r.get('failed', []))})")
                    continue
                info = beds.get(bed, {})
                ue = uehara_depth(mu, ball_density(r), rho_g, r["diameter"], v0, r["g"])
                dd = r["depth"] / ref["depth"] - 1
                dt = r["t_stop"] / ref["t_stop"] - 1
                if bed != "paper":
                    change.setdefault(ball, {}).setdefault(bed, {})[v0] = dd
                box = f"{100 * info['box_x']:g}" if info.get("box_x") else "–"
                grains = f"{info['grains']:,.0f}".replace(",", " ") if info.get("grains") else "–"
                offset = r.get("surface_offset")
                rows.append(f"| {ball} | {v0:g} | {bed} | {grains} | {box} | "
                            f"{1e3 * r['bed_height']:.1f} | "
                            f"{'–' if offset is None else f'{1e3 * offset:+.2f}'} | "
                            f"{1e3 * r['depth_from_contact']:.2f} | {1e3 * r['depth']:.2f} | "
                            f"{'' if bed == 'paper' else f'{dd:+.1%}'} | {r['depth'] / ue:.2f} | "
                            f"{1e3 * r['clearance']:.1f} | {1e3 * r['t_stop']:.1f} | "
                            f"{'' if bed == 'paper' else f'{dt:+.1%}'} |")
    x = {}  # bed -> {v0: x}, like for like: both balls on that bed with the same profile
    for (ball, bed, v0), big in done.items():
        small = done.get(("D5", bed, v0))
        if ball == "D10" and small is not None:
            x.setdefault(bed, {})[v0] = (math.log(scaled_depth(big) / scaled_depth(small))
                                         / math.log(big["diameter"] / small["diameter"]))
    d10 = change.get("D10", {})
    largest = max((abs(d) for c in d10.values() for d in c.values()), default=0.0)
    summary["container"] = {"depth_change": {ball: {bed: {f"{v:g}": d for v, d in c.items()}
                                                    for bed, c in cs.items()}
                                             for ball, cs in change.items()},
                            "x": {bed: {f"{v:g}": xv for v, xv in c.items()} for bed, c in x.items()}}
    lines += ["The container test (`scripts/container_experiment.py`, "
              f"{os.path.relpath(data_dir, ROOT)}): the same impacts on the paper's bed and on "
              "beds that differ from it in the container alone, each prepared as the paper's is, "
              "every impact with `dem_run --profile fast` (one draw each; one impact's chaotic "
              "spread in depth is ~0.4 %, docs/benchmarks.md). Δ: against the same ball at the "
              "same speed on the paper's bed, of the depth below the bed's mean surface (the depth "
              "from first contact less how far above that surface the ball first touched a grain: "
              "the surface under the ball is not the same on every bed).\n",
              "| ball | v0 (m/s) | bed | grains | box (cm) | bed height (mm) | first contact above "
              "the surface (mm) | depth from contact (mm) | depth below the surface (mm) | Δ depth "
              "| d / Uehara | above the floor (mm) | t_stop (ms) | Δ t_stop |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"] + rows
    text = [f"{ball} on the {bed} bed ({beds.get(bed, {}).get('what', bed)}): Δ depth "
            + ", ".join(f"{d:+.1%} at {v:g} m/s" for v, d in sorted(c.items()))
            for ball, cs in change.items() for bed, c in cs.items()]
    lines += ["", "; ".join(text) + "."]
    if x:
        lines.append("The size exponent on each bed, both balls with the same profile: "
                     + "; ".join(f"{bed} bed x = " + ", ".join(
                         f"{xv:.2f} at {v:g} m/s" for v, xv in sorted(c.items()))
                                 for bed, c in sorted(x.items(), key=lambda k: k[0] != "paper"))
                     + " (Uehara: 2/3).")
    if failed:
        lines.append("Not compared (the run did not finish): " + "; ".join(failed) + ".")
    lines.append("")
    return {"largest": largest, "change": change, "x": x,
            "text": "; ".join(f"the {bed} bed moves D10's depths by up to "
                              f"{max(abs(d) for d in c.values()):.1%}" for bed, c in d10.items())}


def log_slope(H, d):
    """Least-squares slope of log d against log H; NaN with fewer than two distinct H."""
    H, d = np.asarray(H), np.asarray(d)
    if len(H) < 2 or np.ptp(np.log(H)) == 0:
        return math.nan
    return float(np.polyfit(np.log(H), np.log(d), 1)[0])


def upper_half_fit(H, d):
    """The power law d = e^intercept H^slope fitted (log-log least squares) over the upper half
    of H, with that half's H range (slope and intercept NaN with fewer than two distinct H
    there); None with no impacts."""
    H, d = np.asarray(H), np.asarray(d)
    if not len(H):
        return None
    high = H >= np.median(H)
    slope = log_slope(H[high], d[high])
    intercept = (float(np.mean(np.log(d[high])) - slope * np.mean(np.log(H[high])))
                 if math.isfinite(slope) else math.nan)
    return {"slope": slope, "intercept": intercept,
            "range": [float(H[high].min()), float(H[high].max())]}


def large_h_fields(fit):
    """An upper_half_fit's slope and H range (NaN and None for no fit), as the summary's
    slope_large_H and large_H_range."""
    return {"slope_large_H": fit["slope"] if fit else math.nan,
            "large_H_range": fit["range"] if fit else None}


def upper_half_slope(H, d):
    """large_h_fields of the upper-half fit of (H, d)."""
    return large_h_fields(upper_half_fit(H, d))


def large_h_departure(summary, clear, lines):
    """The paper's second statement on Fig. 3: the 1/3 law departs at larger H, more so for the
    smaller projectile. Each size's slope over the upper half of its H (clear of the floor, from
    summary["scaling"]), and both sizes' slopes over the H range they both reach clear of the
    floor (clear: label -> (H, d) of those impacts), where they can be compared at equal H."""
    scaling = summary.get("scaling", {})
    labels = ("D = 10 d_g", "D = 5 d_g")
    if not all(k in scaling and k in clear and math.isfinite(scaling[k]["slope_large_H"])
               for k in labels):
        return
    big, small = (scaling[k] for k in labels)
    lo = max(float(np.min(clear[k][0])) for k in labels)
    hi = min(float(np.max(clear[k][0])) for k in labels)
    shared = {}
    for k in labels:
        H, d = (np.asarray(x) for x in clear[k])
        keep = (H >= lo) & (H <= hi)
        shared[k] = log_slope(H[keep], d[keep])
    summary["large_H_departure"] = {"shared_H_range": [lo, hi], "slope_shared_H": shared}
    departs = 1 / 3 - small["slope_large_H"] > 0.05
    more = small["slope_large_H"] < big["slope_large_H"]
    slope_s, slope_b = f"{small['slope_large_H']:.3f}", f"{big['slope_large_H']:.3f}"
    range_s, range_b = (f"H {r[0]:.2f}–{r[1]:.2f} m" for r in (small["large_H_range"],
                                                               big["large_H_range"]))
    verdict("the 1/3 law departs at larger H, more so for the smaller projectile",
            f"upper-half slopes {slope_s} (D = 5 d_g, {range_s}) and {slope_b} (D = 10 d_g, "
            f"{range_b}, clear of the floor)", departs and more,
            "the smaller ball's upper-half slope more than 0.05 below 1/3 and below the larger's")
    line = (f"At larger H: the upper-half slope is {slope_s} for D = 5 d_g ({range_s}) and "
            f"{slope_b} for D = 10 d_g ({range_b}; its larger H are floor-limited), so the smaller "
            "ball departs from the 1/3 law the more, but at larger H than the larger ball reaches "
            "clear of the floor.")
    if all(math.isfinite(v) for v in shared.values()):
        line += (f" Over the H both reach clear of the floor ({lo:.2f}–{hi:.2f} m) the slopes are "
                 f"{shared['D = 5 d_g']:.3f} (D = 5 d_g) and {shared['D = 10 d_g']:.3f} "
                 "(D = 10 d_g), a difference within what single impacts resolve (a 2 % scatter in "
                 "depth moves a slope over a decade of H by about 0.01).")
    lines.append(line)


def size_exponents(d10, d5):
    """x in d / H^(1/3) ∝ D^x between the two projectile sizes (Uehara's law: 2/3), for each v0
    that both sizes have with neither impact floor-limited: the depth with the 1/3 law's H
    dependence taken out, since at equal v0 the two H differ by the depth."""
    big = {round(i["v0"], 6): i for i in d10 if not i["at_floor"]}  # speeds to a µm/s
    out = []
    for small in d5:
        b = big.get(round(small["v0"], 6))
        if b is None or small["at_floor"] or not (b["diameter"] > small["diameter"]):
            continue
        scaled = [scaled_depth(i) for i in (b, small)]
        out.append({"v0": small["v0"],
                    "x": math.log(scaled[0] / scaled[1]) / math.log(b["diameter"] / small["diameter"])})
    return out


def two_regime_linear(model_json):
    """(h1, h2, z_s, k) of the two-regime + linear candidate of a poncelet_fit model file."""
    if not os.path.exists(model_json):
        return None
    with open(model_json) as fh:
        data = json.load(fh)
    for c in data.get("candidates", []):
        if c.get("h") == "two-regime" and c.get("f") == "linear":
            m = c["model"]
            return m["h"]["h1"], m["h"]["h2"], m["h"]["z_s"], m["f"]["k"]
    return None


def fig4_force(d10, fit10, out, summary, lines):
    lines.append("## Fig. 4: the averaged force against the speed\n")
    if not d10 or fit10 is None:
        lines.append("*(needs the D = 10 d_g impacts and their fit)*\n")
        return
    h1, h2, z_s, k = fit10
    # The bed's drag only: impacts the floor stopped (mark_floor) are left out, as from the fits.
    used = [i for i in d10 if not i["at_floor"]] or d10
    z, v, F = (np.concatenate([i[key] for i in used]) for key in ("z", "v", "F_avg"))
    moving = v > 0.02 * np.concatenate([np.full(len(i["v"]), i["v0"]) for i in used])
    z, v, F = z[moving], v[moving], F[moving]
    early, late = z < z_s, z >= z_s

    def coefficient(mask, force):
        return float((force[mask] * v[mask] ** 2).sum() / (v[mask] ** 4).sum()) if mask.any() else math.nan

    c_early, c_late = coefficient(early, F), coefficient(late, F)
    c_early_k, c_late_k = coefficient(early, F - k * z), coefficient(late, F - k * z)
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8))
    vs = np.geomspace(max(v.min(), 1e-2), v.max(), 100)
    for ax, force, (ce, cl), title in ((axes[0], F, (c_early, c_late), r"(a) $\langle F_n\rangle$"),
                                       (axes[1], F - k * z, (c_early_k, c_late_k),
                                        r"(b) $\langle F_n\rangle - k z$")):
        ax.semilogx(v[early], force[early], ".", ms=1, alpha=0.3, label="z < z_s")
        ax.semilogx(v[late], force[late], ".", ms=1, alpha=0.3, label="z ≥ z_s")
        ax.semilogx(vs, ce * vs ** 2, "k--", lw=1, label=f"{ce:.2f} v²")
        ax.semilogx(vs, cl * vs ** 2, "k:", lw=1, label=f"{cl:.2f} v²")
        ax.set(xlabel="v (m/s)", ylabel="N", title=title)
        ax.legend(fontsize=7, markerscale=8)
    figure = save(fig, out, "fig4-force-speed.png")
    summary["force_coefficients"] = {"early": c_early, "late": c_late, "early_minus_kz": c_early_k,
                                     "late_minus_kz": c_late_k, "z_s": z_s, "k": k,
                                     "fit_h1": h1, "fit_h2": h2}
    def quotient(a, b):  # a / b, NaN when b is zero or either is not finite
        return a / b if b and math.isfinite(a) and math.isfinite(b) else math.nan

    def shown(x, spec):  # a number as text; "–" for NaN (the report never prints "nan")
        return format(x, spec) if math.isfinite(x) else "–"

    ratio = quotient(c_early_k, c_late_k)
    verdict("two v² coefficients ≈ 9.1 and ≈ 3.3 (no unit given; ratio 2.76)",
            f"{shown(c_early_k, '.2f')} and {shown(c_late_k, '.2f')} kg/m (ratio {shown(ratio, '.2f')}); "
            f"two-regime fit h1/h2 = {shown(quotient(h1, h2), '.2f')}",
            math.isfinite(ratio) and abs(ratio / 2.76 - 1) <= 0.25,
            "the ratio within 25 % (the values themselves are not comparable, below)", "physics")
    # Are the paper's values kg/m coefficients of Eq. (1) for its ball? Its depths under them.
    ball = used[0]
    mu_rho = grain_material(ball.get("scene", ""))
    depths = {}
    for v0 in (2.0, 5.0):
        depths[v0] = (poncelet_depth(ball["mass"], ball["g"], PAPER["h_early"], PAPER["h_late"], z_s,
                                     k, v0),
                      poncelet_depth(ball["mass"], ball["g"], h1, h2, z_s, k, v0),
                      uehara_depth(mu_rho[1], ball_density(ball),
                                   mu_rho[0], ball["diameter"], v0, ball["g"]))
    summary["paper_coefficients_check"] = {
        str(v0): {"depth_with_paper_h": d[0], "depth_with_our_fit": d[1], "uehara_at_H_v0": d[2]}
        for v0, d in depths.items()}
    lines += [
        f"![force-speed]({figure})\n",
        "The regimes are split at the two-regime fit's switch depth z_s = "
        f"{z_s * 1e3:.2f} mm; k = {k:.1f} N/m from the same fit"
        + (" (the floor-limited impacts at "
           + ", ".join(f"{i['v0']:g}" for i in d10 if i["at_floor"]) + " m/s left out)"
           if len(used) < len(d10) else "") + ".\n",
        "| coefficient of v² (kg/m) | early (z < z_s) | late (z ≥ z_s) | ratio |",
        "| --- | --- | --- | --- |",
        f"| least squares on ⟨F⟩ | {shown(c_early, '.3f')} | {shown(c_late, '.3f')} | "
        f"{shown(quotient(c_early, c_late), '.2f')} |",
        f"| least squares on ⟨F⟩ − k z | {shown(c_early_k, '.3f')} | {shown(c_late_k, '.3f')} | "
        f"{shown(ratio, '.2f')} |",
        f"| two-regime + linear fit (h1, h2) | {h1:.3f} | {h2:.3f} | {shown(quotient(h1, h2), '.2f')} |",
        f"| paper | ≈ 9.1 | ≈ 3.3 | 2.76 |",
        "",
        "Are the paper's 9.1 and 3.3 coefficients of Eq. (1) in kg/m for its ball? Its 40 mm glass "
        f"ball has m = {ball['mass'] * 1e3:.1f} g, so h = 9.1 kg/m would divide v by e every "
        f"m/h = {ball['mass'] / 9.1 * 1e3:.1f} mm (3.3 kg/m: every {ball['mass'] / 3.3 * 1e3:.1f} mm). "
        "Under Eq. (1) with those two coefficients, split at our z_s, and our k, the ball would stop "
        f"at {depths[2.0][0] * 1e3:.1f} mm from 2 m/s and {depths[5.0][0] * 1e3:.1f} mm from 5 m/s "
        f"(our fitted h1, h2: {depths[2.0][1] * 1e3:.1f} and {depths[5.0][1] * 1e3:.1f} mm), where "
        "the paper's depths follow Uehara's law, "
        f"{depths[2.0][2] * 1e3:.1f} and {depths[5.0][2] * 1e3:.1f} mm at those speeds. So read as kg/m for this ball they would stop it at "
        f"{depths[2.0][0] / depths[2.0][2]:.2f} and {depths[5.0][0] / depths[5.0][2]:.2f} of "
        "the depth the paper reports: the paper's values are in some other normalisation (it gives "
        "no unit), and what compares like for like is their ratio, the switch between them and "
        "the shape of ⟨F⟩(v), not the values. (Depths by a Runge–Kutta integration of "
        "d(v²)/dz = 2g − 2h(z)v²/m − 2kz/m in `paper_report.py`.)\n",
    ]


def poncelet_depth(m, g, h1, h2, z_s, k, v0, dz=1e-5):
    """The depth where Eq. (1) with a two-regime h (h1 above z_s, h2 below) and f = k z brings a
    ball from v0 to rest: RK4 on u = v² against z, du/dz = 2g - 2h(z)u/m - 2kz/m, the last step
    cut at the root of u."""
    def du(z, u):
        return 2 * g - 2 * (h1 if z < z_s else h2) * u / m - 2 * k * z / m
    z, u = 0.0, v0 * v0
    while u > 0 and z < 10.0:
        a = du(z, u)
        b = du(z + dz / 2, u + dz / 2 * a)
        c = du(z + dz / 2, u + dz / 2 * b)
        e = du(z + dz, u + dz * c)
        nxt = u + dz / 6 * (a + 2 * b + 2 * c + e)
        if nxt <= 0:
            return z + dz * u / (u - nxt)
        z, u = z + dz, nxt
    return z


def fig5_regimes(d10, fit10, out, summary, lines):
    lines.append("## Fig. 5: v(z) with the regime boundaries, and the force chains\n")
    five = [i for i in d10 if i["snapshots"]]
    if not five or fit10 is None:
        lines.append("*(needs the D = 10 d_g impact with snapshots and the fit)*\n")
        return
    i = five[0]
    h1, h2, z_s, k = fit10
    fig, ax = plt.subplots(figsize=(6, 3.4))
    ax.plot(i["z"] * 1e3, i["v"], "k-", lw=1)
    ax.axvline(z_s * 1e3, color="r", ls="--", label=f"z_s = {z_s * 1e3:.2f} mm (h1 → h2)")
    # Where the depth term overtakes the speed term, k z = h2 v²: the third regime.
    third = np.nonzero((k * i["z"] > h2 * i["v"] ** 2) & (i["z"] > z_s))[0]
    if len(third):
        z3 = i["z"][third[0]]
        ax.axvline(z3 * 1e3, color="b", ls="--", label=f"k z = h2 v² at {z3 * 1e3:.1f} mm")
        summary["third_regime_depth"] = float(z3)
    ax.set(xlabel="z (mm)", ylabel="v (m/s)", title=f"v0 = {i['v0']:g} m/s")
    ax.legend(fontsize=8)
    top = save(fig, out, "fig5-v-of-z.png")
    snaps = i["snapshots"]
    fig, axes = plt.subplots(1, len(snaps), figsize=(3.4 * len(snaps), 3.4), squeeze=False)
    for ax, s in zip(axes[0], snaps):
        fn = s["fn"]
        if len(fn) == 0:
            continue
        rel_f = fn / fn.max()
        order = np.argsort(rel_f)
        cmap = plt.get_cmap("inferno_r")
        for j in order:
            a, b = s["a"][j], s["b"][j]
            ax.plot([a[0], b[0]], [a[2], b[2]], "-", color=cmap(rel_f[j]), lw=0.3 + 2.0 * rel_f[j])
        ax.set_aspect("equal")
        ax.set_title(f"t = {s['time']:.3g} s", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([])
    chains = save(fig, out, "fig5-force-chains.png")
    lines += [f"![v of z]({top})\n", f"![force chains]({chains})\n",
              "Force chains: contacts in a slab through the impact axis, x–z plane, width and "
              "colour by the normal force over its maximum at that instant (the paper's Fig. 5 "
              "bottom, at its four times).\n"]


def model_table(fit_json, label, lines):
    if not os.path.exists(fit_json):
        return None
    with open(fit_json) as fh:
        data = json.load(fh)
    lines += [f"### {label}: every h × f form, joint fit; the forms the data support first, "
              "each group by BIC\n",
              "| h + f | parameters | BIC | rms z (mm) | depth fit / DEM (mm, first trace) | "
              "supported |",
              "| --- | --- | --- | --- | --- | --- |"]
    for c in data.get("candidates", []):
        params = ", ".join(f"{n.split('.')[-1]} = {num(p.get('value'), '.4g')} ± {num(p.get('sigma'), '.2g')}"
                           + ("" if p.get("identifiable", True) else " (n.i.)")
                           for n, p in c.get("parameters", {}).items())
        traces = c.get("per_trace") or [{}]
        t0 = traces[0]
        mm = lambda x: None if x is None else 1e3 * x  # noqa: E731
        stopped = t0.get("model_stopped", True)
        lines.append(f"| {c['h']} + {c['f']} | {params} | {num(c.get('bic'), '.1f')} | "
                     f"{num(mm(t0.get('rms_z')), '.3f')} | "
                     f"{num(mm(t0.get('model_depth')), '.2f') if stopped else 'no stop'} / "
                     f"{num(mm(t0.get('trace_depth')), '.2f')} | "
                     + ("yes" if c.get("supported", True)
                        else "no: " + "; ".join(c.get("unsupported_because", []))) + " |")
    lines.append("")
    return data


def read_holdout(out_dir, label):
    """Rows of fit/LABEL-holdout.csv (reproduce-paper: each form fitted without each speed, then
    predicting it), by form: {"h + f": [{"v0", "depth", "t_stop", "end"}, ...]}."""
    path = os.path.join(out_dir, "fit", f"{label}-holdout.csv")
    forms = {}
    if not os.path.exists(path):
        return forms
    with open(path) as fh:
        for r in csv.DictReader(fh):
            sigma = r.get("depth_sigma") or ""  # absent in tables written without it
            forms.setdefault(f"{r['h']} + {r['f']}", []).append(
                {"v0": float(r["v0"]), "depth": float(r["depth"]), "t_stop": float(r["t_stop"]),
                 "end": r["end"], "depth_sigma": float(sigma) if sigma else None})
    return forms


def holdout_scores(rows, dem):
    """Relative errors of one form's left-out predictions against the DEM (inf: did not stop).
    Stopping times only against impacts that halted (add_halt); one that never did has none."""
    dd, dt = [], []
    for r in rows:
        i = dem[r["v0"]]
        ok = r["end"] == "stopped"
        dd.append(abs(r["depth"] / i["depth"] - 1) if ok else math.inf)
        if i["t_halt"] is not None:
            dt.append(abs(r["t_stop"] / i["t_halt"] - 1) if ok else math.inf)
    return dd, dt or [math.nan]


def holdout_table(out_dir, group, label, summary, lines):
    """The predictive test: each simulated speed against each form fitted without it."""
    dem = {i["v0"]: i for i in group}
    forms = {k: [r for r in rows if r["v0"] in dem] for k, rows in read_holdout(out_dir, label).items()}
    forms = {k: rows for k, rows in forms.items() if rows}
    if not forms:
        return None
    bic = None
    try:
        with open(os.path.join(out_dir, "fit", f"{label}-model.json")) as fh:
            m = json.load(fh)["model"]
        bic = f"{m['h']['form']} + {m['f']['form']}"
    except (OSError, KeyError, ValueError):
        pass
    scores = {k: holdout_scores(rows, dem) for k, rows in forms.items()}
    order = sorted(scores, key=lambda k: (np.mean(scores[k][0]), np.mean(scores[k][1])))
    best = order[0]
    n = len(forms[best])
    lines += [f"Predictive test ({label}, leave-one-out over {n} speeds): each speed is left out in "
              "turn, each form is fitted to the other traces alone, and `predict_depth` predicts "
              "the speed left out (the lowest and highest speeds are extrapolations). Best "
              "out-of-sample form first.\n",
              "| h + f | mean \\|Δ depth\\| | max \\|Δ depth\\| | mean \\|Δ t_stop\\| | note |",
              "| --- | --- | --- | --- | --- |"]
    table = {}
    for k in order:
        dd, dt = scores[k]
        table[k] = {"mean_depth_error": float(np.mean(dd)), "max_depth_error": float(np.max(dd)),
                    "mean_t_stop_error": float(np.mean(dt))}
        missed = sum(not math.isfinite(x) for x in dd)
        if missed:
            cells = f"{missed} of {len(dd)} predictions do not stop (z_max or t_max) | – | –"
        else:
            mean_t = f"{np.mean(dt):.1%}" if math.isfinite(np.mean(dt)) else "– (none halted)"
            cells = f"{np.mean(dd):.1%} | {np.max(dd):.1%} | {mean_t}"
        lines.append(f"| {k} | {cells} | {'first-ranked in the joint fit' if k == bic else ''} |")
    with_sigma = any(r["depth_sigma"] for r in forms[best])
    lines += ["", f"The best out-of-sample form, {best}, speed by speed"
              + (" (σ: the fit's own uncertainty of the predicted depth, `predict_depth "
                 "--uncertainty`):" if with_sigma else ":") + "\n",
              "| v0 left out (m/s) | predicted depth (mm) | DEM (mm) | difference | predicted t_stop "
              "(ms) | DEM (ms) | difference |" + (" σ (mm) | difference / σ |" if with_sigma else ""),
              "| --- | --- | --- | --- | --- | --- | --- |" + (" --- | --- |" if with_sigma else "")]
    ratios = []
    for r in sorted(forms[best], key=lambda r: r["v0"]):
        i = dem[r["v0"]]
        if r["end"] != "stopped":
            lines.append(f"| {r['v0']:g} | does not stop ({r['end']}) | {i['depth'] * 1e3:.2f} | – | – "
                         f"| {stop_time(i) * 1e3:.1f} | – |" + (" – | – |" if with_sigma else ""))
            continue
        sigma_cells = ""
        if with_sigma:
            s_r = r["depth_sigma"]
            if s_r:
                ratios.append((r["depth"] - i["depth"]) / s_r)
                sigma_cells = f" {s_r * 1e3:.2f} | {ratios[-1]:+.1f} |"
            else:
                sigma_cells = " – | – |"
        halted = i["t_halt"] is not None
        dem_t = f"{i['t_halt'] * 1e3:.1f}" if halted else f"≥ {i['t_stop'] * 1e3:.1f} (t_max)"
        diff_t = f"{r['t_stop'] / i['t_halt'] - 1:+.1%}" if halted else "–"
        lines.append(f"| {r['v0']:g} | {r['depth'] * 1e3:.2f} | {i['depth'] * 1e3:.2f} | "
                     f"{r['depth'] / i['depth'] - 1:+.1%} | {r['t_stop'] * 1e3:.1f} | "
                     f"{dem_t} | {diff_t} |" + sigma_cells)
    lines.append("")
    if ratios:
        rms = math.sqrt(sum(x * x for x in ratios) / len(ratios))
        lines.append(f"Out of sample the DEM's depths lie {rms:.1f} σ (RMS) from the predictions: "
                     + ("about what the fit's σ promise (1 for honest σ)." if rms < 2 else
                        "far more than the fit's σ promise (1 for honest σ), so the spread here is "
                        "the form's own error and the single-impact scatter, which σ does not "
                        "cover.") + "\n")
        summary.setdefault("holdout_sigma_rms", {})[label] = rms
    # JSON has no infinity: a form whose prediction did not stop gets null.
    clean = lambda x: x if math.isfinite(x) else None
    summary.setdefault("holdout", {})[label] = {
        "best": best, "lowest_bic": bic,
        "forms": {k: {q: clean(x) for q, x in v.items()} for k, v in table.items()}}
    return forms[best]


TRANSFER_LAWS = ("katsuragi-durian", "uehara")  # reproduce-paper's predict part runs each


def transfer_table(out_dir, groups, summary, lines):
    """Each size's calibration carried to the other size by each scaling law (reproduce-paper:
    fit/SRC-to-DST-LAW.csv from predict_depth --to-diameter), against the DEM there."""
    for src, dst in (("D10", "D5"), ("D5", "D10")):
        dem = {i["v0"]: i for i in groups[dst]}
        rows = {}
        for law in TRANSFER_LAWS:
            path = os.path.join(out_dir, "fit", f"{src}-to-{dst}-{law}.csv")
            if os.path.exists(path):
                with open(path) as fh:
                    rows[law] = {float(r["v0"]): r for r in csv.DictReader(fh)}
        if not rows or not dem:
            continue
        laws = [law for law in TRANSFER_LAWS if law in rows]
        lines += [f"Transfer {src} → {dst}: the {src} calibration carried to the {dst} ball by each "
                  "scaling law (`predict_depth --to-diameter`, models/scaling_law.hpp), against "
                  f"the DEM's {dst} impacts (Δ: predicted / DEM − 1; t_stop against the halt).\n",
                  "| v0 (m/s) | DEM depth (mm) | " + " | ".join(f"Δ depth, {law}" for law in laws)
                  + " | DEM t_stop (ms) | " + " | ".join(f"Δ t_stop, {law}" for law in laws) + " |",
                  "| --- | --- |" + " --- |" * len(laws) + " --- |" + " --- |" * len(laws)]
        errors = {law: ([], []) for law in laws}
        for v0 in sorted(dem):
            i = dem[v0]
            dd, dt = [], []
            for law in laws:
                r = rows[law].get(v0)
                ok = r is not None and r["end"] == "stopped"
                d = float(r["depth"]) / i["depth"] - 1 if ok else None
                t = float(r["t_stop"]) / i["t_halt"] - 1 if ok and i["t_halt"] else None
                dd.append("–" if d is None else f"{d:+.0%}")
                dt.append("–" if t is None else f"{t:+.0%}")
                if d is not None:
                    errors[law][0].append(abs(d))
                if t is not None:
                    errors[law][1].append(abs(t))
            dem_t = f"{i['t_halt'] * 1e3:.1f}" if i["t_halt"] else "–"
            floor = " (floor)" if i.get("at_floor") else ""
            lines.append(f"| {v0:g}{floor} | {i['depth'] * 1e3:.1f} | " + " | ".join(dd)
                         + f" | {dem_t} | " + " | ".join(dt) + " |")
        means = []
        for law in laws:
            d, t = errors[law]
            entry = {"mean_depth_error": float(np.mean(d)) if d else None,
                     "max_depth_error": float(np.max(d)) if d else None,
                     "mean_t_stop_error": float(np.mean(t)) if t else None}
            summary.setdefault("transfer", {}).setdefault(f"{src}->{dst}", {})[law] = entry
            if d:
                means.append(f"{law} {np.mean(d):.0%} (largest {np.max(d):.0%})"
                             + (f", t_stop {np.mean(t):.0%}" if t else ""))
        lines += ["", "Mean |Δ depth| (floor-limited impacts included): " + "; ".join(means) + ".\n"]
    # Where a law goes wrong: the D10 calibration as the law carries it against the D5 fit.
    try:
        with open(os.path.join(out_dir, "fit", "D10-to-D5-katsuragi-durian.json")) as fh:
            carried = json.load(fh)["model"]
        with open(os.path.join(out_dir, "fit", "D5-model.json")) as fh:
            fitted = json.load(fh)["model"]
    except (OSError, KeyError, ValueError):
        return
    same = all(carried[k]["form"] == fitted[k]["form"] for k in ("h", "f"))
    if not same:
        return
    lines += ["The parameters: the D10 calibration as Katsuragi–Durian carries it to the D5 ball, "
              "against the D5 calibration (a ratio of 1 would be a law that holds):\n",
              "| parameter | D10 carried | D5 fitted | D5 / carried |", "| --- | --- | --- | --- |"]
    for k in ("h", "f"):
        for name, value in carried[k].items():
            if name != "form" and value:
                lines.append(f"| {k}.{name} | {value:.4g} | {fitted[k][name]:.4g} | "
                             f"{fitted[k][name] / value:.2f} |")
    lines.append("\nWhere the last column is far from 1, the law's scaling of that parameter with D does "
                 "not hold between these two balls (5 and 10 grain diameters), and the transfer "
                 "errors above follow from it: no law here transfers within the form's own error. "
                 "The fitted law (`--law fitted`, per-parameter exponents from calibrations at two "
                 "or more sizes) reproduces these two sizes by construction; it is judged on sizes "
                 "it did not see.\n")


def holdout_transfer_table(out_dir, holdout_dir, summary, lines):
    """The scaling laws on balls neither calibration saw: reproduce-paper's
    fit/holdout-NAME-SRC-LAW.csv (and -fitted.csv for a size alone) against the hold-out impacts
    in HOLDOUT_DIR/NAME.json (dem_run --profile fast)."""
    held = []
    for path in sorted(glob.glob(os.path.join(holdout_dir, "*.json"))):
        with open(path) as fh:
            held.append((os.path.splitext(os.path.basename(path))[0], json.load(fh)))
    if not held:
        return
    sources = [(f"{law} from {src}", f"{src}-{law}") for law in TRANSFER_LAWS
               for src in ("D10", "D5")] + [("fitted from D10 and D5", "fitted")]
    rows, failed, errors = [], [], {}
    for name, h in held:
        if "depth" not in h:
            failed.append(f"{name} ({h.get('what', '')}: {h.get('failed', 'no result')})")
            continue
        rho = ball_density(h)
        for label, key in sources:
            path = os.path.join(out_dir, "fit", f"holdout-{name}-{key}.csv")
            if not os.path.exists(path):
                continue
            with open(path) as fh:
                r = next(csv.DictReader(fh), None)
            if r is None or r["end"] != "stopped":
                continue
            dd = float(r["depth"]) / h["depth"] - 1
            dt = float(r["t_stop"]) / h["t_stop"] - 1
            sigma = [float(r[k]) / float(r["depth"]) for k in ("depth_sigma", "depth_form_sigma")
                     if r.get(k)]
            sigma = f" (σ {', '.join(f'{x:.1%}' for x in sigma)})" if sigma else ""
            errors.setdefault(label, []).append(abs(dd))
            rows.append(f"| {name} | {1e3 * h['diameter']:g} | {rho:.0f} | {h['v0']:g} | "
                        f"{1e3 * h['depth']:.2f} | {1e3 * h['t_stop']:.1f} | {label} | "
                        f"{1e3 * float(r['depth']):.2f} | {dd:+.1%}{sigma} | "
                        f"{1e3 * float(r['t_stop']):.1f} | {dt:+.1%} |")
            summary.setdefault("transfer_holdout", {}).setdefault(name, {})[label] = {
                "depth_error": dd, "t_stop_error": dt}
    if not rows and not failed:
        return
    lines += ["Transfer to balls neither calibration saw: DEM impacts of another size or density "
              f"({os.path.relpath(holdout_dir, ROOT)}, `dem_run --profile fast`, whose own depth "
              "bias is +0.8 % at D10 and 5 m/s) against each law carried from each calibration "
              "(`predict_depth --to-diameter/--to-density --law`; the fitted law, per-parameter "
              "size exponents from both calibrations, only for a change of size). "
              "Δ: predicted / DEM − 1; σ: the fit's, then the form's (relative).\n",
              "| hold-out | D (mm) | ρp (kg/m³) | v0 (m/s) | DEM depth (mm) | DEM t_stop (ms) | law "
              "| depth (mm) | Δ depth | t_stop (ms) | Δ t_stop |",
              "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"] + rows
    if errors:
        lines += ["", "Mean |Δ depth| over the hold-outs: " + "; ".join(
            f"{label} {np.mean(e):.1%} ({len(e)})" for label, e in errors.items()) + "."]
    if failed:
        lines += ["", "Not compared (the DEM impact did not finish): " + "; ".join(failed) + "."]
    lines.append("")


def compare_study(ref_dir, groups, summary, lines):
    """Each impact against the committed study's (DIR/traces/LABEL-vV.csv headers): the shortcut's
    error over the sweep."""
    rows, dd, dt = [], [], []
    for label, group in groups.items():
        for i in sorted(group, key=lambda i: i["v0"]):
            name = f"{i['v0']:g}".replace(".", "p")
            path = os.path.join(ref_dir, "traces", f"{label}-v{name}.csv")
            if not os.path.exists(path):
                continue
            meta, _ = read_commented_csv(path)
            d, t = float(meta["depth"]), float(meta["t_stop"])
            rows.append((label, i, d, t))
            dd.append(i["depth"] / d - 1)
            dt.append(i["t_stop"] / t - 1)
    if not rows:
        return
    lines += [f"## Against the committed study ({ref_dir})\n",
              "| D | v0 (m/s) | depth (mm) | study (mm) | Δ depth | t_stop (ms) | study (ms) | Δ t_stop |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for (label, i, d, t), a, b in zip(rows, dd, dt):
        lines.append(f"| {label} | {i['v0']:g} | {i['depth'] * 1e3:.2f} | {d * 1e3:.2f} | {a:+.2%} | "
                     f"{i['t_stop'] * 1e3:.1f} | {t * 1e3:.1f} | {b:+.1%} |")
    worst = max(range(len(dd)), key=lambda k: abs(dd[k]))
    summary["compare"] = {"impacts": len(dd), "mean_abs_depth": float(np.mean(np.abs(dd))),
                          "max_abs_depth": float(np.max(np.abs(dd))),
                          "mean_abs_t_stop": float(np.mean(np.abs(dt))),
                          "max_abs_t_stop": float(np.max(np.abs(dt)))}
    lines += ["", f"Over {len(dd)} impacts: mean |Δ depth| {np.mean(np.abs(dd)):.2%}, largest "
              f"{abs(dd[worst]):.2%} ({rows[worst][0]} at {rows[worst][1]['v0']:g} m/s); mean "
              f"|Δ t_stop| {np.mean(np.abs(dt)):.1%}, largest {np.max(np.abs(dt)):.1%}. One impact is "
              "one draw of a chaotic process: runs a part in a million apart differ by ~0.4 % in "
              "depth on the paper-D10 impact at 5 m/s and by ~2 % on s1 (docs/benchmarks.md).\n"]


def predictions(out_dir, group, label, summary, lines):
    path = os.path.join(out_dir, "fit", f"{label}-predicted.csv")
    if not os.path.exists(path) or not group:
        return
    with open(path) as fh:
        rows = list(csv.DictReader(fh))
    v = np.array([float(r["v0"]) for r in rows])
    d = np.array([float(r["depth"]) for r in rows])
    # predict_depth --uncertainty: the fit's covariance propagated (empty where it did not stop)
    sd = (np.array([float(r["depth_sigma"]) if r.get("depth_sigma") else math.nan for r in rows])
          if rows and "depth_sigma" in rows[0] else None)
    held_lines = []
    held = [r for r in (holdout_table(out_dir, group, label, summary, held_lines) or [])
            if r["end"] == "stopped"]
    fig, ax = plt.subplots(figsize=(5.5, 3.6))
    ax.plot(v, d * 1e3, "-", label="predict_depth (best model)")
    if sd is not None:
        ax.fill_between(v, (d - 2 * sd) * 1e3, (d + 2 * sd) * 1e3, alpha=0.25, lw=0,
                        label="± 2σ of the fit (its covariance)")
    ax.plot([i["v0"] for i in group], [i["depth"] * 1e3 for i in group], "o", mfc="none",
            label="dem_run")
    if held:
        ax.plot([r["v0"] for r in held], [r["depth"] * 1e3 for r in held], "x",
                label=f"{summary['holdout'][label]['best']}, fitted without that speed")
    ax.set(xlabel="$v_0$ (m/s)", ylabel="depth (mm)", title=label)
    ax.legend(fontsize=8)
    figure = save(fig, out_dir, f"predict-{label}.png")
    lines += [f"![prediction]({figure})\n",
              "| v0 (m/s) | model (mm) | DEM (mm) | difference |"
              + (" σ of the model (mm) | difference / σ |" if sd is not None else ""),
              "| --- | --- | --- | --- |" + (" --- | --- |" if sd is not None else "")]
    errs = []
    for i in group:
        m = float(np.interp(i["v0"], v, d))
        errs.append(abs(m / i["depth"] - 1))
        row = f"| {i['v0']:g} | {m * 1e3:.2f} | {i['depth'] * 1e3:.2f} | {m / i['depth'] - 1:+.1%} |"
        if sd is not None:
            s_i = float(np.interp(i["v0"], v, sd))
            row += (f" {s_i * 1e3:.2f} | {(m - i['depth']) / s_i:+.1f} |" if s_i > 0 else " — | — |")
        lines.append(row)
    summary.setdefault("prediction_error", {})[label] = float(max(errs))
    lines.append("\n(The model is interpolated on its 0.5–20 m/s grid; speeds between and beyond "
                 "the simulated ones are in the figure.)\n")
    if sd is not None:
        lines.append("σ is the fit's statistical uncertainty (`predict_depth --uncertainty`: the "
                     "parameter covariance, widened for the residuals' correlation, propagated "
                     "to the depth). It does not include the error of the form itself, so a "
                     "difference of many σ says the form misses the DEM there, not that the fit "
                     "is unlucky.\n")
    lines += held_lines


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--scale", default="paper")
    ap.add_argument("--reference", help="also write the small reference copy here")
    ap.add_argument("--blocks", type=int, default=400,
                    help="rows of each reference trace (block means; default 400)")
    ap.add_argument("--planned", action="append", default=[], metavar="LABEL=V,V,...",
                    help="the speeds (m/s) the study runs for LABEL (D10 or D5); the report names "
                         "those not run yet (reproduce-paper passes its lists)")
    ap.add_argument("--compare", metavar="DIR",
                    help="compare every impact's depth and t_stop with the committed study in DIR "
                         "(its traces' headers), e.g. a --fast run against data/reference/paper")
    ap.add_argument("--container", metavar="DIR",
                    help="the container test's summaries (scripts/container_experiment.py), e.g. "
                         "data/reference/container")
    ap.add_argument("--holdouts", metavar="DIR",
                    help="hold-out impacts of the scaling laws (NAME.json; reproduce-paper's "
                         "fit/holdout-NAME-*.csv predict them), e.g. "
                         "data/reference/transfer-holdout")
    ap.add_argument("--traces-only", action="store_true",
                    help="only write the block-mean traces of OUT's HDF5 impacts into --reference "
                         "(what reproduce-paper fits), then stop")
    a = ap.parse_args()
    out = a.out
    if a.traces_only:
        if not a.reference:
            ap.error("--traces-only needs --reference (where the traces go)")
        write_traces(a.reference, load_impacts(os.path.join(out, "D10")),
                     load_impacts(os.path.join(out, "D5")), a.blocks)
        return
    os.makedirs(os.path.join(out, "figures"), exist_ok=True)
    summary, lines = {"scale": a.scale}, []
    lines += [f"# Drag-force regimes in granular impact, reproduced ({a.scale} scale)\n",
              "Tiwari, Krishna Mohan & Sen, Phys. Rev. E 90, 062202 (2014), rerun with this "
              "toolkit by `scripts/reproduce-paper`"
              + (" on the small test scene (not the paper's bed: the pipeline, not the physics)"
                 if a.scale != "paper" else "") + ".\n"]
    d10 = load_impacts(os.path.join(out, "D10"), a.reference, "D10")
    d5 = load_impacts(os.path.join(out, "D5"), a.reference, "D5")
    # The scene the bed was prepared from, when neither the bed file nor a trace carries it:
    # the preset reproduce-paper prepares it with.
    preset = os.path.join(ROOT, "data", "scenes", "paper-D10.toml" if a.scale == "paper"
                          else "small.toml")
    hint = (d10 or d5 or [{"scene": ""}])[0].get("scene", "")
    if not hint and os.path.exists(preset):
        with open(preset) as fh:
            hint = fh.read()
    scene = fig1_bed(os.path.join(out, "bed", "bed.h5"), out, summary, lines, a.reference, hint)
    scene_text = scene or (d10 or d5 or [{"scene": ""}])[0]["scene"]
    rho_g, mu = grain_material(scene_text)
    d_g = grain_diameter(scene_text)
    mark_floor(d10 + d5, summary.get("bed", {}).get("height"), d_g)
    fig2_dynamics(d10, d5, out, summary, lines)
    fig3_scaling(d10, d5, rho_g, mu, out, summary, lines, a.container, a.holdouts)
    fit10 = two_regime_linear(os.path.join(out, "fit", "D10-model.json"))
    fig4_force(d10, fit10, out, summary, lines)
    fig5_regimes(d10, fit10, out, summary, lines)
    lines.append("## Model comparison and predictions\n")
    for label, group in (("D10", d10), ("D5", d5)):
        model_table(os.path.join(out, "fit", f"{label}-model.json"), label, lines)
        floored = [i for i in group if i["at_floor"]]
        left_out = os.path.join(out, "fit", f"{label}-floor-limited.csv")
        if os.path.exists(os.path.join(out, "fit", f"{label}-model.json")):
            speeds = []
            if os.path.exists(left_out):
                with open(left_out) as fh:
                    speeds = [row.split(",")[0] for row in fh if row.strip()]
            if speeds:
                lines.append(
                    f"The {label} fits and the predictive test leave out the floor-limited impacts "
                    f"({', '.join(v + ' m/s' for v in speeds)}, Fig. 3; "
                    "`scripts/floor_clearance.py`): no Poncelet form has a floor, and the floor's "
                    "resistance would enter the fitted h and f at depth. The table below still "
                    "compares the model with them.\n")
            elif floored:
                lines.append(
                    f"The {label} fits include the floor-limited impacts ("
                    + ", ".join(f"{i['v0']:g} m/s" for i in floored)
                    + ", Fig. 3): there the floor's resistance enters the fitted h and f at depth, "
                    "and no Poncelet form has a floor.\n")
        predictions(out, group, label, summary, lines)
    transfer_table(out, {"D10": d10, "D5": d5}, summary, lines)
    if a.holdouts:
        holdout_transfer_table(out, a.holdouts, summary, lines)
    if VERDICTS:
        table = ["## Where this run agrees with the paper and where it does not\n",
                 "| the paper | this run | criterion | verdict | a difference is |",
                 "| --- | --- | --- | --- | --- |"]
        table += [f"| {p} | {o} | {c} | {v} | {k} |" for p, o, c, v, k in VERDICTS]
        table.append("\n(A definition: the two numbers are not the same quantity; setup: the "
                     "simulations differ in something the paper does not give; physics: the same "
                     "quantity of the same setup.) Each speed is a single impact, and a single impact is one draw: "
                     "on s1, runs whose time steps differ by one part in a million scatter by 2 % in "
                     "depth and 4 % in t_stop (docs/benchmarks.md), so differences of that "
                     "size here are not resolved.\n")
        missing = missing_impacts(a.planned, {"D10": d10, "D5": d5})
        summary["missing_impacts"] = missing
        sizes = {"D10": "D = 10 d_g", "D5": "D = 5 d_g"}
        named = [f"{sizes[k]} at {', '.join(f'{v:g}' for v in vs)} m/s"
                 for k, vs in missing.items() if vs]
        if named:
            table.append("Not run yet (of the study's speeds): " + "; ".join(named)
                         + ". Every statement above is over the impacts that are.\n")
        lines[2:2] = table
    summary["verdicts"] = [{"paper": p, "ours": o, "criterion": c, "verdict": v, "kind": k}
                           for p, o, c, v, k in VERDICTS]
    if a.compare:
        compare_study(a.compare, {"D10": d10, "D5": d5}, summary, lines)
    sources = [os.path.join(out, "timings.csv")]
    if a.reference:  # earlier runs' parts first
        sources.insert(0, os.path.join(a.reference, "timings.csv"))
    rows = timing_rows(sources)
    if rows:
        lines += ["## How long each part took (wall time on this machine)\n",
                  "| part | item | seconds | finished |", "| --- | --- | --- | --- |"]
        lines += [f"| {r['part']} | {r['item']} | {r['seconds']} | {r['finished']} |" for r in rows]
        lines.append("")
        if not a.reference:  # one run: from its first part's start to its last part's end
            def at(r):
                return datetime.datetime.strptime(r["finished"], "%Y-%m-%dT%H:%M:%SZ").timestamp()
            start = min(at(r) - float(r["seconds"]) for r in rows)
            span = max(at(r) for r in rows) - start
            summary["wall_seconds"] = span
            lines.append(f"The whole run: {span / 60:.0f} min of wall time, from its first part's "
                         "start to its last part's end (impacts side by side overlap).\n")
    summary["impacts"] = [{"D": i["diameter"], "v0": i["v0"], "depth": i["depth"],
                           "t_stop": i["t_stop"], "ended": i["ended"], "t_halt": i["t_halt"],
                           "floor_clearance": i["clearance"], "at_floor": i["at_floor"],
                           "wall_seconds": i["wall"]}
                          for i in d10 + d5]
    with open(os.path.join(out, "summary.json"), "w") as fh:
        json.dump(summary, fh, indent=1)
    with open(os.path.join(out, "report.md"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    print(f"paper_report: {os.path.join(out, 'report.md')} ({len(d10)} + {len(d5)} impacts)")
    if a.reference:
        write_reference(a.reference, out, d10, d5, a.blocks)


def missing_impacts(planned, groups):
    """{label: planned speeds with no impact}, from --planned LABEL=V,V,... (repeatable)."""
    out = {}
    for item in planned:
        label, _, speeds = item.partition("=")
        if label not in groups or not speeds:
            raise ValueError(f"--planned {item!r}: expected D10=V,V,... or D5=V,V,...")
        have = {i["v0"] for i in groups[label]}
        out[label] = [float(v) for v in speeds.split(",") if float(v) not in have]
    return out


def timing_rows(paths):
    """The rows of the timings files, in order, each once."""
    rows = []
    for path in paths:
        if os.path.exists(path):
            with open(path) as fh:
                rows += [r for r in csv.DictReader(fh) if r not in rows]
    return rows


def merge_timings(ref_path, out_path):
    """The committed timings keep the rows of earlier runs; this run's are appended."""
    rows = timing_rows([ref_path, out_path])
    with open(ref_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["part", "item", "seconds", "finished"],
                           lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def write_reference(ref, out, d10, d5, blocks):
    """summary.json, report.md, figures and block-mean traces: a few hundred kB per impact at most."""
    import shutil

    os.makedirs(os.path.join(ref, "figures"), exist_ok=True)
    os.makedirs(os.path.join(ref, "traces"), exist_ok=True)
    for name in ("summary.json", "report.md"):
        if os.path.exists(os.path.join(out, name)):
            shutil.copy(os.path.join(out, name), os.path.join(ref, name))
    merge_timings(os.path.join(ref, "timings.csv"), os.path.join(out, "timings.csv"))
    for path in glob.glob(os.path.join(out, "figures", "*.png")):
        shutil.copy(path, os.path.join(ref, "figures"))
    write_traces(ref, d10, d5, blocks)
    print(f"paper_report: reference copy in {ref}")


def write_if_changed(path, text):
    """Writes text unless the file already holds it, so that an unchanged trace keeps its time
    stamp (reproduce-paper refits only when a trace is newer than the model)."""
    if os.path.exists(path):
        with open(path) as fh:
            if fh.read() == text:
                return
    with open(path, "w") as fh:
        fh.write(text)


def write_traces(ref, d10, d5, blocks):
    """The block-mean trace (and force chains) of every impact read from HDF5 into ref/traces:
    what the fits of reproduce-paper read for every speed, whichever machine ran it."""
    os.makedirs(os.path.join(ref, "traces"), exist_ok=True)
    for label, group in (("D10", d10), ("D5", d5)):
        for i in group:
            if i.get("from_reference"):
                continue  # already there, from an earlier run
            # Means over `blocks` consecutive blocks of samples, each row with its duration, so that
            # the impulse Σ F duration is the trace's own ∫ F dt (the tests check it against
            # m (v0 - v) + m g t, Newton's law for the projectile).
            n = len(i["t"])
            edges = np.unique(np.linspace(0, n, min(blocks, n) + 1).round().astype(int))
            dt = float(i["t"][1] - i["t"][0]) if n > 1 else 0.0
            v0 = f"{i['v0']:g}".replace(".", "p")
            text = (f"# mass={i['mass']!r}\n# v0={i['v0']!r}\n# g={i['g']!r}\n"
                    f"# diameter={i['diameter']!r}\n# depth={i['depth']!r}\n"
                    f"# t_stop={i['t_stop']!r}\n# stop_ratio={i['stop_ratio']!r}\n"
                    + (f"# t_halt={i['t_halt']!r}\n# depth_halt={i['depth_halt']!r}\n"
                       if lifted(i) else "") +
                    f"# sample_interval={dt!r}\n"
                    f"# ended={i['ended']}\n# wall_seconds={i['wall']!r}\n"
                    f"# source={os.path.basename(i['path'])}, block means of {n} samples\n"
                    "t,z,v,F,F_avg,duration\n")
            rows = []
            for a, b in zip(edges[:-1], edges[1:]):
                cells = [float(np.mean(i[key][a:b])) for key in ("t", "z", "v", "F", "F_avg")]
                cells.append((b - a) * dt)
                rows.append(",".join(repr(c) for c in cells) + "\n")
            write_if_changed(os.path.join(ref, "traces", f"{label}-v{v0}.csv"), text + "".join(rows))
            if i["snapshots"]:  # the force chains (contacts in the slab, x-z plane), 6 digits
                chain_lines = [f"# force chains of {os.path.basename(i['path'])}: the "
                               f"{CHAINS_KEPT} strongest contacts in the slab through the impact "
                               "axis at each snapshot time (x, z of the two centres, m; normal "
                               "force, N)\n",
                               "time,ax,az,bx,bz,normal_force\n"]
                for snap in i["snapshots"]:
                    keep = np.sort(np.argsort(-snap["fn"], kind="stable")[:CHAINS_KEPT])
                    for a, b, fn in zip(snap["a"][keep], snap["b"][keep], snap["fn"][keep]):
                        cells = [snap["time"], a[0], a[2], b[0], b[2], fn]
                        chain_lines.append(",".join(f"{c:.6g}" for c in cells) + "\n")
                write_if_changed(os.path.join(ref, "traces", f"{label}-v{v0}{CHAINS_SUFFIX}"),
                                 "".join(chain_lines))


if __name__ == "__main__":
    try:
        main()
    except (OSError, KeyError, ValueError, TypeError, IndexError) as e:
        print(f"paper_report: error: {type(e).__name__}: {e} (is {sys.argv[1:]} a complete "
              "reproduce-paper folder?)", file=sys.stderr)
        sys.exit(2)
