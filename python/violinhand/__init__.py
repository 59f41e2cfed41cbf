"""violinhand: a musical score in; a violinist's left hand and bow playing it out, as USD."""

from violinhand._core import Mlp, MlpTrainSummary, PlayingPose, StopPoint, Violin, __version__
from violinhand.mlp_io import load_networks, save_networks

__all__ = [
    "Mlp",
    "MlpTrainSummary",
    "PlayingPose",
    "StopPoint",
    "Violin",
    "__version__",
    "load_networks",
    "save_networks",
]
