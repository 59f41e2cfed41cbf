#include <cmath>
#include <limits>
#include <sstream>

#include "bindings.hpp"

namespace violinhand::bindings {

namespace {

// The argument as a numpy array of real numbers (dtype kind i, u or f).
py::array RealArray(const py::object& value, const char* name) {
  const py::array array = py::array::ensure(value);
  if (!array) {
    throw std::invalid_argument(std::string(name) +
                                " must be an array of numbers, got a ragged or non-numeric " +
                                std::string(py::str(py::type::of(value).attr("__name__"))));
  }
  const char kind = array.dtype().kind();
  if (kind != 'i' && kind != 'u' && kind != 'f') {
    throw std::invalid_argument(std::string(name) + " must hold numbers, got dtype " +
                                std::string(py::str(array.dtype())));
  }
  return array;
}

}  // namespace

DoubleArray Doubles(const DoubleArg& arg, const char* name) {
  return DoubleArray::ensure(RealArray(arg.value, name));
}

IntArray Ints(const IntArg& arg, const char* name) {
  const DoubleArray values = DoubleArray::ensure(RealArray(arg.value, name));
  const std::vector<py::ssize_t> shape(values.shape(), values.shape() + values.ndim());
  IntArray out(shape);
  const double* in = values.data();
  int* o = out.mutable_data();
  for (py::ssize_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(in[i]) || in[i] != std::floor(in[i])) {
      throw std::invalid_argument(std::string(name) + " must hold whole numbers, got " +
                                  std::to_string(in[i]) + " at flat index " + std::to_string(i));
    }
    if (in[i] < std::numeric_limits<int>::min() || in[i] > std::numeric_limits<int>::max()) {
      throw std::invalid_argument(std::string(name) + " must hold numbers that fit an int, got " +
                                  std::to_string(in[i]) + " at flat index " + std::to_string(i));
    }
    o[i] = static_cast<int>(in[i]);
  }
  return out;
}

IntArray Flags(const BoolArg& arg, const char* name) {
  const py::array array = py::array::ensure(arg.value);
  // Bools as they are; anything else must be whole numbers 0 or 1.
  const IntArray values = array && array.dtype().kind() == 'b' ? IntArray::ensure(array)
                                                               : Ints(IntArg{arg.value}, name);
  const int* v = values.data();
  for (py::ssize_t i = 0; i < values.size(); ++i) {
    if (v[i] != 0 && v[i] != 1) {
      throw std::invalid_argument(std::string(name) + " must hold booleans, got " +
                                  std::to_string(v[i]) + " at flat index " + std::to_string(i));
    }
  }
  return values;
}

std::vector<int> IntColumn(const IntArg& arg, const char* name, py::ssize_t notes) {
  const IntArray array = Ints(arg, name);
  RequireShape(array, name, {notes}, "(M,) like pitch");
  return std::vector<int>(array.data(), array.data() + array.size());
}

std::vector<double> DoubleColumn(const DoubleArg& arg, const char* name, py::ssize_t notes) {
  const DoubleArray array = Doubles(arg, name);
  RequireShape(array, name, {notes}, "(M,) like pitch");
  RequireFinite(array, name);
  return std::vector<double>(array.data(), array.data() + array.size());
}

py::object Item(const py::dict& d, const char* dict_name, const char* key) {
  if (!d.contains(key)) {
    throw std::invalid_argument(std::string(dict_name) + " must have the key '" + key + "'");
  }
  return d[key];
}

DoubleArray DictDoubles(const py::dict& d, const char* dict_name, const char* key,
                        const std::vector<py::ssize_t>& shape, const char* shape_text) {
  DoubleArray a = Doubles(DoubleArg{Item(d, dict_name, key)}, key);
  RequireShape(a, key, shape, shape_text);
  RequireFinite(a, key);
  return a;
}

IntArray DictInts(const py::dict& d, const char* dict_name, const char* key,
                  const std::vector<py::ssize_t>& shape, const char* shape_text) {
  IntArray a = Ints(IntArg{Item(d, dict_name, key)}, key);
  RequireShape(a, key, shape, shape_text);
  return a;
}

IntArray DictFlags(const py::dict& d, const char* dict_name, const char* key,
                   const std::vector<py::ssize_t>& shape, const char* shape_text) {
  IntArray a = Flags(BoolArg{Item(d, dict_name, key)}, key);
  RequireShape(a, key, shape, shape_text);
  return a;
}

double RequireFinite(double value, const char* name) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument(std::string(name) + " must be finite, got " +
                                std::to_string(value));
  }
  return value;
}

std::string ShapeText(const py::array& array) {
  std::ostringstream text;
  text << "(";
  for (py::ssize_t i = 0; i < array.ndim(); ++i) {
    text << (i ? ", " : "") << array.shape(i);
  }
  text << (array.ndim() == 1 ? ",)" : ")");
  return text.str();
}

void RequireShape(const py::array& array, const char* name,
                  const std::vector<py::ssize_t>& expected, const char* expected_text) {
  bool ok = array.ndim() == static_cast<py::ssize_t>(expected.size());
  for (size_t i = 0; ok && i < expected.size(); ++i) {
    ok = expected[i] < 0 || array.shape(i) == expected[i];
  }
  if (!ok) {
    throw std::invalid_argument(std::string(name) + " must have shape " + expected_text + ", got " +
                                ShapeText(array));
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

DoubleArray ToArray(const glm::dquat& q) {
  DoubleArray out({4});
  double* o = out.mutable_data();
  o[0] = q.w;
  o[1] = q.x;
  o[2] = q.y;
  o[3] = q.z;
  return out;
}

glm::dquat UnitQuaternion(const double* wxyz, const char* name, py::ssize_t index) {
  const glm::dquat q(wxyz[0], wxyz[1], wxyz[2], wxyz[3]);
  const double length = glm::length(q);
  if (!(std::abs(length - 1.0) <= 1e-6)) {
    throw std::invalid_argument(std::string(name) +
                                " must hold unit quaternions (w, x, y, z), got length " +
                                std::to_string(length) + " at index " + std::to_string(index));
  }
  return q / length;
}

py::ssize_t BatchSize(const py::array& array, const char* name,
                      const std::vector<py::ssize_t>& item, const char* expected_text) {
  const py::ssize_t ndim = array.ndim();
  const py::ssize_t item_ndim = static_cast<py::ssize_t>(item.size());
  bool ok = ndim == item_ndim || ndim == item_ndim + 1;
  for (py::ssize_t i = 0; ok && i < item_ndim; ++i)
    ok = array.shape(ndim - item_ndim + i) == item[i];
  if (!ok) {
    throw std::invalid_argument(std::string(name) + " must have shape " + expected_text + ", got " +
                                ShapeText(array));
  }
  return ndim == item_ndim ? -1 : array.shape(0);
}

py::ssize_t SameBatch(const std::vector<std::pair<const char*, py::ssize_t>>& sizes) {
  const std::pair<const char*, py::ssize_t>* first = nullptr;
  for (const auto& size : sizes) {
    if (size.second < 0) continue;
    if (first && first->second != size.second) {
      throw std::invalid_argument(std::string(first->first) +
                                  " has N = " + std::to_string(first->second) + " but " +
                                  size.first + " has N = " + std::to_string(size.second));
    }
    if (!first) first = &size;
  }
  return first ? first->second : -1;
}

glm::dvec3 ToVec3(const DoubleArray& array, const char* name) {
  RequireShape(array, name, {3}, "(3,)");
  RequireFinite(array, name);
  const double* d = array.data();
  return glm::dvec3(d[0], d[1], d[2]);
}

glm::dvec3 ToVec3(const DoubleArg& arg, const char* name) {
  return ToVec3(Doubles(arg, name), name);
}

glm::dquat ToQuat(const DoubleArray& array, const char* name) {
  RequireShape(array, name, {4}, "(4,)");
  RequireFinite(array, name);
  return UnitQuaternion(array.data(), name, 0);
}

glm::dquat ToQuat(const DoubleArg& arg, const char* name) {
  return ToQuat(Doubles(arg, name), name);
}

}  // namespace violinhand::bindings
