#!/usr/bin/python3
"""dem_run's run time against its error on the paper's impacts: the work-precision diagram.

    dem_work_precision.py run --bed BED [--impacts LIST] [--settings LIST] [--runs N] [--parallel N]
    dem_work_precision.py report [--figure FILE] [--table FILE]

A setting is a set of scene overrides that cheapen an impact (softer grains in the impact, fewer
steps per Hertz contact, the adaptive step, a shorter tail after the halt); SETTINGS below lists
them. One impact is one draw of a chaotic process (a 1e-6 change of the step moves the depth by
~0.4 %), so each setting is run N times at v0 x (1 + k 1e-6), k = 0..N-1, and its error is the
mean and spread over those draws, shown beside the spread of the reference's own draws.

`run` keeps one small JSON summary per impact and setting and draw in data/reference/work-precision
(depth, t_stop, steps, wall and CPU seconds of the one-thread dem_run process, z(t) every 0.1 ms),
skips a draw whose summary exists, and runs the rest, --parallel processes of one thread each
(independent impacts scale better than threads inside one); an impact cut short continues from its
checkpoint when run again. `report` reads the summaries and writes the table (Markdown) and the
figure: error against CPU time, one point per setting, error bars the spread over its draws.
Uses Debian's python3-h5py, python3-numpy, python3-matplotlib.
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import threading
import time

import h5py
import numpy as np

from paper_report import attr, read_commented_csv

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "data", "reference", "work-precision")
GRID = 1e-4  # s: z(t) kept every 0.1 ms

# The impacts of the diagram: (scene, v0).
IMPACTS = {"D10-v5": ("paper-D10", 5.0), "D10-v1": ("paper-D10", 1.0), "D5-v10": ("paper-D5", 10.0),
           "D10-v10": ("paper-D10", 10.0)}


def setting(softening=1.0, steps_per_contact=None, adaptive=False, after_halt=None):
    sets = []
    if softening != 1.0:
        sets.append(f"run.softening={softening!r}")
    if steps_per_contact is not None:
        sets.append(f"run.steps_per_contact={steps_per_contact}")
    if adaptive:
        sets.append('run.dt="adaptive"')
    if after_halt is not None:
        sets.append(f"run.after_halt={after_halt!r}")
    return sets


# name: (scene overrides, description). "careful" is the reference: real E, half the automatic
# step, the scene's tail (run.after_halt = 5 ms). The shortcuts end 2 ms after a halt (an impact
# that halts ends "halted" with t_stop at the halt, so the tail changes the cost, not t_stop).
SETTINGS = {
    "careful": (setting(steps_per_contact=100), "real E, 100 steps per contact (dt / 2)"),
    "study": (setting(), "real E, 50 steps per contact, 5 ms after a halt (the committed study's run)"),
    "real-s50": (setting(after_halt=2e-3), "real E, 50 steps per contact (the default step)"),
    "real-s20": (setting(1, 20, after_halt=2e-3), "real E, 20 steps per contact"),
    "real-adaptive": (setting(adaptive=True, after_halt=2e-3), "real E, the adaptive step"),
    "E3-s20": (setting(3, 20, after_halt=2e-3), "E / 3, 20 steps per contact"),
    "E10-s20": (setting(10, 20, after_halt=2e-3), "E / 10, 20 steps per contact"),
    "E10-s10": (setting(10, 10, after_halt=2e-3), "E / 10, 10 steps per contact"),
    "E30-s20": (setting(30, 20, after_halt=2e-3), "E / 30, 20 steps per contact"),
    "E30-s10": (setting(30, 10, after_halt=2e-3), "E / 30, 10 steps per contact"),
    "E10-s20-tail5": (setting(10, 20), "E / 10, 20 steps per contact, 5 ms after a halt"),
    "fast": ([], "dem_run --profile fast (E / 30, less at the fastest impacts; 10 steps per contact)"),
}
PROFILES = {"fast": "fast"}  # settings that are a named dem_run profile (dem_run --profile)
REFERENCES = ("careful", "study")  # the first an impact has: the careful run, else the study's


def summary_path(impact, name, k):
    return os.path.join(DATA, impact, f"{name}-k{k}.json")


def summarise(h5_path, impact, name, k, cpu_seconds):
    with h5py.File(h5_path, "r") as f:
        t, z = f["trace/t"][:], f["trace/z"][:]
        grid = np.arange(0.0, t[-1], GRID)
        s = {key: attr(f, key) for key in ("v0", "depth", "t_stop", "ended", "dt", "dt_mode",
                                             "steps", "wall_seconds", "particles", "code_version",
                                             "profile", "softening")}
    s.update(impact=impact, setting=name, k=k, overrides=SETTINGS[name][0], cpu_seconds=cpu_seconds,
             z_grid=GRID, z=[round(float(x), 9) for x in np.interp(grid, t, z)])
    return s


def write_summary(s):
    path = summary_path(s["impact"], s["setting"], s["k"])
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w") as f:
        json.dump(s, f, separators=(",", ":"))
    os.replace(path + ".tmp", path)


def import_trace(args):
    """A run made before (a block-mean CSV with '# key=value' lines, as data/reference/paper
    keeps them) as draw k of a setting; its CPU time is not known (only its wall time)."""
    meta, columns = read_commented_csv(args.csv)
    rows = list(zip(columns["t"], columns["z"]))
    t, z = np.array([(0.0, 0.0)] + rows, dtype=float).T  # z = 0 at first contact
    grid = np.arange(0.0, t[-1], GRID)
    write_summary({"impact": args.impact, "setting": args.setting, "k": args.k,
                   "overrides": SETTINGS[args.setting][0], "v0": float(meta["v0"]),
                   "depth": float(meta["depth"]), "t_stop": float(meta["t_stop"]),
                   "ended": meta.get("ended"), "wall_seconds": None,  # threads and load not known
                   "recorded_wall_seconds": float(meta["wall_seconds"]),
                   "cpu_seconds": None, "source": os.path.relpath(args.csv, ROOT),
                   "z_grid": GRID, "z": [round(float(x), 9) for x in np.interp(grid, t, z)]})


def record_failure(impact, name, k, log_path):
    """A draw the engine stopped (exit 3): its message, kept as the setting's result."""
    with open(log_path) as f:
        lines = [line.strip() for line in f if "numerical failure" in line]
    write_summary({"impact": impact, "setting": name, "k": k, "overrides": SETTINGS[name][0],
                   "failed": lines[-1] if lines else "dem_run exit 3"})


def run_timed(cmd, log_path):
    """Runs cmd with stdout and stderr appended to log_path; returns its exit status and the CPU
    seconds it used (user + system)."""
    with open(log_path, "a") as err:
        p = subprocess.Popen(cmd, stdout=err, stderr=err)
        _, status, usage = os.wait4(p.pid, 0)
    return os.waitstatus_to_exitcode(status), usage.ru_utime + usage.ru_stime


def run_queue(jobs, parallel, work):
    """Runs work(job, log) for every job, `parallel` at a time (one thread each: independent
    impacts scale better than threads inside one); log prints a timestamped line."""
    todo, lock = list(jobs), threading.Lock()

    def log(msg):
        with lock:
            print(f"{time.strftime('%H:%M:%S')} {msg}", flush=True)

    log(f"{len(todo)} impacts to run, {parallel} at a time, one thread each")

    def worker():
        while True:
            with lock:
                if not todo:
                    return
                job = todo.pop(0)
            work(job, log)

    threads = [threading.Thread(target=worker) for _ in range(max(1, parallel))]
    for t in threads:
        t.start()
    for t in threads:
        t.join()


def run_one(bed, impact, name, k, work, log):
    scene, v0 = IMPACTS[impact]
    out = os.path.join(work, impact, f"{name}-k{k}")
    os.makedirs(out, exist_ok=True)
    speed = v0 * (1.0 + 1e-6 * k)
    cmd = [os.path.join(ROOT, "build", "bin", "dem_run"), scene, "--bed", bed, "-o", out, "-j", "1",
           "--speeds", repr(speed), "--resume", "--checkpoint-every", "300", "--log-every", "60"]
    if name in PROFILES:
        cmd += ["--profile", PROFILES[name]]
    for s in SETTINGS[name][0]:
        cmd += ["--set", s]
    status, cpu = run_timed(cmd, os.path.join(out, "dem_run.log"))
    if status != 0:
        log(f"{impact} {name} k={k}: dem_run exit {status} (see {out}/dem_run.log)")
        if status == 3:  # the engine refused the setting (a numerical failure): a result too
            record_failure(impact, name, k, os.path.join(out, "dem_run.log"))
        return
    files = glob.glob(os.path.join(out, "impact-v*.h5"))
    s = summarise(files[0], impact, name, k, cpu)
    write_summary(s)
    log(f"{impact} {name} k={k}: depth {1e3 * s['depth']:.3f} mm, t_stop {1e3 * s['t_stop']:.2f} ms,"
        f" {s['cpu_seconds'] / 60:.1f} CPU min")


def run(args):
    todo = [(i, n, k) for i in args.impacts for n in args.settings for k in range(args.runs)
            if not os.path.exists(summary_path(i, n, k))]
    run_queue(todo, args.parallel, lambda job, log: run_one(args.bed, *job, args.work, log))


def load():
    runs = {}
    for path in sorted(glob.glob(os.path.join(DATA, "*", "*.json"))):
        with open(path) as f:
            s = json.load(f)
        runs.setdefault(s["impact"], {}).setdefault(s["setting"], []).append(s)
    return runs


def z_error(s, z_ref, depth_ref):
    n = min(len(s["z"]), len(z_ref))
    return float(np.max(np.abs(np.asarray(s["z"][:n]) - z_ref[:n]))) / depth_ref


def ensemble(draws, ref, z_ref):
    """Relative errors (mean, spread) of depth, t_stop, max |z(t) - z_ref(t)| against the
    reference's means; the spread is the sample standard deviation (0 for a single draw)."""
    d_ref = np.mean([r["depth"] for r in ref])
    t_ref = np.mean([r["t_stop"] for r in ref])

    def ms(x):
        x = np.asarray(x)
        return float(x.mean()), float(x.std(ddof=1)) if len(x) > 1 else 0.0

    def known(key):  # a run imported from before has no CPU time or step count on record
        x = [s.get(key) for s in draws]
        return ms(x) if None not in x and all(v > 0 for v in x) else None

    return {"n": len(draws),
            "depth": ms([s["depth"] / d_ref - 1.0 for s in draws]),
            "t_stop": ms([s["t_stop"] / t_ref - 1.0 for s in draws]),
            "z": ms([z_error(s, z_ref, d_ref) for s in draws]),
            "cpu": known("cpu_seconds"), "wall": known("wall_seconds"), "steps": known("steps")}


def report(args):
    runs = load()
    lines = []
    points = {}
    for impact in IMPACTS:
        reference = next((r for r in REFERENCES if r in runs.get(impact, {})), None)
        if reference is None:
            lines.append(f"\n{impact}: no reference draws yet.\n")
            continue
        ref = runs[impact][reference]
        n = min(len(r["z"]) for r in ref)
        z_ref = np.mean([r["z"][:n] for r in ref], axis=0)
        scene, v0 = IMPACTS[impact]
        lines += [f"\n### {scene} at {v0:g} m/s\n",
                  f"Reference: {SETTINGS[reference][1]}, {len(ref)} draw(s), depth "
                  f"{1e3 * np.mean([r['depth'] for r in ref]):.3f} mm, t_stop "
                  f"{1e3 * np.mean([r['t_stop'] for r in ref]):.2f} ms.\n",
                  "| setting | draws | CPU min per impact | wall min | steps | depth error, mean ± "
                  "spread (%) | t_stop error (%) | max z(t) error (% of depth) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for name in SETTINGS:
            if name not in runs[impact]:
                continue
            failed = [s for s in runs[impact][name] if "failed" in s]
            if failed:
                lines.append(f"| {SETTINGS[name][1]} | {len(failed)} | stopped by the engine in "
                             f"{len(failed)} of {len(runs[impact][name])} runs: "
                             f"{failed[0]['failed'].replace('|', '/')} | | | | | |")
                continue
            e = ensemble(runs[impact][name], ref, z_ref)
            points.setdefault(impact, []).append((name, e))
            def pm(x, spec):  # mean ± spread in %, the mean alone for one draw
                return (format(100 * x[0], spec) + (f" ± {100 * x[1]:.2f}" if e["n"] > 1 else ""))

            def cell(x, scale, spec):
                return "–" if x is None else format(x[0] * scale, spec)

            lines.append(f"| {SETTINGS[name][1]} | {e['n']} | {cell(e['cpu'], 1 / 60, '.1f')} | "
                         f"{cell(e['wall'], 1 / 60, '.1f')} | {cell(e['steps'], 1, '.0f')} | "
                         f"{pm(e['depth'], '+.2f')} | {pm(e['t_stop'], '+.2f')} | "
                         f"{pm(e['z'], '.2f')} |")
    text = "\n".join(lines).lstrip("\n") + "\n"
    if args.table:
        with open(args.table, "w") as f:
            f.write(text)
    print(text, end="")
    if args.figure and points:
        figure(points, args.figure)


def figure(points, path):
    """Per impact, the mean error of depth and of t_stop against CPU minutes, one point per
    setting measured here (error bars: the spread over its draws), the fast profile's bounds
    shaded (1 % in depth, 3 % in t_stop)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    points = {k: [(n, e) for n, e in v if e["cpu"]] for k, v in points.items()}
    points = {k: v for k, v in points.items() if v}
    if not points:
        return
    fig, axes = plt.subplots(len(points), 2, figsize=(11, 3.8 * len(points)), squeeze=False)
    for row, (impact, pts) in zip(axes, points.items()):
        for ax, key, target in ((row[0], "depth", 1.0), (row[1], "t_stop", 3.0)):
            for name, e in pts:
                mean, spread = e[key]
                ax.errorbar(e["cpu"][0] / 60, 100 * mean, yerr=100 * spread,
                            xerr=e["cpu"][1] / 60, fmt="o", capsize=3,
                            color=f"C{list(SETTINGS).index(name) % 10}",
                            label=f"{name} ({e['n']} run{'s' if e['n'] > 1 else ''})")
            ax.axhspan(-target, target, color="grey", alpha=0.15, lw=0)
            ax.axhline(0.0, color="black", lw=0.8)
            ax.set_xscale("log")
            ax.set_xlabel("CPU minutes per impact (one thread)")
            ax.set_ylabel(f"{key} error, mean ± spread (%)")
            ax.set_title(f"{impact}: {key} against the reference")
            ax.grid(True, which="both", alpha=0.3)
        row[1].legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    fig.tight_layout()
    fig.savefig(path)


def add_names(parser, flag, names, what):
    """A comma-separated option of names, each one of `names` (argparse refuses any other with
    exit status 2); default all of them."""
    def parse(text):
        given = text.split(",")
        for g in given:
            if g not in names:
                raise argparse.ArgumentTypeError(f"unknown {what} {g!r}; expected one of "
                                                 f"{', '.join(names)}")
        return given
    parser.add_argument(flag, type=parse, default=list(names),
                        help=f"comma-separated, of {','.join(names)} (default all)")


def fail(message):
    """Bad input: one line on stderr, exit status 2."""
    print(message, file=sys.stderr)
    sys.exit(2)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the draws that have no summary yet")
    r.add_argument("--bed", required=True, help="the paper bed (results/paper/bed/bed.h5)")
    add_names(r, "--impacts", IMPACTS, "impact")
    add_names(r, "--settings", SETTINGS, "setting")
    r.add_argument("--runs", type=int, default=3, help="draws per setting (default 3)")
    r.add_argument("--parallel", type=int, default=os.cpu_count(), help="processes at once")
    r.add_argument("--work", default=os.path.join(ROOT, "results", "work-precision"),
                   help="where the HDF5 outputs and checkpoints go")
    i = sub.add_parser("import", help="a run made before, from its block-mean CSV")
    i.add_argument("csv")
    i.add_argument("--impact", required=True, choices=list(IMPACTS))
    i.add_argument("--setting", required=True, choices=list(SETTINGS))
    i.add_argument("--k", type=int, default=0, help="its draw (0: v0 unperturbed)")
    q = sub.add_parser("report", help="the table and the figure from the summaries")
    q.add_argument("--table", help="also write the Markdown table here")
    q.add_argument("--figure", help="write the figure here (.svg or .png)")
    args = p.parse_args()
    if args.command == "run":
        run(args)
    elif args.command == "import":
        import_trace(args)
    else:
        report(args)


if __name__ == "__main__":
    main()
