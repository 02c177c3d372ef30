#!/usr/bin/env bash
# The predictive test of scripts/reproduce-paper (leave-one-out over the speeds) on traces whose
# truth is known: four noise-free trajectories of a two-regime h + linear f model stand in for
# DEM traces. Each form is fitted without each speed and predicts it; the true form must then
# predict every left-out depth to 1e-5 of the model's exact depth (extrapolation included), win
# the hold-out score, and beat the constant-h forms, which cannot represent the regime switch.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=$root/build/bin
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

model=$root/data/models/example-two-regime.json
mkdir -p "$out/ref/traces"
speeds=(1 2 4 6)
for v in "${speeds[@]}"; do
  "$bin/predict_depth" "$model" --v0 "$v" --trajectory "$out/ref/traces/D10-v$v.csv" \
    --samples 300 >/dev/null 2>&1 || fail "predict_depth --trajectory at $v m/s"
done
"$root/scripts/reproduce-paper" --no-build --parts fit --out "$out/r" --reference "$out/ref" \
  >"$out/log" 2>&1 || { tail -20 "$out/log"; fail "reproduce-paper --parts fit exited non-zero"; }
table=$out/r/fit/D10-holdout.csv
[ -s "$table" ] || { tail -20 "$out/log"; fail "no $table"; }
"$bin/predict_depth" "$model" --v0 "$(IFS=,; echo "${speeds[*]}")" --precision 12 >"$out/truth.csv"

/usr/bin/python3 - "$table" "$out/truth.csv" <<'PY' || fail "hold-out predictions"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
truth = {float(r["v0"]): float(r["depth"]) for r in csv.DictReader(open(sys.argv[2]))}
forms = {}
for r in rows:
    assert r["end"] == "stopped", r
    err = abs(float(r["depth"]) - truth[float(r["v0"])]) / truth[float(r["v0"])]
    forms.setdefault((r["h"], r["f"]), []).append(err)
assert len(forms) == 6 and all(len(e) == 4 for e in forms.values()), forms
true = forms[("two-regime", "linear")]
assert max(true) < 1e-5, ("the true form mispredicts a left-out speed", true)
mean = {k: sum(e) / len(e) for k, e in forms.items()}
best = min(mean, key=mean.get)
assert best == ("two-regime", "linear"), ("hold-out winner", mean)
for f in ("linear", "quadratic", "exponential"):
    assert mean[("constant", f)] > 5 * mean[("two-regime", "linear")], (f, mean)
print("hold-out mean depth errors:", {f"{h}+{f}": f"{e:.2e}" for (h, f), e in mean.items()})
PY
echo "hold-out on a known model: ok"
