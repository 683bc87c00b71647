#!/usr/bin/env bash
# End to end on a real (single-node, private) Slurm: `submit --slurm` chains one job array per stage
# and a merge job; the merged report equals an uninterrupted run's. Needs root (slurmd).
# Usage: slurm_single_node.sh EQUIVBENCH_EXE FIXTURE_DIR FIXTURE_PLUGIN_DIR SOURCE_DIR
set -euo pipefail
exe=$1 fixtures=$2 plugins=$3 src=$4
[ "$(id -u)" -eq 0 ] || { echo "this test starts slurmd and needs root" >&2; exit 1; }
work=$(mktemp -d /tmp/eb_slurm_XXXXXX)
cluster="$src/scripts/slurm-single-node.sh"
trap '"$cluster" stop "$work/slurm" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
"$cluster" start "$work/slurm"
export SLURM_CONF=$work/slurm/slurm.conf EQUIVBENCH_PLUGIN_PATH=$plugins
study=$fixtures/studies/fixture.yaml
cd "$work"
"$exe" run "$study" --results "$work/straight" -j 2 --plain > straight.log 2>&1 || { cat straight.log; exit 1; }
"$exe" submit "$study" --slurm --shards 2 --cpus-per-task 1 --results "$work/sharded" | tee submit.log
jobs=$(grep -o 'job [0-9]*' submit.log | wc -l)
[ "$jobs" -ge 5 ] || { echo "expected 5 jobs (4 stages and merge), got $jobs" >&2; exit 1; }
for _ in $(seq 1 300); do
  [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h -o %i)" ] || { echo "jobs still queued after 300 s:" >&2; squeue >&2; exit 1; }
report=$work/sharded/fixture/report/results.csv
[ -f "$report" ] || { echo "the merge job wrote no report" >&2; cat "$work"/sharded/fixture/slurm/logs/* >&2; exit 1; }
[ -z "$(ls "$work/sharded/fixture/shards" | grep -v '\.sqlite' | grep -v -- '-wal$' | grep -v -- '-shm$')" ]
python3 - "$work/straight/fixture/report/results.csv" "$report" <<'PY'
import csv, sys
def rows(path):
    out = list(csv.DictReader(open(path)))
    for r in out: r.pop("wall_s", None)
    return out
a, b = rows(sys.argv[1]), rows(sys.argv[2])
assert a and a == b, f"sharded results differ from the uninterrupted run ({len(a)} vs {len(b)} rows)"
print(f"{len(b)} result rows equal the uninterrupted run's")
PY
