"""Runs inside Blender's Python (the `bpy` module): imports a violinhand stage with Blender's
own USD importer and reports what Blender plays, as JSON, so that the package can check it.

    python playback.py STAGE REQUEST.json REPORT.json

REQUEST: {"frames": [int, ...], "bones": [name, ...], "objects": [name, ...]}. REPORT: the
scene's frame range and rate, the frames at which each animated object has keys, every
armature's bones, each requested bone's head and each requested object's origin in Blender's
world (Z up, metres) at each requested frame, and each mesh's skinning (armature modifier,
vertex groups) and materials (base colour of the Principled BSDF, or the viewport colour).
"""

import json
import sys

import bpy


def principled_base_color(material):
    if material.use_nodes and material.node_tree:
        for node in material.node_tree.nodes:
            if node.type == "BSDF_PRINCIPLED":
                return list(node.inputs["Base Color"].default_value)
    return list(material.diffuse_color)


def mesh_report(obj):
    armatures = [m.object.name for m in obj.modifiers if m.type == "ARMATURE" and m.object]
    materials = [
        {"name": slot.material.name, "base_color": principled_base_color(slot.material)}
        for slot in obj.material_slots
        if slot.material is not None
    ]
    return {
        "name": obj.name,
        "armatures": armatures,
        "vertex_groups": [group.name for group in obj.vertex_groups],
        "vertex_count": len(obj.data.vertices),
        "materials": materials,
        "color_attributes": [attribute.name for attribute in obj.data.color_attributes],
    }


def main(stage_path, request_path, report_path):
    with open(request_path, encoding="utf-8") as f:
        request = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.usd_import(filepath=stage_path)
    scene = bpy.context.scene
    armatures = [obj for obj in scene.objects if obj.type == "ARMATURE"]
    report = {
        "frame_start": scene.frame_start,
        "frame_end": scene.frame_end,
        "fps": scene.render.fps / scene.render.fps_base,
        "armatures": {arm.name: [bone.name for bone in arm.data.bones] for arm in armatures},
        "meshes": [mesh_report(obj) for obj in scene.objects if obj.type == "MESH"],
        "animated_objects": sorted(
            obj.name for obj in scene.objects if obj.animation_data and obj.animation_data.action
        ),
        "keyframes": {
            obj.name: sorted(
                {
                    round(k.co.x, 6)
                    for c in obj.animation_data.action.fcurves
                    for k in c.keyframe_points
                }
            )
            for obj in scene.objects
            if obj.animation_data and obj.animation_data.action
        },
        "heads": {},
        "origins": {},
    }
    for frame in request["frames"]:
        scene.frame_set(int(frame))
        depsgraph = bpy.context.evaluated_depsgraph_get()
        heads = {}
        for arm in armatures:
            evaluated = arm.evaluated_get(depsgraph)
            for name in request["bones"]:
                bone = evaluated.pose.bones.get(name)
                if bone is not None:
                    heads[name] = list(evaluated.matrix_world @ bone.head)
        report["heads"][str(int(frame))] = heads
        report["origins"][str(int(frame))] = {
            name: list(scene.objects[name].evaluated_get(depsgraph).matrix_world.translation)
            for name in request.get("objects", [])
            if name in scene.objects
        }
    with open(report_path, "w", encoding="utf-8") as f:
        json.dump(report, f)


if __name__ == "__main__":
    # Under the `blender` executable the script's own arguments follow "--".
    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    main(*args[:3])
