#!/usr/bin/python3
"""Does the container set the D10 ball's depth? The same impacts (dem_run --profile fast) on beds
that differ only in the container: the paper's bed (84 mm deep in a 30 cm box, 7.5 D10 ball
diameters), one prepared the same way with twice the grains (twice as deep: the floor twice as
far below the ball), and one in a 20 cm box (5 ball diameters) with the grains that keep the
paper's depth (the walls nearer: if they matter, they matter more there). The D5 ball on the
same beds gives the size exponent like for like.

    container_experiment.py run --bed results/paper/bed/bed.h5 [--balls D10,D5] [--beds deep,narrow]
                                [--speeds 1,2,3]
    container_experiment.py report [--table FILE]

`run` prepares each bed it needs (dem_run --prepare-only, all cores, in WORK/BED-bed/) unless
present, then runs every impact (one thread each, one per core, resumable from checkpoints, in
WORK/BALL/BED/) and keeps one JSON summary per ball, bed and speed in data/reference/container/
(depth from first contact and below the bed's mean surface, t_stop, the bed's height, the ball's
clearance above the floor, CPU seconds), beside one
per bed (grains, height, packing fraction). `report` writes the table the paper report carries
(paper_report.container_table). Uses Debian's python3-h5py.
"""
import argparse
import json
import os
import sys

import h5py

from dem_work_precision import add_names, fail, run_queue, run_timed
from paper_report import ROOT, attr, container_table, grain_material

DATA = os.path.join(ROOT, "data", "reference", "container")
BALLS = {"D10": "paper-D10", "D5": "paper-D5"}  # ball: its scene (the same bed, another ball)
# name: (the scene overrides that make its bed, what it is). "paper" is the bed given with --bed.
BEDS = {
    "paper": ([], "the paper's bed: 124 000 grains, 30 cm box"),
    "deep": (["bed.grains=248000"], "twice the grains in the same box: twice as deep"),
    "narrow": (["container.size=[0.2,0.2]", "bed.grains=55111"],
               "a 20 cm box with the grains that keep the paper's depth (124 000 x (2/3)^2)"),
}


def dem_run():
    return os.path.join(ROOT, "build", "bin", "dem_run")


def sets(bed):
    out = []
    for s in BEDS[bed][0]:
        out += ["--set", s]
    return out


def bed_path(args, bed):
    return args.bed if bed == "paper" else os.path.join(args.work, f"{bed}-bed", "bed.h5")


def write_json(path, value):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path + ".tmp", "w") as f:
        json.dump(value, f, indent=1)
    os.replace(path + ".tmp", path)


def prepare(args, bed):
    path = bed_path(args, bed)
    if not os.path.exists(path):
        print(f"container_experiment.py: preparing the {bed} bed ({BEDS[bed][1]}) in "
              f"{os.path.dirname(path)}", flush=True)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        status, cpu = run_timed([dem_run(), BALLS["D10"], *sets(bed), "--prepare-only", "-o",
                                 os.path.dirname(path)], os.path.dirname(path) + ".log")
        if status != 0:
            print(f"container_experiment.py: preparing the {bed} bed failed (exit {status}); "
                  f"see {os.path.dirname(path)}.log", file=sys.stderr)
            sys.exit(3)
    with h5py.File(path, "r") as f:
        stats = {k: attr(f, k) for k in ("grains", "height", "packing_fraction",
                                         "packing_fraction_error", "coordination_mean", "box_x",
                                         "box_y", "settle_time", "code_version")}
    stats.update(bed=bed, what=BEDS[bed][1], overrides=BEDS[bed][0])
    write_json(os.path.join(DATA, f"{bed}-bed.json"), stats)


def summary_path(ball, bed, v0):
    return os.path.join(DATA, f"{ball}-{bed}-v{v0:g}.json")


def run_one(args, ball, bed, v0, log):
    out = os.path.join(args.work, ball, bed)
    os.makedirs(out, exist_ok=True)
    cmd = [dem_run(), BALLS[ball], *sets(bed), "--bed", bed_path(args, bed), "-o", out, "-j", "1",
           "--profile", "fast", "--speeds", f"{v0:g}", "--resume", "--checkpoint-every", "300",
           "--log-every", "120"]
    status, cpu = run_timed(cmd, os.path.join(out, f"dem_run-v{v0:g}.log"))
    if status != 0:
        log(f"{ball} on the {bed} bed, {v0:g} m/s: dem_run exit {status} (see {out}/dem_run-v{v0:g}.log)")
        if status == 3:  # a numerical failure is a result too
            with open(os.path.join(out, f"dem_run-v{v0:g}.log")) as f:
                failed = [line.strip() for line in f if "numerical failure" in line]
            write_json(summary_path(ball, bed, v0),
                       {"ball": ball, "bed": bed, "v0": v0, "failed": failed[-1:]})
        return
    with h5py.File(os.path.join(out, f"impact-v{v0:g}.h5"), "r") as f:
        s = {k: attr(f, k) for k in ("v0", "depth", "t_stop", "t_halt", "ended", "diameter",
                                     "mass", "g", "bed_height", "packing_fraction", "steps", "profile",
                                     "softening", "code_version", "contact_above_surface")}
    # The ball starts on the highest grain under it, which on a heaped surface stands well above
    # the bed's mean surface: depths are compared below that surface.
    offset = s.pop("contact_above_surface")
    s.update(ball=ball, bed=bed, clearance=s["bed_height"] - s["depth"] + offset,
             surface_offset=offset, depth_below_surface=s["depth"] - offset, cpu_seconds=cpu,
             command=" ".join(os.path.relpath(c, ROOT) if c.startswith(ROOT) else c
                              for c in cmd[:-5]))
    write_json(summary_path(ball, bed, v0), s)
    log(f"{ball} on the {bed} bed, {v0:g} m/s: depth {1e3 * s['depth']:.2f} mm, clearance "
        f"{1e3 * s['clearance']:.1f} mm, {cpu / 60:.1f} CPU min")


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="prepare the beds and run the impacts that have no summary")
    r.add_argument("--bed", required=True, help="the paper bed (results/paper/bed/bed.h5)")
    add_names(r, "--beds", BEDS, "bed")
    add_names(r, "--balls", BALLS, "ball")
    r.add_argument("--speeds", type=lambda s: [float(x) for x in s.split(",")],
                   default=[1.0, 2.0, 3.0], help="m/s, comma-separated (default 1,2,3)")
    r.add_argument("--parallel", type=int, default=os.cpu_count(), help="impacts at once")
    r.add_argument("--work", default=os.path.join(ROOT, "results", "container"),
                   help="where the beds, the HDF5 outputs and checkpoints go")
    q = sub.add_parser("report", help="the table from the summaries")
    q.add_argument("--table", help="also write the Markdown here")
    args = p.parse_args()
    if args.command == "run":
        if not os.path.exists(args.bed):
            fail(f"container_experiment.py: --bed {args.bed}: no such file (scripts/"
                     "reproduce-paper --parts bed prepares it)")
        for bed in args.beds:
            prepare(args, bed)
        todo = [(ball, bed, v0) for ball in args.balls for bed in args.beds for v0 in args.speeds
                if not os.path.exists(summary_path(ball, bed, v0))]
        run_queue(todo, args.parallel, lambda job, log: run_one(args, *job, log))
    else:
        with open(os.path.join(ROOT, "data", "scenes", f"{BALLS['D10']}.toml")) as f:
            rho_g, mu = grain_material(f.read())
        summary, lines = {}, []
        if container_table(DATA, rho_g, mu, summary, lines) is None:
            fail(f"container_experiment.py: no impacts on the paper's bed in {DATA} yet (run first)")
        text = "\n".join(lines) + "\n"
        print(text)
        if args.table:
            with open(args.table, "w") as f:
                f.write(text)


if __name__ == "__main__":
    main()
