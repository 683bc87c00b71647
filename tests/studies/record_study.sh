#!/usr/bin/env bash
# Recorded demonstrations end to end: `equivbench record` drives the reference robot's teleoperator (the
# task's expert) through the robot protocol, and a study trains and evaluates on the recorded file
# (data.demos_files) instead of generating demonstrations. Usage: record_study.sh EQUIVBENCH FIXTURES_DIR
set -euo pipefail
exe="$1"
fixtures="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
"$exe" record --task object_cover --episodes 3 --out "$work/recorded.h5" --backend-param serve=bullet > record.log 2>&1 ||
  { cat record.log; exit 1; }
grep -q "3 demonstrations recorded" record.log || { cat record.log; exit 1; }
cat > study.yaml <<YAML
study: recorded
profile: smoke
methods_file: $fixtures/methods.yaml
seeds: [0]
episodes: 2
data: {demos: 3, pretrain: 2, demos_files: {object_cover: $work/recorded.h5}}
tasks: [object_cover]
methods: [knn]
setups: [original]
YAML
"$exe" run study.yaml --results "$work/results" --plain > run.log 2>&1 || { tail -40 run.log; exit 1; }
/usr/bin/python3 - "$work/results/recorded/results.sqlite" <<'PY'
import json, sqlite3, sys
db = sqlite3.connect(sys.argv[1])
rows = db.execute("select stage, status, outputs from cells").fetchall()
demos = [json.loads(o or "{}") for s, st, o in rows if s == "data" and "imported_from" in (o or "")]
assert demos and demos[0]["demos"] == 3, rows
assert all(st == "done" for s, st, o in rows), [(s, st) for s, st, o in rows]
episodes = db.execute("select count(*) from episodes e join cells c on e.cell_key = c.key where c.stage = 'eval' and c.method = 'knn' and e.reward is not null").fetchone()[0]
assert episodes == 2, episodes
print("a study trained on 3 recorded demonstrations and scored", episodes, "episodes")
PY
