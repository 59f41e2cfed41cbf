"""Named sets of networks saved as one .npz file that plain numpy reads (no pickles).

Format version 1 (also documented in cpp/include/violinhand/mlp.hpp): the key
"format_version" holds 1; each network <name> has the entries of ``Mlp.to_arrays()`` under
"<name>/": "layer_sizes" int64 (L+1,), "activations" str (L,), "layer<l>/weights" float64
(n[l+1], n[l]) and "layer<l>/biases" (n[l+1],) for l = 0..L-1, "input_scale" and
"input_offset" (n[0],), "output_scale" and "output_offset" (n[L],). The network computes
u = input_scale * x + input_offset, h[l+1] = f_l(W_l h[l] + b_l), y = (h[L] - output_offset)
/ output_scale, with f one of binary_sigmoid 1/(1+e^-s), tanh, relu max(0, s), linear s.

Format version 2 adds attributes: "attributes/<key>" str scalars that say how the networks'
numbers are to be read (the wrist networks': training.WRIST_POSITION_ATTRIBUTE). Version 1
files are still read; they have no attributes.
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

FORMAT_VERSION = 2
READABLE_VERSIONS = (1, 2)
FORMAT_KEY = "format_version"
ATTRIBUTES = "attributes"


def save_networks(
    path: str | os.PathLike[str],
    networks: Mapping[str, Mlp],
    attributes: Mapping[str, str] | None = None,
) -> None:
    """Write `networks` and the str `attributes` to the .npz file `path`, atomically: readers
    see the old file or the whole new one, never a part (written beside it, then renamed over
    it). A path that cannot be written is an error before anything is done
    (violinhand.files.check_output_path)."""
    target = files.check_output_path(path, (".npz",))
    arrays: dict[str, np.ndarray] = {FORMAT_KEY: np.array(FORMAT_VERSION, dtype=np.int64)}
    for key, value in (attributes or {}).items():
        if not key or "/" in key or not isinstance(value, str):
            raise ValueError(f"attribute must be a str under a key without '/', got {key!r}")
        arrays[f"{ATTRIBUTES}/{key}"] = np.array(value)
    for name, net in networks.items():
        if not name or "/" in name or name in (FORMAT_KEY, ATTRIBUTES):
            raise ValueError(
                f"network name must be non-empty, without '/', not {FORMAT_KEY!r} or "
                f"{ATTRIBUTES!r}; got {name!r}"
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
    return load_networks_and_attributes(path)[0]


def load_attributes(path: str | os.PathLike[str]) -> dict[str, str]:
    """The attributes that save_networks wrote to `path` (none for a version 1 file); the
    errors of load_networks."""
    return _read(path)[1]


def load_networks_and_attributes(
    path: str | os.PathLike[str],
) -> tuple[dict[str, Mlp], dict[str, str]]:
    """load_networks and load_attributes from one reading of the file."""
    grouped, attributes = _read(path)
    label = repr(os.fspath(path))
    networks = {}
    for name, arrays in grouped.items():
        try:
            networks[name] = Mlp.from_arrays(arrays)
        except ValueError as error:
            raise ValueError(f"network {name!r} in {label}: {error}") from error
    return networks, attributes


def _read(path: str | os.PathLike[str]) -> tuple[dict[str, dict[str, np.ndarray]], dict[str, str]]:
    """A network file's arrays grouped by network name, and its attributes."""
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
            if int(version) not in READABLE_VERSIONS:
                raise ValueError(
                    f"its format version is {int(version)}, not one of {READABLE_VERSIONS}"
                )
            grouped: dict[str, dict[str, np.ndarray]] = {}
            attributes: dict[str, str] = {}
            for key in data.files:
                if key == FORMAT_KEY:
                    continue
                name, _, entry = key.partition("/")
                value = data[key]
                if name != ATTRIBUTES:
                    grouped.setdefault(name, {})[entry] = value
                elif value.shape == () and value.dtype.kind == "U":
                    attributes[entry] = str(value)
                else:
                    raise ValueError(f"its attribute {entry!r} is not a str")
    except (ValueError, OSError, zipfile.BadZipFile, EOFError) as error:
        raise ValueError(f"{label} is not a violinhand network file: {error}") from error
    return grouped, attributes
