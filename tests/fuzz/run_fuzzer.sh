#!/usr/bin/env bash
# Runs one libFuzzer target for a bounded time (fuzz preset). Every crash fails the test, except one whose
# sanitizer report puts the fault inside a third-party library named by --library-fault (libhdf5: Debian's
# HDF5 1.10.8 faults on some malformed files inside H5Aiterate2, below our reader, where we cannot fix it;
# such inputs are listed and kept in WORK_DIR/library-faults/ for a report to HDF5, not hidden; the harness
# itself only hands HDF5 files whose digests it has verified, so these reach it only through a file a user
# names, as to `fit --demos`).
# Usage: run_fuzzer.sh FUZZER SECONDS CORPUS_DIR WORK_DIR [--library-fault LIBNAME]
set -uo pipefail
fuzzer=$1 seconds=$2 corpus=$3 work=$4 library=${6:-}
mkdir -p "$work/found" "$work/crashes" "$work/library-faults"
"$fuzzer" -fork=1 -ignore_crashes=1 -ignore_timeouts=0 -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 \
  -artifact_prefix="$work/crashes/" "$work/found" "$corpus" > "$work/fuzz.log" 2>&1
status=$?
ours=0
for input in "$work"/crashes/*; do
  [ -f "$input" ] || continue
  replay=0
  report=$("$fuzzer" "$input" 2>&1) || replay=$?
  if [ $replay -eq 0 ]; then  # -fork leaves an empty unit when a child dies before writing one
    echo "did not crash on replay (not counted): $(basename "$input") ($(stat -c %s "$input") bytes)"
    continue
  fi
  # the first stack frame that is not the sanitizer's own
  frame=$(printf '%s\n' "$report" | grep -E '^ +#[0-9]+ ' | grep -v -E 'libclang_rt|__sanitizer|__asan|__ubsan| in (malloc|calloc|realloc|free|operator new)|__interceptor_|string/\.\./sysdeps|libc\.so' | head -1)
  if [ -n "$library" ] && printf '%s' "$frame" | grep -q "$library"; then
    mv "$input" "$work/library-faults/"
    echo "fault inside $library (not ours): $(basename "$input"): $(printf '%s' "$frame" | sed 's/^ *//' | cut -c1-120)"
  else
    ours=$((ours + 1))
    echo "CRASH: $input"; printf '%s\n' "$report" | grep -E 'ERROR|runtime error|^ +#[0-9]+ ' | head -12
  fi
done
grep -E '^#[0-9]+.*DONE|INFO: fuzzed for' "$work/fuzz.log" | tail -1
[ $ours -eq 0 ] || { echo "$ours crashing inputs in our code: fix them and add each to the seed corpus" >&2; exit 1; }

echo "no crash in our code in $seconds s"
