#!/usr/bin/env bash
# A cell killed by SIGTERM from outside the runner (what Slurm does to every process of a preempted or
# requeued job, the cells' own process groups included, in no set order) is stopped, not failed: the run
# ends as interrupted (exit 130) with no failed cell in the store, and the same command then completes
# to the results of an uninterrupted run. The cell is signalled alone, so the runner always sees its
# death before any signal of its own: the order under which Slurm's requeue left a cell failed.
# Usage: cell_stopped_from_outside.sh EQUIVBENCH_EXE FIXTURE_DIR FIXTURE_PLUGIN_DIR
set -euo pipefail
export PYTHONPATH="$(cd "$(dirname "${BASH_SOURCE[0]}")/../support" && pwd)${PYTHONPATH:+:$PYTHONPATH}"  # results_check.py
exe=$1 fixtures=$2 plugins=$3
work=$(mktemp -d /tmp/eb_stopped_XXXXXX)
trap 'rm -rf "$work"' EXIT
export EQUIVBENCH_PLUGIN_PATH=$plugins
study=$fixtures/studies/fixture.yaml
cd "$work"
"$exe" run "$study" --results "$work/straight" -j 2 --plain > straight.log 2>&1 || { cat straight.log; exit 1; }

EQUIVBENCH_TEST_CELL_DELAY_MS=2000 "$exe" run "$study" --results "$work/stopped" -j 2 --plain > stopped.log 2>&1 &
runner=$!
cell=""
for _ in $(seq 1 200); do  # one of this run's evaluation cells (other tests run cells beside it)
  cell=$(pgrep -f "exec-cell $work/stopped/cache/eval/" | head -1 || true)
  [ -n "$cell" ] && break
  sleep 0.1
done
[ -n "$cell" ] || { kill "$runner"; cat stopped.log; echo "no evaluation cell was seen running" >&2; exit 1; }
kill -TERM "$cell"
status=0
wait "$runner" || status=$?
[ "$status" -eq 130 ] || { cat stopped.log; echo "the run exited $status, not 130 (interrupted)" >&2; exit 1; }
grep -q "a signal from outside the runner" stopped.log || { cat stopped.log; echo "no line names the stop" >&2; exit 1; }
python3 - "$work/stopped/fixture/results.sqlite" <<'PY'
import sys
from results_check import failed_cells
failed = failed_cells(sys.argv[1])
assert not failed, f"a cell stopped from outside was recorded failed: {failed}"
PY
"$exe" run "$study" --results "$work/stopped" -j 2 --plain > resumed.log 2>&1 || { cat resumed.log; exit 1; }
python3 - "$work/straight/fixture/report/results.csv" "$work/stopped/fixture/report/results.csv" <<'PY'
import sys
from results_check import assert_same_results
n = assert_same_results(sys.argv[1], sys.argv[2], "the resumed run (the reference: an uninterrupted run)")
print(f"a cell stopped from outside: the run interrupted, nothing failed, {n} result rows equal after resuming")
PY
