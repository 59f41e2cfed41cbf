#include <sstream>

#include "bindings.hpp"

namespace violinhand::bindings {

std::string ShapeText(const py::array& array) {
  std::ostringstream text;
  text << "(";
  for (py::ssize_t i = 0; i < array.ndim(); ++i) {
    text << (i ? ", " : "") << array.shape(i);
  }
  text << (array.ndim() == 1 ? ",)" : ")");
  return text.str();
}

void RequireShape(const py::array& array, const char* name, const std::vector<py::ssize_t>& expected,
                  const char* expected_text) {
  bool ok = array.ndim() == static_cast<py::ssize_t>(expected.size());
  for (size_t i = 0; ok && i < expected.size(); ++i) {
    ok = expected[i] < 0 || array.shape(i) == expected[i];
  }
  if (!ok) {
    throw std::invalid_argument(std::string(name) + " must have shape " + expected_text +
                                ", got " + ShapeText(array));
  }
}

void RequireFinite(const DoubleArray& array, const char* name) {
  const double* data = array.data();
  for (py::ssize_t i = 0; i < array.size(); ++i) {
    if (!std::isfinite(data[i])) {
      throw std::invalid_argument(std::string(name) + " must be finite, got " +
                                  std::to_string(data[i]) + " at flat index " + std::to_string(i));
    }
  }
}

DoubleArray ToArray(const glm::dvec3& v) {
  DoubleArray out({3});
  auto o = out.mutable_unchecked<1>();
  for (int i = 0; i < 3; ++i) o(i) = v[i];
  return out;
}

DoubleArray ToArray(const glm::dmat4& m) {
  DoubleArray out({4, 4});
  auto o = out.mutable_unchecked<2>();
  for (int row = 0; row < 4; ++row) {
    for (int col = 0; col < 4; ++col) o(row, col) = m[col][row];  // glm is column-major
  }
  return out;
}

glm::dvec3 ToVec3(const DoubleArray& array, const char* name) {
  RequireShape(array, name, {3}, "(3,)");
  RequireFinite(array, name);
  const double* d = array.data();
  return glm::dvec3(d[0], d[1], d[2]);
}

}  // namespace violinhand::bindings
