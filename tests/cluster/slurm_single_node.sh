#!/usr/bin/env bash
# End to end on a real (single-node, private) Slurm: `submit --slurm` chains one job array per stage
# and a merge job; the merged report equals an uninterrupted run's. Then a preempted task: an evaluation
# array task requeued by `scontrol requeue` while it runs is started again, resumes its shard, and the
# merged results still equal the uninterrupted run's, with no duplicate row. Needs root (slurmd).
# Usage: slurm_single_node.sh EQUIVBENCH_EXE FIXTURE_DIR FIXTURE_PLUGIN_DIR SOURCE_DIR
set -euo pipefail
export PYTHONPATH="$(cd "$(dirname "${BASH_SOURCE[0]}")/../support" && pwd)${PYTHONPATH:+:$PYTHONPATH}"  # results_check.py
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
wait_for_queue() {
  for _ in $(seq 1 400); do
    [ -z "$(squeue -h -o %i 2>/dev/null)" ] && return 0
    sleep 1
  done
  echo "jobs still queued after 400 s:" >&2; squeue >&2; exit 1
}
wait_for_queue
report=$work/sharded/fixture/report/results.csv
[ -f "$report" ] || { echo "the merge job wrote no report" >&2; cat "$work"/sharded/fixture/slurm/logs/* >&2; exit 1; }
[ -z "$(ls "$work/sharded/fixture/shards" | grep -v '\.sqlite' | grep -v -- '-wal$' | grep -v -- '-shm$')" ]
python3 - "$work/straight/fixture/report/results.csv" "$report" <<'PY'
import sys
from results_check import assert_same_results
n = assert_same_results(sys.argv[1], sys.argv[2], "the sharded run (the reference: an uninterrupted run)")
print(f"{n} result rows equal the uninterrupted run's")
PY

# Preemption: slow cells so that an evaluation task is caught running, requeue it, and let it finish.
grep -q -- "--requeue" "$work/sharded/fixture/slurm/eval.sbatch" || { echo "the job scripts do not ask for requeue" >&2; exit 1; }
export EQUIVBENCH_TEST_CELL_DELAY_MS=1500
"$exe" submit "$study" --slurm --shards 2 --cpus-per-task 1 --results "$work/requeued" > submit2.log
task=""
for _ in $(seq 1 300); do
  task=$(squeue -h -t R -o "%i %j" 2>/dev/null | awk '$2 ~ /-eval$/ {print $1; exit}')
  [ -n "$task" ] && break
  sleep 0.5
done
[ -n "$task" ] || { echo "no evaluation task was seen running" >&2; squeue >&2; exit 1; }
sleep 3  # into its shard: some cells done, one running
scontrol requeue "$task"
echo "requeued $task while it ran"
wait_for_queue
restarts=$(scontrol show job "$task" 2>/dev/null | grep -o 'Restarts=[0-9]*' | cut -d= -f2)
[ "${restarts:-0}" -ge 1 ] || { echo "task $task was not restarted (Restarts=${restarts:-?})" >&2; exit 1; }
report=$work/requeued/fixture/report/results.csv
[ -f "$report" ] || { echo "the merge job wrote no report after the requeue" >&2; cat "$work"/requeued/fixture/slurm/logs/* >&2; exit 1; }
python3 - "$work/straight/fixture/report/results.csv" "$report" "$work/requeued/fixture/results.sqlite" <<'PY'
import sys
from results_check import assert_same_results, duplicate_episodes, failed_cells
n = assert_same_results(sys.argv[1], sys.argv[2], "the requeued run (the reference: an uninterrupted run)")
dup = duplicate_episodes(sys.argv[3])
assert not dup, f"duplicate episode rows: {dup}"
failed = len(failed_cells(sys.argv[3]))
assert failed == 0, f"{failed} cells failed after the requeue"
print(f"after a requeue: {n} result rows equal the uninterrupted run's, no duplicate, nothing failed")
PY
