// The extension module violinhand._core: one Bind<Module> call per C++ module.
#include "bindings.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "violinhand's C++ core: violin and hand models, IK, optimisation, networks, search.";
  m.attr("__version__") = VIOLINHAND_VERSION;
  // Classes before the functions whose signatures name them (stubs show Python types).
  violinhand::bindings::BindViolin(m);
  violinhand::bindings::BindHand(m);
  violinhand::bindings::BindIk(m);
  violinhand::bindings::BindMlp(m);
  violinhand::bindings::BindSkeleton(m);
  violinhand::bindings::BindFingering(m);
  violinhand::bindings::BindPowell(m);
  violinhand::bindings::BindWrist(m);
  violinhand::bindings::BindWristNetworks(m);
  violinhand::bindings::BindMotion(m);
}
