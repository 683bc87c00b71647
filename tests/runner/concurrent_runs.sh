#!/usr/bin/env bash
# Two runs at once on one results root (two terminals, two Slurm jobs on a shared file system): the
# fixture study started twice in parallel, every cell slowed so that they overlap. Both must finish
# cleanly, no cell may be failed in the store, each cell is computed once (the other run waits for it
# and imports it), the results equal a run alone, and the later run warns that the two ask for more
# threads than the machine has cores. Then a second study that shares cells runs beside
# the first. Usage: concurrent_runs.sh EQUIVBENCH_EXE FIXTURE_DIR FIXTURE_PLUGIN_DIR
set -euo pipefail
export PYTHONPATH="$(cd "$(dirname "${BASH_SOURCE[0]}")/../support" && pwd)${PYTHONPATH:+:$PYTHONPATH}"  # results_check.py
exe=$1 fixtures=$2 plugins=$3
work=$(mktemp -d /tmp/eb_concurrent_XXXXXX)
trap 'rm -rf "$work"' EXIT
export EQUIVBENCH_PLUGIN_PATH=$plugins
export EQUIVBENCH_RUNS_DIR=$work/runs  # the machine's registry of runs, apart from other tests' runs
study=$fixtures/studies/fixture.yaml
cd "$work"
"$exe" run "$study" --results "$work/alone" -j 2 --plain > alone.log 2>&1 || { cat alone.log; exit 1; }

export EQUIVBENCH_TEST_CELL_DELAY_MS=400
"$exe" run "$study" --results "$work/shared" -j 2 --plain > one.log 2>&1 & one=$!
"$exe" run "$study" --results "$work/shared" -j 2 --plain > two.log 2>&1 & two=$!
rc1=0; rc2=0
wait $one || rc1=$?
wait $two || rc2=$?
[ $rc1 -eq 0 ] && [ $rc2 -eq 0 ] || { cat one.log two.log; echo "exit statuses $rc1 and $rc2, expected 0 and 0" >&2; exit 1; }
grep -q "BUSY" one.log two.log || { cat one.log two.log; echo "the two runs never met on a cell: the test proves nothing" >&2; exit 1; }
# two -j 2 runs each ask for every core: the later one says so, naming the other
grep -q "other equivbench run on this machine: pid [0-9]* (fixture" one.log two.log ||
  { cat one.log two.log; echo "neither run warned that together they ask for more threads than cores" >&2; exit 1; }
python3 - "$work" <<'PY'
import sys
from results_check import assert_same_results, failed_cells
work = sys.argv[1]
failed = failed_cells(f"{work}/shared/fixture/results.sqlite")
assert not failed, f"failed cells in the store: {failed}"
n = assert_same_results(f"{work}/alone/fixture/report/results.csv", f"{work}/shared/fixture/report/results.csv",
                        "the concurrent runs (the reference: a run alone)")
print(f"{n} result rows equal a run alone's; no failed cell")
PY
ran1=$(grep -c "^\[.*done   " one.log || true); ran2=$(grep -c "^\[.*done   " two.log || true)
cells=$(grep -o -m1 "[0-9]* cells (" alone.log | grep -o "^[0-9]*")
[ $((ran1 + ran2)) -eq "$cells" ] || { echo "$ran1 + $ran2 cells computed for $cells: some twice" >&2; exit 1; }
echo "two runs at once: $ran1 + $ran2 = $cells cells computed once each, the rest imported"

# Two different studies that share the data, pre-training and training cells (the second evaluates four
# episodes instead of three), started at the same moment on a fresh root: both finish cleanly, nothing
# is failed, and each ends with the rows it has when the two run one after the other.
unset EQUIVBENCH_TEST_CELL_DELAY_MS
sed -e 's/^episodes: 3$/episodes: 4/' -e 's/^study: fixture$/study: fixture_four/' \
    -e "s|methods_file: ../methods.yaml|methods_file: $fixtures/methods.yaml|" "$study" > four.yaml
grep -q '^episodes: 4' four.yaml
"$exe" run four.yaml --results "$work/alone" -j 2 --plain > alone-four.log 2>&1 || { cat alone-four.log; exit 1; }
export EQUIVBENCH_TEST_CELL_DELAY_MS=400
"$exe" run "$study" --results "$work/pair" -j 2 --plain > pair-three.log 2>&1 & one=$!
"$exe" run four.yaml --results "$work/pair" -j 2 --plain > pair-four.log 2>&1 & two=$!
rc1=0; rc2=0
wait $one || rc1=$?
wait $two || rc2=$?
[ $rc1 -eq 0 ] && [ $rc2 -eq 0 ] ||
  { cat pair-three.log pair-four.log; echo "exit statuses $rc1 and $rc2, expected 0 and 0" >&2; exit 1; }
grep -q "BUSY" pair-three.log pair-four.log ||
  { cat pair-three.log pair-four.log; echo "the two studies never met on a shared cell" >&2; exit 1; }
python3 - "$work" <<'PY'
import sys
from results_check import assert_same_results, failed_cells
work = sys.argv[1]
for name in ("fixture", "fixture_four"):
    failed = failed_cells(f"{work}/pair/{name}/results.sqlite")
    assert not failed, f"{name}: failed cells in the store: {failed}"
    assert_same_results(f"{work}/alone/{name}/report/results.csv", f"{work}/pair/{name}/report/results.csv",
                        f"{name}, run at once with the other study (the reference: one after the other)")
print("two studies at once: the same rows as one after the other, no failed cell")
PY
