#!/usr/bin/env bash
# `equivbench views` compares one Rot scene's first cloud with the same scene's under the turned camera:
# with (almost) no turn the two agree to the point-draw noise, and over Box Closing's turns the fixed
# camera sees a cloud several times farther away than that noise (another side of the box).
# Usage: views.sh EQUIVBENCH_EXE
set -euo pipefail
"$1" views --task box_close --episodes 6 --json > /tmp/eb_views_$$.json
python3 - /tmp/eb_views_$$.json <<'PY'
import json, math, sys
rows = json.load(open(sys.argv[1]))
small = [r for r in rows if abs(math.sin(math.radians(r["yaw_deg"]) / 2)) < 0.02]
assert small, "no episode with a yaw near 0 among the first six: pick others"
for r in small:
    assert r["centroid_shift"] < 0.02 and r["chamfer"] < 2 * r["chamfer_two_draws"], f"no turn, yet the views differ: {r}"
turned = [r for r in rows if r not in small]
chamfer = sum(r["chamfer"] for r in turned) / len(turned)
noise = sum(r["chamfer_two_draws"] for r in turned) / len(turned)
assert chamfer > 2 * noise, f"turned views of the box as close as two point draws ({chamfer:.3f} vs {noise:.3f})"
print(f"no turn: shift {small[0]['centroid_shift']:.3f}; turned: chamfer {chamfer:.3f} against draws {noise:.3f} (mean radii)")
PY
rm -f /tmp/eb_views_$$.json
