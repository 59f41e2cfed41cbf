"""The USD writer, checked by USD itself: its validators, its skeleton evaluation (UsdSkel),
its skinning queries and its transform evaluation, on the performance violinhand.animate()
makes of the paper's piece 1 and on one built by forward kinematics alone
(tests/fk_performance.py), whose every fingertip is known without the motion code."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from pxr import Usd, UsdGeom, UsdShade, UsdSkel, UsdValidation

import violinhand
from fk_performance import fk_performance
from violinhand import usd

FINGER_NAMES = ["index", "middle", "ring", "little"]
PIECE_1 = Path(__file__).resolve().parent.parent / "examples" / "g_major_broken_octaves.musicxml"


def animated(hand: violinhand.Hand | None = None) -> violinhand.Performance:
    """The paper's piece 1 (G major in broken octaves) as violinhand.animate() plays it."""
    return violinhand.animate(PIECE_1, hand=hand, progress=False)


@pytest.fixture(scope="module", params=["animate", "fk"])
def make_performance(request) -> Callable[[], object]:
    """Makes the performance afresh on each call (the same input each time)."""
    return animated if request.param == "animate" else fk_performance


@pytest.fixture(scope="module")
def performance(make_performance):
    return make_performance()


@pytest.fixture(scope="module")
def stage_path(performance, tmp_path_factory) -> Path:
    return usd.write_usd(performance, tmp_path_factory.mktemp("stage") / "scale.usda")


@pytest.fixture(scope="module")
def stage(stage_path) -> Usd.Stage:
    opened = Usd.Stage.Open(str(stage_path))
    assert opened is not None
    return opened


def _skeleton_query(stage: Usd.Stage) -> tuple[UsdSkel.Cache, UsdSkel.SkeletonQuery]:
    root = UsdSkel.Root(stage.GetDefaultPrim())
    assert root, "the default prim is the SkelRoot"
    cache = UsdSkel.Cache()
    cache.Populate(root, Usd.PrimDefaultPredicate)
    skeletons = [p for p in Usd.PrimRange(root.GetPrim()) if p.IsA(UsdSkel.Skeleton)]
    assert len(skeletons) == 1
    return cache, cache.GetSkelQuery(UsdSkel.Skeleton(skeletons[0]))


def test_stage_metadata(stage, performance) -> None:
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.y
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert stage.GetTimeCodesPerSecond() == performance.fps
    assert stage.GetFramesPerSecond() == performance.fps
    assert stage.GetStartTimeCode() == 0.0
    assert stage.GetEndTimeCode() == len(performance.time) - 1
    assert stage.GetDefaultPrim().GetName() == "Violinist"


def test_usd_validators_report_no_errors(stage) -> None:
    registry = UsdValidation.ValidationRegistry()
    validators = registry.GetOrLoadAllValidators()
    assert any(v.GetMetadata().name.startswith("usdSkelValidators:") for v in validators)
    context = UsdValidation.ValidationContext(validators)
    errors = [
        f"{e.GetName()}: {e.GetMessage()}"
        for e in context.Validate(stage)
        if e.GetType() == UsdValidation.ValidationErrorType.Error
    ]
    assert errors == []


def test_validators_would_catch_a_missing_binding_api(stage_path, tmp_path) -> None:
    # The check above is only worth something if the validators see a broken skin.
    copy = tmp_path / "broken.usda"
    copy.write_bytes(stage_path.read_bytes())
    broken = Usd.Stage.Open(str(copy))
    broken.GetPrimAtPath(usd.HAND_BODY_PATH.AppendChild("index_distal")).RemoveAPI(
        UsdSkel.BindingAPI
    )
    context = UsdValidation.ValidationContext(
        UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
    )
    names = [e.GetName() for e in context.Validate(broken)]
    assert "MissingSkelBindingAPI" in names


def test_every_stopped_note_is_under_its_fingertip(stage, performance) -> None:
    """By Pixar's skeleton evaluation: at the middle of each stopped note, the tip joint of
    the note's finger is on the note's contact, and that contact is the violin model's stop
    point placed in the world."""
    _check_fingertips_on_contacts(stage, performance)


@pytest.mark.parametrize("make", [animated, fk_performance], ids=["animate", "fk"])
def test_a_smaller_hand_plays_the_same_notes(make, tmp_path) -> None:
    hand = violinhand.Hand.adult(0.8)
    if make is animated:  # NN mode with the adult hand's networks says so, and plays
        with pytest.warns(UserWarning, match="learned a hand"):
            performance = make(hand=hand)
    else:
        performance = make(hand=hand)
    stage = Usd.Stage.Open(str(usd.write_usd(performance, tmp_path / "small.usda", hand=hand)))
    _check_fingertips_on_contacts(stage, performance)
    _, query = _skeleton_query(stage)
    rest = np.array(query.GetSkeleton().GetRestTransformsAttr().Get())
    # The index's proximal phalanx, from its MCP to its PIP, is 0.8 x 39.8 mm long.
    pip = list(query.GetJointOrder()).index("wrist/index_mcp/index_pip")
    assert np.linalg.norm(rest[pip][3, :3]) == pytest.approx(0.8 * 0.0398, abs=1e-6)


def _notes(stage: Usd.Stage) -> dict[str, np.ndarray]:
    """The notes recorded on the stage's default prim, by name (onset, finger, contact...)."""
    root = stage.GetDefaultPrim()
    return {
        name: np.array(root.GetAttribute(f"{usd.NOTES_NAMESPACE}{name}").Get())
        for name in ("onset", "duration", "pitch", "string", "finger", "position", "contact")
    }


def _check_fingertips_on_contacts(stage: Usd.Stage, performance) -> None:
    _, query = _skeleton_query(stage)
    assert query.GetAnimQuery(), "the animation is bound"
    joints = [str(j).rsplit("/", 1)[-1] for j in query.GetJointOrder()]
    notes = _notes(stage)
    contact, finger = notes["contact"], notes["finger"]
    onset, duration = notes["onset"], notes["duration"]
    violin = violinhand.Violin()
    to_world = violin.violin_to_world()
    checked = 0
    for i in np.flatnonzero(finger > 0):
        code = round((onset[i] + 0.5 * duration[i]) * performance.fps)
        world = query.ComputeJointWorldTransforms(UsdGeom.XformCache(code))
        tip = np.array(
            world[joints.index(f"{FINGER_NAMES[finger[i] - 1]}_tip")].ExtractTranslation()
        )
        assert np.linalg.norm(tip - contact[i]) < 1e-3
        pitch, string = performance.notes.pitch[i], performance.notes.string[i]
        stop = violin.stop_point(string, pitch - violin.open_pitch_midi[string]).pad_target
        np.testing.assert_allclose(contact[i], to_world[:3, :3] @ stop + to_world[:3, 3], atol=1e-9)
        checked += 1
    assert checked == int(np.sum(performance.notes.finger > 0))


def test_open_string_contact_is_on_the_string_under_the_hair(stage, performance) -> None:
    """An open string's contact lies on the string's centre line where the hair, resting on
    the string, crosses it: the hair's line passes within the string's radius of it, and the
    shortest way from the contact to the hair is square to the string."""
    notes = _notes(stage)
    violin = violinhand.Violin()
    from_world = np.linalg.inv(violin.violin_to_world())
    open_notes = np.flatnonzero(notes["finger"] == 0)
    assert open_notes.size > 0
    for i in open_notes:
        local = from_world[:3, :3] @ notes["contact"][i] + from_world[:3, 3]
        string = performance.notes.string[i]
        nut = violin.string_point(string, 0.0)
        direction = violin.string_direction(string)
        along = (local - nut) @ direction
        assert 0.0 < along < violin.string_length_m
        np.testing.assert_allclose(local, nut + along * direction, atol=1e-9)
        frame = round((notes["onset"][i] + 0.5 * notes["duration"][i]) * performance.fps)
        pose = performance.bow_pose[frame]
        hair_origin, hair_direction = pose[:3, 3], pose[:3, 0]
        offset = local - hair_origin
        to_hair = (offset @ hair_direction) * hair_direction - offset
        radius = 0.5 * violin.string_diameter_m[string]
        assert np.linalg.norm(to_hair) <= radius + 5e-5
        assert abs(to_hair @ direction) < 1e-9


def test_time_codes_are_the_frames(stage, performance) -> None:
    _, query = _skeleton_query(stage)
    animation = UsdSkel.Animation(query.GetAnimQuery().GetPrim())
    expected = list(np.round(performance.time * performance.fps, 6))
    for attribute in (
        animation.GetTranslationsAttr(),
        animation.GetRotationsAttr(),
        animation.GetScalesAttr(),
    ):
        assert attribute.GetTimeSamples() == expected


def test_bow_is_time_sampled_and_placed_by_its_pose(stage, performance) -> None:
    bow = UsdGeom.Xformable(stage.GetPrimAtPath(usd.BOW_PATH))
    ops = bow.GetOrderedXformOps()
    assert len(ops) == 1
    assert len(ops[0].GetAttr().GetTimeSamples()) == len(performance.time)
    to_world = violinhand.Violin().violin_to_world()
    for frame in (0, len(performance.time) // 2, len(performance.time) - 1):
        world = UsdGeom.XformCache(frame).GetLocalToWorldTransform(bow.GetPrim())
        # USD's matrices act on row vectors: transpose to compare with p' = M p.
        np.testing.assert_allclose(
            np.array(world).T, to_world @ performance.bow_pose[frame], atol=1e-9
        )


def test_every_hand_mesh_is_rigidly_skinned_and_follows_its_bone(stage, performance) -> None:
    cache, query = _skeleton_query(stage)
    root = UsdSkel.Root(stage.GetDefaultPrim())
    bindings = cache.ComputeSkelBindings(root, Usd.PrimDefaultPredicate)
    assert len(bindings) == 1
    targets = bindings[0].GetSkinningTargets()
    meshes = [
        p for p in Usd.PrimRange(stage.GetPrimAtPath(usd.HAND_BODY_PATH)) if p.IsA(UsdGeom.Mesh)
    ]
    assert {t.GetPrim().GetPath() for t in targets} == {m.GetPath() for m in meshes}
    for mesh in meshes:
        skinning = cache.GetSkinningQuery(mesh)
        assert skinning, mesh.GetPath()
        assert skinning.IsRigidlyDeformed()
        assert UsdShade.MaterialBindingAPI(mesh).ComputeBoundMaterial()[0].GetPath().name == "Skin"
    # The pad point lies on the surface of the skinned distal segment (within the mesh's
    # resolution), for the finger sounding a note.
    i = int(np.flatnonzero(performance.notes.finger > 0)[0])
    code = round(
        (performance.notes.onset_s[i] + 0.5 * performance.notes.duration_s[i]) * performance.fps
    )
    distal = stage.GetPrimAtPath(
        usd.HAND_BODY_PATH.AppendChild(f"{FINGER_NAMES[performance.notes.finger[i] - 1]}_distal")
    )
    skinning = cache.GetSkinningQuery(distal)
    transforms = query.ComputeSkinningTransforms(code)
    points = UsdGeom.Mesh(distal).GetPointsAttr().Get()
    assert skinning.ComputeSkinnedPoints(transforms, points, code)
    world = UsdGeom.XformCache(code).GetParentToWorldTransform(query.GetSkeleton().GetPrim())
    skinned = np.array([world.Transform(p) for p in points])
    contact = np.array(stage.GetDefaultPrim().GetAttribute("violinhand:notes:contact").Get())[i]
    assert np.min(np.linalg.norm(skinned - contact, axis=1)) < 2.5e-3


def test_materials_are_preview_surfaces(stage) -> None:
    looks = stage.GetPrimAtPath(usd.LOOKS_PATH)
    names = set()
    for prim in looks.GetChildren():
        material = UsdShade.Material(prim)
        shader = material.ComputeSurfaceSource()[0]
        assert shader.GetIdAttr().Get() == "UsdPreviewSurface"
        names.add(prim.GetName())
    assert {"Skin", "Wood", "Ebony", "String"} <= names
    for name in ("Body", "Fingerboard", "Strings/A"):
        prim = stage.GetPrimAtPath(usd.INSTRUMENT_PATH.AppendPath(name))
        assert UsdShade.MaterialBindingAPI(prim).ComputeBoundMaterial()[0], name


def test_sounding_string_lights_up(stage, performance) -> None:
    for s, name in enumerate(usd.STRING_NAMES):
        colour = UsdGeom.Mesh(
            stage.GetPrimAtPath(usd.INSTRUMENT_PATH.AppendPath(f"Strings/{name}"))
        )
        primvar = colour.GetDisplayColorPrimvar()
        for frame in range(len(performance.time)):
            lit = tuple(primvar.Get(frame)[0]) == pytest.approx(usd.SOUNDING_STRING_COLOUR)
            assert lit == bool(np.any(performance.bow_string[frame] == s)), (name, frame)


def test_notes_are_recorded(stage, performance) -> None:
    prim = stage.GetDefaultPrim()
    notes = performance.notes
    for name, values in (
        ("onset", notes.onset_s),
        ("duration", notes.duration_s),
        ("pitch", notes.pitch),
        ("string", notes.string),
        ("finger", notes.finger),
        ("position", notes.position),
    ):
        np.testing.assert_array_equal(
            np.array(prim.GetAttribute(f"violinhand:notes:{name}").Get()), values
        )


@pytest.mark.parametrize("extension", [".usdc", ".usdz"])
def test_binary_and_packaged_stages_play_the_same(performance, stage, tmp_path, extension) -> None:
    other = Usd.Stage.Open(str(usd.write_usd(performance, tmp_path / f"scale{extension}")))
    assert other.GetRootLayer().GetFileFormat().formatId == extension[1:]
    _, a = _skeleton_query(stage)
    _, b = _skeleton_query(other)
    code = len(performance.time) // 2
    wa = a.ComputeJointWorldTransforms(UsdGeom.XformCache(code))
    wb = b.ComputeJointWorldTransforms(UsdGeom.XformCache(code))
    np.testing.assert_allclose(np.array(wa), np.array(wb), atol=1e-12)


def test_same_input_gives_identical_bytes(performance, make_performance, tmp_path) -> None:
    first = usd.write_usd(performance, tmp_path / "first.usda").read_bytes()
    second = usd.write_usd(make_performance(), tmp_path / "second.usda").read_bytes()
    assert first == second


def test_a_failed_write_leaves_nothing(performance, tmp_path, monkeypatch) -> None:
    target = tmp_path / "broken.usda"

    def export_half_then_fail(stage, path):
        Path(path).write_text("#usda 1.0\n(\n")
        raise OSError("disk full")

    monkeypatch.setattr(usd, "_export", export_half_then_fail)
    with pytest.raises(OSError, match="disk full"):
        usd.write_usd(performance, target)
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_keeps_the_previous_file(performance, tmp_path, monkeypatch) -> None:
    target = usd.write_usd(performance, tmp_path / "kept.usda")
    before = target.read_bytes()
    monkeypatch.setattr(
        usd, "_export", lambda stage, path: (_ for _ in ()).throw(KeyboardInterrupt)
    )
    with pytest.raises(KeyboardInterrupt):
        usd.write_usd(performance, target)
    assert target.read_bytes() == before
    assert list(tmp_path.iterdir()) == [target]


def test_output_is_checked_before_any_work(tmp_path) -> None:
    nothing = object()  # not a performance: any work on it would fail differently
    with pytest.raises(FileNotFoundError, match="does not exist"):
        usd.write_usd(nothing, tmp_path / "missing" / "out.usda")
    with pytest.raises(ValueError, match=r"\.usda, \.usdc, \.usdz"):
        usd.write_usd(nothing, tmp_path / "out.fbx")
    (tmp_path / "taken.usda").mkdir()
    with pytest.raises(IsADirectoryError):
        usd.write_usd(nothing, tmp_path / "taken.usda")


def test_bad_arrays_are_value_errors(tmp_path) -> None:
    bad = fk_performance()
    bad.wrist_position = bad.wrist_position.copy()
    bad.wrist_position[3, 1] = np.nan
    with pytest.raises(ValueError, match="wrist_position must be finite"):
        usd.write_usd(bad, tmp_path / "nan.usda")
    short = fk_performance()
    short.finger_angles = short.finger_angles[:-1]
    with pytest.raises(ValueError, match=r"finger_angles must have shape \(N, 4, 4\)"):
        usd.write_usd(short, tmp_path / "short.usda")
    ragged = fk_performance()
    ragged.notes.finger = ragged.notes.finger[:-1]
    with pytest.raises(ValueError, match=r"finger has \(9,\)"):
        usd.write_usd(ragged, tmp_path / "ragged.usda")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("extension", usd.SUPPORTED_EXTENSIONS)
def test_animate_writes_the_format_of_the_extension(tmp_path, extension) -> None:
    output = tmp_path / f"piece{extension}"
    performance = violinhand.animate(PIECE_1, output=output, fps=30, progress=False)
    stage = Usd.Stage.Open(str(output))
    assert stage.GetRootLayer().GetFileFormat().formatId == extension[1:]
    assert stage.GetEndTimeCode() == len(performance) - 1
    _check_fingertips_on_contacts(stage, performance)
    assert list(tmp_path.iterdir()) == [output]
