"""violinhand: a musical score in; a violinist's left hand and bow playing it out, as USD."""

from violinhand._core import PlayingPose, StopPoint, Violin, __version__

__all__ = ["PlayingPose", "StopPoint", "Violin", "__version__"]
