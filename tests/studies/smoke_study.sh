#!/usr/bin/env bash
# The smoke profile of every shipped study, end to end (all methods, tasks and setups at toy sizes):
# every table cell is filled or counted as failed, and a second run does no work and writes the
# identical report. Usage: smoke_study.sh EQUIVBENCH STUDIES_DIR [KEEP_REPORT_DIR]
# KEEP_REPORT_DIR: where to leave a copy of the report (the browser test renders it).
set -euo pipefail
exe="$1"
studies="$2"
keep="${3:-}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$exe" run "$studies/smoke.yaml" --results "$work" --plain > "$work/run1.log" 2>&1 || { tail -40 "$work/run1.log"; exit 1; }
report="$work/smoke/report"
for f in report.md report.html results.json results.csv episodes.csv; do test -s "$report/$f"; done
if [ -n "$keep" ]; then rm -rf "$keep"; mkdir -p "$keep"; cp -r "$report/." "$keep/"; fi
# every artefact, task, method and setup has a cell: filled, or its failures counted
python3 - "$report/results.json" "$studies" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
cells = r["tables"]
assert cells, "no table cells"
for c in cells:
    filled = c["n"] > 0
    counted = c["failed"] >= c["expected"] - c["episodes"]
    assert filled or counted, c
    assert c["episodes"] + c["failed"] >= c["expected"], c
arts = {c["artefact"] for c in cells}
assert arts == {"fig5", "fig6", "table1"}, arts
methods = {c["method"] for c in cells}
expected = {"equivact", "equivact_text", "pointnet_bc", "pointnet_bc_aug", "pointcontrast_bc", "pointcontrast_aug_bc",
            "pointcontrast_twin_bc", "pointcontrast_twin_aug_bc", "equivact_no_pretrain", "equivact_no_equiv", "equivact_no_equiv_aug", "oracle"}
assert methods == expected, methods
print(len(cells), "cells, all filled or counted")
PY
cp "$report/report.md" "$work/first.md"
cp "$report/results.csv" "$work/first.csv"
"$exe" run "$studies/smoke.yaml" --results "$work" --plain > "$work/run2.log" 2>&1
grep -q "0 cells ran, 0 imported from the cache" "$work/run2.log" || { cat "$work/run2.log"; exit 1; }
cmp "$work/first.md" "$report/report.md"
cmp "$work/first.csv" "$report/results.csv"
echo "smoke study: end to end, and a second run did no work and wrote the identical report"
