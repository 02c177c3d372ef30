#!/usr/bin/env python3
"""The build enforces the layering (docs/architecture.md): a library's sources see the headers of
the libraries it depends on and no others. For every pair of libraries, a one-line file that
includes the other's header is compiled with the flags of one of this library's own sources
(from BUILD/compile_commands.json): it must compile where the dependency is allowed and fail with
"No such file" where it is not. Exits non-zero on a failure.

Usage: layering_test.py BUILD_DIR"""

import json
import os
import shlex
import subprocess
import sys
import tempfile

from script_checks import check, finish

# library: (one of its sources, one of its headers, the libraries it may see besides itself)
LIBRARIES = {
    "dem": ("dem/engine.cpp", "dem/engine.hpp", set()),
    "models": ("models/poncelet_model.cpp", "models/poncelet_model.hpp", set()),
    "fitting": ("fitting/calibration.cpp", "fitting/trace.hpp", {"models"}),
    "io": ("src/io/atomic_file.cpp", "src/io/atomic_file.hpp", set()),
    "model_io": ("src/model_io/model_file.cpp", "src/model_io/model_file.hpp",
                 {"io", "models", "fitting"}),
    "dem_run": ("src/dem_run/scene.cpp", "src/dem_run/scene.hpp", {"dem", "io"}),
    "predict": ("src/predict_depth/prediction.cpp", "src/predict_depth/prediction.hpp", {"models"}),
}


def flags_of(commands, source):
    entry = next(e for e in commands if e["file"].endswith("/" + source))
    args = shlex.split(entry["command"]) if "command" in entry else entry["arguments"]
    keep, it = [], iter(args[1:])
    for a in it:
        if a in ("-I", "-isystem", "-D"):
            keep += [a, next(it)]
        elif a.startswith(("-I", "-isystem", "-D", "-std=")):
            keep.append(a)
    return args[0], keep


def main():
    build = sys.argv[1]
    with open(os.path.join(build, "compile_commands.json")) as f:
        commands = json.load(f)
    with tempfile.TemporaryDirectory() as tmp:
        probe = os.path.join(tmp, "probe.cpp")
        for lib, (source, _, allowed) in LIBRARIES.items():
            compiler, flags = flags_of(commands, source)
            for other, (_, header, _) in LIBRARIES.items():
                if other == lib:
                    continue
                with open(probe, "w") as f:
                    f.write(f'#include "{header}"\n')
                r = subprocess.run([compiler, "-fsyntax-only", *flags, probe], capture_output=True,
                                   text=True)
                if other in allowed:
                    check(r.returncode == 0, f"{lib} may include {header}: {r.stderr[-300:]}")
                else:
                    check(r.returncode != 0 and "No such file" in r.stderr,
                          f"{lib} must not see {header}, but it compiles")
    finish("layering_test")


if __name__ == "__main__":
    main()
