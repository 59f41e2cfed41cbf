#include <pybind11/stl.h>

#include "bindings.hpp"
#include "violinhand/violin.hpp"

namespace violinhand::bindings {

namespace {

// The model, once it has passed its checks: every method asks for it, since Python can set
// any field to anything between calls.
const ViolinModel& Valid(const ViolinModel& violin) {
  violin.Validate();
  return violin;
}

// Points (N, 3) in, one value per point out.
template <typename Fn>
DoubleArray MapPoints(const DoubleArg& arg, const char* name, Fn fn) {
  const DoubleArray points = Doubles(arg, name);
  RequireShape(points, name, {-1, 3}, "(N, 3)");
  RequireFinite(points, name);
  const auto in = points.unchecked<2>();
  DoubleArray out({in.shape(0)});
  auto o = out.mutable_unchecked<1>();
  for (py::ssize_t i = 0; i < in.shape(0); ++i) o(i) = fn(glm::dvec3(in(i, 0), in(i, 1), in(i, 2)));
  return out;
}

}  // namespace

void BindViolin(py::module_& m) {
  py::class_<PlayingPose>(m, "PlayingPose",
                          "Where the violin sits in the world (Y up, player facing +Z).")
      .def(py::init<>())
      .def_property(
          "nut_position_m", [](const PlayingPose& p) { return ToArray(p.nut_position_m); },
          [](PlayingPose& p, const DoubleArg& v) {
            p.nut_position_m = ToVec3(v, "nut_position_m");
          },
          "Nut position in the world, (3,), metres.")
      .def_readwrite("yaw_rad", &PlayingPose::yaw_rad, "Scroll turned to the player's left.")
      .def_readwrite("elevation_rad", &PlayingPose::elevation_rad, "Scroll raised.")
      .def_readwrite("roll_rad", &PlayingPose::roll_rad, "Top plate turned, E side down.");

  py::class_<StopPoint>(m, "StopPoint", "A stop of one string, violin frame, metres.")
      .def_readonly("string", &StopPoint::string)
      .def_readonly("semitones", &StopPoint::semitones)
      .def_readonly("x_m", &StopPoint::x_m)
      .def_property_readonly("fingerboard_point", [](const StopPoint& s) { return ToArray(s.fingerboard_point); })
      .def_property_readonly("pad_target", [](const StopPoint& s) { return ToArray(s.pad_target); })
      .def_property_readonly("resting_point", [](const StopPoint& s) { return ToArray(s.resting_point); })
      .def_property_readonly("surface_normal", [](const StopPoint& s) { return ToArray(s.surface_normal); });

  py::class_<ViolinModel>(m, "Violin",
                          "A 4/4 violin's geometry. Violin frame: origin at the nut on the "
                          "fingerboard's centre line, +x toward the bridge, +z away from the "
                          "fingerboard, +y toward the E string; metres.")
      .def(py::init<>())
      .def_readwrite("string_length_m", &ViolinModel::string_length_m)
      .def_readwrite("open_pitch_midi", &ViolinModel::open_pitch_midi)
      .def_readwrite("string_spread_nut_m", &ViolinModel::string_spread_nut_m)
      .def_readwrite("string_spread_bridge_m", &ViolinModel::string_spread_bridge_m)
      .def_readwrite("fingerboard_length_m", &ViolinModel::fingerboard_length_m)
      .def_readwrite("fingerboard_width_nut_m", &ViolinModel::fingerboard_width_nut_m)
      .def_readwrite("fingerboard_width_end_m", &ViolinModel::fingerboard_width_end_m)
      .def_readwrite("fingerboard_cross_radius_m", &ViolinModel::fingerboard_cross_radius_m)
      .def_readwrite("fingerboard_edge_thickness_m", &ViolinModel::fingerboard_edge_thickness_m)
      .def_readwrite("string_height_nut_m", &ViolinModel::string_height_nut_m)
      .def_readwrite("string_height_end_m", &ViolinModel::string_height_end_m)
      .def_readwrite("string_diameter_m", &ViolinModel::string_diameter_m)
      .def_readwrite("neck_length_m", &ViolinModel::neck_length_m)
      .def_readwrite("neck_depth_nut_m", &ViolinModel::neck_depth_nut_m)
      .def_readwrite("neck_depth_heel_m", &ViolinModel::neck_depth_heel_m)
      .def_readwrite("fingerboard_end_margin_m", &ViolinModel::fingerboard_end_margin_m)
      .def_readwrite("pose", &ViolinModel::pose)
      .def("validate", &ViolinModel::Validate,
           "Raise ValueError naming the first unphysical field.")
      .def(
          "stop_distance",
          [](const ViolinModel& v, double n) {
            return StopDistance(Valid(v), RequireFinite(n, "semitones"));
          },
          py::arg("semitones"),
          "Distance from the nut of the stop n semitones up: L(1 - 2^(-n/12)).")
      .def(
          "semitones_at",
          [](const ViolinModel& v, double x) {
            return SemitonesAt(Valid(v), RequireFinite(x, "x_m"));
          },
          py::arg("x_m"), "Fractional semitones of the stop at x metres from the nut.")
      .def_property_readonly(
          "highest_semitone", [](const ViolinModel& v) { return HighestSemitone(Valid(v)); },
          "Highest semitone count still on the fingerboard.")
      .def(
          "stop_point",
          [](const ViolinModel& v, int s, int n) { return StopPointOf(Valid(v), s, n); },
          py::arg("string"), py::arg("semitones"),
          "The stop of `string` (0 G .. 3 E) at `semitones`; IndexError outside the fingerboard.")
      .def(
          "placements",
          [](const ViolinModel& v, int pitch) {
            std::vector<std::pair<int, int>> out;
            for (const StringPlacement& p : PlacementsOf(Valid(v), pitch))
              out.emplace_back(p.string, p.semitones);
            return out;
          },
          py::arg("pitch_midi"),
          "Every (string, semitones) that sounds the MIDI pitch, lowest string first; [] if none.")
      .def(
          "string_point",
          [](const ViolinModel& v, int s, double x) {
            return ToArray(StringPoint(Valid(v), s, RequireFinite(x, "x_m")));
          },
          py::arg("string"), py::arg("x_m"), "Centre of the unpressed string at x, (3,), metres.")
      .def(
          "string_direction",
          [](const ViolinModel& v, int s) { return ToArray(StringDirection(Valid(v), s)); },
          py::arg("string"), "Unit direction of the string from nut to bridge, (3,).")
      .def(
          "fingerboard_width",
          [](const ViolinModel& v, double x) {
            return FingerboardWidth(Valid(v), RequireFinite(x, "x_m"));
          },
          py::arg("x_m"), "Fingerboard width in metres at x metres from the nut.")
      .def(
          "fingerboard_surface_height",
          [](const ViolinModel& v, double y) {
            return FingerboardSurfaceHeight(Valid(v), RequireFinite(y, "y_m"));
          },
          py::arg("y_m"),
          "Height z in metres of the fingerboard's top surface at lateral position y (crown z = "
          "0).")
      .def(
          "fingerboard_normal",
          [](const ViolinModel& v, double y) {
            return ToArray(FingerboardNormal(Valid(v), RequireFinite(y, "y_m")));
          },
          py::arg("y_m"), "Unit fingerboard normal at lateral position y, (3,).")
      .def(
          "signed_distance",
          [](const ViolinModel& v, const DoubleArg& points) {
            Valid(v);
            return MapPoints(points, "points",
                             [&](const glm::dvec3& p) { return SignedDistanceToInstrument(v, p); });
          },
          py::arg("points"),
          "Signed distance (N,) in metres from points (N, 3) to fingerboard and neck; negative "
          "inside.")
      .def(
          "height_above_string",
          [](const ViolinModel& v, int s, const DoubleArg& points) {
            Valid(v);
            return MapPoints(points, "points",
                             [&](const glm::dvec3& p) { return HeightAboveString(v, s, p); });
          },
          py::arg("string"), py::arg("points"),
          "Height (N,) in metres of points (N, 3) above the surface of the unpressed string.")
      .def(
          "neck_surface_point",
          [](const ViolinModel& v, double x, double a) {
            return ToArray(
                NeckSurfacePoint(Valid(v), RequireFinite(x, "x_m"), RequireFinite(a, "angle_rad")));
          },
          py::arg("x_m"), py::arg("angle_rad"),
          "Point (3,) on the neck at x; angle 0 G-side edge, pi/2 bottom, pi E-side edge.")
      .def(
          "violin_to_world", [](const ViolinModel& v) { return ToArray(ViolinToWorld(Valid(v))); },
          "Rigid transform (4, 4) from the violin frame to the world (Y up), column vectors.");
}

}  // namespace violinhand::bindings
