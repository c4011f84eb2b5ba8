#!/usr/bin/env bash
# Blender imports a run's BVH rig and animates it (scripts/check_blender.py): a manual check for
# machines with Blender (Debian: blender), not part of CTest, since Blender is not a dependency.
#   scripts/check_blender.sh ARCHIVE RUN [BUILD_DIR]
# Exits 77 when Blender is missing.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
archive="$1"
run="$2"
build="${3:-$root/build}"
command -v blender >/dev/null || { echo "check_blender: skipped: no blender on PATH (Debian: blender)"; exit 77; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$build/apps/synergy" export "$archive" "$run" --bvh "$work/rig.bvh"
/usr/bin/python3 - "$archive" "$run" "$work/expect.json" <<'EOF'
import json, sys
import h5py
path, run, out = sys.argv[1:]
with h5py.File(path, "r") as f:
    s = f["runs"][run]["syntheses"]["0"]
    dec = lambda v: v.decode() if isinstance(v, bytes) else v
    roles = [dec(r) for r in s["motion"]["roles"][()]]
    pos = s["motion"]["positions"][()]
    names = [dec(n) for n in s["chain"]["joint_names"][()]]
    hand = roles.index("end_effector")
    frames = sorted(set(range(0, pos.shape[0], max(1, pos.shape[0] // 10))) | {pos.shape[0] - 1})
    json.dump({"bones": names, "last_bone": names[-1],
               "frames": [[k, pos[k, hand, :].tolist()] for k in frames]}, open(out, "w"))
EOF
rc=0
blender -b --factory-startup --python-exit-code 1 --python "$root/scripts/check_blender.py" -- \
  "$work/rig.bvh" "$work/expect.json" >"$work/blender.log" 2>&1 || rc=$?
grep -E "^(ok|FAIL|blender) |Error" "$work/blender.log" || cat "$work/blender.log"
exit $rc
