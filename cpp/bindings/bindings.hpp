// Declarations shared by the binding files: one Bind<Module> per C++ module, and the array
// conversions they all use. Bindings convert and check; algorithms stay in the core.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <array>
#include <cmath>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace violinhand::bindings {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

/// An array argument as the caller passed it (a numpy array, a list, a number), for
/// Doubles and Ints to convert: a wrong dtype then becomes a ValueError naming the argument,
/// where py::array_t would silently cast strings and dates or fail with pybind11's TypeError
/// about overloads. Signatures and stubs read as for the py::array_t it converts to.
template <typename T>
struct ArrayArg {
  py::object value;
};
using DoubleArg = ArrayArg<double>;
using IntArg = ArrayArg<int>;
using BoolArg = ArrayArg<bool>;

void BindViolin(py::module_& m);
void BindMlp(py::module_& m);
void BindPowell(py::module_& m);
void BindSkeleton(py::module_& m);
void BindHand(py::module_& m);
void BindIk(py::module_& m);
void BindFingering(py::module_& m);
void BindWrist(py::module_& m);
void BindWristNetworks(py::module_& m);
void BindMotion(py::module_& m);

/// `arg` as a C-contiguous float64 array. std::invalid_argument naming `name` unless it is
/// array-like (not ragged) with an integer or floating-point dtype: bools, strings, dates,
/// complex numbers and objects are not numbers here.
DoubleArray Doubles(const DoubleArg& arg, const char* name);

/// `arg` as a C-contiguous int array: an integer dtype, or floating-point values that are
/// whole numbers; every value must fit an int. std::invalid_argument naming `name` otherwise.
IntArray Ints(const IntArg& arg, const char* name);

/// `arg` as a C-contiguous int array of 0 and 1: a bool dtype, or whole numbers 0 or 1.
/// std::invalid_argument naming `name` otherwise.
IntArray Flags(const BoolArg& arg, const char* name);

/// A (M,) per-note array argument as a vector, converted by name (a wrong dtype, a fractional
/// or oversized integer, NaN or infinity is a ValueError naming it), its length checked
/// against the notes'.
std::vector<int> IntColumn(const IntArg& arg, const char* name, py::ssize_t notes);
std::vector<double> DoubleColumn(const DoubleArg& arg, const char* name, py::ssize_t notes);

/// The entry `key` of a dict argument `dict_name`; std::invalid_argument if it is missing.
py::object Item(const py::dict& d, const char* dict_name, const char* key);

/// Entries of a dict argument, by key, with their dtype and shape checked (numbers finite).
DoubleArray DictDoubles(const py::dict& d, const char* dict_name, const char* key,
                        const std::vector<py::ssize_t>& shape, const char* shape_text);
IntArray DictInts(const py::dict& d, const char* dict_name, const char* key,
                  const std::vector<py::ssize_t>& shape, const char* shape_text);
IntArray DictFlags(const py::dict& d, const char* dict_name, const char* key,
                   const std::vector<py::ssize_t>& shape, const char* shape_text);

/// Throws std::invalid_argument naming `name` unless `value` is finite.
double RequireFinite(double value, const char* name);

/// Shape as text, e.g. "(N, 3)", for error messages.
std::string ShapeText(const py::array& array);

/// Throws std::invalid_argument unless `array` has `ndim` dimensions whose sizes match
/// `expected` (-1 = any size); `expected_text` is what the message says, e.g. "(N, 3)".
void RequireShape(const py::array& array, const char* name,
                  const std::vector<py::ssize_t>& expected, const char* expected_text);

/// Throws std::invalid_argument if any element is NaN or infinite.
void RequireFinite(const DoubleArray& array, const char* name);

/// Copies a 3-vector into a numpy array of shape (3,).
DoubleArray ToArray(const glm::dvec3& v);

/// Copies a 4x4 transform into a numpy array of shape (4, 4), row-major (m[i, j] = row i).
DoubleArray ToArray(const glm::dmat4& m);

/// Copies a quaternion into a numpy array of shape (4,): w, x, y, z.
DoubleArray ToArray(const glm::dquat& q);

/// A unit quaternion from (w, x, y, z) at `wxyz`; throws std::invalid_argument naming `name`
/// and `index` unless its length is 1 within 1e-6; renormalised.
glm::dquat UnitQuaternion(const double* wxyz, const char* name, py::ssize_t index);

/// Leading batch size of `array`: -1 when it has exactly the shape `item`, N when it is
/// (N, *item); otherwise std::invalid_argument with `expected_text`, e.g. "(3,) or (N, 3)".
py::ssize_t BatchSize(const py::array& array, const char* name,
                      const std::vector<py::ssize_t>& item, const char* expected_text);

/// The common N of the batched arguments (sizes >= 0; -1 = not batched), -1 if none is;
/// std::invalid_argument naming two arguments whose N differ.
py::ssize_t SameBatch(const std::vector<std::pair<const char*, py::ssize_t>>& sizes);

/// Reads a (3,) array argument into a vector, checking dtype, shape and finiteness.
glm::dvec3 ToVec3(const DoubleArray& array, const char* name);
glm::dvec3 ToVec3(const DoubleArg& arg, const char* name);

/// Reads a (4,) array argument (w, x, y, z) into a unit quaternion, checking shape, finiteness
/// and length (UnitQuaternion).
glm::dquat ToQuat(const DoubleArray& array, const char* name);
glm::dquat ToQuat(const DoubleArg& arg, const char* name);

}  // namespace violinhand::bindings

namespace pybind11::detail {

// ArrayArg<T> takes any object; the conversion, with its checks, happens by name in the
// binding. Its name in signatures is that of py::array_t<T>.
template <typename T>
struct type_caster<violinhand::bindings::ArrayArg<T>> {
  using Converted = array_t<T, array::c_style | array::forcecast>;
  PYBIND11_TYPE_CASTER(violinhand::bindings::ArrayArg<T>, handle_type_name<Converted>::name);
  bool load(handle source, bool) {
    value.value = reinterpret_borrow<object>(source);
    return true;
  }
  static handle cast(const violinhand::bindings::ArrayArg<T>& arg, return_value_policy, handle) {
    return arg.value.inc_ref();
  }
};

}  // namespace pybind11::detail
