"""Checks of the numbers users hand to the public functions, shared by every module that
takes them, so that each bad value gets the same ValueError wherever it is passed."""

from __future__ import annotations

import math
import numbers
from typing import Any

__all__ = ["MAX_FPS", "check_fps"]

# Frame rates above this are a mistake, not an animation: film runs at 24, games at 60-240,
# high-speed capture of string players at 500-1000 (and the C++ synthesis refuses more).
MAX_FPS = 1000.0


def check_fps(fps: Any, name: str = "fps") -> float:
    """`fps` as a float; ValueError naming `name` unless it is a number in (0, MAX_FPS]."""
    if isinstance(fps, bool) or not isinstance(fps, numbers.Real):
        raise ValueError(f"{name} must be a number of frames per second, got {fps!r}")
    value = float(fps)
    if not (math.isfinite(value) and 0.0 < value <= MAX_FPS):
        raise ValueError(f"{name} must lie in (0, {MAX_FPS:g}] frames per second, got {fps!r}")
    return value
