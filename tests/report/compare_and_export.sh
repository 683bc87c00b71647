#!/usr/bin/env bash
# Two real runs of the fixture study and one with a shorter task horizon:
#  - episodes.csv and the episodes of results.json read back in Python to the rewards in the store, and
#    the learning curves to what the fixture policy reported (its losses and its metrics.jsonl);
#  - `compare` passes (exit 0) on the two identical runs and flags (exit 1) a cell the change moved,
#    and only cells it moved; a missing store is trouble (exit 2) with the path named.
# Usage: compare_and_export.sh EQUIVBENCH_EXE FIXTURE_DIR FIXTURE_PLUGIN_DIR
set -euo pipefail
exe=$1 fixtures=$2 plugins=$3
work=$(mktemp -d /tmp/eb_compare_XXXXXX)
trap 'rm -rf "$work"' EXIT
export EQUIVBENCH_PLUGIN_PATH=$plugins
study=$fixtures/studies/fixture.yaml
cd "$work"
for run in a b; do
  "$exe" run "$study" --results "$work/$run" -j 2 --plain > "$run.log" 2>&1 || { cat "$run.log"; exit 1; }
done
# the deliberate change: 4 control steps instead of 12
sed -e 's/horizon: 12/horizon: 4/' -e 's/^study: fixture$/study: fixture_short/' \
    -e "s|methods_file: ../methods.yaml|methods_file: $fixtures/methods.yaml|" "$study" > short.yaml
grep -q 'horizon: 4' short.yaml
"$exe" run short.yaml --results "$work/c" -j 2 --plain > c.log 2>&1 || { cat c.log; exit 1; }

python3 - "$work/a/fixture" <<'PY'
import csv, json, sqlite3, sys
root = sys.argv[1]
db = sqlite3.connect(f"{root}/results.sqlite")
stored = {(cell, ep): reward for cell, ep, reward in db.execute(
    "SELECT e.cell_key, e.episode, e.reward FROM episodes e JOIN cells c ON c.key = e.cell_key WHERE c.stage = 'eval'")}
with open(f"{root}/report/episodes.csv", newline="") as f:
    rows = list(csv.DictReader(f))
assert rows, "episodes.csv is empty"
seen = set()
for r in rows:
    key = (r["cell"], int(r["episode"]))
    assert key in stored, f"episodes.csv row {key} is not in the store"
    want = stored[key]
    got = float(r["reward"]) if r["reward"] else None
    assert got == want, f"{key}: episodes.csv says {got}, the store {want}"
    assert r["scene_psi"] != "", f"{key}: no sampled scene values"
    seen.add(key)
assert seen == set(stored), f"{len(set(stored) - seen)} stored episodes are missing from episodes.csv"
j = json.load(open(f"{root}/report/results.json"))
assert j["schema_version"] == 2
assert {(e["cell"], e["episode"]): e["reward"] for e in j["episodes"]} == stored
for t in j["tables"]:  # schema 1's fields are still there
    assert {"mean", "std", "ci95", "n", "unit", "seed_means"} <= set(t), t
    if t["n"]:
        lo, hi = t["ci"]
        assert 0 <= lo <= t["mean"] <= hi <= 1, t
print(f"{len(rows)} episodes read back to the store's rewards")
# learning curves: the losses the fixture policy reported (1/i at i/4) and the metric it wrote
curves = [c for c in j["curves"] if c["method"] == "faulty_ok" and c["stage"] == "train"]
assert len(curves) == 2, curves  # seeds 0 and 1
for c in curves:
    assert c["series"]["loss"] == [[i / 4, 1 / i] for i in range(1, 5)], c
    assert c["series"]["fixture_metric"] == [[1.0, 0.5]], c  # the torn second line is skipped
PY

set +e
"$exe" compare "$work/a/fixture" "$work/b/fixture" > same.txt; same=$?
"$exe" compare "$work/a/fixture" "$work/c/fixture_short" --json changed.json > changed.txt; changed=$?
"$exe" compare "$work/a/fixture" "$work/nowhere" > /dev/null 2> missing.txt; missing=$?
# two methods of different names: B's kNN compared as A's do-nothing policy must differ where kNN reaches
"$exe" compare "$work/a/fixture" "$work/b/fixture" --match faulty_ok=knn --json matched.json > matched.txt; matched=$?
# two methods of one study: one store given twice compares the matched pair and nothing else
"$exe" compare "$work/a/fixture" "$work/a/fixture" --match faulty_ok=knn --json within.json > within.txt; within=$?
set -e
cat same.txt changed.txt
[ "$same" -eq 0 ] || { echo "identical runs: exit $same, expected 0" >&2; exit 1; }
grep -q 'no cell differs beyond noise (9 compared)' same.txt
[ "$changed" -eq 1 ] || { echo "changed horizon: exit $changed, expected 1" >&2; exit 1; }
[ "$missing" -eq 2 ] || { echo "missing store: exit $missing, expected 2" >&2; exit 1; }
grep -q "$work/nowhere: no results store" missing.txt
[ "$matched" -eq 1 ] || { cat matched.txt; echo "--match faulty_ok=knn: exit $matched, expected 1" >&2; exit 1; }
python3 - matched.json <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
pairs = {(x["method"], x["setup"]): x for x in c["cells"]}
assert ("faulty_ok", "original") in pairs and not any(m == "knn" for m, _ in pairs), sorted(pairs)
assert pairs[("faulty_ok", "original")]["significant"], pairs[("faulty_ok", "original")]
PY
[ "$within" -eq 1 ] || { cat within.txt; echo "one store, --match faulty_ok=knn: exit $within, expected 1" >&2; exit 1; }
python3 - within.json matched.json <<'PY'
import json, sys
within, across = (json.load(open(f)) for f in sys.argv[1:])
assert {x["method"] for x in within["cells"]} == {"faulty_ok"}, within["cells"]  # no cell against itself
assert not within["only_a"] and not within["only_b"], (within["only_a"], within["only_b"])
assert len(within["cells"]) == sum(x["method"] == "faulty_ok" for x in across["cells"]), within["cells"]
PY
python3 - changed.json <<'PY'
import json, sys
c = json.load(open(sys.argv[1]))
flagged = {(x["method"], x["setup"]) for x in c["cells"] if x["significant"]}
assert flagged, "the shorter horizon changed no cell"
for x in c["cells"]:
    if x["method"] == "faulty_ok":  # it never moves: the horizon cannot change its reward
        assert not x["significant"] and x["difference"] == 0, x
    if x["significant"]:
        assert abs(x["difference"]) > c["tolerance"] and (x["ci"][0] > 0 or x["ci"][1] < 0), x
print("flagged:", sorted(flagged))
PY
