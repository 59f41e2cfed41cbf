"""Output files that appear complete or not at all."""

from __future__ import annotations

import contextlib
import os
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path

__all__ = ["atomic_output", "check_output_path"]


def check_output_path(path: str | os.PathLike[str], extensions: Sequence[str]) -> Path:
    """Raise before any work if `path` cannot be written: an extension not in `extensions`
    (ValueError), a missing directory (FileNotFoundError), a directory that is not writable
    (PermissionError), a directory in its place (IsADirectoryError)."""
    target = Path(path)
    if target.suffix.lower() not in extensions:
        raise ValueError(f"output {str(target)!r} must end in one of {', '.join(extensions)}")
    directory = target.parent
    if not directory.is_dir():
        raise FileNotFoundError(f"output directory {str(directory)!r} does not exist")
    if not os.access(directory, os.W_OK | os.X_OK):
        raise PermissionError(f"output directory {str(directory)!r} is not writable")
    if target.is_dir():
        raise IsADirectoryError(f"output {str(target)!r} is a directory")
    return target


@contextlib.contextmanager
def atomic_output(target: Path) -> Iterator[str]:
    """Yield a temporary path beside `target` (same extension, so format-sniffing writers
    pick the right format); on success rename it onto `target`, on any error (Ctrl-C too)
    remove it. The file gets the permissions a newly created file would."""
    descriptor, temporary = tempfile.mkstemp(
        dir=target.parent, prefix=f".{target.stem}.", suffix=f".partial{target.suffix}"
    )
    os.close(descriptor)
    try:
        yield temporary
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(temporary, 0o666 & ~mask)
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
