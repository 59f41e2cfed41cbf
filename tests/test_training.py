"""The wrist networks from Python: training from the optimiser, network files, the CLI, and
the weights shipped in the package."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

import violinhand
from violinhand import _core, cli, training
from violinhand.mlp_io import load_networks_and_attributes, save_networks

SMALL = dict(samples=10, epochs=15, starts=1, piece_frames=0, progress=False)
NN_QUALITY = Path(__file__).resolve().parent.parent / "bench" / "nn_quality.py"


@pytest.fixture(scope="module")
def examples() -> _core.WristExampleSet:
    options = violinhand.WristExampleOptions()
    options.samples = 24
    options.starts = 1
    options.seed = 4
    return _core.generate_wrist_examples(violinhand.Hand.adult(), violinhand.Violin(), options)


def _weights(result: training.TrainingResult) -> dict[str, np.ndarray]:
    arrays: dict[str, np.ndarray] = {}
    for networks in result.networks.values():
        for name, net in networks.networks().items():
            for key, value in net.to_arrays().items():
                arrays[f"{name}/{key}"] = value
    return arrays


def _numpy_forward(data: dict[str, np.ndarray], name: str, x: np.ndarray) -> np.ndarray:
    """The saved format's formula (mlp_io) in numpy, from the file's arrays alone."""
    h = data[f"{name}/input_scale"] * x + data[f"{name}/input_offset"]
    activations = {
        "binary_sigmoid": lambda s: 1.0 / (1.0 + np.exp(-s)),
        "tanh": np.tanh,
        "relu": lambda s: np.maximum(s, 0.0),
        "linear": lambda s: s,
    }
    for layer, activation in enumerate(data[f"{name}/activations"]):
        weights = data[f"{name}/layer{layer}/weights"]
        biases = data[f"{name}/layer{layer}/biases"]
        h = activations[str(activation)](h @ weights.T + biases)
    return (h - data[f"{name}/output_offset"]) / data[f"{name}/output_scale"]


def test_the_constrained_fingers_pick_the_member_of_their_extremes() -> None:
    names = {}
    for mask in range(16):
        constrained = np.array([(mask >> f) & 1 for f in range(4)], dtype=bool)
        member = violinhand.wrist_network_member(constrained)
        if mask == 0:
            assert member == -1
            continue
        down = np.flatnonzero(constrained) + 1
        expected = str(down[0]) if down[0] == down[-1] else f"{down[0]}{down[-1]}"
        assert violinhand.wrist_network_member_name(member) == expected
        names[expected] = member
    assert sorted(names.values()) == list(range(10))


def test_examples_come_from_the_optimiser_and_round_trip_through_a_file(
    examples: _core.WristExampleSet, tmp_path
) -> None:
    arrays = examples.arrays
    n = len(examples)
    assert examples.sampled == 24 and n + examples.infeasible == 24 and n >= 20
    assert arrays["targets"].shape == (n, 4, 3) and arrays["wrist"].shape == (n, 6)
    assert np.all(arrays["constrained"].sum(axis=1) >= 1)
    # Every constrained pad lies on a string's stop: within the fingerboard, near the strings.
    on = arrays["targets"][arrays["constrained"]]
    assert np.all((on[:, 0] > 0.0) & (on[:, 0] < violinhand.Violin().fingerboard_length_m))
    assert np.all(np.abs(on[:, 1]) < 0.02)
    path = tmp_path / "examples.npz"
    training.save_examples(path, examples)
    back = training.load_examples(path)
    for key, value in arrays.items():
        np.testing.assert_array_equal(back.arrays[key], value, err_msg=key)


def test_retraining_with_the_same_seed_gives_the_same_weights(
    examples: _core.WristExampleSet, tmp_path
) -> None:
    first = training.train(seed=3, examples=examples, threads=1, **SMALL)
    second = training.train(seed=3, examples=examples, threads=2, **SMALL)
    a, b = _weights(first), _weights(second)
    assert a.keys() == b.keys()
    for key in a:
        np.testing.assert_array_equal(a[key], b[key], err_msg=key)
    other = _weights(training.train(seed=4, examples=examples, threads=2, **SMALL))
    assert not np.array_equal(other["position_1/layer0/weights"], a["position_1/layer0/weights"])
    # From the sampling on: the same seed samples and solves the same examples.
    fresh = training.train(seed=3, threads=2, kinds=("paper_set",), **SMALL)
    again = training.train(seed=3, threads=1, kinds=("paper_set",), **SMALL)
    for key in ("targets", "wrist"):
        np.testing.assert_array_equal(fresh.example_set.arrays[key], again.example_set.arrays[key])
    np.testing.assert_array_equal(
        fresh.networks["paper_set"].networks()["orientation_13"].to_arrays()["layer1/weights"],
        again.networks["paper_set"].networks()["orientation_13"].to_arrays()["layer1/weights"],
    )


def test_training_learns_and_writes_the_networks_and_the_loss_curve(
    examples: _core.WristExampleSet, tmp_path
) -> None:
    output, curve = tmp_path / "w.npz", tmp_path / "loss.png"
    result = training.train(
        seed=1, examples=examples, output=output, loss_curve=curve, **{**SMALL, "epochs": 60}
    )
    assert result.output == output and output.exists()
    assert curve.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    for kind in training.NETWORK_KINDS:
        summary = result.summaries[kind]
        assert sum(summary["training_examples"]) + sum(summary["validation_examples"]) == (
            len(examples) * (2 if kind == "paper_set" else 1)
        )
        assert sum(summary["final_cost"]) < sum(summary["initial_cost"]), kind
    # The file holds both kinds; each loads and predicts as the trained networks do.
    arrays = examples.arrays
    for kind in training.NETWORK_KINDS:
        loaded = training.load_wrist_networks(output, kind)
        assert loaded.kind == kind
        np.testing.assert_array_equal(
            loaded.predict(arrays["targets"], arrays["constrained"]),
            result.networks[kind].predict(arrays["targets"], arrays["constrained"]),
        )
    with pytest.raises(ValueError, match="kind"):
        training.load_wrist_networks(output, "both")
    with pytest.raises(ValueError, match=r"\.npz"):
        training.train(examples=examples, output=tmp_path / "w.txt", **SMALL)


def test_relabelling_lowers_no_label_and_the_labellers_ship_in_the_file(
    examples: _core.WristExampleSet, tmp_path
) -> None:
    output = tmp_path / "w.npz"
    result = training.train(
        seed=2, examples=examples, output=output, kinds=("paper_set",), relabel_rounds=2, **SMALL
    )
    sampled, final = result.sampled_examples.arrays, result.example_set.arrays
    for key in ("targets", "constrained", "hand_position_x_m"):
        np.testing.assert_array_equal(final[key], sampled[key], err_msg=key)
    assert np.all(final["g"] <= sampled["g"])
    changed = np.any(final["wrist"] != sampled["wrist"], axis=1)
    assert np.all(final["g"][changed] < sampled["g"][changed])
    assert len(result.relabelled) == 2 and changed.sum() <= sum(result.relabelled)
    labellers = training.load_labellers(output)
    assert len(labellers) == 2
    for loaded, trained in zip(labellers, result.labellers, strict=True):
        np.testing.assert_array_equal(
            loaded.predict(final["targets"], final["constrained"]),
            trained.predict(final["targets"], final["constrained"]),
        )
    plain = tmp_path / "plain.npz"
    unrelabelled = training.train(
        seed=2, examples=examples, output=plain, kinds=("paper_set",), relabel_rounds=0, **SMALL
    )
    assert training.load_labellers(plain) == [] and unrelabelled.relabelled == []
    np.testing.assert_array_equal(unrelabelled.example_set.arrays["wrist"], sampled["wrist"])
    with pytest.raises(ValueError, match="relabel_rounds"):
        training.train(examples=examples, relabel_rounds=-1, **SMALL)


def _stop_distance_m(violin: violinhand.Violin, target: np.ndarray, string: int) -> float:
    """How far `target` lies from the nearest stop on `string` (or between it and the same
    stop of the string above, a fifth), taken as the segment from its pad target up the
    surface normal by the timeline's hover height (a push or a pull passes there)."""
    height = violinhand.TimelineOptions().hover_height_m
    distances = []
    for semitones in range(1, violin.highest_semitone + 1):
        stop = violin.stop_point(string, semitones)
        stops = [(stop.pad_target, stop.surface_normal)]
        if string < 3:
            upper = violin.stop_point(string + 1, semitones)
            normal = stop.surface_normal + upper.surface_normal
            stops.append(
                (0.5 * (stop.pad_target + upper.pad_target), normal / np.linalg.norm(normal))
            )
        for point, normal in stops:
            along = np.clip(np.dot(target - point, normal), 0.0, height)
            distances.append(np.linalg.norm(target - point - along * normal))
    return float(min(distances))


def test_frames_of_corpus_pieces_become_examples_none_from_the_held_out_works() -> None:
    spec = importlib.util.spec_from_file_location("nn_quality", NN_QUALITY)
    nn_quality = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(nn_quality)
    held_out = {
        "/".join(str(source).split("/")[:2])
        for _, source, _, _ in nn_quality.PIECES
        if isinstance(source, str)
    }
    assert held_out == {"mozart/k155", "mozart/k458", "mozart/k80"}
    trained = {"/".join(work.split("/")[:2]) for work in training.TRAINING_WORKS}
    assert not trained & held_out
    # Frames of one short movement: each with a finger on the string, its pad target on a
    # stop of the violin (or between two, for a fifth), the hand position the fingers imply.
    hand, violin = violinhand.Hand.adult(), violinhand.Violin()
    works = ("mozart/k156/movement3",)
    frames = training.frames_of_works(hand, 30, seed=5, works=works)
    assert frames["targets"].shape == (30, 4, 3)
    assert frames["constrained"].any(axis=1).all()
    assert not frames["open_string_sounding"].any()
    for k, f in zip(*np.nonzero(frames["constrained"]), strict=True):
        string = int(frames["string"][k, f])
        assert _stop_distance_m(violin, frames["targets"][k, f], string) < 1e-9, (k, f)
    # As FrameSolver's targets, a frame's solve puts each constrained pad on its stop.
    solver = violinhand.FrameSolver(violin=violin)
    for k in range(3):
        targets = training.frame_targets(frames, k)
        solution = solver.solve(targets, solver.rest_pose(targets["hand_position_x_m"]), 0.1)
        on = frames["constrained"][k]
        reached = np.linalg.norm(
            np.asarray(solution.pad_points)[on] - frames["targets"][k][on], axis=1
        )
        assert reached.max() < 5e-4, (k, reached)
    again = training.frames_of_works(hand, 30, seed=5, works=works)
    np.testing.assert_array_equal(again["targets"], frames["targets"])
    other = training.frames_of_works(hand, 30, seed=6, works=works)
    assert not np.array_equal(other["targets"], frames["targets"])
    # train() solves them after the sampled examples, each feasible one an example.
    small = {**SMALL, "piece_frames": 12, "piece_works": works}
    result = training.train(seed=5, kinds=("paper_set",), relabel_rounds=0, **small)
    assert result.piece_frames == 12
    made = result.sampled_examples.arrays
    pieces = len(made["targets"]) - (result.sampled - result.infeasible)
    assert pieces == 12 - result.piece_infeasible
    drawn = training.frames_of_works(hand, 12, seed=5, works=works)
    if result.piece_infeasible == 0:
        np.testing.assert_array_equal(made["targets"][-12:], drawn["targets"])
    with pytest.raises(ValueError, match="piece_frames"):
        training.train(**{**small, "piece_frames": -1})


def test_the_networks_learn_the_hand_they_are_given_and_nn_mode_warns_for_another(
    tmp_path,
) -> None:
    small, adult = violinhand.Hand.adult(0.8), violinhand.Hand.adult()
    # Hand.length_m from the digits' own geometry: MCP head's distance plus the phalanges.
    lengths = [np.linalg.norm(d.base_position) + d.segment_length_m.sum() for d in adult.digits[:4]]
    assert adult.length_m == pytest.approx(np.mean(lengths), rel=1e-12)
    assert small.length_m == pytest.approx(0.8 * adult.length_m, rel=1e-12)
    output = tmp_path / "small.npz"
    result = training.train(
        seed=1, hand=small, output=output, kinds=("paper_set",), relabel_rounds=1, **SMALL
    )
    same = training.train(seed=1, kinds=("paper_set",), relabel_rounds=0, **SMALL)
    # The examples are the small hand's: from the same seed's stops (less those either hand
    # finds infeasible), its wrist nearer the pads by about its size.

    def wrist_to_pads(examples: _core.WristExampleSet) -> float:
        a = examples.arrays
        flags = a["constrained"][:, :, None]
        pads = (a["targets"] * flags).sum(axis=1) / flags.sum(axis=1)
        return float(np.linalg.norm(a["wrist"][:, :3] - pads, axis=1).mean())

    ratio = wrist_to_pads(result.sampled_examples) / wrist_to_pads(same.sampled_examples)
    assert 0.7 < ratio < 0.9
    with np.load(output) as file:
        assert float(file["attributes/trained_hand_length_m"]) == small.length_m
    loaded = training.load_wrist_networks(output, "paper_set")
    assert loaded.trained_hand_length_m == small.length_m
    assert [n.trained_hand_length_m for n in training.load_labellers(output)] == [small.length_m]
    assert violinhand.load_wrist_networks().trained_hand_length_m == adult.length_m
    piece = violinhand.Score.from_notes([67, 71, 74], [0.0, 1.0, 2.0], [1.0, 1.0, 1.0])
    violinhand.animate(piece, hand=small, networks=output, fps=10, progress=False)
    with pytest.warns(UserWarning, match="learned a hand 128.0 mm long and this one is 160.0 mm"):
        violinhand.animate(piece, networks=output, fps=10, progress=False)
    violinhand.animate(piece, mode="optimize", networks=output, fps=10, progress=False)
    # A file whose recorded length is no length is refused, naming the attribute.
    networks, attributes = load_networks_and_attributes(output)
    bad = tmp_path / "bad.npz"
    save_networks(bad, networks, {**attributes, "trained_hand_length_m": "-1"})
    with pytest.raises(ValueError, match="trained_hand_length_m.*positive length"):
        training.load_wrist_networks(bad)


def test_the_cli_trains_and_reports(tmp_path, capsys) -> None:
    output = tmp_path / "weights.npz"
    status = cli.main(
        ["train", "--samples", "6", "--epochs", "5", "--seed", "2", "--piece-frames", "0"]
        + ["-o", str(output), "--quiet"]
    )
    assert status == cli.EXIT_OK
    printed = capsys.readouterr().out
    assert "examples" in printed and "of 0 piece frames" in printed and str(output) in printed
    assert (tmp_path / "weights-loss.png").exists()
    assert training.load_wrist_networks(output, "paper_set").parameter_count == 732
    smaller = tmp_path / "smaller.npz"
    argv = ["train", "--samples", "6", "--epochs", "5", "--hand-size", "0.9", "--quiet"]
    argv += ["--piece-frames", "0"]
    assert cli.main([*argv, "-o", str(smaller)]) == cli.EXIT_OK
    trained = training.load_wrist_networks(smaller).trained_hand_length_m
    assert trained == violinhand.Hand.adult(0.9).length_m
    assert cli.main(["train", "--samples", "0", "-o", str(output), "--quiet"]) == cli.EXIT_BAD_INPUT


def test_the_shipped_weights_load_and_match_a_numpy_forward_pass() -> None:
    assert training.DEFAULT_WEIGHTS.is_file()
    with np.load(training.DEFAULT_WEIGHTS, allow_pickle=False) as file:
        data = {key: file[key] for key in file.files}
    assert violinhand.load_wrist_networks().kind == training.DEFAULT_KIND
    networks = violinhand.load_wrist_networks(kind="paper_set")
    assert networks.parameter_count == 732
    rng = np.random.default_rng(0)
    count = 200
    constrained = rng.random((count, 4)) < 0.5
    constrained[~constrained.any(axis=1), 1] = True
    violin = violinhand.Violin()
    targets = np.zeros((count, 4, 3))
    for n in range(count):
        frame = rng.integers(1, 12)
        for f in np.flatnonzero(constrained[n]):
            targets[n, f] = violin.stop_point(int(rng.integers(0, 4)), int(frame + f)).pad_target
    predicted = networks.predict(targets, constrained)
    for n in range(count):
        down = np.flatnonzero(constrained[n])
        lowest, highest = down[0] + 1, down[-1] + 1
        name = str(lowest) if lowest == highest else f"{lowest}{highest}"
        x = targets[n, down[[0, -1]]].ravel() if lowest != highest else targets[n, down[0]]
        # The position is measured from the mean of the pad targets the member reads.
        anchor = targets[n, down[[0, -1]]].mean(axis=0)
        expected = np.concatenate(
            [
                anchor + _numpy_forward(data, f"position_{name}", x),
                _numpy_forward(data, f"orientation_{name}", x),
            ]
        )
        np.testing.assert_allclose(predicted[n], expected, rtol=0, atol=1e-12)
    assert str(data["attributes/wrist_position"]) == "offset_from_pad_mean"
    # The single network is shipped beside the set.
    single = violinhand.load_wrist_networks(kind="single")
    flags = constrained.astype(float)
    scale, offset = data["single/input_scale"], data["single/input_offset"]
    centre = (-offset / scale)[:12].reshape(4, 3)
    x = np.where(constrained[:, :, None], targets, centre).reshape(count, 12)
    expected = _numpy_forward(data, "single", np.concatenate([x, flags], axis=1))
    expected[:, :3] += (targets * flags[:, :, None]).sum(axis=1) / flags.sum(axis=1)[:, None]
    np.testing.assert_allclose(single.predict(targets, constrained), expected, rtol=0, atol=1e-12)
    # No constrained finger, no prediction.
    none = networks.predict(targets[:2], np.zeros((2, 4), dtype=bool))
    assert np.all(np.isnan(none))


def test_the_held_out_reference_is_each_frames_example_as_the_labels_were_made() -> None:
    """compare_network_wrists' training-mode answer is solve_training_frames' on the frame's
    example (its constrained fingers alone); on the whole frame, where a finger flies or an
    open string sounds, it may differ, and where neither does it is the same."""
    hand, violin = violinhand.Hand.adult(), violinhand.Violin()
    score = violinhand.Score.from_notes(
        [67, 69, 71, 72, 74, 76], [0, 1, 2, 3, 4, 5], [1] * 6, tempo=120
    )
    fps = 20.0
    performance = violinhand.animate(score, fps=fps, mode="optimize", progress=False)
    notes = {
        name: getattr(performance.notes, name)
        for name in ("onset_s", "duration_s", "pitch", "string", "finger", "position")
    }
    notes["hand_frame"] = performance.notes.hand_frame
    training_options = violinhand.WristExampleOptions()
    compared = _core.compare_network_wrists(
        violinhand.load_wrist_networks(),
        notes,
        performance.wrist_position,
        performance.wrist_orientation,
        performance.finger_angles,
        performance.thumb_angles,
        fps,
        hand,
        violin,
        training_options,
    )
    frames = _core.constrained_frame_targets(notes, len(performance), fps, hand, violin)
    np.testing.assert_array_equal(compared["frame"], frames["frame"])
    solved = _core.solve_training_frames(frames, frames["frame"], hand, violin, training_options)
    np.testing.assert_array_equal(compared["training_feasible"], solved["feasible"])
    # The same parameters, once through the orientation and back (rounding only).
    np.testing.assert_allclose(compared["training"], solved["wrist"], rtol=0, atol=1e-12)
    # Without labellers the relabelled answer is the four-start one.
    np.testing.assert_array_equal(compared["relabelled"], compared["training"])
    examples = _core.example_frames(frames, violin)
    np.testing.assert_array_equal(examples["constrained"], frames["constrained"])
    np.testing.assert_array_equal(examples["state"][~frames["constrained"]], 0)
    assert not examples["open_string_sounding"].any()
    np.testing.assert_array_equal(examples["hand_position_x_m"], solved["hand_position_x_m"])
    free = ~frames["constrained"]
    flying = (free & (frames["state"] != 0)).any(axis=1)
    sounding = frames["open_string_sounding"].any(axis=1)
    plain = ~flying & ~sounding
    assert plain.any() and flying.any()
    np.testing.assert_array_equal(
        compared["relabelled_whole_frame"][plain], compared["relabelled"][plain]
    )
    moved = np.linalg.norm(
        compared["relabelled_whole_frame"][flying, :3] - compared["relabelled"][flying, :3], axis=1
    )
    assert moved.max() > 1e-4  # a flight's soft target moves the wrist
