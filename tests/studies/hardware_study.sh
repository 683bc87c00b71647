#!/usr/bin/env bash
# The shipped hardware study at the smoke profile, end to end on the reference robot (every cell starts
# and stops its own robot server), and its per-episode rewards equal those of the same protocol on
# Bullet (table1-real-protocol.yaml). Usage: hardware_study.sh EQUIVBENCH STUDIES_DIR
set -euo pipefail
exe="$1"
studies="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for s in table1-hardware table1-real-protocol; do
  "$exe" run "$studies/$s.yaml" --profile smoke --results "$work" --plain > "$work/$s.log" 2>&1 || { tail -40 "$work/$s.log"; exit 1; }
done
/usr/bin/python3 - "$work" <<'PY'
import sqlite3, sys
def rewards(study):
    db = sqlite3.connect(f"{sys.argv[1]}/{study}/results.sqlite")
    q = ("select c.task, c.method, c.setup, e.episode, e.reward, e.failure from episodes e "
         "join cells c on e.cell_key = c.key where c.stage = 'eval'")
    return {r[:4]: r[4:] for r in db.execute(q)}
robot, sim = rewards("table1-hardware"), rewards("table1-real-protocol")
assert robot.keys() == sim.keys(), (len(robot), len(sim))
diff = [(k, robot[k], sim[k]) for k in robot if robot[k] != sim[k]]
assert not diff, diff[:5]
assert all(v[0] is not None for v in robot.values()), "an episode has no reward"
print(len(robot), "episodes on the reference robot, each equal to its Bullet episode")
PY
