#!/usr/bin/env bash
# Every file of tests/fixtures/hostile/ (and a 100 MB one made here) is refused by `plan`: exit status 4,
# a message naming the file (and its line where a line is to blame), within 20 s, with no signal.
# Usage: hostile_inputs.sh EQUIVBENCH_EXE HOSTILE_DIR
set -euo pipefail
exe=$1 dir=$2
work=$(mktemp -d /tmp/eb_hostile_XXXXXX)
trap 'rm -rf "$work"' EXIT
{ echo "study: big"; head -c 100000000 /dev/zero | tr '\0' '#'; echo; } > "$work/huge-file.yaml"
no_line="alias-bomb.yaml empty.yaml huge-file.yaml"  # whole-file problems: no line to name
bad=0 n=0
for f in "$dir"/*.yaml "$work/huge-file.yaml"; do
  n=$((n + 1))
  name=$(basename "$f")
  rc=0
  timeout 20 "$exe" plan "$f" > "$work/out.txt" 2>&1 || rc=$?
  if [ $rc -eq 124 ]; then echo "$name: still running after 20 s" >&2; bad=1; continue; fi
  if [ $rc -ne 4 ]; then echo "$name: exit status $rc, expected 4 (invalid study)" >&2; head -5 "$work/out.txt" >&2; bad=1; continue; fi
  pattern="$f:"
  case " $no_line " in *" $name "*) ;; *) pattern="$f:[0-9]+:" ;; esac
  if ! grep -Eq "$pattern" "$work/out.txt"; then
    echo "$name: the message does not name the file${pattern##*:+:}" >&2; cat "$work/out.txt" >&2; bad=1; continue
  fi
  echo "$name: $(grep -E -m1 "$pattern" "$work/out.txt" | sed "s|$f|FILE|" | cut -c1-140)"
done
[ $bad -eq 0 ] || exit 1
echo "$n hostile files refused, each with its name, none hung or crashed"
