"""
violinhand's C++ core: violin and hand models, IK, optimisation, networks, search.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['BowOptions', 'Digit', 'FingeringGraph', 'FingeringOptions', 'FingeringSolution', 'FrameSolution', 'FrameSolver', 'G_TERM_NAMES', 'Hand', 'HandKinematics', 'HandSpan', 'HandSpanOptions', 'IkBatchResult', 'IkOptions', 'IkResult', 'IkStatus', 'IkSummary', 'Mlp', 'MlpTrainSummary', 'NetworkWristOptions', 'PlayingPose', 'PowellResult', 'PowellStatus', 'StopPoint', 'SynthesisOptions', 'TimelineOptions', 'Violin', 'WristExampleOptions', 'WristExampleSet', 'WristLikeProblem', 'WristNetworks', 'WristObjective', 'WristOptions', 'bone_segments', 'compare_network_wrists', 'constrained_frame_targets', 'example_frames', 'fingering_hand_span', 'generate_wrist_examples', 'minimize_powell', 'position_number', 'relabel_wrist_examples', 'skeleton_joint_parents', 'skeleton_joint_paths', 'skeleton_transforms', 'solve_training_frames', 'synthesize', 'train_wrist_networks', 'wrist_network_member', 'wrist_network_member_name']
class PlayingPose:
    """
    Where the violin sits in the world (Y up, player facing +Z).
    """
    def __init__(self) -> None:
        ...
    @property
    def elevation_rad(self) -> float:
        """
        Scroll raised.
        """
    @elevation_rad.setter
    def elevation_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def nut_position_m(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Nut position in the world, (3,), metres.
        """
    @nut_position_m.setter
    def nut_position_m(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def roll_rad(self) -> float:
        """
        Top plate turned, E side down.
        """
    @roll_rad.setter
    def roll_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def yaw_rad(self) -> float:
        """
        Scroll turned to the player's left.
        """
    @yaw_rad.setter
    def yaw_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class StopPoint:
    """
    A stop of one string, violin frame, metres.
    """
    @property
    def fingerboard_point(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def pad_target(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def resting_point(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def semitones(self) -> int:
        ...
    @property
    def string(self) -> int:
        ...
    @property
    def surface_normal(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def x_m(self) -> float:
        ...
class Violin:
    """
    A 4/4 violin's geometry. Violin frame: origin at the nut on the fingerboard's centre line, +x toward the bridge, +z away from the fingerboard, +y toward the E string; metres.
    """
    pose: PlayingPose
    def __init__(self) -> None:
        ...
    def fingerboard_normal(self, y_m: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        Unit fingerboard normal at lateral position y, (3,).
        """
    def fingerboard_surface_height(self, y_m: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Height z in metres of the fingerboard's top surface at lateral position y (crown z = 0).
        """
    def fingerboard_width(self, x_m: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Fingerboard width in metres at x metres from the nut.
        """
    def height_above_string(self, string: typing.SupportsInt | typing.SupportsIndex, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Height (N,) in metres of points (N, 3) above the surface of the unpressed string.
        """
    def neck_surface_point(self, x_m: typing.SupportsFloat | typing.SupportsIndex, angle_rad: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        Point (3,) on the neck at x; angle 0 G-side edge, pi/2 bottom, pi E-side edge.
        """
    def placements(self, pitch_midi: typing.SupportsInt | typing.SupportsIndex) -> list[tuple[int, int]]:
        """
        Every (string, semitones) that sounds the MIDI pitch, lowest string first; [] if none.
        """
    def semitones_at(self, x_m: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Fractional semitones of the stop at x metres from the nut.
        """
    def signed_distance(self, points: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Signed distance (N,) in metres from points (N, 3) to fingerboard and neck; negative inside.
        """
    def stop_distance(self, semitones: typing.SupportsFloat | typing.SupportsIndex) -> float:
        """
        Distance from the nut of the stop n semitones up: L(1 - 2^(-n/12)).
        """
    def stop_point(self, string: typing.SupportsInt | typing.SupportsIndex, semitones: typing.SupportsInt | typing.SupportsIndex) -> StopPoint:
        """
        The stop of `string` (0 G .. 3 E) at `semitones`; IndexError outside the fingerboard.
        """
    def string_direction(self, string: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        Unit direction of the string from nut to bridge, (3,).
        """
    def string_point(self, string: typing.SupportsInt | typing.SupportsIndex, x_m: typing.SupportsFloat | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        Centre of the unpressed string at x, (3,), metres.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first unphysical field.
        """
    def violin_to_world(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Rigid transform (4, 4) from the violin frame to the world (Y up), column vectors.
        """
    @property
    def fingerboard_cross_radius_m(self) -> float:
        ...
    @fingerboard_cross_radius_m.setter
    def fingerboard_cross_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fingerboard_edge_thickness_m(self) -> float:
        ...
    @fingerboard_edge_thickness_m.setter
    def fingerboard_edge_thickness_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fingerboard_end_margin_m(self) -> float:
        ...
    @fingerboard_end_margin_m.setter
    def fingerboard_end_margin_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fingerboard_length_m(self) -> float:
        ...
    @fingerboard_length_m.setter
    def fingerboard_length_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fingerboard_width_end_m(self) -> float:
        ...
    @fingerboard_width_end_m.setter
    def fingerboard_width_end_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def fingerboard_width_nut_m(self) -> float:
        ...
    @fingerboard_width_nut_m.setter
    def fingerboard_width_nut_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def highest_semitone(self) -> int:
        """
        Highest semitone count still on the fingerboard.
        """
    @property
    def neck_depth_heel_m(self) -> float:
        ...
    @neck_depth_heel_m.setter
    def neck_depth_heel_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def neck_depth_nut_m(self) -> float:
        ...
    @neck_depth_nut_m.setter
    def neck_depth_nut_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def neck_length_m(self) -> float:
        ...
    @neck_length_m.setter
    def neck_length_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def open_pitch_midi(self) -> typing.Annotated[list[int], "FixedSize(4)"]:
        ...
    @open_pitch_midi.setter
    def open_pitch_midi(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], "FixedSize(4)"]) -> None:
        ...
    @property
    def string_diameter_m(self) -> typing.Annotated[list[float], "FixedSize(4)"]:
        ...
    @string_diameter_m.setter
    def string_diameter_m(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(4)"]) -> None:
        ...
    @property
    def string_height_end_m(self) -> typing.Annotated[list[float], "FixedSize(4)"]:
        ...
    @string_height_end_m.setter
    def string_height_end_m(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(4)"]) -> None:
        ...
    @property
    def string_height_nut_m(self) -> typing.Annotated[list[float], "FixedSize(4)"]:
        ...
    @string_height_nut_m.setter
    def string_height_nut_m(self, arg0: typing.Annotated[collections.abc.Sequence[typing.SupportsFloat | typing.SupportsIndex], "FixedSize(4)"]) -> None:
        ...
    @property
    def string_length_m(self) -> float:
        ...
    @string_length_m.setter
    def string_length_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def string_spread_bridge_m(self) -> float:
        ...
    @string_spread_bridge_m.setter
    def string_spread_bridge_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def string_spread_nut_m(self) -> float:
        ...
    @string_spread_nut_m.setter
    def string_spread_nut_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class Digit:
    """
    One digit of the hand: base frame, bone lengths, joint ranges, pad. Lengths in metres, angles in radians. Free angles, in order: flexion 1 (MCP; thumb CMC), abduction 1, flexion 2 (PIP; thumb MCP); flexion 3 (DIP; thumb IP) = flexion3_ratio x flexion 2.
    """
    def coupled_angles(self, free_angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        The four stored angles (4,) from the three free ones (3,), radians.
        """
    def pad_in_base(self, free_angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Pad point (3,) in the digit's base frame, metres, for free angles (3,), radians.
        """
    @property
    def abduction1_range(self) -> tuple[float, float]:
        """
        (min_rad, max_rad) of abduction 1; positive toward the little finger.
        """
    @abduction1_range.setter
    def abduction1_range(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def base_orientation(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Hand frame <- digit base frame, unit quaternion (4,) w, x, y, z.
        """
    @base_orientation.setter
    def base_orientation(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def base_position(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        MCP head (fingers) or CMC joint (thumb) in the hand frame, (3,), metres.
        """
    @base_position.setter
    def base_position(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def flexion1_range(self) -> tuple[float, float]:
        """
        (min_rad, max_rad) of flexion 1.
        """
    @flexion1_range.setter
    def flexion1_range(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def flexion2_range(self) -> tuple[float, float]:
        """
        (min_rad, max_rad) of flexion 2.
        """
    @flexion2_range.setter
    def flexion2_range(self, arg1: tuple[typing.SupportsFloat | typing.SupportsIndex, typing.SupportsFloat | typing.SupportsIndex]) -> None:
        ...
    @property
    def flexion3_ratio(self) -> float:
        """
        flexion 3 = ratio x flexion 2.
        """
    @flexion3_ratio.setter
    def flexion3_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lower_limits(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Lower limits of the free angles, (3,), radians.
        """
    @property
    def name(self) -> str:
        ...
    @property
    def pad_angle_rad(self) -> float:
        """
        Where on the sphere the pad touches: from palmar (-Z) toward the tip (+X).
        """
    @pad_angle_rad.setter
    def pad_angle_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def pad_radius_m(self) -> float:
        """
        Fingertip sphere around the distal bone's end, metres.
        """
    @pad_radius_m.setter
    def pad_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def relaxed_angles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Relaxed free angles (3,): mid-range curl, no abduction; radians.
        """
    @property
    def segment_length_m(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Proximal, middle, distal phalanx (thumb: metacarpal, proximal, distal), (3,), metres.
        """
    @segment_length_m.setter
    def segment_length_m(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def upper_limits(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Upper limits of the free angles, (3,), radians.
        """
class HandKinematics:
    """
    Forward kinematics of one pose or of N poses (leading N only for batched input). Violin frame, metres.
    """
    @property
    def joint_world(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N, 21, 4, 4) violin frame <- joint, row-major, p' = M @ p; joints in Hand.joint_names order.
        """
    @property
    def pad_normals(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N, 5, 3) outward unit pad normals.
        """
    @property
    def pad_points(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N, 5, 3) pad points, metres.
        """
class Hand:
    """
    The violinist's left hand. Hand frame: origin at the wrist joint, +X along the middle metacarpal, +Y toward the little finger, +Z out of the back of the hand. Digits 0..4: index, middle, ring, little, thumb.
    """
    joint_parents: typing.ClassVar[numpy.ndarray]
    @staticmethod
    def adult(size: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> Hand:
        """
        The adult hand (Buryanov and Kotiuk 2010), every length times `size`.
        """
    def __copy__(self) -> Hand:
        ...
    def __deepcopy__(self, memo: dict) -> Hand:
        ...
    def digit(self, index: typing.SupportsInt | typing.SupportsIndex) -> Digit:
        """
        Digit `index` (0..4), a live view; IndexError outside 0..4.
        """
    def forward_kinematics(self, wrist_position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], wrist_orientation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> HandKinematics:
        """
        Forward kinematics of one pose or of N. wrist_position (3,) or (N, 3), metres, violin frame; wrist_orientation (4,) or (N, 4), unit quaternions w, x, y, z (violin <- hand); angles (5, 4) or (N, 5, 4), radians, per digit [flexion 1, abduction 1, flexion 2, flexion 3]. A single input applies to every pose of the batched ones. Returns HandKinematics; ValueError on a wrong shape, a non-finite value or a quaternion not of unit length (within 1e-6).
        """
    def relaxed_angles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        All digits relaxed, (5, 4) radians, the layout forward_kinematics takes.
        """
    def solve_ik(self, digit: typing.SupportsInt | typing.SupportsIndex, target: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], wrist_position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], wrist_orientation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, options: IkOptions | None = None) -> IkResult:
        """
        Free angles of digit `digit` (0..4) that put its pad on `target` (3,), metres, violin frame, for the wrist at wrist_position (3,), metres, and wrist_orientation (4,), unit quaternion w, x, y, z (violin <- hand). start (3,) radians, default the relaxed pose. An unreachable target gives status UNREACHABLE and the closest pose found inside the limits. ValueError on a wrong shape or a non-finite value, IndexError for a digit outside 0..4.
        """
    def solve_ik_batch(self, digits: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], targets: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], wrist_positions: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], wrist_orientations: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], starts: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, options: IkOptions | None = None) -> IkBatchResult:
        """
        solve_ik for N problems at once, without the GIL: digits (N,) int, targets (N, 3) metres, wrist_positions (N, 3) or (3,) for all, wrist_orientations (N, 4) or (4,) for all, starts (N, 3) radians or None (relaxed). Returns IkBatchResult.
        """
    def validate(self) -> None:
        """
        Raise ValueError naming the first unphysical field.
        """
    @property
    def digits(self) -> list[Digit]:
        """
        The five digits (index, middle, ring, little, thumb), live views: setting a field of one changes this hand.
        """
    @property
    def fingertip_top_speed_mps(self) -> float:
        ...
    @fingertip_top_speed_mps.setter
    def fingertip_top_speed_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joint_names(self) -> list[str]:
        """
        The 21 joint names in skeleton order: 'wrist', then per digit mcp, pip, dip, tip (thumb: cmc, mcp, ip, tip).
        """
    @property
    def length_m(self) -> float:
        """
        The mean over the four fingers of the wrist's distance to the MCP head plus the phalanges, metres (adult(size): size times the adult's).
        """
    @property
    def max_spread_rad(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Largest abduction spread index-middle, middle-ring, ring-little, (3,), radians.
        """
    @max_spread_rad.setter
    def max_spread_rad(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
    @property
    def wrist_top_speed_mps(self) -> float:
        ...
    @wrist_top_speed_mps.setter
    def wrist_top_speed_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class IkStatus:
    """
    How a finger IK solve ended.
    
    Members:
    
      CONVERGED : the pad is on the target (residual <= tolerance_m)
    
      UNREACHABLE : stationary inside the limits above tolerance: the closest pose found
    
      MAX_ITERATIONS : max_iterations reached first
    """
    CONVERGED: typing.ClassVar[IkStatus]
    MAX_ITERATIONS: typing.ClassVar[IkStatus]
    UNREACHABLE: typing.ClassVar[IkStatus]
    __members__: typing.ClassVar[dict[str, IkStatus]]
    @typing.overload
    def __eq__(self, other: IkStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: IkStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class IkOptions:
    """
    Settings of the finger IK (damped Newton-Raphson with a projected backtracking line search). Metres and radians.
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first setting out of range.
        """
    @property
    def armijo(self) -> float:
        """
        Sufficient-decrease constant of the line search.
        """
    @armijo.setter
    def armijo(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def backtrack(self) -> float:
        """
        Step factor after a rejected trial.
        """
    @backtrack.setter
    def backtrack(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def damping(self) -> float:
        """
        Levenberg damping lambda = damping |r|^2 of the Gauss-Newton steps (> 0).
        """
    @damping.setter
    def damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def function_tolerance(self) -> float:
        ...
    @function_tolerance.setter
    def function_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_iterations(self) -> int:
        """
        Newton steps at most per descent.
        """
    @max_iterations.setter
    def max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_line_search_steps(self) -> int:
        ...
    @max_line_search_steps.setter
    def max_line_search_steps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def max_step_rad(self) -> float:
        """
        Longest step of any angle.
        """
    @max_step_rad.setter
    def max_step_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def restart_when_stationary(self) -> bool:
        """
        Descend again from the 8 corners of the limits when stuck above tolerance.
        """
    @restart_when_stationary.setter
    def restart_when_stationary(self, arg0: bool) -> None:
        ...
    @property
    def second_order_ratio(self) -> float:
        """
        Switch to full-Hessian Newton steps once the linear model leaves more than this fraction of |r|.
        """
    @second_order_ratio.setter
    def second_order_ratio(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def step_tolerance_rad(self) -> float:
        ...
    @step_tolerance_rad.setter
    def step_tolerance_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tolerance_m(self) -> float:
        """
        Converged when |pad - target| <= this.
        """
    @tolerance_m.setter
    def tolerance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class IkSummary:
    """
    What one solve did.
    """
    @property
    def initial_residual_m(self) -> float:
        """
        |pad - target| at the start (projected into the limits), metres.
        """
    @property
    def iterations(self) -> int:
        """
        Newton steps, restarts included.
        """
    @property
    def residual_m(self) -> float:
        """
        |pad - target| at the answer, metres.
        """
    @property
    def status(self) -> IkStatus:
        ...
class IkResult:
    """
    One finger IK answer.
    """
    @property
    def angles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Free angles (3,) [flexion 1, abduction 1, flexion 2], radians, inside the limits.
        """
    @property
    def summary(self) -> IkSummary:
        ...
class IkBatchResult:
    """
    Answers of solve_ik_batch, index-aligned with its targets.
    """
    @property
    def angles(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N, 3) free angles, radians, inside the limits.
        """
    @property
    def initial_residual_m(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N,) the same at the start.
        """
    @property
    def iterations(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        (N,) Newton steps, restarts included.
        """
    @property
    def residual_m(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N,) |pad - target| at the answer, metres.
        """
    @property
    def status(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        (N,) int: IkStatus values.
        """
class MlpTrainSummary:
    """
    What Mlp.train did. Costs are E = mean over examples of 1/2 |output - target|^2 in network units (after output scaling).
    """
    def __repr__(self) -> str:
        ...
    @property
    def best_epoch(self) -> int:
        """
        Epoch whose parameters were kept, an index into the curves; -1: the initial ones.
        """
    @property
    def cost_per_epoch(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Training cost after each epoch, (epochs,).
        """
    @property
    def epochs(self) -> int:
        """
        Epochs run.
        """
    @property
    def final_cost(self) -> float:
        """
        Cost of the parameters the network holds now (those after best_epoch).
        """
    @property
    def final_validation_cost(self) -> float:
        ...
    @property
    def initial_cost(self) -> float:
        ...
    @property
    def initial_validation_cost(self) -> float:
        """
        NaN without validation examples.
        """
    @property
    def status(self) -> str:
        """
        'hit_max_epochs', 'cost_too_small', 'validation_stalled' or 'diverged'.
        """
    @property
    def validation_cost_per_epoch(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Validation cost after each epoch, (epochs,); (0,) without validation examples.
        """
class Mlp:
    """
    A fully connected network: u = input_scale * x + input_offset, h[l+1] = f_l(W_l h[l] + b_l), y = (h[L] - output_offset) / output_scale.
    """
    @staticmethod
    def from_arrays(arrays: dict) -> Mlp:
        """
        The network that to_arrays described; ValueError on a missing or misshapen entry.
        """
    def __init__(self, layer_sizes: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex], activations: collections.abc.Sequence[str], seed: typing.SupportsInt | typing.SupportsIndex = 0) -> None:
        """
        layer_sizes: inputs, hidden layers..., outputs (e.g. [3, 6, 3]); activations: one of 'binary_sigmoid', 'tanh', 'relu', 'linear' per layer of weights; seed: initial weights (Glorot or He uniform), biases zero, scalings identity.
        """
    def __repr__(self) -> str:
        ...
    def cost(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        E = mean over examples of 1/2 |output - target|^2, network units.
        """
    def fit_scaling(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], input_low: typing.SupportsFloat | typing.SupportsIndex = -1.0, input_high: typing.SupportsFloat | typing.SupportsIndex = 1.0) -> None:
        """
        Fit the input map to x's per-feature range (onto [input_low, input_high]) and the output map to y's (onto [0.1, 0.9] for a sigmoid output, [-0.9, 0.9] tanh, [0.1, 0.9] ReLU, [-1, 1] linear).
        """
    def forward(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Outputs (N, output_size) of inputs x (N, input_size), data units.
        """
    def gradient(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        dE/d(parameters), (parameter_count,), by backpropagation.
        """
    def to_arrays(self) -> dict:
        """
        Dict of numpy arrays: layer_sizes (L+1,) int64, activations (L,) str, layer<l>/weights (n[l+1], n[l]), layer<l>/biases (n[l+1],), input_scale, input_offset (n[0],), output_scale, output_offset (n[L],).
        """
    def train(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], y: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], *, epochs: typing.SupportsInt | typing.SupportsIndex = 100, learning_rate: typing.SupportsFloat | typing.SupportsIndex = 0.04, batch_size: typing.SupportsInt | typing.SupportsIndex = 1, optimizer: str = 'sgd', momentum: typing.SupportsFloat | typing.SupportsIndex = 0.0, adam_beta1: typing.SupportsFloat | typing.SupportsIndex = 0.9, adam_beta2: typing.SupportsFloat | typing.SupportsIndex = 0.999, adam_epsilon: typing.SupportsFloat | typing.SupportsIndex = 1e-08, shuffle: bool = True, seed: typing.SupportsInt | typing.SupportsIndex = 0, cost_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.0, validation_patience: typing.SupportsInt | typing.SupportsIndex = 0, validation: tuple[typing.Annotated[numpy.typing.ArrayLike, numpy.float64], typing.Annotated[numpy.typing.ArrayLike, numpy.float64]] | None = None) -> MlpTrainSummary:
        """
        Train on x (N, input_size) -> y (N, output_size), data units, with the current scalings (call fit_scaling first). Defaults: the paper's online SGD, learning rate 0.04. optimizer 'sgd' or 'adam'; validation: (x, y) to watch, and with validation_patience > 0 early stopping that keeps the best validation epoch. Same network, data and options give the same weights bit for bit.
        """
    @property
    def activations(self) -> list[str]:
        ...
    @property
    def input_size(self) -> int:
        ...
    @property
    def layer_sizes(self) -> list[int]:
        ...
    @property
    def output_size(self) -> int:
        ...
    @property
    def parameter_count(self) -> int:
        ...
    @property
    def parameters(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Every weight and bias, (parameter_count,): per layer W_l row-major (rows = units of layer l+1), then b_l.
        """
    @parameters.setter
    def parameters(self, arg1: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> None:
        ...
class FingeringOptions:
    """
    Weights of the fingering effort (dimensionless; 1 = a finger at the edge of its comfortable reach). See cpp/include/violinhand/fingering.hpp for each term.
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        ...
    @property
    def beyond_heel_weight_per_cm(self) -> float:
        ...
    @beyond_heel_weight_per_cm.setter
    def beyond_heel_weight_per_cm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def broken_double_stop_weight(self) -> float:
        ...
    @broken_double_stop_weight.setter
    def broken_double_stop_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def broken_string_pair_change_weight(self) -> float:
        ...
    @broken_string_pair_change_weight.setter
    def broken_string_pair_change_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def contraction_weight(self) -> float:
        ...
    @contraction_weight.setter
    def contraction_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def crossing_fast_ioi_s(self) -> float:
        ...
    @crossing_fast_ioi_s.setter
    def crossing_fast_ioi_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def crossing_skip_weight(self) -> float:
        ...
    @crossing_skip_weight.setter
    def crossing_skip_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def crossing_weight(self) -> float:
        ...
    @crossing_weight.setter
    def crossing_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def open_loud_velocity(self) -> float:
        ...
    @open_loud_velocity.setter
    def open_loud_velocity(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def open_loud_weight(self) -> float:
        ...
    @open_loud_weight.setter
    def open_loud_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def open_sustain_s(self) -> float:
        ...
    @open_sustain_s.setter
    def open_sustain_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def open_sustain_weight(self) -> float:
        ...
    @open_sustain_weight.setter
    def open_sustain_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def outside_first_position_weight(self) -> float:
        ...
    @outside_first_position_weight.setter
    def outside_first_position_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_weight_per_cm(self) -> float:
        ...
    @position_weight_per_cm.setter
    def position_weight_per_cm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def same_finger_fifth_weight(self) -> float:
        ...
    @same_finger_fifth_weight.setter
    def same_finger_fifth_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def same_finger_weight(self) -> float:
        ...
    @same_finger_weight.setter
    def same_finger_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_free_discount(self) -> float:
        ...
    @shift_free_discount.setter
    def shift_free_discount(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_free_full_s(self) -> float:
        ...
    @shift_free_full_s.setter
    def shift_free_full_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_hold_share(self) -> float:
        ...
    @shift_hold_share.setter
    def shift_hold_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_speed_weight(self) -> float:
        ...
    @shift_speed_weight.setter
    def shift_speed_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_weight(self) -> float:
        ...
    @shift_weight.setter
    def shift_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_weight_per_cm(self) -> float:
        ...
    @shift_weight_per_cm.setter
    def shift_weight_per_cm(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def stretch_weight(self) -> float:
        ...
    @stretch_weight.setter
    def stretch_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class HandSpanOptions:
    """
    How the hand's span is derived.
    """
    def __init__(self) -> None:
        ...
    @property
    def comfortable_share(self) -> float:
        ...
    @comfortable_share.setter
    def comfortable_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def playing_mcp_flexion_rad(self) -> float:
        ...
    @playing_mcp_flexion_rad.setter
    def playing_mcp_flexion_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def playing_pip_flexion_rad(self) -> float:
        ...
    @playing_pip_flexion_rad.setter
    def playing_pip_flexion_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class HandSpan:
    """
    Reach of each finger (index 0 = finger 1) along the string in one hand frame, metres from the index's natural place toward the bridge.
    """
    @property
    def comfortable_back_m(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def comfortable_forward_m(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def max_back_m(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def max_forward_m(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def natural_m(self) -> numpy.typing.NDArray[numpy.float64]:
        ...
    @property
    def pad_width_m(self) -> float:
        ...
class FingeringSolution:
    """
    One fingering, score order.
    """
    @property
    def cost(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        (N,) float: each note's effort and that of the step into it
        """
    @property
    def finger(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        (N,) int: 0 open .. 4 little
        """
    @property
    def frame(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        (N,) int: semitones of the index's natural stop (hand frame)
        """
    @property
    def position(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        (N,) int: conventional position number
        """
    @property
    def string(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        (N,) int: 0 G .. 3 E
        """
    @property
    def total_cost(self) -> float:
        ...
class FingeringGraph:
    """
    Candidates and effort of a score's fingering. Arrays are (N,) in score order: MIDI pitch, onset and duration in seconds, velocity 0..1, chord id (-1 alone), and the string and finger printed in the score (-1 free). forbidden: (note, string, finger, position) tuples, -1 = any.
    """
    def __init__(self, pitch: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], onset_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], duration_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], chord: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], string: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], finger: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], hand: Hand | None = None, options: FingeringOptions | None = None, span_options: HandSpanOptions | None = None, violin: Violin | None = None, forbidden: collections.abc.Sequence[tuple[typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex, typing.SupportsInt | typing.SupportsIndex]] = []) -> None:
        ...
    def alternatives(self) -> list:
        """
        Per score note, [(string, finger, position, frame, total_cost)] cheapest first: the best complete fingering through each placement (exact min-marginals).
        """
    def candidates(self, k: typing.SupportsInt | typing.SupportsIndex) -> dict:
        """
        Candidates of serial note k: dict of (K,) arrays.
        """
    def k_best(self, k: typing.SupportsInt | typing.SupportsIndex) -> list[FingeringSolution]:
        """
        The k cheapest fingerings differing in some note's (string, finger, position).
        """
    def path_cost(self, path: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> float:
        """
        Total effort of a path (candidate index per serial note).
        """
    def solve(self, method: str = 'best_first') -> tuple[FingeringSolution, dict]:
        """
        (FingeringSolution, summary dict); the solution is empty when infeasible.
        """
    def transition_costs(self, k: typing.SupportsInt | typing.SupportsIndex) -> numpy.typing.NDArray[numpy.float64]:
        """
        (K_k, K_k+1) efforts of stepping from serial note k to k + 1, excluding the second note's own effort; inf where impossible.
        """
    @property
    def feasible(self) -> bool:
        ...
    @property
    def note_count(self) -> int:
        ...
    @property
    def order(self) -> numpy.typing.NDArray[numpy.int32]:
        """
        (N,) int: score index of each note in serial order
        """
    @property
    def span(self) -> HandSpan:
        ...
class PowellStatus:
    """
    Why minimize_powell stopped.
    
    Members:
    
      CONVERGED : the function or x tolerance was met
    
      MAX_ITERATIONS : max_iterations ran out
    
      MAX_EVALUATIONS : max_evaluations ran out
    
      FAILED : the objective returned NaN or an infinity
    """
    CONVERGED: typing.ClassVar[PowellStatus]
    FAILED: typing.ClassVar[PowellStatus]
    MAX_EVALUATIONS: typing.ClassVar[PowellStatus]
    MAX_ITERATIONS: typing.ClassVar[PowellStatus]
    __members__: typing.ClassVar[dict[str, PowellStatus]]
    @typing.overload
    def __eq__(self, other: PowellStatus) -> bool:
        ...
    @typing.overload
    def __eq__(self, other: typing.Any) -> bool:
        ...
    def __getstate__(self) -> int:
        ...
    def __hash__(self) -> int:
        ...
    def __index__(self) -> int:
        ...
    def __init__(self, value: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __int__(self) -> int:
        ...
    @typing.overload
    def __ne__(self, other: PowellStatus) -> bool:
        ...
    @typing.overload
    def __ne__(self, other: typing.Any) -> bool:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, state: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    def __str__(self) -> str:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def value(self) -> int:
        ...
class PowellResult:
    """
    What minimize_powell found.
    """
    def __repr__(self) -> str:
        ...
    @property
    def evaluations(self) -> int:
        """
        Objective evaluations, the one at x0 included.
        """
    @property
    def fun(self) -> float:
        """
        Objective at x, the lowest value seen.
        """
    @property
    def initial_fun(self) -> float:
        """
        Objective at x0.
        """
    @property
    def iterations(self) -> int:
        """
        Completed iterations.
        """
    @property
    def status(self) -> PowellStatus:
        ...
    @property
    def x(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Best point found, (n,).
        """
class WristLikeProblem:
    """
    A stand-in for the wrist objective with its shape: x (6,) = wrist position (m) and rotation vector (rad), violin frame.
    """
    @staticmethod
    def rest_state() -> numpy.typing.NDArray[numpy.float64]:
        """
        Frame 0's optimum, (6,).
        """
    @staticmethod
    def scale() -> numpy.typing.NDArray[numpy.float64]:
        """
        Typical size of each coordinate, (6,): 0.01 m, 0.1 rad.
        """
    def __call__(self, x: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        The objective at x (6,).
        """
    def __init__(self, frame: typing.SupportsInt | typing.SupportsIndex = 1, previous_state: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, frames_per_second: typing.SupportsFloat | typing.SupportsIndex = 60.0) -> None:
        """
        The problem of `frame`, measuring movement from `previous_state` (6,), by default the rest state (frame 0's optimum).
        """
class WristOptions:
    """
    Weights and scales of the wrist objective G (see wrist.hpp for each default's source); a violation v counts weight * (v/scale)^2.
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad setting.
        """
    @property
    def bone_radius_m(self) -> float:
        ...
    @bone_radius_m.setter
    def bone_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def feasible_residual_m(self) -> float:
        ...
    @feasible_residual_m.setter
    def feasible_residual_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def finger_radius_m(self) -> float:
        ...
    @finger_radius_m.setter
    def finger_radius_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def friction_cone_half_angle_rad(self) -> float:
        ...
    @friction_cone_half_angle_rad.setter
    def friction_cone_half_angle_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def joint_clearance_m(self) -> float:
        ...
    @joint_clearance_m.setter
    def joint_clearance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def powell_ftol(self) -> float:
        """
        Wrist Powell: relative decrease of G per iteration below which it stops.
        """
    @powell_ftol.setter
    def powell_ftol(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def powell_line_tolerance(self) -> float:
        """
        Wrist Powell: relative resolution of each line minimisation.
        """
    @powell_line_tolerance.setter
    def powell_line_tolerance(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def powell_max_evaluations(self) -> int:
        """
        Wrist Powell: most evaluations of G per solve.
        """
    @powell_max_evaluations.setter
    def powell_max_evaluations(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def powell_xtol(self) -> float:
        """
        Wrist Powell: move per iteration (units of 1 cm and 0.1 rad) below which it stops.
        """
    @powell_xtol.setter
    def powell_xtol(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reference_tilt_rad(self) -> float:
        ...
    @reference_tilt_rad.setter
    def reference_tilt_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_across_scale_m(self) -> float:
        ...
    @shift_across_scale_m.setter
    def shift_across_scale_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_along_scale_m(self) -> float:
        ...
    @shift_along_scale_m.setter
    def shift_along_scale_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_rotation_scale_rad(self) -> float:
        ...
    @shift_rotation_scale_rad.setter
    def shift_rotation_scale_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def tip_clearance_m(self) -> float:
        ...
    @tip_clearance_m.setter
    def tip_clearance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weight_collision(self) -> float:
        ...
    @weight_collision.setter
    def weight_collision(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weight_finger_crossing(self) -> float:
        ...
    @weight_finger_crossing.setter
    def weight_finger_crossing(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weight_friction_cone(self) -> float:
        ...
    @weight_friction_cone.setter
    def weight_friction_cone(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weight_ik_residual(self) -> float:
        ...
    @weight_ik_residual.setter
    def weight_ik_residual(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weight_joint_limits(self) -> float:
        ...
    @weight_joint_limits.setter
    def weight_joint_limits(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weight_wrist_rest(self) -> float:
        ...
    @weight_wrist_rest.setter
    def weight_wrist_rest(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def weight_wrist_shift(self) -> float:
        ...
    @weight_wrist_shift.setter
    def weight_wrist_shift(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class FrameSolution:
    """
    One solved frame (violin frame, metres, radians).
    """
    @property
    def evaluations(self) -> int:
        ...
    @property
    def feasible(self) -> bool:
        ...
    @property
    def g(self) -> float:
        ...
    @property
    def g_terms(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        G's terms at the final pose, (7,), in G_TERM_NAMES order.
        """
    @property
    def infeasible_finger(self) -> int:
        ...
    @property
    def pad_points(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Pad points of the four fingers, (4, 3), metres, violin frame.
        """
    @property
    def passive_optimised(self) -> int:
        ...
    @property
    def pose(self) -> dict:
        """
        dict: wrist_position (3,), wrist_orientation (4,) w,x,y,z, angles (5, 4).
        """
    @property
    def wrist_summary(self) -> dict:
        """
        dict: initial_cost, final_cost, iterations, evaluations, status of the wrist solve.
        """
class WristObjective:
    """
    G of one frame as a function of the wrist parameters (6,): position (m, violin frame), rotation vector (rad) about the reference playing orientation.
    """
    def __call__(self, parameters: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> float:
        """
        G at the parameters (6,).
        """
    def minimize(self, start: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> tuple[numpy.typing.NDArray[numpy.float64], dict]:
        """
        Our Powell from `start` (6,): (parameters (6,), summary dict with initial_cost, final_cost, iterations, evaluations, status).
        """
    def terms(self, parameters: typing.Annotated[numpy.typing.ArrayLike, numpy.float64]) -> numpy.typing.NDArray[numpy.float64]:
        """
        G's terms (7,) at the parameters (6,).
        """
    @property
    def start(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        The previous wrist's parameters (6,): the warm start.
        """
class FrameSolver:
    """
    The per-frame solve of the optimisation mode: the wrist by Powell on G, the active fingers by IK, the passive fingers by a spring-damper. Targets are dicts: state (4,) int, pad_constrained (4,) bool, target (4, 3) m, string (4,) int, hand_position_x_m. Poses are dicts: wrist_position (3,), wrist_orientation (4,) w,x,y,z, angles (5, 4).
    """
    def __init__(self, hand: Hand | None = None, violin: Violin | None = None, options: WristOptions | None = None) -> None:
        """
        Defaults: the adult hand, a 4/4 violin, WristOptions(). ValueError naming the first unphysical field of hand, violin or options.
        """
    def objective(self, targets: dict, previous: dict, dt_s: typing.SupportsFloat | typing.SupportsIndex) -> WristObjective:
        """
        G of this frame as a callable of the wrist parameters (a copy of the solver).
        """
    def reset(self) -> None:
        """
        Zero the passive fingers' velocities.
        """
    def rest_pose(self, hand_position_x_m: typing.SupportsFloat | typing.SupportsIndex) -> dict:
        """
        The rest pose (a pose dict) for the hand position: the index's stop, metres.
        """
    def solve(self, targets: dict, previous: dict, dt_s: typing.SupportsFloat | typing.SupportsIndex) -> FrameSolution:
        """
        Solve one frame.
        """
class WristNetworks:
    """
    Networks from the constrained fingers' pad targets to the six wrist parameters (position in the violin frame, metres; rotation vector in radians about the wrist module's reference playing orientation): the paper's set (kind 'paper_set') or one single network (kind 'single').
    """
    @staticmethod
    def from_networks(networks: dict, kind: str = 'paper_set') -> WristNetworks:
        """
        From named networks (a dict name -> Mlp, as load_networks returns): position_<member> and orientation_<member> for the set, 'single' for the single network; other names are ignored.
        """
    @staticmethod
    def paper_set(seed: typing.SupportsInt | typing.SupportsIndex = 0) -> WristNetworks:
        """
        The paper's set with random initial weights: per member a position network (3-3 or 6-3) and an orientation network (3-6-3 or 6-6-3), binary sigmoid.
        """
    @staticmethod
    def single(hidden: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex] = [64, 64], activation: str = 'tanh', seed: typing.SupportsInt | typing.SupportsIndex = 0) -> WristNetworks:
        """
        One network 16 -> hidden -> 6 (four pad targets and four active flags in), `activation` on the hidden layers, linear output.
        """
    def networks(self) -> dict:
        """
        Copies of the networks by file name (for save_networks), in a fixed order.
        """
    def predict(self, targets: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], constrained: typing.Annotated[numpy.typing.ArrayLike, numpy.bool]) -> numpy.typing.NDArray[numpy.float64]:
        """
        Wrist parameters (N, 6) for pad targets (N, 4, 3) (violin frame, metres) with constrained flags (N, 4); NaN rows where no finger is constrained.
        """
    @property
    def kind(self) -> str:
        ...
    @property
    def parameter_count(self) -> int:
        """
        Weights and biases in all.
        """
    @property
    def trained_hand_length_m(self) -> float:
        """
        Hand.length_m of the hand whose examples the networks learned (the adult hand's unless set; network files record it).
        """
    @trained_hand_length_m.setter
    def trained_hand_length_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class NetworkWristOptions:
    """
    NN mode's settings: the drift to the rest pose with no constrained finger, and the repair of a wrist that misses a stop.
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad setting.
        """
    @property
    def hold_or_solve_infeasible(self) -> bool:
        """
        A frame still infeasible after the repair: try the wrist of the frame before moved onto the stops, then the optimisation mode's solve.
        """
    @hold_or_solve_infeasible.setter
    def hold_or_solve_infeasible(self, arg0: bool) -> None:
        ...
    @property
    def polish_ftol(self) -> float:
        """
        Powell's relative tolerance on G for the polish.
        """
    @polish_ftol.setter
    def polish_ftol(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def polish_infeasible(self) -> bool:
        """
        Polish a frame still infeasible by Powell over G.
        """
    @polish_infeasible.setter
    def polish_infeasible(self, arg1: bool) -> None:
        ...
    @property
    def polish_xtol(self) -> float:
        """
        Powell's tolerance on the scaled wrist for the polish.
        """
    @polish_xtol.setter
    def polish_xtol(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reach_iterations(self) -> int:
        """
        Gauss-Newton steps moving the networks' wrist onto the stops (0: none).
        """
    @reach_iterations.setter
    def reach_iterations(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def reach_tolerance_m(self) -> float:
        """
        Pad-to-target distance (m) at which the reach steps stop.
        """
    @reach_tolerance_m.setter
    def reach_tolerance_m(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rescue_polished(self) -> bool:
        """
        After a failed polish, also run the optimisation mode's rescue search.
        """
    @rescue_polished.setter
    def rescue_polished(self, arg1: bool) -> None:
        ...
    @property
    def rest_time_constant_s(self) -> float:
        ...
    @rest_time_constant_s.setter
    def rest_time_constant_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class WristExampleOptions:
    """
    The sampling of fingertip configurations and the training-mode solve (see wrist_networks.hpp for each default's source).
    """
    @staticmethod
    def training_wrist_options(base: WristOptions) -> WristOptions:
        """
        `base` without the wrist-shift term and with the rest term at weight 1.
        """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad setting.
        """
    @property
    def fifth_share(self) -> float:
        ...
    @fifth_share.setter
    def fifth_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def highest_frame(self) -> int:
        ...
    @highest_frame.setter
    def highest_frame(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def in_between_share(self) -> float:
        ...
    @in_between_share.setter
    def in_between_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lift_max_m(self) -> float:
        ...
    @lift_max_m.setter
    def lift_max_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lifted_share(self) -> float:
        ...
    @lifted_share.setter
    def lifted_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def lowest_frame(self) -> int:
        ...
    @lowest_frame.setter
    def lowest_frame(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def pair_share(self) -> float:
        ...
    @pair_share.setter
    def pair_share(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def samples(self) -> int:
        ...
    @samples.setter
    def samples(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def start_position_m(self) -> float:
        ...
    @start_position_m.setter
    def start_position_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def start_rotation_rad(self) -> float:
        ...
    @start_rotation_rad.setter
    def start_rotation_rad(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def starts(self) -> int:
        ...
    @starts.setter
    def starts(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def threads(self) -> int:
        ...
    @threads.setter
    def threads(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def wrist(self) -> WristOptions:
        """
        The training-mode G's WristOptions (training_wrist_options of the defaults).
        """
    @wrist.setter
    def wrist(self, arg0: WristOptions) -> None:
        ...
class WristExampleSet:
    """
    Training examples: the feasible sampled frames and their training-mode wrists.
    """
    @staticmethod
    def from_arrays(arrays: dict) -> WristExampleSet:
        """
        Examples from the dict that `arrays` gives (e.g. saved with numpy).
        """
    def __len__(self) -> int:
        ...
    @property
    def arrays(self) -> dict:
        """
        Dict of arrays over the N examples: targets (N, 4, 3) metres, constrained (N, 4) bool, string (N, 4) (-1 none), state (N, 4) finger states, hand_position_x_m (N,), wrist (N, 6) parameters, g (N,).
        """
    @property
    def evaluations(self) -> int:
        ...
    @property
    def infeasible(self) -> int:
        ...
    @property
    def sampled(self) -> int:
        ...
class TimelineOptions:
    """
    Settings of the active-finger timeline (seconds, metres).
    """
    keep_fingers_down: bool
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad setting.
        """
    @property
    def fastest_shift_fraction(self) -> float:
        ...
    @fastest_shift_fraction.setter
    def fastest_shift_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def flight_arc_height_m(self) -> float:
        ...
    @flight_arc_height_m.setter
    def flight_arc_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hover_height_m(self) -> float:
        ...
    @hover_height_m.setter
    def hover_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def idle_height_m(self) -> float:
        ...
    @idle_height_m.setter
    def idle_height_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kept_down_spacing_m(self) -> float:
        ...
    @kept_down_spacing_m.setter
    def kept_down_spacing_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def min_sound_fraction(self) -> float:
        ...
    @min_sound_fraction.setter
    def min_sound_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def post_fly_lift_m(self) -> float:
        ...
    @post_fly_lift_m.setter
    def post_fly_lift_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def post_fly_time_s(self) -> float:
        ...
    @post_fly_time_s.setter
    def post_fly_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def push_time_s(self) -> float:
        ...
    @push_time_s.setter
    def push_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_min_sound_fraction(self) -> float:
        ...
    @shift_min_sound_fraction.setter
    def shift_min_sound_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def shift_speed_fraction(self) -> float:
        ...
    @shift_speed_fraction.setter
    def shift_speed_fraction(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class BowOptions:
    """
    Settings of the bowing (metres, seconds).
    """
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad setting.
        """
    @property
    def bow_length_m(self) -> float:
        ...
    @bow_length_m.setter
    def bow_length_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def bridge_distance_m(self) -> float:
        ...
    @bridge_distance_m.setter
    def bridge_distance_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def crossing_time_s(self) -> float:
        ...
    @crossing_time_s.setter
    def crossing_time_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def hair_length_m(self) -> float:
        ...
    @hair_length_m.setter
    def hair_length_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_bow_speed_mps(self) -> float:
        ...
    @max_bow_speed_mps.setter
    def max_bow_speed_mps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SynthesisOptions:
    """
    Settings of the synthesis: frame rate and each stage's options.
    """
    bow: BowOptions
    timeline: TimelineOptions
    wrist: WristOptions
    def __init__(self) -> None:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first bad setting.
        """
    @property
    def fps(self) -> float:
        """
        Frames per second, (0, 1000].
        """
    @fps.setter
    def fps(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def max_refingerings(self) -> int:
        ...
    @max_refingerings.setter
    def max_refingerings(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def networks(self) -> NetworkWristOptions:
        """
        NN mode's settings.
        """
    @networks.setter
    def networks(self, arg0: NetworkWristOptions) -> None:
        ...
    @property
    def settle_frames(self) -> int:
        ...
    @settle_frames.setter
    def settle_frames(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def thumb_between_fingers(self) -> float:
        ...
    @thumb_between_fingers.setter
    def thumb_between_fingers(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def thumb_slide_m(self) -> float:
        ...
    @thumb_slide_m.setter
    def thumb_slide_m(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def wrist_top_turn_rate_rad_s(self) -> float:
        ...
    @wrist_top_turn_rate_rad_s.setter
    def wrist_top_turn_rate_rad_s(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
def bone_segments(hand: Hand | None = None) -> dict:
    """
    The hand's visible body as rounded segments, each rigidly bound to one joint: a dict of 'name' (M names), 'joint' (M,) skeleton joint index, 'start' and 'end' (M, 3) in that joint's frame, metres, 'radius' (M, 2) radii at start and end, metres.
    """
def compare_network_wrists(networks: WristNetworks, notes: dict, wrist_position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], wrist_orientation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], finger_angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], thumb_angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], fps: typing.SupportsFloat | typing.SupportsIndex, hand: Hand, violin: Violin, training: WristExampleOptions, labellers: collections.abc.Sequence[WristNetworks] = [], progress: collections.abc.Callable[[int, int], None] = None) -> dict:
    """
    The networks against the optimiser on every frame with a constrained finger of an optimisation-mode performance (its notes dict and per-frame poses at fps): per frame (M rows) frame, member, the wrist parameters (M, 6) optimised, training (the training-mode optimiser on the frame's example: its constrained fingers alone, as the examples are made), relabelled (that relabelled from each of `labellers` in turn; training without them) and predicted, training_feasible, relabelled_whole_frame and whole_frame_feasible (the same on the frame's whole targets, fingers in flight and open strings included), reaches (IK puts every stop within 0.5 mm at the networks' wrist), feasible, reaches_after_steps (the same after NN mode's reach steps), and the optimisation mode's G (and its terms) at the optimised and the predicted wrist.
    """
def constrained_frame_targets(notes: dict, frame_count: typing.SupportsInt | typing.SupportsIndex, fps: typing.SupportsFloat | typing.SupportsIndex, hand: Hand, violin: Violin) -> dict:
    """
    The frames with a constrained finger of a performance (its notes dict, frame_count frames at fps), the frames compare_network_wrists compares: a dict of M frames' targets as WristExampleSet.arrays has them (targets (M, 4, 3) m, constrained, string, state, hand_position_x_m (M,) the timeline's, open_string_sounding (M, 4)) and frame (M,), their indices.
    """
def example_frames(frames: dict, violin: Violin) -> dict:
    """
    Each of M frames (a dict as constrained_frame_targets gives) as a training example holds it, the dict solve_training_frames solves: the constrained fingers alone (no finger in flight, no open string sounding) and the hand position they imply. ValueError for a frame without a constrained finger.
    """
def fingering_hand_span(hand: Hand, options: HandSpanOptions | None = None) -> HandSpan:
    """
    How far each finger of `hand` reaches along a string in one hand frame.
    """
def generate_wrist_examples(hand: Hand, violin: Violin, options: WristExampleOptions, progress: collections.abc.Callable[[int, int], None] = None) -> WristExampleSet:
    """
    Sample options.samples fingertip configurations and solve each in training mode; progress(done, total) is called now and then. Deterministic given options.seed.
    """
def minimize_powell(fun: typing.Any, x0: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], lower: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, upper: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, *, initial_step: typing.SupportsFloat | typing.SupportsIndex = 0.1, scale: typing.Annotated[numpy.typing.ArrayLike, numpy.float64] | None = None, ftol: typing.SupportsFloat | typing.SupportsIndex = 1e-08, ftol_absolute: typing.SupportsFloat | typing.SupportsIndex = 1e-20, xtol: typing.SupportsFloat | typing.SupportsIndex = 1e-06, line_tolerance: typing.SupportsFloat | typing.SupportsIndex = 0.001, max_iterations: typing.SupportsInt | typing.SupportsIndex = 200, max_evaluations: typing.SupportsInt | typing.SupportsIndex = 10000) -> PowellResult:
    """
    Minimise fun(x) -> float from x0 (n,) by Powell's direction-set method with Brent line searches, inside the box lower <= x <= upper ((n,) each, infinities allowed) if given; fun is never evaluated outside it. Lengths are in units of scale (n,), default ones. Converged when an iteration lowers f from f0 to f1 with 2|f0 - f1| <= ftol (|f0| + |f1|) + ftol_absolute, or moves every x[i] by at most xtol * scale[i]. A WristLikeProblem as fun runs without the interpreter (GIL released). Exceptions raised by fun propagate; NaN or infinite values end the run with status FAILED. ValueError for bad x0, bounds or options.
    """
def position_number(frame_semitones: typing.SupportsInt | typing.SupportsIndex) -> int:
    """
    Conventional position number of a hand frame (semitones of the index's stop).
    """
def relabel_wrist_examples(examples: WristExampleSet, labeller: WristNetworks, hand: Hand, violin: Violin, options: WristExampleOptions, progress: collections.abc.Callable[[int, int], None] = None) -> tuple[WristExampleSet, int]:
    """
    The examples relabelled (continuation): each solved in training mode again from the labeller's prediction, one start, and replaced where that is feasible and of lower G. Returns (the new WristExampleSet, how many were replaced); evaluations adds theirs.
    """
def skeleton_joint_parents() -> list[int]:
    """
    Parent index of each joint in skeleton order (-1 for the wrist).
    """
def skeleton_joint_paths(hand: Hand | None = None) -> list[str]:
    """
    Joint paths in skeleton order ('wrist', 'wrist/index_mcp', ...), as UsdSkel's joints attribute takes them; hand None = the adult hand.
    """
def skeleton_transforms(wrist_position: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], wrist_orientation: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], finger_angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], thumb_angles: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], hand: Hand | None = None) -> dict:
    """
    Joint transforms of N poses by forward kinematics. In: wrist_position (N, 3) metres, violin frame; wrist_orientation (N, 4) unit quaternions w, x, y, z (violin <- hand); finger_angles (N, 4, 4) radians [MCP flexion, MCP abduction, PIP, DIP] per finger index..little; thumb_angles (N, 4) radians [CMC flexion, CMC abduction, MCP, IP]. Out, a dict: 'translations' (N, 21, 3) joint origins in the parent frame, metres; 'rotations' (N, 21, 4) parent <- joint quaternions w, x, y, z, each on the previous frame's hemisphere; 'skeleton_transforms' (N, 21, 4, 4) violin frame <- joint, p' = M @ p.
    """
def solve_training_frames(frames: dict, seed_indices: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], hand: Hand, violin: Violin, options: WristExampleOptions, labellers: collections.abc.Sequence[WristNetworks] = [], progress: collections.abc.Callable[[int, int], None] = None) -> dict:
    """
    The training-mode solve of M frames (a dict as constrained_frame_targets gives; each frame taken as its example: its constrained fingers alone and the hand position they imply), frame k's starts drawn from (options.seed, seed_indices[k]), each feasible one then relabelled from the prediction of each of `labellers` in turn: dict of wrist (M, 6) parameters, g (M,), feasible (M,) bool, evaluations (M,), hand_position_x_m (M,) the implied one. On options.threads threads, the same result.
    """
def synthesize(pitch: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], onset_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], duration_s: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], velocity: typing.Annotated[numpy.typing.ArrayLike, numpy.float64], chord: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], slur: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], score_string: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], score_finger: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], string: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], finger: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], position: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], hand_frame: typing.Annotated[numpy.typing.ArrayLike, numpy.int32], options: SynthesisOptions | None = None, hand: Hand | None = None, violin: Violin | None = None, fingering_options: FingeringOptions | None = None, search_again: bool = True, progress: collections.abc.Callable[[int, int], None] | None = None, networks: WristNetworks = None) -> dict:
    """
    The optimisation mode, or with `networks` (WristNetworks) NN mode: notes (M,) arrays (score: pitch, onset_s, duration_s, velocity, chord, slur, the score's own string/finger marks or -1; fingering: string, finger, position, hand_frame or -1) -> a dict of per-frame arrays (N frames at options.fps from time 0; shapes as in violinhand.Performance), per-note fingering ('notes') and diagnostics. With search_again, a frame that cannot be made feasible makes the fingering search forbid that placement and search again (fingering_options, None = the defaults); hand None = the adult hand; wrist_source (N,) codes: 0 optimised, 1 networks, 2 networks then polished, 3 drifting to the rest pose, 4 approaching a jump; progress(done, total) is called now and then. Runs without the GIL; a signal (Ctrl-C: KeyboardInterrupt) stops it within a few frames.
    """
def train_wrist_networks(networks: WristNetworks, examples: WristExampleSet, *, epochs: typing.SupportsInt | typing.SupportsIndex, validation_share: typing.SupportsFloat | typing.SupportsIndex = 0.1, validation_patience: typing.SupportsInt | typing.SupportsIndex = 0, threads: typing.SupportsInt | typing.SupportsIndex = 1, seed: typing.SupportsInt | typing.SupportsIndex = 0, recipe: str = 'paper', learning_rate_decay: typing.SupportsFloat | typing.SupportsIndex | None = None, progress: collections.abc.Callable[[int, int], None] = None) -> dict:
    """
    Train each network on its share of the examples: recipe 'paper' (online SGD, learning rate 0.04) or 'adam' (Adam, WristTrainOptions::SingleNetworkTrainOptions), the recipe's step-size decay per epoch unless learning_rate_decay is given. Returns a dict per network (names, examples, cost curves, status).
    """
def wrist_network_member(constrained: typing.Annotated[numpy.typing.ArrayLike, numpy.bool]) -> int:
    """
    Member of the paper's set that the constrained fingers (4,) bool pick: 0..3 the 1-finger networks NN_1..NN_4, 4..9 the pairs NN_12, NN_13, NN_14, NN_23, NN_24, NN_34 of the lowest and highest constrained finger; -1 for none.
    """
def wrist_network_member_name(member: typing.SupportsInt | typing.SupportsIndex) -> str:
    """
    The member's name in network files: '1'..'4', '12'..'34'.
    """
G_TERM_NAMES: tuple = ('wrist_shift', 'wrist_rest', 'finger_crossing', 'friction_cone', 'collision', 'joint_limits', 'ik_residual')
__version__: str = '0.1.0'
