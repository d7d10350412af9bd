# Blender side of bench/blender_compare: unwraps each OBJ of a folder with Blender's ABF++
# ("Angle Based" unwrap, margin 0), times the unwrap operator alone, and writes the result
# as OBJ for tools/uveval (OBJ both ways: Blender 3.4's glTF add-on fails with Debian 12's numpy). Run: blender -b --factory-startup -P blender_abf.py -- IN_DIR OUT_DIR
# Prints one JSON line per model: {"model", "faces", "seconds"}.
import json
import os
import sys
import time

import bpy

in_dir, out_dir = sys.argv[sys.argv.index("--") + 1:][:2]
os.makedirs(out_dir, exist_ok=True)

for name in sorted(os.listdir(in_dir)):
    if not name.endswith(".obj"):
        continue
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.obj_import(filepath=os.path.join(in_dir, name))
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    bpy.context.view_layer.objects.active = meshes[0]
    for o in meshes:
        o.select_set(True)
    faces = sum(len(o.data.polygons) for o in meshes)
    bpy.ops.object.mode_set(mode="EDIT")
    bpy.ops.mesh.select_all(action="SELECT")
    start = time.perf_counter()
    bpy.ops.uv.unwrap(method="ANGLE_BASED", margin=0.0)
    seconds = time.perf_counter() - start
    bpy.ops.object.mode_set(mode="OBJECT")
    bpy.ops.wm.obj_export(filepath=os.path.join(out_dir, name), export_uv=True, export_normals=False,
                          export_materials=False, apply_modifiers=False)
    print(json.dumps({"model": name[:-4], "faces": faces, "seconds": seconds}), flush=True)
