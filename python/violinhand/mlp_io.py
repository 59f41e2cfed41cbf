"""Named sets of networks saved as one .npz file that plain numpy reads (no pickles).

Format version 1 (also documented in cpp/include/violinhand/mlp.hpp): the key
"format_version" holds 1; each network <name> has the entries of ``Mlp.to_arrays()`` under
"<name>/": "layer_sizes" int64 (L+1,), "activations" str (L,), "layer<l>/weights" float64
(n[l+1], n[l]) and "layer<l>/biases" (n[l+1],) for l = 0..L-1, "input_scale" and
"input_offset" (n[0],), "output_scale" and "output_offset" (n[L],). The network computes
u = input_scale * x + input_offset, h[l+1] = f_l(W_l h[l] + b_l), y = (h[L] - output_offset)
/ output_scale, with f one of binary_sigmoid 1/(1+e^-s), tanh, relu max(0, s), linear s.
"""

from __future__ import annotations

import errno
import os
import zipfile
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from violinhand import files
from violinhand._core import Mlp

FORMAT_VERSION = 1
FORMAT_KEY = "format_version"


def save_networks(path: str | os.PathLike[str], networks: Mapping[str, Mlp]) -> None:
    """Write `networks` to the .npz file `path`, atomically: readers see the old file or the
    whole new one, never a part (written beside it, then renamed over it). A path that cannot
    be written is an error before anything is done (violinhand.files.check_output_path)."""
    target = files.check_output_path(path, (".npz",))
    arrays: dict[str, np.ndarray] = {FORMAT_KEY: np.array(FORMAT_VERSION, dtype=np.int64)}
    for name, net in networks.items():
        if not name or "/" in name or name == FORMAT_KEY:
            raise ValueError(
                f"network name must be non-empty, without '/', not {FORMAT_KEY!r}; got {name!r}"
            )
        for key, value in net.to_arrays().items():
            arrays[f"{name}/{key}"] = value
    with files.atomic_output(target) as temporary, open(temporary, "wb") as file:
        np.savez(file, **arrays)
        file.flush()
        os.fsync(file.fileno())


def load_networks(path: str | os.PathLike[str]) -> dict[str, Mlp]:
    """The networks that save_networks wrote to `path`, by name, in the order saved.

    Raises:
        FileNotFoundError: no file at `path`.
        ValueError: the file is not a violinhand network file (numpy's reason is given), or
            a network in it is malformed.
    """
    label = repr(os.fspath(path))
    if not Path(path).is_file():
        if Path(path).exists():
            raise ValueError(f"{label} is not a violinhand network file: it is not a file")
        raise FileNotFoundError(errno.ENOENT, "no such network file", os.fspath(path))
    try:
        # Opened here, not by numpy, which leaves the file open when it is no zip archive.
        with open(path, "rb") as file, np.load(file, allow_pickle=False) as data:
            version = data[FORMAT_KEY] if FORMAT_KEY in data.files else None
            if version is None or version.shape != () or version.dtype.kind not in "iu":
                raise ValueError(f"it has no integer {FORMAT_KEY!r}")
            if int(version) != FORMAT_VERSION:
                raise ValueError(f"its format version is {int(version)}, not {FORMAT_VERSION}")
            grouped: dict[str, dict[str, np.ndarray]] = {}
            for key in data.files:
                if key == FORMAT_KEY:
                    continue
                name, _, entry = key.partition("/")
                grouped.setdefault(name, {})[entry] = data[key]
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as error:
        raise ValueError(f"{label} is not a violinhand network file: {error}") from error
    networks = {}
    for name, arrays in grouped.items():
        try:
            networks[name] = Mlp.from_arrays(arrays)
        except ValueError as error:
            raise ValueError(f"network {name!r} in {label}: {error}") from error
    return networks
