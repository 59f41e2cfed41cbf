"""The MLP through the bindings: shapes, dtypes, errors, the .npz format read by plain numpy."""

from pathlib import Path

import numpy as np
import pytest

import violinhand
from violinhand import Mlp, load_networks, save_networks
from violinhand.mlp_io import load_attributes

ACTIVATIONS = {
    "binary_sigmoid": lambda s: 1.0 / (1.0 + np.exp(-s)),
    "tanh": np.tanh,
    "relu": lambda s: np.maximum(s, 0.0),
    "linear": lambda s: s,
}


def numpy_forward(arrays: dict[str, np.ndarray], x: np.ndarray) -> np.ndarray:
    """The forward pass of the documented format, from the arrays alone."""
    h = arrays["input_scale"] * x + arrays["input_offset"]
    for layer, name in enumerate(arrays["activations"]):
        weights = arrays[f"layer{layer}/weights"]
        biases = arrays[f"layer{layer}/biases"]
        h = ACTIVATIONS[str(name)](h @ weights.T + biases)
    return (h - arrays["output_offset"]) / arrays["output_scale"]


def twist(x: np.ndarray) -> np.ndarray:
    angle = 0.8 * x[:, 2]
    return np.stack(
        [
            np.cos(angle) * x[:, 0] - np.sin(angle) * x[:, 1],
            np.sin(angle) * x[:, 0] + np.cos(angle) * x[:, 1],
            np.sin(2.0 * x[:, 2]),
        ],
        axis=1,
    )


@pytest.fixture
def examples() -> tuple[np.ndarray, np.ndarray]:
    x = np.random.default_rng(0).uniform(-1.0, 1.0, (200, 3))
    return x, twist(x)


def trained_network(x: np.ndarray, y: np.ndarray) -> Mlp:
    net = Mlp([3, 6, 3], ["binary_sigmoid", "binary_sigmoid"], seed=3)
    net.fit_scaling(x, y)
    net.train(x, y, epochs=5)
    return net


def test_shapes_and_dtypes(examples: tuple[np.ndarray, np.ndarray]) -> None:
    x, y = examples
    net = Mlp([3, 6, 3], ["binary_sigmoid", "binary_sigmoid"], seed=1)
    assert net.layer_sizes == [3, 6, 3]
    assert net.activations == ["binary_sigmoid", "binary_sigmoid"]
    assert net.parameter_count == 3 * 6 + 6 + 6 * 3 + 3
    assert net.parameters.shape == (45,)
    assert net.parameters.dtype == np.float64
    out = net.forward(x)
    assert out.shape == (200, 3)
    assert out.dtype == np.float64
    assert net.forward(np.zeros((0, 3))).shape == (0, 3)
    assert net.forward(x.astype(np.float32)).shape == (200, 3)
    assert net.gradient(x, y).shape == (45,)
    summary = net.train(x, y, epochs=4, validation=(x[:50], y[:50]))
    assert summary.status == "hit_max_epochs"
    assert summary.epochs == 4
    assert summary.cost_per_epoch.shape == (4,)
    assert summary.validation_cost_per_epoch.shape == (4,)
    assert summary.best_epoch == 3
    assert summary.final_cost == summary.cost_per_epoch[-1]
    assert np.isnan(net.train(x, y, epochs=1).final_validation_cost)


def test_training_learns_and_is_deterministic(examples: tuple[np.ndarray, np.ndarray]) -> None:
    x, y = examples
    first, second = trained_network(x, y), trained_network(x, y)
    np.testing.assert_array_equal(first.parameters, second.parameters)
    adam = Mlp([3, 16, 3], ["tanh", "linear"], seed=2)
    adam.fit_scaling(x, y)
    summary = adam.train(x, y, epochs=200, optimizer="adam", learning_rate=1e-2, batch_size=16)
    assert summary.final_cost < 0.05 * summary.initial_cost


def test_bad_arguments_raise_value_errors_naming_them(
    examples: tuple[np.ndarray, np.ndarray],
) -> None:
    x, y = examples
    net = Mlp([3, 6, 3], ["binary_sigmoid", "binary_sigmoid"])
    with pytest.raises(ValueError, match=r"x must have shape \(N, 3\), got \(200, 2\)"):
        net.forward(x[:, :2])
    with pytest.raises(ValueError, match=r"x must have shape \(N, 3\), got \(3,\)"):
        net.forward(x[0])
    with pytest.raises(ValueError, match=r"y must have shape \(200, 3\), got \(199, 3\)"):
        net.train(x, y[:-1])
    bad = x.copy()
    bad[5, 1] = np.nan
    with pytest.raises(ValueError, match="x must be finite"):
        net.forward(bad)
    bad_targets = y.copy()
    bad_targets[0, 2] = np.inf
    with pytest.raises(ValueError, match="y must be finite"):
        net.fit_scaling(x, bad_targets)
    with pytest.raises(ValueError, match="validation y must have shape"):
        net.train(x, y, validation=(x, y[:, :2]))
    with pytest.raises(ValueError, match="optimizer must be sgd or adam, got 'rmsprop'"):
        net.train(x, y, optimizer="rmsprop")
    with pytest.raises(ValueError, match="learning_rate must be positive"):
        net.train(x, y, learning_rate=0.0)
    with pytest.raises(ValueError, match="training examples must be at least one"):
        net.train(x[:0], y[:0])
    with pytest.raises(ValueError, match="activation must be one of"):
        Mlp([3, 3], ["sigmoid"])
    with pytest.raises(ValueError, match="activations must have one entry per layer"):
        Mlp([3, 6, 3], ["tanh"])
    with pytest.raises(ValueError, match=r"parameters must have shape \(45,\)"):
        net.parameters = np.zeros(44)


def test_gradient_matches_central_differences_of_the_numpy_cost(
    examples: tuple[np.ndarray, np.ndarray],
) -> None:
    x, y = examples[0][:20], examples[1][:20]
    net = Mlp([3, 5, 3], ["tanh", "binary_sigmoid"], seed=4)
    net.fit_scaling(x, y)
    scale = net.to_arrays()["output_scale"]

    def cost(parameters: np.ndarray) -> float:
        net.parameters = parameters
        error = (net.forward(x) - y) * scale  # network units: t = scale * y + offset
        return float(0.5 * np.mean(np.sum(error**2, axis=1)))

    start = net.parameters
    analytic = net.gradient(x, y)
    step = 1e-6
    numeric = np.array(
        [(cost(start + step * e) - cost(start - step * e)) / (2 * step) for e in np.eye(start.size)]
    )
    net.parameters = start
    np.testing.assert_allclose(analytic, numeric, rtol=1e-6, atol=1e-9 * np.abs(numeric).max())
    assert net.cost(x, y) == pytest.approx(cost(start), rel=1e-12)


def test_npz_round_trip_is_exact(tmp_path: Path, examples: tuple[np.ndarray, np.ndarray]) -> None:
    x, y = examples
    networks = {
        "orientation_1": trained_network(x, y),
        "position_12": Mlp([6, 3], ["binary_sigmoid"], seed=5),
        "single": Mlp([16, 64, 64, 6], ["tanh", "relu", "linear"], seed=6),
    }
    path = tmp_path / "weights.npz"
    save_networks(path, networks)
    loaded = load_networks(path)
    assert list(loaded) == list(networks)
    for name, net in networks.items():
        assert loaded[name].layer_sizes == net.layer_sizes
        assert loaded[name].activations == net.activations
        np.testing.assert_array_equal(loaded[name].parameters, net.parameters)
        for key, value in net.to_arrays().items():
            np.testing.assert_array_equal(loaded[name].to_arrays()[key], value)
        inputs = np.random.default_rng(1).uniform(-1, 1, (7, net.input_size))
        np.testing.assert_array_equal(loaded[name].forward(inputs), net.forward(inputs))


def test_forward_equals_a_numpy_forward_from_the_saved_file(
    tmp_path: Path, examples: tuple[np.ndarray, np.ndarray]
) -> None:
    x, y = examples
    modern = Mlp([3, 12, 8, 3], ["tanh", "relu", "linear"], seed=7)
    modern.fit_scaling(x, y)
    modern.train(x, y, epochs=3, optimizer="adam", learning_rate=1e-3, batch_size=8)
    path = tmp_path / "weights.npz"
    save_networks(path, {"paper": trained_network(x, y), "modern": modern})
    with np.load(path, allow_pickle=False) as data:
        assert int(data["format_version"]) == 2
        assert data["paper/layer0/weights"].shape == (6, 3)
        assert data["paper/activations"].dtype.kind == "U"
        files = {
            name: {k.split("/", 1)[1]: data[k] for k in data.files if k.startswith(name)}
            for name in ("paper", "modern")
        }
    for name, net in load_networks(path).items():
        np.testing.assert_allclose(
            net.forward(x), numpy_forward(files[name], x), rtol=1e-13, atol=1e-13
        )


def test_attributes_round_trip_and_version_1_files_still_load(
    tmp_path: Path, examples: tuple[np.ndarray, np.ndarray]
) -> None:
    net = trained_network(*examples)
    path = tmp_path / "weights.npz"
    save_networks(path, {"a": net}, {"units": "metres", "note": "from the test"})
    assert load_attributes(path) == {"units": "metres", "note": "from the test"}
    assert list(load_networks(path)) == ["a"]
    # A version 1 file, written with numpy alone: the same networks, no attributes.
    old = tmp_path / "version1.npz"
    np.savez(old, format_version=np.array(1), **{f"a/{k}": v for k, v in net.to_arrays().items()})
    assert load_attributes(old) == {}
    np.testing.assert_array_equal(
        load_networks(old)["a"].forward(examples[0]), net.forward(examples[0])
    )
    with pytest.raises(ValueError, match="attribute"):
        save_networks(tmp_path / "b.npz", {"a": net}, {"a/b": "x"})
    with pytest.raises(ValueError, match="network name"):
        save_networks(tmp_path / "b.npz", {"attributes": net})


def test_save_is_atomic(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, examples: tuple[np.ndarray, np.ndarray]
) -> None:
    path = tmp_path / "weights.npz"
    save_networks(path, {"a": trained_network(*examples)})
    before = path.read_bytes()

    def failing_savez(*args: object, **kwargs: object) -> None:
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez", failing_savez)
    with pytest.raises(OSError, match="disk full"):
        save_networks(path, {"b": Mlp([3, 3], ["linear"])})
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["weights.npz"]
    with pytest.raises(ValueError, match="network name"):
        save_networks(path, {"a/b": Mlp([3, 3], ["linear"])})


def test_load_rejects_other_files(tmp_path: Path) -> None:
    path = tmp_path / "other.npz"
    np.savez(path, weights=np.zeros(3))
    with pytest.raises(ValueError, match="not a violinhand network file"):
        load_networks(path)
    arrays = Mlp([3, 3], ["linear"]).to_arrays()
    del arrays["layer0/biases"]
    with pytest.raises(ValueError, match="arrays has no entry 'layer0/biases'"):
        Mlp.from_arrays(arrays)
    arrays = Mlp([3, 3], ["linear"]).to_arrays()
    arrays["input_scale"] = np.zeros(2)
    with pytest.raises(ValueError, match=r"arrays\['input_scale'\] must have shape \(3,\)"):
        Mlp.from_arrays(arrays)


def test_package_exports_the_network_api() -> None:
    assert violinhand.Mlp is Mlp
    assert violinhand.save_networks is save_networks
