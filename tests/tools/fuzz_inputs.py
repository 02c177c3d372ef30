#!/usr/bin/env python3
"""Malformed inputs for every reader of the three tools, generated from a seed.

Each case mutates one valid input (a model file, a CSV or HDF5 trace, a scene, a text or HDF5
bed, a checkpoint) or the command line, runs the tool on it, and asserts what the tools promise
for bad input (docs/stress-tests.md, "Bad input"):
  - the exit status is 0 or 2: never a signal, a timeout or 3 (a numerical failure);
  - with 2, every line on stderr starts with the tool's name, is printable, and the error names
    the file or the option that was changed;
  - with 0, stdout and every output file are finite (no nan, inf or null where a number goes);
  - whatever the status, every file under its final name opens (JSON, HDF5), and no temporary
    is left behind.

usage: fuzz_inputs.py --bin build/bin --cases 200 [--seed 1] [--jobs 2] [--keep DIR]
Prints one line per failing case (with the command to repeat it) and a closing count.
"""

import argparse
import concurrent.futures
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TIMEOUT = 60.0

TINY_SCENE = """\
[scene]
name = "tiny"
seed = 3
[materials.glass]
density = 1520.0
youngs_modulus = 6.47e10
poisson_ratio = 0.3
friction = 0.45
restitution = 0.5
[materials.steel]
density = 7800.0
youngs_modulus = 2.0e11
poisson_ratio = 0.3
friction = 0.45
restitution = 0.5
[container]
size = [0.012, 0.012]
material = "glass"
[bed]
material = "glass"
diameter_min = 2.0e-3
diameter_max = 2.4e-3
grains = 40
softening = 100.0
settle_time_max = 0.3
[projectile]
diameter = 0.005
material = "steel"
speeds = [1.0]
[run]
t_max = 2e-3
[output]
directory = "out"
trace_interval = 1e-5
force_window = 2e-5
"""

# Values a hostile user tries, as JSON and as TOML literals.
JSON_VALUES = [0, -1, 1e-320, 5e-324, 1e308, 1.7976931348623157e308, -1e308, 1e-300, 1e300,
               1e12, -1e-9, "abc", "", None, True, False, [], {}, [1, 2, 3], 3000000000,
               4294967297, "1e400"]
TOML_VALUES = ["-1", "0", "1e-300", "1e300", "inf", "nan", "-inf", '"x"', "[1, 2]", "true",
               "3000000000", "4294967297", "1099511627776", "{a = 1}", '""', "1e-12", "1e12",
               "0.5", "2", "-0.0", "1.7976931348623157e308", "[]", "[0, 1, 2]"]
NUMBER_TEXT = ["0", "-1", "1e-320", "5e-324", "1e308", "-1e308", "1e300", "1e-300", "1e400",
               "nan", "inf", "-inf", "abc", "", "1e4", "1e-9", "1e6", "3000000000", "0x10",
               "1,2", " ", "1e", "--1"]
SCENE_KEYS = [
    "scene.seed", "scene.name", "materials.glass.density", "materials.glass.youngs_modulus",
    "materials.glass.poisson_ratio", "materials.glass.friction", "materials.glass.restitution",
    "materials.steel.density", "materials.steel.youngs_modulus", "container.size",
    "container.material", "bed.material", "bed.diameter_min", "bed.diameter_max", "bed.grains",
    "bed.height", "bed.softening", "bed.settle_time_max", "bed.rest_energy", "bed.restitution",
    "bed.steps_per_contact", "bed.relax_damping", "bed.stiffening_damping", "bed.sleep",
    "projectile.diameter", "projectile.material", "projectile.speeds", "run.dt",
    "run.steps_per_contact", "run.t_max", "run.stop_ratio", "run.hold", "run.after_halt",
    "run.threads", "run.min_particles_per_thread", "run.coulomb_truncation", "run.max_overlap",
    "run.restore_springs", "sleep.enabled", "sleep.speed", "sleep.force_ratio",
    "sleep.quiet_steps", "sleep.wake_on_force", "output.trace_interval", "output.force_window",
    "output.snapshots", "output.slab_width", "run.unknown", "nothing.here"]
# Keys whose values never change the bed: cases on them reuse the prepared one.
IMPACT_SECTIONS = ("projectile.", "run.", "output.", "sleep.")


class Case:
    def __init__(self, name, tool, args, names, cwd, outputs=()):
        self.name, self.tool, self.args, self.names, self.cwd = name, tool, args, names, cwd
        self.outputs = list(outputs)  # directories or files whose contents are checked
        self.status = None


class Fixture:
    """The valid inputs every case starts from, made once by the tools themselves."""

    def __init__(self, bindir, work):
        self.bin, self.work = bindir, work
        os.makedirs(work, exist_ok=True)
        self.models = sorted(os.path.join(ROOT, "data", "models", n)
                             for n in os.listdir(os.path.join(ROOT, "data", "models"))
                             if n.endswith(".json"))
        run = lambda *a: subprocess.run(a, cwd=work, check=True, capture_output=True, text=True)
        self.csv = os.path.join(work, "trace.csv")
        run(self.tool("predict_depth"), self.models[0], "--v0", "2", "--trajectory", self.csv,
            "--samples", "120")
        self.fitted = os.path.join(work, "fitted.json")
        run(self.tool("poncelet_fit"), self.csv, "-q", "--h", "constant", "--f", "linear", "-o",
            self.fitted)
        self.models.append(self.fitted)
        self.scene = os.path.join(work, "tiny.toml")
        with open(self.scene, "w") as fh:
            fh.write(TINY_SCENE)
        self.dem_out = os.path.join(work, "dem")
        run(self.tool("dem_run"), self.scene, "-q", "-j", "1", "-o", self.dem_out)
        self.bed_h5 = os.path.join(self.dem_out, "bed.h5")
        self.trace_h5 = os.path.join(self.dem_out, "impact-v1.h5")
        self.bed_txt = os.path.join(work, "bed.txt")
        with h5py.File(self.bed_h5, "r") as f:
            pos, rad = f["grains/position"][:], f["grains/radius"][:]
        with open(self.bed_txt, "w") as fh:
            fh.write("# x y z radius (m)\n")
            for p, r in zip(pos, rad):
                fh.write(f"{p[0]!r} {p[1]!r} {p[2]!r} {r!r}\n")
        self.cp_out = os.path.join(work, "cp")
        os.makedirs(self.cp_out)
        shutil.copy(self.bed_h5, self.cp_out)
        run(self.tool("dem_run"), self.scene, "-q", "-j", "1", "-o", self.cp_out, "--stop-at",
            "1e-3")
        self.checkpoint = os.path.join(self.cp_out, "impact-v1.checkpoint")
        assert os.path.exists(self.checkpoint), "the fixture's checkpoint was not written"

    def tool(self, name):
        return os.path.join(self.bin, name)


# ---- mutations of one input each ------------------------------------------------------------

def json_paths(doc, prefix=()):
    if isinstance(doc, dict):
        for k, v in doc.items():
            yield prefix + (k,)
            yield from json_paths(v, prefix + (k,))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            yield prefix + (i,)
            yield from json_paths(v, prefix + (i,))


def set_path(doc, path, value, delete=False):
    for k in path[:-1]:
        doc = doc[k]
    if delete:
        del doc[path[-1]]
    else:
        doc[path[-1]] = value


def mutate_text(rng, text):
    b = bytearray(text.encode())
    kind = rng.randrange(6)
    if kind == 0:
        return bytes(b[:rng.randrange(len(b) + 1)]), "truncated"
    if kind == 1:
        for _ in range(rng.randint(1, 8)):
            b[rng.randrange(len(b))] = rng.randrange(256)
        return bytes(b), "bytes changed"
    if kind == 2:
        at = rng.randrange(len(b) + 1)
        return bytes(b[:at] + bytes(rng.randrange(256) for _ in range(rng.randint(1, 40))) +
                     b[at:]), "garbage inserted"
    if kind == 3:
        return bytes(b) + rng.choice([b"x", b"{}", b"\n[1]", b"\x00\xff", b"\n# more\n1,2,3"]), \
            "trailing text"
    if kind == 4:
        return bytes(rng.randrange(256) for _ in range(rng.randint(0, 300))), "random bytes"
    return b"", "empty"


def model_case(rng, fx, d):
    src = rng.choice(fx.models)
    with open(src) as fh:
        doc = json.load(fh)
    path = os.path.join(d, "model.json")
    kind = rng.randrange(10)
    if kind < 5:
        paths = list(json_paths(doc))
        p = rng.choice(paths)
        set_path(doc, p, rng.choice(JSON_VALUES))
        text = json.dumps(doc).replace('"1e400"', "1e400") if rng.random() < 0.3 else \
            json.dumps(doc)
        what = f"{'.'.join(map(str, p))} changed"
    elif kind == 5:
        p = rng.choice(list(json_paths(doc)))
        set_path(doc, p, None, delete=True)
        text, what = json.dumps(doc), f"{'.'.join(map(str, p))} removed"
    elif kind == 6:
        depth = rng.choice([100, 1000, 100000])
        text, what = "[" * depth + "]" * depth, f"nested {depth} deep"
    elif kind == 7:
        text = json.dumps(doc)
        text, what = text.replace(str(doc["model"]["mass"]), rng.choice(NUMBER_TEXT[:12]), 1), \
            "mass as text"
    else:
        raw, what = mutate_text(rng, json.dumps(doc, indent=1))
        with open(path, "wb") as fh:
            fh.write(raw)
        text = None
    if text is not None:
        with open(path, "w") as fh:
            fh.write(text)
    args = [fx.tool("predict_depth"), path, "--v0", rng.choice(["1", "2,5", "0.5,3,8"])]
    if rng.random() < 0.3:
        args.append("--uncertainty")
    if rng.random() < 0.2:
        args += ["--method", "cvode"]
    if rng.random() < 0.3:
        args += ["--format", "json"]
    return Case(f"model file, {what} (from {os.path.basename(src)})", "predict_depth", args,
                ["model.json", "--"], d)


def predict_options_case(rng, fx, d):
    model = rng.choice(fx.models)
    option = rng.choice(["--v0", "--v0-range", "--drop-height", "--z-max", "--t-max", "--rtol",
                         "--precision", "--samples", "-o", "--trajectory", "--mu"])
    if option == "--v0-range":
        value = rng.choice(["1:10:1.5", "1:10", "a:b:c", "1:10:0", "1:10:-3", "1e308:1e308:2",
                            "10:1:3", "1:10:1e9", "1:10:3x", ":::", "1:nan:3", "-1:2:3"])
    elif option in ("-o", "--trajectory"):
        value = rng.choice([d, "/nonexistent/dir/out.csv", "/dev/full", "/proc/version",
                            os.path.join(d, "no", "such", "file.csv"), ""])
    else:
        value = rng.choice(NUMBER_TEXT)
    args = [fx.tool("predict_depth"), model]
    if option not in ("--v0", "--v0-range", "--drop-height"):
        args += ["--v0", "2"]
    args += [option, value]
    if option == "--mu":
        args += ["--rho-p", "2500", "--rho-g", "1520", "--diameter", "0.04"]
    names = [option] + ([value] if value else [])
    return Case(f"predict_depth {option} {value!r}", "predict_depth", args, names, d, [d])


def write_csv(path, meta, columns, rows):
    with open(path, "w") as fh:
        for k, v in meta.items():
            fh.write(f"# {k}={v}\n")
        fh.write(",".join(columns) + "\n")
        for r in rows:
            fh.write(",".join(r) + "\n")


def read_csv(path):
    meta, columns, rows = {}, None, []
    with open(path) as fh:
        for line in fh:
            line = line.strip()
            if line.startswith("#"):
                if "=" in line:
                    k, v = line[1:].split("=", 1)
                    meta[k.strip()] = v.strip()
            elif columns is None:
                columns = line.split(",")
            elif line:
                rows.append(line.split(","))
    return meta, columns, rows


def scaled(value, factor):
    try:
        return repr(float(value) * factor)
    except (OverflowError, ValueError):
        return value


def csv_case(rng, fx, d):
    meta, columns, rows = read_csv(fx.csv)
    path = os.path.join(d, "trace.csv")
    kind = rng.randrange(9)
    if kind == 0:
        key = rng.choice(["mass", "v0", "g"])
        meta[key] = rng.choice(NUMBER_TEXT)
        what = f"# {key}={meta[key]}"
    elif kind == 1:
        c = rng.randrange(len(columns))
        factor = rng.choice([0.0, -1.0, 1e300, 1e-300, 1e200, -1e-300, 1e150])
        rows = [[scaled(x, factor) if j == c else x for j, x in enumerate(r)] for r in rows]
        what = f"column {columns[c]} x {factor}"
    elif kind == 2:
        r, c = rng.randrange(len(rows)), rng.randrange(len(columns))
        rows[r][c] = rng.choice(NUMBER_TEXT)
        what = f"row {r} {columns[c]} = {rows[r][c]!r}"
    elif kind == 3:
        rows = rows[:rng.choice([0, 1, 2, 3, 5, 8])]
        what = f"{len(rows)} rows"
    elif kind == 4:
        c = rng.randrange(len(columns))
        drop = columns[c]
        columns = columns[:c] + columns[c + 1:]
        rows = [r[:c] + r[c + 1:] for r in rows]
        what = f"without column {drop}"
    elif kind == 5:
        zc = columns.index("z")
        rows = [[("0" if j == zc else x) for j, x in enumerate(r)] for r in rows]
        if rng.random() < 0.5 and "v" in columns:
            vc = columns.index("v")
            columns = columns[:vc] + columns[vc + 1:]
            rows = [r[:vc] + r[vc + 1:] for r in rows]
        what = "z = 0 throughout"
    elif kind == 6:
        r = rng.randrange(1, len(rows))
        rows[r] = list(rows[r - 1])
        what = f"row {r} repeated"
    elif kind == 7:
        columns = [rng.choice(["t", "z", "v", "F", "x", "", "t"]) for _ in columns]
        what = f"header {','.join(columns)}"
    else:
        write_csv(path, meta, columns, rows)
        with open(path) as fh:
            raw, what = mutate_text(rng, fh.read())
        with open(path, "wb") as fh:
            fh.write(raw)
        return fit_case(rng, fx, d, path, what)
    write_csv(path, meta, columns, rows)
    return fit_case(rng, fx, d, path, what)


def fit_case(rng, fx, d, trace, what, kind="CSV"):
    out = os.path.join(d, "fit")
    os.makedirs(out, exist_ok=True)
    args = [fx.tool("poncelet_fit"), trace, "-q", "-o", os.path.join(out, "model.json")]
    forms = rng.choice([["--h", "constant", "--f", "linear"], ["--h", "two-regime", "--f",
                        "exponential"], ["--h", "constant", "--f", "quadratic,none"]])
    args += forms + ["--global-evals", "200", "--local-evals", "200"]
    if rng.random() < 0.2:
        args += ["--route", "force"]
    if rng.random() < 0.15:
        args += ["--plot", os.path.join(out, "figures")]
    return Case(f"{kind} trace, {what}", "poncelet_fit", args,
                [os.path.basename(trace), "--"], d, [out])


def h5_value(rng, original):
    kind = rng.randrange(9)
    if kind == 0:
        return np.array([original] * rng.choice([3, 64]))
    if kind == 1:
        return np.full((8, 8), original)
    if kind == 2:
        return "text"
    if kind == 3:
        return np.bool_(True)
    if kind == 4:
        return np.array([], dtype=float)
    if kind == 5:
        return np.int64(rng.choice([0, -1, 2 ** 40]))
    return rng.choice([0.0, -1.0, 5e-324, 1e308, 1e300, 1e-300, float("nan"), float("inf")])


def mutate_h5(rng, path, attrs, datasets):
    with h5py.File(path, "r+") as f:
        if rng.random() < 0.5 and attrs:
            name = rng.choice(attrs)
            original = float(f.attrs[name]) if name in f.attrs and \
                np.issubdtype(np.asarray(f.attrs[name]).dtype, np.number) else 1.0
            if rng.random() < 0.15:
                if name in f.attrs:
                    del f.attrs[name]
                return f"attribute {name} removed"
            f.attrs[name] = h5_value(rng, original)
            return f"attribute {name} = {np.asarray(f.attrs[name]).tolist()!r:.60}"
        name = rng.choice(datasets)
        data = f[name][()]
        del f[name]
        kind = rng.randrange(8)
        if kind == 0:
            f[name] = data[:rng.choice([0, 1, 2, 5])]
            return f"{name} cut to {len(f[name])}"
        if kind == 1:
            f[name] = np.array(data, dtype=np.int64) if data.dtype.kind == "f" else \
                np.array(data, dtype=float)
            return f"{name} of another type"
        if kind == 2:
            f[name] = np.stack([data, data])
            return f"{name} 2-D"
        if kind == 3:
            f[name] = np.array([b"a"] * len(data))
            return f"{name} as strings"
        if kind == 4:
            flat = np.array(data, dtype=float).ravel()
            flat[rng.randrange(len(flat))] = rng.choice([np.nan, np.inf, 1e308, -1e308, 1e200])
            f[name] = flat.reshape(data.shape)
            return f"{name} with a non-finite or huge value"
        if kind == 5:
            f[name] = np.array(data, dtype=float) * rng.choice([0.0, -1.0, 1e300, 1e-300])
            return f"{name} scaled"
        if kind == 6:
            f[name] = np.array(data > 0 if data.dtype.kind != "S" else data)
            return f"{name} as bool"
        f[name] = np.concatenate([data, data[:3]])
        return f"{name} three longer"


def hdf5_trace_case(rng, fx, d):
    path = os.path.join(d, "trace.h5")
    shutil.copy(fx.trace_h5, path)
    what = mutate_h5(rng, path, ["mass", "v0", "g"],
                     ["trace/t", "trace/z", "trace/v", "trace/F"])
    return fit_case(rng, fx, d, path, what, "HDF5")


def dem_args(fx, d, out, extra):
    return [fx.tool("dem_run"), fx.scene, "-q", "-j", "1", "-o", out] + extra


def scene_case(rng, fx, d):
    out = os.path.join(d, "out")
    key = rng.choice(SCENE_KEYS)
    value = rng.choice(TOML_VALUES)
    if key.startswith(IMPACT_SECTIONS) or rng.random() < 0.5:
        os.makedirs(out)
        shutil.copy(fx.bed_h5, out)  # reused when the bed's keys are unchanged
    extra = ["--set", f"{key}={value}"]
    if rng.random() < 0.3:
        extra.append("--prepare-only")
    return Case(f"scene --set {key}={value}", "dem_run", dem_args(fx, d, out, extra),
                [key.split(".")[-1], "--set", "tiny.toml"], d, [out])


def scene_text_case(rng, fx, d):
    out = os.path.join(d, "out")
    path = os.path.join(d, "scene.toml")
    raw, what = mutate_text(rng, TINY_SCENE)
    with open(path, "wb") as fh:
        fh.write(raw)
    args = [fx.tool("dem_run"), path, "-q", "-j", "1", "-o", out, "--set", "run.t_max=5e-4"]
    return Case(f"scene text, {what}", "dem_run", args, ["scene.toml"], d, [out])


def text_bed_case(rng, fx, d):
    out = os.path.join(d, "out")
    path = os.path.join(d, "bed.txt")
    with open(fx.bed_txt) as fh:
        lines = fh.read().splitlines()
    kind = rng.randrange(7)
    if kind == 0:
        i = rng.randrange(1, len(lines))
        f = lines[i].split()
        f[rng.randrange(4)] = rng.choice(NUMBER_TEXT)
        lines[i] = " ".join(f)
        what = f"line {i + 1}: {lines[i]}"
    elif kind == 1:
        lines.append(lines[1])
        what = "a grain twice (overlapping)"
    elif kind == 2:
        lines.append(rng.choice(["0.5 0.5 0.01 0.001", "-0.01 0.006 0.002 0.001",
                                 "0.006 0.006 0.002 0.02", "0.006 0.006 1e300 0.001"]))
        what = f"a grain at {lines[-1]}"
    elif kind == 3:
        lines = lines[:1]
        what = "no grains"
    elif kind == 4:
        lines[1] += " 7"
        what = "five columns"
    elif kind == 5:
        i = rng.randrange(1, len(lines))
        f = lines[i].split()
        f[3] = repr(float(f[3]) * rng.choice([3.0, 10.0, 0.0, -1.0]))
        lines[i] = " ".join(f)
        what = f"radius changed on line {i + 1}"
    else:
        raw, what = mutate_text(rng, "\n".join(lines))
        with open(path, "wb") as fh:
            fh.write(raw)
        return Case(f"text bed, {what}", "dem_run",
                    dem_args(fx, d, out, ["--bed", path, "--set", "run.t_max=5e-4"]),
                    ["bed.txt"], d, [out])
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    return Case(f"text bed, {what}", "dem_run",
                dem_args(fx, d, out, ["--bed", path, "--set", "run.t_max=5e-4"]),
                ["bed.txt"], d, [out])


def hdf5_bed_case(rng, fx, d):
    out = os.path.join(d, "out")
    path = os.path.join(d, "mybed.h5")
    shutil.copy(fx.bed_h5, path)
    what = mutate_h5(rng, path, ["height", "grains", "box_x", "packing_fraction",
                                 "coordination_mean", "settle_time", "softening"],
                     ["grains/position", "grains/radius", "grains/material", "springs/grain",
                      "springs/partner", "springs/shear"])
    return Case(f"HDF5 bed, {what}", "dem_run",
                dem_args(fx, d, out, ["--bed", path, "--set", "run.t_max=5e-4"]),
                ["mybed.h5"], d, [out])


def checkpoint_case(rng, fx, d):
    out = os.path.join(d, "out")
    shutil.copytree(fx.cp_out, out)
    path = os.path.join(out, "impact-v1.checkpoint")
    with open(path, "rb") as fh:
        b = bytearray(fh.read())
    kind = rng.randrange(4)
    if kind == 0:
        for _ in range(rng.randint(1, 3)):
            i = rng.randrange(len(b))
            b[i] ^= 1 << rng.randrange(8)
        what = "bits flipped"
    elif kind == 1:
        b = b[:rng.randrange(len(b))]
        what = f"cut to {len(b)} bytes"
    elif kind == 2:
        b += b"\x00" * rng.randint(1, 64)
        what = "padded"
    else:
        i = rng.randrange(len(b) - 8)
        b[i:i + 8] = rng.choice([b"\xff" * 8, b"\x00" * 8, (2 ** 40).to_bytes(8, "little")])
        what = "eight bytes overwritten"
    with open(path, "wb") as fh:
        fh.write(b)
    return Case(f"checkpoint, {what}", "dem_run", dem_args(fx, d, out, ["--resume"]),
                ["impact-v1.checkpoint"], d, [out])


def dem_options_case(rng, fx, d):
    out = os.path.join(d, "out")
    os.makedirs(out)
    shutil.copy(fx.bed_h5, out)
    option = rng.choice(["--speeds", "-j", "--checkpoint-every", "--stop-at", "--log-every",
                         "--ranks", "--engine", "--probe-steps", "-o", "--bed", "--set"])
    if option == "-o":
        value = rng.choice(["/proc/version/x", "/dev/full", fx.scene, ""])
    elif option == "--bed":
        value = rng.choice(["/nonexistent.h5", d, fx.scene, fx.csv, ""])
    elif option == "--set":
        value = rng.choice(["=", "a", "run.t_max", ".=1", "run..t_max=1", "run.t_max.x=1",
                            "materials=1", "bed.grains.x=3", "=3"])
    elif option == "--engine":
        value = rng.choice(["x", "", "LAMMPS"])
    else:
        value = rng.choice(NUMBER_TEXT)
    args = [fx.tool("dem_run"), fx.scene, "-q", "-o", out, "--set", "run.t_max=5e-4", option,
            value]
    if option in ("-o",):
        args = [fx.tool("dem_run"), fx.scene, "-q", "--set", "run.t_max=5e-4", option, value]
    if option == "--probe-steps" or rng.random() < 0.1:
        args.append("--plan")
    names = [option, "--threads" if option == "-j" else option] + ([value] if value else [])
    if option == "--set":
        names.append(value.split("=")[0] or "--set")
    return Case(f"dem_run {option} {value!r}", "dem_run", args, names, d, [out])


def fit_options_case(rng, fx, d):
    out = os.path.join(d, "fit")
    os.makedirs(out)
    option = rng.choice(["--mass", "--global", "--local", "--global-evals", "--local-evals",
                         "--rtol", "--search-samples", "--weight-z", "--weight-v",
                         "--force-points", "--h", "--f", "--route", "-o", "--plot", "--seed"])
    if option in ("--global", "--local", "--h", "--f", "--route"):
        value = rng.choice(["", "x", "GN_FOO", "LN_BOBYQA", "GN_DIRECT_L", "constant,,linear",
                            "LM", "force", "none"])
    elif option in ("-o", "--plot"):
        value = rng.choice(["/proc/version/x", "/dev/full", d, "", "/nonexistent/a/b"])
    else:
        value = rng.choice(NUMBER_TEXT)
    args = [fx.tool("poncelet_fit"), rng.choice([fx.csv, fx.trace_h5]), "-q", "--global-evals",
            "200", "--local-evals", "200", option, value]
    if option not in ("--h", "--f"):
        args += ["--h", "constant", "--f", "linear"]
    names = [option] + ([value] if value else [])
    return Case(f"poncelet_fit {option} {value!r}", "poncelet_fit", args, names, d, [out])


GENERATORS = [model_case, model_case, predict_options_case, csv_case, csv_case, hdf5_trace_case,
              hdf5_trace_case, scene_case, scene_case, scene_text_case, text_bed_case,
              hdf5_bed_case, checkpoint_case, dem_options_case, fit_options_case]


# ---- the checks ------------------------------------------------------------------------------

NONFINITE = re.compile(r"(?<![A-Za-z_])-?(nan|inf|infinity)(?![A-Za-z_])", re.IGNORECASE)
ALLOWED_NULLS = set()


def json_problems(path):
    try:
        with open(path) as fh:
            doc = json.load(fh, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))
    except (ValueError, UnicodeDecodeError) as e:
        return [f"{path} is not valid finite JSON: {e}"]
    out = []

    def walk(x, key):
        if x is None and key not in ALLOWED_NULLS:
            out.append(f"{path}: null at {key}")
        elif isinstance(x, float) and not math.isfinite(x):
            out.append(f"{path}: {x} at {key}")
        elif isinstance(x, dict):
            for k, v in x.items():
                walk(v, k)
        elif isinstance(x, list):
            for v in x:
                walk(v, key)
    walk(doc, "")
    return out


def h5_problems(path):
    out = []
    try:
        with h5py.File(path, "r") as f:
            def check(name, obj):
                items = list(obj.attrs.items())
                if isinstance(obj, h5py.Dataset):
                    items.append((name, obj[()]))
                for k, v in items:
                    a = np.asarray(v)
                    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                        out.append(f"{path}: {name}:{k} is not finite")
            check("/", f)
            f.visititems(check)
    except OSError as e:
        out.append(f"{path} does not open: {e}")
    return out


def file_problems(path, success):
    base = os.path.basename(path)
    if ".partial-" in base:
        return [f"temporary left behind: {path}"]
    if base.endswith(".json"):
        return json_problems(path)
    if base.endswith(".h5"):
        return h5_problems(path)
    if success and base.endswith((".csv", ".svg", ".vtk", ".vtu", ".txt")):
        with open(path, errors="replace") as fh:
            text = fh.read()
        if base.endswith(".csv") and NONFINITE.search(text):
            return [f"{path}: non-finite value"]
        if base.endswith(".svg") and re.search(r'="[^"]*(nan|inf)[^"]*"', text, re.I):
            return [f"{path}: non-finite coordinate"]
    return []


def run_case(case):
    try:
        p = subprocess.run(case.args, cwd=case.cwd, capture_output=True, timeout=TIMEOUT,
                           stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return [f"timed out after {TIMEOUT:.0f} s"]
    problems = []
    case.status = p.returncode
    err = p.stderr.decode("utf-8", errors="replace")
    outtext = p.stdout.decode("utf-8", errors="replace")
    if p.returncode < 0:
        problems.append(f"killed by signal {-p.returncode}")
    elif p.returncode not in (0, 2):
        problems.append(f"exit {p.returncode}")
    if p.returncode == 2:
        lines = [ln for ln in err.splitlines() if ln.strip()]
        if not lines:
            problems.append("exit 2 with nothing on stderr")
        for ln in lines:
            if not ln.startswith(case.tool + ": "):
                problems.append(f"stderr line without the tool's name: {ln[:200]!r}")
            if any(ord(c) < 32 and c != "\t" for c in ln) or "\ufffd" in ln:
                problems.append(f"unprintable stderr line: {ln[:200]!r}")
            if len(ln) > 1000:
                problems.append(f"stderr line of {len(ln)} characters")
        errors = [ln for ln in lines if ": error: " in ln]
        if not errors:
            problems.append(f"exit 2 without an error line: {lines[:2]}")
        elif not any(n in ln for ln in errors for n in case.names):
            problems.append(f"the error names none of {case.names}: {errors[0][:300]!r}")
    if p.returncode == 0 and NONFINITE.search(outtext):
        problems.append(f"non-finite value on stdout: {NONFINITE.search(outtext).group(0)}")
    for root in case.outputs:
        if os.path.isfile(root):
            problems += file_problems(root, p.returncode == 0)
            continue
        for dirpath, _, files in os.walk(root):
            for f in files:
                problems += file_problems(os.path.join(dirpath, f), p.returncode == 0)
    if problems:
        problems.append("stderr: " + err.strip()[:300].replace("\n", " | "))
    return problems


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bin", required=True, help="folder of predict_depth, poncelet_fit, dem_run")
    ap.add_argument("--cases", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--keep", help="keep the cases' folders here")
    ap.add_argument("--only", help="run only the generators whose name contains this")
    args = ap.parse_args()
    work = args.keep or tempfile.mkdtemp(prefix="gi-fuzz-")
    os.makedirs(work, exist_ok=True)
    try:
        fx = Fixture(os.path.abspath(args.bin), os.path.join(work, "fixture"))
    except (OSError, subprocess.CalledProcessError, AssertionError) as e:
        print(f"fuzz_inputs: the fixture failed: {e}", file=sys.stderr)
        return 1
    rng = random.Random(args.seed)
    generators = [g for g in GENERATORS if not args.only or args.only in g.__name__]
    cases = []
    for k in range(args.cases):
        d = os.path.join(work, f"case-{k:04d}")
        os.makedirs(d)
        g = generators[k % len(generators)]
        cases.append(g(random.Random(rng.getrandbits(64)), fx, d))
    failed, counts = 0, {}
    kinds = [generators[k % len(generators)].__name__ for k in range(len(cases))]
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        for k, (case, problems) in enumerate(zip(cases, pool.map(run_case, cases))):
            key = f"{case.tool} {kinds[k].replace('_case', '')}"
            counts.setdefault(key, [0, 0, 0])[0] += 1
            counts[key][2] += case.status == 0
            if problems:
                failed += 1
                counts[key][1] += 1
                print(f"FAIL case {k} ({case.name}): " + "; ".join(problems))
                print("  repeat: cd " + case.cwd + " && " +
                      " ".join(repr(a) if (" " in a or not a) else a for a in case.args))
    for key, (n, f, ok) in sorted(counts.items()):
        print(f"fuzz_inputs: {key}: {n} cases ({ok} ran, {n - ok} rejected), {f} failed")
    if not args.keep:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{len(cases) - failed} passed, {failed} failed")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
