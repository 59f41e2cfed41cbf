"""The performance as a USD stage: a UsdSkel hand on a violin, with the bow, for usdview.

Stage layout (Y up, metres, one time code per frame)::

    /Violinist              SkelRoot, defaultPrim; the notes under violinhand:notes:*
        Looks/              UsdPreviewSurface materials: skin, wood, ebony, string, bow
        ViolinFrame         Xform = ViolinToWorld: everything below is in the violin frame
            LeftHand        Skeleton (wrist, per digit three joints and the pad point "tip")
                Motion      SkelAnimation, bound on the Skeleton by skel:animationSource
            HandBody/*      one rounded segment per bone, rigidly skinned to its joint
            Instrument/*    body, neck, fingerboard, bridge, scroll, pegs, four strings
            Bow             Xform, time-sampled from the performance's bow pose
                Stick, Hair, Frog

Bow frame (the frame bow_pose maps into the violin frame): origin on the hair at the frog,
+x along the hair toward the tip, +z from the hair toward the stick, metres.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Protocol

import numpy as np
from pxr import Gf, Sdf, Usd, UsdGeom, UsdShade, UsdSkel, UsdUtils, Vt

from violinhand import _core, files, geometry
from violinhand.checks import check_fps

__all__ = [
    "SUPPORTED_EXTENSIONS",
    "PerformanceLike",
    "build_stage",
    "check_output_path",
    "note_contacts",
    "write_usd",
]

SUPPORTED_EXTENSIONS = (".usda", ".usdc", ".usdz")

ROOT_PATH = Sdf.Path("/Violinist")
FRAME_PATH = ROOT_PATH.AppendChild("ViolinFrame")
SKELETON_PATH = FRAME_PATH.AppendChild("LeftHand")
ANIMATION_PATH = SKELETON_PATH.AppendChild("Motion")
HAND_BODY_PATH = FRAME_PATH.AppendChild("HandBody")
INSTRUMENT_PATH = FRAME_PATH.AppendChild("Instrument")
BOW_PATH = FRAME_PATH.AppendChild("Bow")
LOOKS_PATH = ROOT_PATH.AppendChild("Looks")
NOTES_NAMESPACE = "violinhand:notes:"
STRING_NAMES = ("G", "D", "A", "E")

# Colours (linear RGB) of the materials.
COLOURS = {
    "Skin": (0.80, 0.56, 0.43),
    "Wood": (0.45, 0.17, 0.04),
    "Ebony": (0.03, 0.025, 0.02),
    "String": (0.70, 0.70, 0.66),
    "BowStick": (0.22, 0.09, 0.03),
    "BowHair": (0.92, 0.90, 0.84),
}
SOUNDING_STRING_COLOUR = (1.0, 0.45, 0.05)


class NotesLike(Protocol):
    onset_s: np.ndarray
    duration_s: np.ndarray
    pitch: np.ndarray
    string: np.ndarray
    finger: np.ndarray
    position: np.ndarray


class PerformanceLike(Protocol):
    """What the writer reads from a violinhand.Performance (see DESIGN.md)."""

    fps: float
    time: np.ndarray
    wrist_position: np.ndarray
    wrist_orientation: np.ndarray
    finger_angles: np.ndarray
    thumb_angles: np.ndarray
    bow_pose: np.ndarray
    bow_string: np.ndarray
    notes: NotesLike


def check_output_path(path: str | os.PathLike[str]) -> Path:
    """Raise before any work if a stage cannot be written at `path` (see
    violinhand.files.check_output_path)."""
    return files.check_output_path(path, SUPPORTED_EXTENSIONS)


def write_usd(
    performance: PerformanceLike,
    path: str | os.PathLike[str],
    *,
    hand: _core.Hand | None = None,
    violin: _core.Violin | None = None,
) -> Path:
    """Write `performance` as a USD stage; the format follows the extension (.usda, .usdc,
    .usdz). The file appears complete or not at all: it is written beside the target under a
    temporary name and renamed. The same input gives a byte-identical .usda. `hand`: a hand
    model (None = the adult hand); `violin`: a violinhand.Violin (None = the default)."""
    target = check_output_path(path)
    stage = build_stage(performance, hand=hand, violin=violin)
    with files.atomic_output(target) as temporary:
        if target.suffix.lower() == ".usdz":
            with tempfile.TemporaryDirectory(dir=target.parent, prefix=".usdz-") as scratch:
                layer_path = os.path.join(scratch, f"{target.stem}.usdc")
                _export(stage, layer_path)
                if not UsdUtils.CreateNewUsdzPackage(Sdf.AssetPath(layer_path), temporary):
                    raise OSError(f"could not package {str(target)!r} as usdz")
        else:
            _export(stage, temporary)
    return target


def _export(stage: Usd.Stage, path: str) -> None:
    if not stage.GetRootLayer().Export(path):
        raise OSError(f"USD could not write {path!r}")


def build_stage(
    performance: PerformanceLike,
    *,
    hand: _core.Hand | None = None,
    violin: _core.Violin | None = None,
) -> Usd.Stage:
    """The performance as an in-memory USD stage (see the module's docstring)."""
    violin = violin if violin is not None else _core.Violin()
    fps = check_fps(performance.fps, "performance.fps")
    time = np.asarray(performance.time, dtype=np.float64)
    if time.ndim != 1 or time.size == 0:
        raise ValueError(f"performance.time must be a non-empty (N,) array, got {time.shape}")
    if not (np.all(np.isfinite(time)) and np.all(np.diff(time) > 0)):
        raise ValueError("performance.time must be finite and increasing")
    codes = np.round(time * fps, 6)
    frames = _core.skeleton_transforms(
        performance.wrist_position,
        performance.wrist_orientation,
        performance.finger_angles,
        performance.thumb_angles,
        hand=hand,
    )

    stage = Usd.Stage.CreateInMemory()
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    stage.SetTimeCodesPerSecond(fps)
    stage.SetFramesPerSecond(fps)
    stage.SetStartTimeCode(float(codes[0]))
    stage.SetEndTimeCode(float(codes[-1]))

    root = UsdSkel.Root.Define(stage, ROOT_PATH)
    stage.SetDefaultPrim(root.GetPrim())
    materials = _define_materials(stage)
    frame = UsdGeom.Xform.Define(stage, FRAME_PATH)
    frame.AddTransformOp().Set(_matrix(violin.violin_to_world()))
    skeleton = _define_skeleton(stage, frames, codes, hand)
    _define_hand_body(stage, skeleton, frames, hand, materials["Skin"])
    strings = _define_instrument(stage, violin, materials)
    _light_sounding_strings(strings, np.asarray(performance.bow_string), codes)
    _define_bow(stage, np.asarray(performance.bow_pose, dtype=np.float64), codes, materials)
    _record_notes(root.GetPrim(), performance, violin)
    return stage


def note_contacts(performance: PerformanceLike, violin: _core.Violin | None = None) -> np.ndarray:
    """World position (M, 3) of each note's contact, metres: a stopped note's stop point (the
    top of the pressed string under the pad), an open string's point under the bow's hair at
    the note's middle frame."""
    violin = violin if violin is not None else _core.Violin()
    notes = performance.notes
    to_world = violin.violin_to_world()
    time = np.asarray(performance.time, dtype=np.float64)
    bow_pose = np.asarray(performance.bow_pose, dtype=np.float64)
    contacts = np.empty((len(notes.pitch), 3))
    for i, (pitch, string, finger) in enumerate(
        zip(notes.pitch, notes.string, notes.finger, strict=True)
    ):
        semitones = int(pitch) - violin.open_pitch_midi[int(string)]
        if int(finger) > 0:
            point = violin.stop_point(int(string), semitones).pad_target
        else:
            middle = notes.onset_s[i] + 0.5 * notes.duration_s[i]
            frame = int(np.argmin(np.abs(time - middle)))
            point = _string_point_under_hair(violin, int(string), bow_pose[frame])
        contacts[i] = to_world[:3, :3] @ point + to_world[:3, 3]
    return contacts


def _string_point_under_hair(violin: _core.Violin, string: int, bow_pose: np.ndarray) -> np.ndarray:
    """The point of the string's centre line nearest to the hair's line (violin frame)."""
    nut = violin.string_point(string, 0.0)
    direction = violin.string_direction(string)
    hair_origin = bow_pose[:3, 3]
    hair_direction = bow_pose[:3, 0]
    # Closest points of two lines: solve for the parameter along the string.
    w = nut - hair_origin
    b = direction @ hair_direction
    denominator = 1.0 - b * b
    if denominator < 1e-12:  # hair parallel to the string: no single crossing
        along = -(w @ direction)
    else:
        along = (b * (w @ hair_direction) - (w @ direction)) / denominator
    bridge = violin.string_point(string, violin.string_length_m)
    along = float(np.clip(along, 0.0, np.linalg.norm(bridge - nut)))
    return nut + along * direction


def _record_notes(prim: Usd.Prim, performance: PerformanceLike, violin: _core.Violin) -> None:
    notes = performance.notes
    columns: Sequence[tuple[str, Any, Any]] = (
        ("onset", Sdf.ValueTypeNames.DoubleArray, Vt.DoubleArray),
        ("duration", Sdf.ValueTypeNames.DoubleArray, Vt.DoubleArray),
        ("pitch", Sdf.ValueTypeNames.IntArray, Vt.IntArray),
        ("string", Sdf.ValueTypeNames.IntArray, Vt.IntArray),
        ("finger", Sdf.ValueTypeNames.IntArray, Vt.IntArray),
        ("position", Sdf.ValueTypeNames.IntArray, Vt.IntArray),
    )
    sources = {
        "onset": notes.onset_s,
        "duration": notes.duration_s,
        "pitch": notes.pitch,
        "string": notes.string,
        "finger": notes.finger,
        "position": notes.position,
    }
    count = len(sources["pitch"])
    for name, type_name, array_type in columns:
        dtype = np.float64 if array_type is Vt.DoubleArray else np.int32
        values = np.asarray(sources[name], dtype=dtype)
        if values.shape != (count,):
            raise ValueError(
                f"performance.notes arrays must all have shape ({count},) like pitch; "
                f"{name} has {values.shape}"
            )
        attribute = prim.CreateAttribute(NOTES_NAMESPACE + name, type_name, custom=True)
        attribute.Set(array_type.FromNumpy(values))
    contact = prim.CreateAttribute(
        NOTES_NAMESPACE + "contact", Sdf.ValueTypeNames.Point3dArray, custom=True
    )
    contact.Set(Vt.Vec3dArray.FromNumpy(note_contacts(performance, violin)))


def _matrix(m: np.ndarray) -> Gf.Matrix4d:
    """A column-vector transform (p' = M p) as USD's row-vector Gf.Matrix4d."""
    return Gf.Matrix4d(np.asarray(m, dtype=np.float64).T.tolist())


# --- Skeleton and hand -------------------------------------------------------------------


def _define_skeleton(
    stage: Usd.Stage, frames: dict[str, np.ndarray], codes: np.ndarray, hand: _core.Hand | None
) -> UsdSkel.Skeleton:
    joints = _core.skeleton_joint_paths(hand=hand)
    skeleton = UsdSkel.Skeleton.Define(stage, SKELETON_PATH)
    skeleton.CreateJointsAttr(joints)
    # Rest and bind pose: the performance's first frame.
    rest = _local_matrices(frames["translations"][0], frames["rotations"][0])
    skeleton.CreateRestTransformsAttr(Vt.Matrix4dArray.FromNumpy(rest))
    bind = np.ascontiguousarray(np.transpose(frames["skeleton_transforms"][0], (0, 2, 1)))
    skeleton.CreateBindTransformsAttr(Vt.Matrix4dArray.FromNumpy(bind))

    animation = UsdSkel.Animation.Define(stage, ANIMATION_PATH)
    animation.CreateJointsAttr(joints)
    translations = animation.CreateTranslationsAttr()
    rotations = animation.CreateRotationsAttr()
    scales = animation.CreateScalesAttr()
    t = frames["translations"].astype(np.float32)
    # Gf quaternions are stored imaginary part first: (x, y, z, w).
    q = np.ascontiguousarray(frames["rotations"][:, :, [1, 2, 3, 0]].astype(np.float32))
    ones = Vt.Vec3hArray.FromNumpy(np.ones((len(joints), 3), dtype=np.float16))
    for i, code in enumerate(codes.tolist()):
        translations.Set(Vt.Vec3fArray.FromNumpy(t[i]), code)
        rotations.Set(Vt.QuatfArray.FromNumpy(q[i]), code)
        scales.Set(ones, code)
    binding = UsdSkel.BindingAPI.Apply(skeleton.GetPrim())
    binding.CreateAnimationSourceRel().SetTargets([ANIMATION_PATH])
    return skeleton


def _local_matrices(translations: np.ndarray, rotations: np.ndarray) -> np.ndarray:
    """Row-vector 4x4 matrices (J, 4, 4) from translations (J, 3) and quaternions (J, 4)."""
    out = np.zeros((len(translations), 4, 4))
    for j, (p, q) in enumerate(zip(translations, rotations, strict=True)):
        rotation = Gf.Matrix3d(Gf.Rotation(Gf.Quatd(q[0], Gf.Vec3d(*q[1:]))))
        out[j, :3, :3] = np.array(rotation)
        out[j, 3, :3] = p
        out[j, 3, 3] = 1.0
    return out


def _define_hand_body(
    stage: Usd.Stage,
    skeleton: UsdSkel.Skeleton,
    frames: dict[str, np.ndarray],
    hand: _core.Hand | None,
    material: UsdShade.Material,
) -> None:
    bind = frames["skeleton_transforms"][0]
    UsdGeom.Xform.Define(stage, HAND_BODY_PATH)
    for name, joint, (points, counts, indices) in geometry.hand_segment_meshes(hand):
        # Points at the bind pose in skeleton space, so geomBindTransform is the identity.
        points = geometry.transform_points(points, bind[joint])
        mesh = _define_part(
            stage, HAND_BODY_PATH.AppendChild(name), (points, counts, indices), material
        )
        binding = UsdSkel.BindingAPI.Apply(mesh.GetPrim())
        binding.CreateSkeletonRel().SetTargets([skeleton.GetPath()])
        binding.CreateJointIndicesPrimvar(constant=True, elementSize=1).Set(Vt.IntArray([joint]))
        binding.CreateJointWeightsPrimvar(constant=True, elementSize=1).Set(Vt.FloatArray([1.0]))
        binding.CreateGeomBindTransformAttr().Set(Gf.Matrix4d(1.0))


def _define_mesh(
    stage: Usd.Stage, path: Sdf.Path, points: np.ndarray, counts: np.ndarray, indices: np.ndarray
) -> UsdGeom.Mesh:
    mesh = UsdGeom.Mesh.Define(stage, path)
    mesh.CreatePointsAttr(Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(points, dtype=np.float32)))
    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.asarray(counts, dtype=np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(np.asarray(indices, dtype=np.int32)))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    low, high = points.min(axis=0), points.max(axis=0)
    mesh.CreateExtentAttr(Vt.Vec3fArray([Gf.Vec3f(*low.tolist()), Gf.Vec3f(*high.tolist())]))
    return mesh


# --- Instrument ----------------------------------------------------------------------------


def _define_instrument(
    stage: Usd.Stage, violin: _core.Violin, materials: dict[str, UsdShade.Material]
) -> list[UsdGeom.Mesh]:
    UsdGeom.Xform.Define(stage, INSTRUMENT_PATH)
    for name, (mesh, material) in geometry.instrument_meshes(violin).items():
        _define_part(stage, INSTRUMENT_PATH.AppendChild(name), mesh, materials[material])
    strings_path = INSTRUMENT_PATH.AppendChild("Strings")
    UsdGeom.Xform.Define(stage, strings_path)
    return [
        _define_part(stage, strings_path.AppendChild(name), mesh, materials["String"])
        for name, mesh in zip(STRING_NAMES, geometry.string_meshes(violin), strict=True)
    ]


def _define_part(
    stage: Usd.Stage, path: Sdf.Path, mesh_data: geometry.Mesh, material: UsdShade.Material
) -> UsdGeom.Mesh:
    mesh = _define_mesh(stage, path, *mesh_data)
    colour = material.GetPrim().GetName()
    mesh.CreateDisplayColorPrimvar().Set([COLOURS[colour]])
    UsdShade.MaterialBindingAPI.Apply(mesh.GetPrim()).Bind(material)
    return mesh


def _light_sounding_strings(
    strings: list[UsdGeom.Mesh], bow_string: np.ndarray, codes: np.ndarray
) -> None:
    """A string's displayColor turns to the sounding colour while the bow plays it, keyed
    at the frames where that changes (held across a frame, not blended)."""
    if bow_string.ndim != 2 or len(bow_string) != len(codes):
        raise ValueError(f"performance.bow_string must have shape (N, 2), got {bow_string.shape}")
    for s, mesh in enumerate(strings):
        sounding = np.any(bow_string == s, axis=1)
        attribute = mesh.GetDisplayColorPrimvar().GetAttr()
        rest = attribute.Get()
        lit = Vt.Vec3fArray([SOUNDING_STRING_COLOUR])
        changes = np.flatnonzero(np.diff(sounding.astype(np.int8))) + 1
        attribute.Set(lit if sounding[0] else rest, float(codes[0]))
        for i in changes.tolist():
            attribute.Set(lit if sounding[i - 1] else rest, float(codes[i - 1]))
            attribute.Set(lit if sounding[i] else rest, float(codes[i]))


# --- Bow -----------------------------------------------------------------------------------


def _define_bow(
    stage: Usd.Stage,
    bow_pose: np.ndarray,
    codes: np.ndarray,
    materials: dict[str, UsdShade.Material],
) -> None:
    if bow_pose.shape != (len(codes), 4, 4):
        raise ValueError(f"performance.bow_pose must have shape (N, 4, 4), got {bow_pose.shape}")
    if not np.all(np.isfinite(bow_pose)):
        raise ValueError("performance.bow_pose must be finite")
    bow = UsdGeom.Xform.Define(stage, BOW_PATH)
    op = bow.AddTransformOp()
    rows = np.ascontiguousarray(np.transpose(bow_pose, (0, 2, 1)))
    for i, code in enumerate(codes.tolist()):
        op.Set(Gf.Matrix4d(rows[i].tolist()), code)
    for name, (mesh, material) in geometry.bow_meshes().items():
        _define_part(stage, BOW_PATH.AppendChild(name), mesh, materials[material])


# --- Materials -----------------------------------------------------------------------------


def _define_materials(stage: Usd.Stage) -> dict[str, UsdShade.Material]:
    UsdGeom.Scope.Define(stage, LOOKS_PATH)
    settings = {
        "Skin": {"roughness": 0.55, "metallic": 0.0},
        "Wood": {"roughness": 0.35, "metallic": 0.0},
        "Ebony": {"roughness": 0.3, "metallic": 0.0},
        "String": {"roughness": 0.25, "metallic": 1.0},
        "BowStick": {"roughness": 0.4, "metallic": 0.0},
        "BowHair": {"roughness": 0.8, "metallic": 0.0},
    }
    materials = {}
    for name, values in settings.items():
        material = UsdShade.Material.Define(stage, LOOKS_PATH.AppendChild(name))
        shader = UsdShade.Shader.Define(stage, material.GetPath().AppendChild("Surface"))
        shader.CreateIdAttr("UsdPreviewSurface")
        colour = shader.CreateInput("diffuseColor", Sdf.ValueTypeNames.Color3f)
        if name == "String":
            # The strings read their colour from displayColor, which lights up while sounding.
            reader = UsdShade.Shader.Define(stage, material.GetPath().AppendChild("DisplayColor"))
            reader.CreateIdAttr("UsdPrimvarReader_float3")
            reader.CreateInput("varname", Sdf.ValueTypeNames.String).Set("displayColor")
            reader.CreateInput("fallback", Sdf.ValueTypeNames.Float3).Set(Gf.Vec3f(*COLOURS[name]))
            colour.ConnectToSource(
                reader.ConnectableAPI(),
                "result",
                UsdShade.AttributeType.Output,
                Sdf.ValueTypeNames.Float3,
            )
        else:
            colour.Set(Gf.Vec3f(*COLOURS[name]))
        shader.CreateInput("roughness", Sdf.ValueTypeNames.Float).Set(values["roughness"])
        shader.CreateInput("metallic", Sdf.ValueTypeNames.Float).Set(values["metallic"])
        surface = shader.CreateOutput("surface", Sdf.ValueTypeNames.Token)
        material.CreateSurfaceOutput().ConnectToSource(surface)
        materials[name] = material
    return materials
