#!/usr/bin/env bash
# A full disk loses nothing: the fixture study runs on a small tmpfs mounted by the test, twice, at two
# sizes (one where a cell's own write fails, one so small that the results store fills first). Each run
# must stop with exit 1 and a message that says "no space left on device", record no cell as failed,
# leave no half-written entry in the cache, and, once space is freed (the tmpfs grown), the same command
# must finish and give the results of a run on a roomy disk, with no entry found damaged.
# Skipped (exit 77) where the test may not mount a tmpfs. Usage: full_disk.sh EQUIVBENCH_EXE FIXTURE_DIR FIXTURE_PLUGIN_DIR
set -euo pipefail
export PYTHONPATH="$(cd "$(dirname "${BASH_SOURCE[0]}")/../support" && pwd)${PYTHONPATH:+:$PYTHONPATH}"  # results_check.py
shopt -s nullglob
exe=$1 fixtures=$2 plugins=$3
work=$(mktemp -d /tmp/eb_full_disk_XXXXXX)
small=$work/small
mkdir -p "$small"
cleanup() { umount "$small" 2> /dev/null || true; rm -rf "$work"; }
trap cleanup EXIT
export EQUIVBENCH_PLUGIN_PATH=$plugins
study=$fixtures/studies/fixture.yaml
cd "$work"
if ! mount -t tmpfs -o size=64k tmpfs "$small" 2> mount.err; then
  echo "SKIPPED: cannot mount a tmpfs here ($(cat mount.err)); the full-disk guarantees are untested" >&2
  exit 77
fi
umount "$small"
"$exe" run "$study" --results "$work/roomy" -j 2 --plain > roomy.log 2>&1 || { cat roomy.log; exit 1; }
need_kb=$(du -sk "$work/roomy" | cut -f1)

for percent in 70 15; do
  size_kb=$((need_kb * percent / 100))
  mount -t tmpfs -o size=${size_kb}k tmpfs "$small"
  rc=0
  "$exe" run "$study" --results "$small" -j 2 --plain > full-$percent.log 2>&1 || rc=$?
  [ $rc -eq 1 ] || { cat full-$percent.log; echo "exit status $rc on a full disk (${size_kb} KiB), expected 1" >&2; exit 1; }
  grep -q "no space left on device" full-$percent.log ||
    { cat full-$percent.log; echo "the message does not say the disk is full" >&2; exit 1; }
  if [ -f "$small/fixture/results.sqlite" ]; then
    failed=$(sqlite3 "$small/fixture/results.sqlite" "SELECT COUNT(*) FROM cells WHERE status != 'done'")
    [ "$failed" -eq 0 ] || { cat full-$percent.log; echo "$failed cells recorded failed on a full disk" >&2; exit 1; }
  fi
  # every entry in place is whole: its manifest is there (the work directories are *.partial)
  for d in "$small"/cache/*/*/; do
    case $d in *.partial/) continue ;; esac
    [ -f "$d/done.json" ] || { echo "half-written entry promoted: $d" >&2; exit 1; }
  done
  mount -o remount,size=$((need_kb * 4))k "$small"
  "$exe" run "$study" --results "$small" -j 2 --plain > resumed-$percent.log 2>&1 ||
    { cat full-$percent.log resumed-$percent.log; echo "the resumed run failed" >&2; exit 1; }
  if grep -q "DAMAGED" resumed-$percent.log; then
    cat resumed-$percent.log; echo "the full disk left a damaged entry" >&2; exit 1
  fi
  python3 - "$work/roomy/fixture/report/results.csv" "$small/fixture/report/results.csv" <<'PY'
import sys
from results_check import assert_same_results
assert_same_results(sys.argv[1], sys.argv[2], "the resumed run (the reference: a run on a roomy disk)")
PY
  echo "full at ${size_kb} KiB ($percent % of what the study needs): $(grep -m1 'no space' full-$percent.log | cut -c1-160)"
  umount "$small"
done
echo "a full disk stops the run, records no failure, promotes nothing half-written, and the same command resumes"
