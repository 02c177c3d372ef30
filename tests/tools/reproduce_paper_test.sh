#!/usr/bin/env bash
# scripts/reproduce-paper end to end on the small scene: every part runs, the report has each of
# the paper's figures and tables, the summary's numbers are finite, and a second run resumes
# (it skips every finished impact and fit instead of redoing them).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

"$root/scripts/reproduce-paper" --scale small --no-build -j 1 --out "$out/r" --reference "$out/ref" \
  >"$out/log" 2>&1 || { tail -20 "$out/log"; fail "reproduce-paper exited non-zero"; }
report=$out/r/report.md
for section in "Where this run agrees" "Fig. 1" "Fig. 2" "Fig. 3" "Fig. 4" "Fig. 5" "Model comparison" "How long each part took"; do
  grep -q "## $section" "$report" || fail "report lacks '$section'"
done
for fig in fig1-coordination fig2-dynamics fig2c-force fig3-scaling fig4-force-speed \
           fig5-v-of-z fig5-force-chains predict-D10 predict-D5; do
  [ -s "$out/r/figures/$fig.png" ] || fail "missing figure $fig.png"
  grep -q "figures/$fig.png" "$report" || fail "report does not show $fig.png"
done
grep -qiw "nan" "$report" && fail "a NaN in the report"
/usr/bin/python3 - "$out/r/summary.json" <<'PY' || fail "summary.json"
import json, math, sys
s = json.load(open(sys.argv[1]))
assert len(s["impacts"]) == 7, s["impacts"]
for i in s["impacts"]:
    assert math.isfinite(i["depth"]) and i["depth"] > 0 and math.isfinite(i["t_stop"]), i
b = s["bed"]
assert 0.5 < b["packing_fraction"] < 0.66 and 3 < b["coordination_mean"] < 7, b
# Every planned speed ran, and the summary says so (reproduce-paper passes its speed lists).
assert s["missing_impacts"] == {"D10": [], "D5": []}, s["missing_impacts"]
# Fig. 3's large-H end: each size's upper-half slope (clear of the floor) and the comparison.
for label in ("D = 10 d_g", "D = 5 d_g"):
    assert math.isfinite(s["scaling"][label]["slope_large_H"]), s["scaling"][label]
lo, hi = s["large_H_departure"]["shared_H_range"]
assert 0 < lo < hi, s["large_H_departure"]
for k, v in s["force_coefficients"].items():
    assert math.isfinite(v), (k, v)
# The predictive test (leave-one-out): six stopping forms scored for each size; the best one's
# errors are finite, and no better score hides behind it.
for label in ("D10", "D5"):
    h = s["holdout"][label]
    assert len(h["forms"]) == 6, h
    best = h["forms"][h["best"]]["mean_depth_error"]
    assert best is not None and math.isfinite(best) and best >= 0, h
    assert all(f["mean_depth_error"] is None or f["mean_depth_error"] >= best
               for f in h["forms"].values()), h
PY
grep -q "Predictive test (D10, leave-one-out over 4 speeds)" "$report" || fail "report lacks the D10 hold-out table"
grep -q "| the 1/3 law departs at larger H, more so for the smaller projectile |" "$report" ||
  fail "report lacks the large-H verdict"
[ "$(tail -n +2 "$out/r/fit/D10-holdout.csv" | wc -l)" = 24 ] || fail "D10-holdout.csv: expected 6 forms x 4 speeds"
[ "$(ls "$out/ref/traces" | grep -vc -- -chains)" = 7 ] || fail "reference traces"
[ -s "$out/ref/traces/D10-v2-chains.csv" ] || fail "no force chains in the reference copy"
# Resume: nothing left to do but the report.
"$root/scripts/reproduce-paper" --scale small --no-build -j 1 --out "$out/r" --reference "$out/ref" \
  >"$out/log2" 2>&1
[ "$(grep -c 'done (' "$out/log2")" = 7 ] || { cat "$out/log2"; fail "the second run did not skip the 7 impacts"; }
grep -q "is up to date" "$out/log2" || fail "the second run refitted unchanged traces"
# A later run: a new results folder, no bed, only the committed copy. Nothing is rerun; the
# fits, the report (every figure, the force chains included) and the summary use the copy.
"$root/scripts/reproduce-paper" --scale small --no-build --out "$out/later" --reference "$out/ref" \
  --parts D10,D5,fit,predict,report >"$out/log3" 2>&1 || { cat "$out/log3"; fail "the later run failed"; }
[ "$(grep -c 'done in an earlier run' "$out/log3")" = 7 ] || { cat "$out/log3"; fail "the later run did not reuse the 7 traces"; }
grep -q "on the 4 D10 traces" "$out/log3" || fail "the later run did not fit the 4 committed D10 traces"
for fig in fig1-coordination fig2-dynamics fig5-force-chains predict-D10; do
  [ -s "$out/later/figures/$fig.png" ] || fail "later run: missing figure $fig.png"
done
# The fits read the committed block means for every speed, so the later run's models are the
# first run's, to the last digit (full HDF5 traces beside block means would change them).
/usr/bin/python3 - "$out/r/fit" "$out/later/fit" <<'PY' || fail "the later run's models differ from the first run's"
import json, sys
for part in ("D10", "D5"):
    a, b = (json.load(open(f"{d}/{part}-model.json")) for d in sys.argv[1:])
    assert a["model"] == b["model"] and a["covariance"] == b["covariance"], part
    keys = ("h", "f", "parameters", "covariance", "rss", "bic")
    assert [[c.get(k) for k in keys] for c in a["candidates"]] == \
        [[c.get(k) for k in keys] for c in b["candidates"]], part
PY
/usr/bin/python3 - "$out/r/summary.json" "$out/later/summary.json" <<'PY' || fail "later summary"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
assert [(i["D"], i["v0"], i["depth"]) for i in a["impacts"]] == \
    [(i["D"], i["v0"], i["depth"]) for i in b["impacts"]], (a["impacts"], b["impacts"])
assert b["bed"]["grains"] == a["bed"]["grains"]
PY
echo "reproduce-paper small: ok"
