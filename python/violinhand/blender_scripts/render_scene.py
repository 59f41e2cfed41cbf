"""Runs inside Blender's Python (the `bpy` module): imports a violinhand stage and renders it
with Cycles on the CPU in a small studio set-up, one PNG per frame.

    python render_scene.py STAGE SETTINGS.json OUT_DIR

SETTINGS: {"frames": [int, ...], "eye": [x, y, z], "target": [x, y, z] (Blender world, Z up,
metres), "lens_mm": float, "samples": int, "resolution": [w, h], "fps": the stage's rate}.
Writes frame_00000.png, frame_00001.png, ... in the order of "frames", printing one line
"rendered <frame> <path>" per frame as it is written, for the caller's progress bar.
"""

import json
import math
import os
import sys

import bpy
from mathutils import Vector

# Studio: a neutral grey background and a key light, a fill light and a rim light around the
# camera's line of sight (the classic three-point set-up), sized to a hand-scale subject.
BACKGROUND_RGB = (0.16, 0.16, 0.17)
KEY = {"azimuth_deg": 35.0, "elevation_deg": 40.0, "energy_w": 12.0, "size_m": 0.6}
FILL = {"azimuth_deg": -50.0, "elevation_deg": 15.0, "energy_w": 4.0, "size_m": 1.0}
RIM = {"azimuth_deg": 180.0, "elevation_deg": 50.0, "energy_w": 8.0, "size_m": 0.4}
LIGHT_DISTANCE_M = 0.8
FALLBACK_RGBA = (0.6, 0.6, 0.6, 1.0)


def look_at(obj, target):
    direction = Vector(target) - obj.location
    obj.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()


def add_area_light(name, spec, eye, target):
    target = Vector(target)
    view = (Vector(eye) - target).normalized()
    side = view.cross(Vector((0.0, 0.0, 1.0)))
    if side.length < 1e-6:
        side = Vector((1.0, 0.0, 0.0))
    side.normalize()
    azimuth = math.radians(spec["azimuth_deg"])
    elevation = math.radians(spec["elevation_deg"])
    horizontal = view * math.cos(azimuth) + side * math.sin(azimuth)
    direction = horizontal * math.cos(elevation) + Vector((0.0, 0.0, 1.0)) * math.sin(elevation)
    data = bpy.data.lights.new(name, type="AREA")
    data.energy = spec["energy_w"]
    data.size = spec["size_m"]
    light = bpy.data.objects.new(name, data)
    light.location = target + LIGHT_DISTANCE_M * direction.normalized()
    bpy.context.scene.collection.objects.link(light)
    look_at(light, target)


def set_up_studio(settings):
    scene = bpy.context.scene
    scene.render.engine = "CYCLES"
    scene.cycles.device = "CPU"
    scene.cycles.samples = int(settings["samples"])
    scene.cycles.use_denoising = True
    # OpenImageDenoise's fast mode: at preview sample counts it takes a frame from about 3.5 s
    # to 2 s (320x180, 8 samples, 2 CPU cores), with no loss that shows at that size.
    scene.cycles.denoising_quality = "FAST"
    scene.cycles.denoising_prefilter = "NONE"
    scene.render.resolution_x, scene.render.resolution_y = settings["resolution"]
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = "PNG"
    world = bpy.data.worlds.new("Studio")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (*BACKGROUND_RGB, 1.0)
    scene.world = world
    camera_data = bpy.data.cameras.new("Camera")
    camera_data.lens = settings["lens_mm"]
    camera_data.clip_start = 0.01
    camera = bpy.data.objects.new("Camera", camera_data)
    camera.location = Vector(settings["eye"])
    scene.collection.objects.link(camera)
    look_at(camera, settings["target"])
    scene.camera = camera
    for name, spec in (("Key", KEY), ("Fill", FILL), ("Rim", RIM)):
        add_area_light(name, spec, settings["eye"], settings["target"])
    for obj in scene.objects:
        if obj.type == "MESH" and not obj.material_slots:
            material = bpy.data.materials.new(obj.name + "_fallback")
            material.diffuse_color = FALLBACK_RGBA
            obj.data.materials.append(material)


def main(stage_path, settings_path, out_dir):
    with open(settings_path, encoding="utf-8") as f:
        settings = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.wm.usd_import(filepath=stage_path)
    set_up_studio(settings)
    scene = bpy.context.scene
    # Blender's importer keeps the scene's own rate; the stage's is passed in.
    scene.render.fps, scene.render.fps_base = round(settings["fps"]), 1.0
    # Frames are numbered in render order so that encoders read an unbroken sequence.
    for index, frame in enumerate(settings["frames"]):
        scene.frame_set(int(frame))
        path = os.path.join(out_dir, f"frame_{index:05d}.png")
        scene.render.filepath = path
        bpy.ops.render.render(write_still=True)
        print(f"rendered {int(frame)} {path}", flush=True)


if __name__ == "__main__":
    # Under the `blender` executable the script's own arguments follow "--".
    args = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else sys.argv[1:]
    main(*args[:3])
