# Checks a `shoal export --gltf` file in Blender (run headless by `make test-blender`):
#
#   blender -b --python-exit-code 1 --python viewer/film/blender_check.py -- FILE.glb NODES.json
#
# NODES.json is what `shoal export --nodes-json` wrote beside the file: the recording's node
# positions at every exported frame, read by the library's recording reader. The script
# imports the file with Blender's own glTF importer and checks that
#   - there is one armature per exported fish (named as the fishes are),
#   - each fish's action spans the exported frames (frame k = exported frame k, the scene's
#     frame rate set to the recording's),
#   - every joint's world position at every frame matches the recorded node within 1e-3 body
#     lengths,
# and prints the figures on lines starting FIGURE. Any failed check raises, which
# --python-exit-code 1 turns into exit status 1.
import json
import sys

import numpy

# Blender 3.4's glTF importer uses numpy.bool, which newer numpy removed.
if not hasattr(numpy, "bool"):
    numpy.bool = bool

import bpy  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1 :]
glb, nodes_json = args[0], args[1]
ref = json.load(open(nodes_json))
times = ref["times"]
n = len(times)
fps = round((n - 1) / (times[-1] - times[0])) if n > 1 else 24

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = fps
scene.render.fps_base = 1.0
bpy.ops.import_scene.gltf(filepath=glb)

armatures = {o.name: o for o in bpy.data.objects if o.type == "ARMATURE"}
fishes = ref["fishes"]
names = [f["name"] for f in fishes]
missing = [x for x in names if x not in armatures]
print(f"FIGURE blender_armatures {len(armatures)} (fishes {len(names)}, others: {sorted(set(armatures) - set(names))})")
assert not missing, f"no armature for {missing}"
fish_arms = [armatures[x] for x in names]
assert len(fish_arms) == len(fishes), "armature count differs from the fish count"

ranges = set()
for a in fish_arms:
    act = a.animation_data.action if a.animation_data else None
    assert act is not None, f"{a.name} has no action"
    ranges.add(tuple(round(x, 6) for x in act.frame_range))
print(f"FIGURE blender_action_frame_ranges {sorted(ranges)} exported_frames {n}")
assert ranges == {(0.0, float(n - 1))}, f"action frame ranges {ranges}, expected (0, {n - 1})"

colored = [o.name for o in bpy.data.objects if o.type == "MESH" and o.name.startswith("fish") and len(o.data.color_attributes) > 0]
print(f"FIGURE blender_fish_meshes_with_vertex_colors {len(colored)}")

worst = (0.0, None)
checked = 0
for k in range(n):
    scene.frame_set(k)
    for f, a in zip(fishes, fish_arms):
        nodes = f["nodes"][k]
        if nodes is None:
            continue
        bl = f["body_length"]
        m = a.matrix_world
        for j in range(23):
            pb = a.pose.bones[f"{f['name']} node {j}"]
            p = m @ pb.head
            e = max(abs(p[c] - nodes[j][c]) for c in range(3)) / bl
            checked += 1
            if e > worst[0]:
                worst = (e, f"{f['name']} node {j} frame {k}")
print(f"FIGURE blender_joint_error_max_bl {worst[0]:.3g} at {worst[1]} ({checked} joint positions over {n} frames)")
assert worst[0] < 1e-3, f"joint position error {worst[0]} BL at {worst[1]}"
print("blender check: ok")
