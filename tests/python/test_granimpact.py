"""The Python module granimpact (src/python/granimpact.cpp) against exact solutions, the tools'
files and its own error contract: bad input raises ValueError, nothing crashes the interpreter.
Run by CTest (PYTHONPATH=build/python) with Debian's python3-pytest."""
import json
import math
import os
import signal
import subprocess
import sys

import h5py
import numpy as np
import pytest

import granimpact as gi

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.environ.get("GI_BIN", os.path.join(ROOT, "build", "bin"))

# No drag and a linear resistance: m z'' = m g - k z, an oscillator about g/w^2, w^2 = k/m.
# From z = 0 at v0 it stops where v = 0 first: w t = pi - atan(v0 w / g).
M, G, K = 0.05, 9.81, 400.0
OSCILLATOR = {"mass": M, "g": G, "h": {"form": "constant", "h": 0.0}, "f": {"form": "linear", "k": K}}


def oscillator(v0, t):
    w = math.sqrt(K / M)
    return G / w**2 * (1 - np.cos(w * t)) + v0 / w * np.sin(w * t)


def oscillator_stop(v0):
    w = math.sqrt(K / M)
    t = (math.pi - math.atan(v0 * w / G)) / w
    return oscillator(v0, t), t


def test_predict_matches_the_oscillator_for_a_float_and_arrays():
    model = gi.Model({"model": OSCILLATOR})
    speeds = np.array([[0.5, 1.0], [2.0, 5.0]])
    for method in ("exact", "cvode"):
        r = gi.predict(model, speeds, method=method)
        assert r["depth"].shape == speeds.shape and r["end"].shape == speeds.shape
        for v0, depth, t_stop in zip(speeds.ravel(), r["depth"].ravel(), r["t_stop"].ravel()):
            d, t = oscillator_stop(v0)
            assert depth == pytest.approx(d, rel=1e-8)
            assert t_stop == pytest.approx(t, rel=1e-7)
        assert set(r["end"].ravel()) == {"stopped"}
    one = gi.predict(model, 2.0)
    assert one["depth"].shape == () and float(one["depth"]) == pytest.approx(oscillator_stop(2.0)[0])


def test_trajectory_follows_the_oscillator():
    model = gi.Model(OSCILLATOR)
    t = np.linspace(0.0, oscillator_stop(3.0)[1], 50)
    tr = gi.trajectory(model, 3.0, t)
    assert np.allclose(tr["t"], t)
    assert np.max(np.abs(tr["z"] - oscillator(3.0, t))) < 1e-8 * oscillator_stop(3.0)[0]
    default = gi.trajectory(model, 3.0, samples=11)
    assert len(default["t"]) == 11 and default["t"][-1] == pytest.approx(1.05 * oscillator_stop(3.0)[1])


def test_two_regime_model_file_round_trip_and_switch(tmp_path):
    model = gi.load_model(os.path.join(ROOT, "data", "models", "example-two-regime.json"))
    r = gi.predict(model, [1.0, 3.0])
    assert np.all(r["t_switch"] > 0) and np.all(r["v_switch"] > 0)
    path = tmp_path / "copy.json"
    model.write(path)
    again = gi.load_model(path)
    assert again.to_dict() == model.to_dict()
    out = subprocess.run([os.path.join(BIN, "predict_depth"), str(path), "--v0", "1,3",
                          "--precision", "17"], capture_output=True, text=True, check=True).stdout
    cli = [float(line.split(",")[1]) for line in out.splitlines()[1:]]
    assert cli == list(r["depth"])  # the same core: the same bits


def synthetic_traces(h, k, speeds):
    """Noise-free traces of constant h + quadratic f, from the module's own CVODE path."""
    model = gi.Model({"mass": M, "g": G, "h": {"form": "constant", "h": h},
                      "f": {"form": "quadratic", "k": k}})
    traces = []
    for v0 in speeds:
        t = np.linspace(0.0, 1.02 * float(gi.predict(model, v0)["t_stop"]), 400)
        tr = gi.trajectory(model, v0, t)
        traces.append({"t": tr["t"], "z": tr["z"], "v": tr["v"], "mass": M, "v0": v0})
    return traces


def test_fit_recovers_the_parameters_of_noise_free_traces_and_writes_a_model_file(tmp_path):
    traces = synthetic_traces(0.6, 4000.0, [2.0, 3.0, 4.0])
    result = gi.fit(traces, h=["constant", "two-regime"], f=["quadratic"])
    assert result.best == "constant + quadratic"  # the simpler of two that both fit
    best = result.candidates[0]
    assert best["parameters"]["h.h"]["value"] == pytest.approx(0.6, rel=1e-5)
    assert best["parameters"]["f.k"]["value"] == pytest.approx(4000.0, rel=1e-5)
    assert {"aic", "bic", "supported", "per_trace"} <= set(best)
    assert result.model.label == "constant + quadratic"
    path = tmp_path / "fit.json"
    result.write(path)
    assert json.loads(path.read_text())["model"] == result.to_dict()["model"]
    r = gi.predict(gi.load_model(path), 2.5, uncertainty=True)
    assert "depth_sigma" in r or "depth_form_sigma" in r


def test_bad_input_raises_value_error_naming_what_is_wrong():
    model = gi.Model(OSCILLATOR)
    cases = [
        (lambda: gi.Model({"mass": "x"}), "mass"),
        (lambda: gi.Model({"model": {**OSCILLATOR, "f": {"form": "cubic"}}}), "cubic"),
        (lambda: gi.predict(model, -1.0), "v0"),
        (lambda: gi.predict(model, [1.0, float("nan")]), "v0"),
        (lambda: gi.predict(model, 1.0, method="rk4"), "method"),
        (lambda: gi.predict(model, 1.0, uncertainty=True), "covariance"),
        (lambda: gi.trajectory(model, 1.0, [0.0, -1.0]), "t"),
        (lambda: gi.fit([]), "traces"),
        (lambda: gi.fit([{"t": [0, 1, 2], "z": [0, 1]}], h=["constant"]), "traces[0]"),
        (lambda: gi.fit(["/no/such/trace.h5"]), "no such file"),
        (lambda: gi.fit(synthetic_traces(0.6, 4000.0, [2.0]), f=["cubic"]), "cubic"),
        (lambda: gi.load_model("/no/such/model.json"), "model.json"),
        (lambda: gi.run_dem("no-such-scene"), "no-such-scene"),
        (lambda: gi.run_dem("small", set={"run.t_max": -1.0}), "t_max"),
        (lambda: gi.run_dem("small", speeds=[0.0]), "speeds"),
    ]
    for call, word in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert word in str(e.value)


def test_a_short_fuzz_of_the_bindings_raises_only_python_errors():
    rng = np.random.default_rng(7)
    junk = [None, "", "x", -1, 0, 1e308, float("nan"), float("inf"), [], {}, [1, "a"],
            {"form": None}, np.zeros((2, 2, 2)), np.array(["a"]), object()]
    model = gi.Model(OSCILLATOR)
    rejected = [0] * 6  # per binding; any other exception fails the test, a crash ends it
    for _ in range(300):
        a, b = junk[rng.integers(len(junk))], junk[rng.integers(len(junk))]
        for k, call in enumerate((lambda: gi.Model(a), lambda: gi.predict(model, a),
                     lambda: gi.trajectory(model, 1.0, a), lambda: gi.fit([a]),
                     lambda: gi.fit([{"t": a, "z": b, "mass": M}]),
                     lambda: gi.Model({"model": {**OSCILLATOR, "h": a}}))):
            try:
                call()
            except ValueError:
                rejected[k] += 1
            except TypeError:  # a Python type the binding does not convert
                pass
    # Every binding's own checks see the junk (a ValueError), not only pybind11's casts.
    assert all(n > 0 for n in rejected), rejected


# The DEM: a short impact on the small scene (its bed is prepared once, ~25 s, then reused).
@pytest.fixture(scope="module")
def dem_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("dem")


def test_run_dem_returns_the_trace_it_writes(dem_dir):
    seen = []
    out = gi.run_dem("small", speeds=[2.0], threads=1, set={"run.t_max": 0.004},
                     output=dem_dir, progress=seen.append)
    assert len(out) == 1
    r = out[0]
    assert r["ended"] == "t_max" and r["v0"] == 2.0
    assert len(r["t"]) == len(r["z"]) == len(r["v"]) == len(r["F"]) > 100
    assert 0.0 < r["depth"] < 0.05 and np.all(np.isfinite(r["z"]))
    with h5py.File(r["path"], "r") as f:
        assert np.array_equal(f["trace/z"][:], r["z"])
        assert f.attrs["v0"] == 2.0
    assert any(s["stage"] == "bed" for s in seen)


def test_a_numerical_failure_raises_runtime_error(dem_dir):
    """The overlap guard at its tightest and a coarse step at 30 m/s: the engine stops at its first
    step, as dem_run does with exit 3."""
    with pytest.raises(RuntimeError, match="numerical failure"):
        gi.run_dem("small", speeds=[30.0], threads=1, bed=dem_dir / "bed.h5",
                   output=dem_dir / "guard", set={"run.t_max": 0.002, "run.max_overlap": 0.001,
                                                  "run.steps_per_contact": 10})


INTERRUPTED = """
import os, sys, granimpact as gi
def progress(p):
    if p["stage"] == "impact":
        print("impact", flush=True)
try:
    gi.run_dem("small", speeds=[2.0], threads=1, set={"run.t_max": 0.02}, output=sys.argv[1],
               progress=progress, checkpoint_every=0)
except KeyboardInterrupt:
    print("interrupted", flush=True)
    sys.exit(0)
print("finished", flush=True)
"""


def test_ctrl_c_stops_an_impact_with_its_checkpoint_kept_and_resume_gives_the_same_bits(dem_dir):
    env = dict(os.environ, PYTHONPATH=os.path.dirname(gi.__file__))
    p = subprocess.Popen([sys.executable, "-c", INTERRUPTED, str(dem_dir)], stdout=subprocess.PIPE,
                         text=True, env=env)
    assert p.stdout.readline().strip() == "impact"
    p.send_signal(signal.SIGINT)
    rest, _ = p.communicate(timeout=120)
    assert "interrupted" in rest and p.returncode == 0
    assert (dem_dir / "impact-v2.checkpoint").exists()
    settings = {"speeds": [2.0], "threads": 1, "set": {"run.t_max": 0.02}}
    resumed = gi.run_dem("small", output=dem_dir, resume=True, **settings)[0]
    fresh = gi.run_dem("small", output=dem_dir / "fresh", bed=dem_dir / "bed.h5", **settings)[0]
    assert resumed["ended"] == fresh["ended"]
    assert np.array_equal(resumed["t"], fresh["t"]) and np.array_equal(resumed["z"], fresh["z"])


def test_the_example_of_docs_python_md_runs_as_written(tmp_path):
    text = open(os.path.join(ROOT, "docs", "python.md")).read()
    script = text.split("```python\n")[1].split("```")[0]
    assert 15 <= len(script.strip().splitlines()) <= 25
    env = dict(os.environ, PYTHONPATH=os.path.dirname(gi.__file__))
    out = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    assert len(out.stdout.splitlines()) == 3 and "BIC" in out.stdout
    assert (tmp_path / "dem-output" / "python" / "depth.png").stat().st_size > 10000
    model = gi.load_model(tmp_path / "dem-output" / "python" / "model.json")
    assert float(gi.predict(model, 2.0)["depth"]) > 0


def test_transfer_matches_predict_depth_to_the_bit():
    model = gi.load_model(os.path.join(ROOT, "data", "models", "example-two-regime.json"))
    carried = gi.transfer(model, 0.02, law="uehara", from_diameter=0.04)
    assert carried.mass == pytest.approx(model.mass / 8)
    ours = gi.predict(carried, [2.0, 5.0])["depth"]
    out = subprocess.run([os.path.join(BIN, "predict_depth"), os.path.join(ROOT, "data", "models",
                          "example-two-regime.json"), "--v0", "2,5", "--precision", "17",
                          "--to-diameter", "0.02", "--from-diameter", "0.04", "--law", "uehara"],
                         capture_output=True, text=True, check=True).stdout
    assert [float(line.split(",")[1]) for line in out.splitlines()[1:]] == list(ours)
    with pytest.raises(ValueError, match="from-diameter"):
        gi.transfer(model, 0.02)


def test_long_work_releases_the_gil():
    """While predict runs in a thread, the main thread keeps running Python: with the GIL held
    throughout it would not get a turn until the call returned."""
    import threading
    model = gi.Model(OSCILLATOR)
    speeds = np.linspace(0.5, 10.0, 300_000)
    done = threading.Event()
    worker = threading.Thread(target=lambda: (gi.predict(model, speeds), done.set()))
    worker.start()
    turns = 0
    while not done.is_set():
        turns += 1
        done.wait(0.001)
    worker.join()
    assert turns > 20
