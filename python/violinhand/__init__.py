"""violinhand: a musical score in; a violinist's left hand and bow playing it out, as USD."""

from violinhand._core import (
    Digit,
    Hand,
    HandKinematics,
    IkBatchResult,
    IkOptions,
    IkResult,
    IkStatus,
    IkSummary,
    Mlp,
    MlpTrainSummary,
    PlayingPose,
    PowellResult,
    PowellStatus,
    StopPoint,
    Violin,
    __version__,
    minimize_powell,
)
from violinhand.mlp_io import load_networks, save_networks
from violinhand.score import Score, load_score

__all__ = [
    "Digit",
    "Hand",
    "HandKinematics",
    "IkBatchResult",
    "IkOptions",
    "IkResult",
    "IkStatus",
    "IkSummary",
    "Mlp",
    "MlpTrainSummary",
    "PlayingPose",
    "PowellResult",
    "PowellStatus",
    "Score",
    "StopPoint",
    "Violin",
    "__version__",
    "load_networks",
    "load_score",
    "minimize_powell",
    "save_networks",
]
