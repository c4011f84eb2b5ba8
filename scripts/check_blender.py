# Imports a synergy BVH rig into Blender and checks that it animates as a skeleton: an armature with
# a bone per joint, rotation curves that change, and the hand (the last bone's tail) where the
# archive's positions put it at every checked frame. Run by scripts/check_blender.sh:
#   blender -b --factory-startup --python scripts/check_blender.py -- RIG.bvh EXPECT.json
# EXPECT.json: {"bones": [names], "last_bone": name, "frames": [[frame, [x, y, z] trunk metres], ...]}
import builtins
import json
import sys

import bpy

bvh, expect_path = sys.argv[sys.argv.index("--") + 1:]
expect = json.load(open(expect_path))
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


# Debian 12's Blender 3.4 runs on Python 3.11, whose open() no longer takes mode 'rU', which its
# BVH importer still passes: strip the 'U' (a bug of that Blender with that Python, not of the file).
_open = builtins.open
builtins.open = lambda file, mode="r", *a, **k: _open(file, mode.replace("U", ""), *a, **k)

bpy.ops.wm.read_factory_settings(use_empty=True)
# Blender's defaults for BVH: Y up, -Z forward, so Blender (X, Y, Z) = BVH (X, -Z, Y).
bpy.ops.import_anim.bvh(filepath=bvh, global_scale=1.0, frame_start=1, use_fps_scale=False,
                        rotate_mode="NATIVE", axis_forward="-Z", axis_up="Y")
armatures = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
check(len(armatures) == 1, f"one armature imported ({len(armatures)})")
arm = armatures[0]
names = [b.name for b in arm.data.bones]
check(all(n in names for n in expect["bones"]), f"bones {names} hold {expect['bones']}")
action = arm.animation_data.action if arm.animation_data else None
check(action is not None, "the armature has an action")
moving = 0
for fc in action.fcurves:
    if "rotation" in fc.data_path:
        values = [k.co[1] for k in fc.keyframe_points]
        if values and max(values) - min(values) > 1e-3:
            moving += 1
check(moving >= 3, f"{moving} rotation curves change over the motion")

worst = 0.0
for frame, hand in expect["frames"]:
    bpy.context.scene.frame_set(frame + 1)
    tail = arm.matrix_world @ arm.pose.bones[expect["last_bone"]].tail
    # trunk (x, y, z) -> BVH (y, z, x) -> Blender (y, -x, z)
    want = (hand[1], -hand[0], hand[2])
    worst = max(worst, sum((tail[i] - want[i]) ** 2 for i in range(3)) ** 0.5)
check(worst < 1e-4, f"the hand is where the archive says at {len(expect['frames'])} frames ({worst * 1e3:.4f} mm off)")
print(f"blender {bpy.app.version_string}: {len(failures)} failure(s)")
if failures:
    raise SystemExit(1)  # with --python-exit-code 1, Blender exits 1
