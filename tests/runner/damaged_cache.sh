#!/usr/bin/env bash
# Damaged cache entries are never trusted: after a run of the fixture study, a flipped byte in a
# checkpoint, a truncated dataset and a file replaced by hand are found when a cell is about to read
# them (a study that evaluates four episodes instead of three reuses the damaged training and data
# cells), each named in a DAMAGED line, moved aside, and computed again; the results then equal those of
# a clean run. A damaged evaluation entry is found when it is imported into a fresh store.
# Usage: damaged_cache.sh EQUIVBENCH_EXE FIXTURE_DIR FIXTURE_PLUGIN_DIR
set -euo pipefail
export PYTHONPATH="$(cd "$(dirname "${BASH_SOURCE[0]}")/../support" && pwd)${PYTHONPATH:+:$PYTHONPATH}"  # results_check.py
exe=$1 fixtures=$2 plugins=$3
work=$(mktemp -d /tmp/eb_damaged_XXXXXX)
trap 'rm -rf "$work"' EXIT
export EQUIVBENCH_PLUGIN_PATH=$plugins
cd "$work"
sed -e 's/^episodes: 3$/episodes: 4/' -e 's/^study: fixture$/study: fixture_four/' \
    -e "s|methods_file: ../methods.yaml|methods_file: $fixtures/methods.yaml|" "$fixtures/studies/fixture.yaml" > four.yaml
grep -q '^episodes: 4' four.yaml
"$exe" run "$fixtures/studies/fixture.yaml" --results "$work/r" -j 2 --plain > first.log 2>&1 || { cat first.log; exit 1; }
"$exe" run four.yaml --results "$work/clean" -j 2 --plain > clean.log 2>&1 || { cat clean.log; exit 1; }

# the damage: one entry of each kind
python3 - "$work/r/cache" <<'PY'
import glob, json, os, sys
cache = sys.argv[1]
def entry(stage, pred):
    for d in sorted(glob.glob(f"{cache}/{stage}/*/")):
        done = json.load(open(d + "done.json"))
        for rel in done["files"]:
            if pred(rel): return d + rel
    raise SystemExit(f"no {stage} entry to damage")
dataset = entry("data", lambda r: r.endswith(".h5"))
with open(dataset, "r+b") as f: f.truncate(os.path.getsize(dataset) // 2)          # truncated
ckpts = sorted(glob.glob(f"{cache}/train/*/*")); ckpts = [c for c in ckpts if not c.endswith(("done.json", "cell.json", ".jsonl"))]
with open(ckpts[0], "r+b") as f: b = bytearray(f.read()); b[len(b) // 2] ^= 0x40; f.seek(0); f.write(b)  # one flipped byte
with open(ckpts[-1], "w") as f: f.write("policy seed 0\n# edited by hand\n")                           # replaced
print("damaged:", dataset, ckpts[0], ckpts[-1], sep="\n  ")
PY
"$exe" run four.yaml --results "$work/r" -j 2 --plain > four.log 2>&1 || { cat four.log; exit 1; }
grep "DAMAGED" four.log
[ "$(grep -c DAMAGED four.log)" -ge 2 ] || { cat four.log; echo "expected the damaged entries to be reported" >&2; exit 1; }
grep -q "DAMAGED.*bytes, done.json says" four.log       # the truncated (or replaced) file, by its size
grep -q "DAMAGED.*content differs" four.log              # the flipped byte, by its digest
ls -d "$work"/r/cache/*/*.damaged-* > /dev/null          # kept for inspection
python3 - "$work/clean/fixture_four/report/results.csv" "$work/r/fixture_four/report/results.csv" <<'PY'
import sys
from results_check import assert_same_results
assert_same_results(sys.argv[1], sys.argv[2], "the run after the damage (the reference: a clean run)")
print("results after redoing the damaged cells equal a clean run's")
PY

# an evaluation entry damaged, then imported into a fresh store of the same study
all_episodes=("$work"/r/cache/eval/*/episodes.json)  # a glob, not ls | head: pipefail and SIGPIPE
episodes=${all_episodes[0]}
sed -i 's/"reward"/"rewarD"/' "$episodes"
rm -rf "$work/r/fixture_four"
"$exe" run four.yaml --results "$work/r" -j 2 --plain > import.log 2>&1 || { cat import.log; exit 1; }
grep -q "DAMAGED.*episodes.json" import.log || { cat import.log; echo "the damaged evaluation entry was imported" >&2; exit 1; }
echo "every damaged entry was found, named, set aside and recomputed"
