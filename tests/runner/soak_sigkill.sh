#!/usr/bin/env bash
# Soak: a study killed with SIGKILL at KILLS random moments (seeded), resumed after each, ends with
# exactly the per-episode rewards of an uninterrupted run, no duplicate or missing episode row, and no cell
# process outliving its killed runner. Long with a real study, so it carries the ctest label `soak` and
# `./test.sh` leaves it out: `ctest --preset soak` (studies/smoke.yaml, 20 kills).
# Usage: soak_sigkill.sh EQUIVBENCH_EXE STUDY KILLS [MAX_SECONDS_BETWEEN_KILLS]
set -euo pipefail
exe=$1 study=$2 kills=$3 max_wait=${4:-20}
work=$(mktemp -d /tmp/eb_soak_XXXXXX)
trap 'pkill -KILL -f "exec-cell $work" 2> /dev/null || true; rm -rf "$work"' EXIT
cd "$work"
start=$(date +%s)
"$exe" run "$study" --results "$work/straight" -j 2 --plain > straight.log 2>&1 || { tail -20 straight.log; exit 1; }
straight_s=$(( $(date +%s) - start ))
echo "uninterrupted run: ${straight_s} s"
waits=$(python3 -c "import random; r = random.Random(20261216); print(' '.join(f'{r.uniform(0.5, $max_wait):.2f}' for _ in range($kills)))")
round=0
for wait_s in $waits; do
  round=$((round + 1))
  "$exe" run "$study" --results "$work/killed" -j 2 --plain >> killed.log 2>&1 & runner=$!
  sleep "$wait_s"
  if ! kill -0 $runner 2> /dev/null; then
    wait $runner || true
    echo "round $round: the run had finished before its kill at ${wait_s} s"
    break
  fi
  kill -KILL $runner
  wait $runner 2> /dev/null || true
  sleep 1  # PR_SET_PDEATHSIG delivers the children's SIGKILL at once; give the kernel a moment
  if pgrep -f "exec-cell $work/killed" > /dev/null; then
    echo "round $round: cell processes outlived their killed runner:" >&2; pgrep -af "exec-cell $work/killed" >&2; exit 1
  fi
  echo "round $round: killed at ${wait_s} s; no cell process left"
done
"$exe" run "$study" --results "$work/killed" -j 2 --plain >> killed.log 2>&1 || { tail -20 killed.log; exit 1; }
name=$(basename "$(dirname "$(ls -d "$work"/straight/*/results.sqlite)")")
python3 - "$work/straight/$name/results.sqlite" "$work/killed/$name/results.sqlite" <<'PY'
import sqlite3, sys
def episodes(path):
    db = sqlite3.connect(path)
    rows = db.execute("SELECT cell_key, episode, reward, steps, failure FROM episodes ORDER BY cell_key, episode").fetchall()
    failed = db.execute("SELECT COUNT(*) FROM cells WHERE status != 'done'").fetchone()[0]
    return rows, failed
a, fa = episodes(sys.argv[1])
b, fb = episodes(sys.argv[2])
assert len(set((r[0], r[1]) for r in b)) == len(b), "duplicate episode rows"
assert a == b, f"episodes differ from the uninterrupted run ({len(a)} vs {len(b)} rows)"
assert fa == fb, f"failed cells differ: {fa} vs {fb}"
print(f"{len(b)} episode rows equal the uninterrupted run's, no duplicate, no missing")
PY
echo "$round kills survived"
