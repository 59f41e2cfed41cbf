"""MLP training, ours against PyTorch on the CPU: same topology, data, initial weights, example
order, epochs, learning rate and batch size, in float64, so both must end with the same weights.

Run: .venv/bin/python bench/mlp_vs_torch.py  (needs torch; prints a notice and exits without it).
The record returned by compare_training has issue 6's fields: name, ours_s, peer_s, ratio,
agree (plus the details that show agreement).
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

import violinhand

LEARNING_RATE = 0.04  # the paper's (section 6.2)


def twist_examples(count: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Inputs uniform in [-1, 1]^3 and a smooth 3-D map of them (rotation about z by an angle
    growing with z, and a sine): the shape of a fingertip-to-wrist-orientation map."""
    x = np.random.default_rng(seed).uniform(-1.0, 1.0, (count, 3))
    angle = 0.8 * x[:, 2]
    y = np.stack(
        [
            np.cos(angle) * x[:, 0] - np.sin(angle) * x[:, 1],
            np.sin(angle) * x[:, 0] + np.cos(angle) * x[:, 1],
            np.sin(2.0 * x[:, 2]),
        ],
        axis=1,
    )
    return x, y


def _torch_network(arrays: dict[str, np.ndarray]) -> Any:
    import torch

    layers: list[torch.nn.Module] = []
    for layer in range(len(arrays["activations"])):
        weights = arrays[f"layer{layer}/weights"]
        linear = torch.nn.Linear(weights.shape[1], weights.shape[0], dtype=torch.float64)
        with torch.no_grad():
            linear.weight.copy_(torch.from_numpy(weights))
            linear.bias.copy_(torch.from_numpy(arrays[f"layer{layer}/biases"]))
        layers += [linear, torch.nn.Sigmoid()]
    return torch.nn.Sequential(*layers)


def compare_training(
    layer_sizes: list[int], count: int, epochs: int, batch_size: int, repeats: int = 3
) -> dict[str, Any]:
    """Times `epochs` epochs of SGD on `count` twist examples for both, alternating sides,
    and returns the medians with the largest weight difference at the end."""
    import torch

    x, y = twist_examples(count)
    net = violinhand.Mlp(layer_sizes, ["binary_sigmoid"] * (len(layer_sizes) - 1), seed=1)
    net.fit_scaling(x, y)
    arrays = net.to_arrays()
    inputs = torch.from_numpy(arrays["input_scale"] * x + arrays["input_offset"])
    targets = torch.from_numpy(arrays["output_scale"] * y + arrays["output_offset"])
    start = net.parameters
    ours_s, peer_s = [], []
    for _ in range(repeats):
        net.parameters = start
        began = time.perf_counter()
        summary = net.train(
            x, y, epochs=epochs, learning_rate=LEARNING_RATE, batch_size=batch_size, shuffle=False
        )
        ours_s.append(time.perf_counter() - began)

        peer = _torch_network(arrays)
        optimizer = torch.optim.SGD(peer.parameters(), lr=LEARNING_RATE)
        began = time.perf_counter()
        for _ in range(epochs):
            for first in range(0, count, batch_size):
                batch = slice(first, first + batch_size)
                optimizer.zero_grad()
                error = peer(inputs[batch]) - targets[batch]
                (0.5 * (error**2).sum(dim=1).mean()).backward()
                optimizer.step()
            with torch.no_grad():  # the epoch-end cost that ours reports too
                peer_cost = float(0.5 * ((peer(inputs) - targets) ** 2).sum(dim=1).mean())
        peer_s.append(time.perf_counter() - began)
    peer_parameters = np.concatenate(
        [
            np.concatenate([m.weight.detach().numpy().ravel(), m.bias.detach().numpy()])
            for m in peer
            if isinstance(m, torch.nn.Linear)
        ]
    )
    weight_difference = float(np.abs(peer_parameters - net.parameters).max())
    ours, theirs = statistics.median(ours_s), statistics.median(peer_s)
    topology = "-".join(map(str, layer_sizes))
    return {
        "name": f"MLP training {topology}, {count} examples, {epochs} epoch(s), batch {batch_size}"
        " vs PyTorch CPU",
        "ours_s": ours,
        "peer_s": theirs,
        "ratio": theirs / ours,
        "agree": weight_difference < 1e-9,
        "max_weight_difference": weight_difference,
        "ours_cost": summary.final_cost,
        "peer_cost": peer_cost,
    }


def main() -> None:
    try:
        import torch
    except ImportError:
        print("MLP training vs PyTorch CPU: skipped, torch is not installed")
        return
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads")
    for record in (
        compare_training([3, 6, 3], 10_000, 1, 1),
        compare_training([3, 6, 3], 50_000, 3, 32),
    ):
        print(
            f"{record['name']}: ours {record['ours_s']:.4f} s, torch {record['peer_s']:.4f} s, "
            f"{record['ratio']:.0f}x; same weights {record['agree']} "
            f"(max difference {record['max_weight_difference']:.1e})"
        )


if __name__ == "__main__":
    main()
