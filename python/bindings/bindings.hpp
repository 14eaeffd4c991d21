#pragma once
/// \file bindings.hpp
/// Shared by the translation units of the `hmpc._hmpc` extension module:
/// the nanobind headers it uses and the registration functions of each part.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/array.h>
#include <nanobind/stl/filesystem.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/unique_ptr.h>
#include <nanobind/stl/vector.h>

#include <functional>
#include <map>
#include <string>
#include <type_traits>

namespace hmpc::python {
namespace nb = nanobind;

/// Read-only numpy view (no copy) of an Eigen vector or matrix owned by the
/// Python object `owner`, which it keeps alive.
using VectorView = nb::ndarray<nb::numpy, const double, nb::ndim<1>>;
using MatrixView = nb::ndarray<nb::numpy, const double, nb::ndim<2>>;

template <class Derived>
auto view(const Eigen::PlainObjectBase<Derived>& m, nb::handle owner) {
  static_assert(std::is_same_v<typename Derived::Scalar, double>);
  if constexpr (Derived::ColsAtCompileTime == 1) {
    const std::size_t shape[1] = {static_cast<std::size_t>(m.rows())};
    return VectorView(m.data(), 1, shape, owner);
  } else {
    const std::size_t shape[2] = {static_cast<std::size_t>(m.rows()),
                                  static_cast<std::size_t>(m.cols())};
    const std::int64_t strides[2] = {static_cast<std::int64_t>(m.rowStride()),
                                     static_cast<std::int64_t>(m.colStride())};
    return MatrixView(m.data(), 2, shape, owner, strides);
  }
}

/// `h` as T, or TypeError naming `field` and what it expects.
template <class T>
T cast_field(nb::handle h, const std::string& field, const char* expected) {
  try {
    return nb::cast<T>(h);
  } catch (const nb::cast_error&) {
    const std::string got = nb::cast<std::string>(nb::str(nb::handle(h.type()).attr("__name__")));
    throw nb::type_error((field + ": expected " + expected + ", got " + got).c_str());
  }
}

template <class M>
const char* type_name() {
  if constexpr (std::is_same_v<M, bool>)
    return "bool";
  else if constexpr (std::is_integral_v<M>)
    return "int";
  else if constexpr (std::is_floating_point_v<M>)
    return "float";
  else
    return "the field's type";
}

/// The fields of a settings aggregate, bound as read-write attributes and
/// settable by keyword in its constructor (`T(**fields)`), with an
/// `as_dict()` of their values. Unknown keywords raise TypeError.
template <class T>
class Fields {
 public:
  explicit Fields(nb::class_<T>& cls) : cls_(cls) {}

  template <class M>
  Fields& rw(const char* name, M T::*member, const char* doc) {
    const std::string field = name;
    const auto set = [member, field](T& o, nb::handle h) {
      o.*member = cast_field<M>(h, field, type_name<M>());
    };
    cls_.def_prop_rw(
        name, [member](const T& o) { return o.*member; }, set, doc);
    table()[name] = {set, [member](const T& o) { return nb::cast(o.*member); }};
    return *this;
  }

  /// A field set from any value `convert` accepts (an enum from its name).
  template <class M, class Convert>
  Fields& rw(const char* name, M T::*member, Convert convert, const char* doc) {
    cls_.def_prop_rw(
        name, [member](const T& o) { return o.*member; },
        [member, convert](T& o, nb::handle h) { o.*member = convert(h); }, doc);
    table()[name] = {[member, convert](T& o, nb::handle h) { o.*member = convert(h); },
                     [member](const T& o) { return nb::cast(o.*member); }};
    return *this;
  }

  /// A field read and written by functions (a field described by a table,
  /// not a member pointer).
  Fields& rw_fn(const std::string& name, std::function<nb::object(const T&)> get,
                std::function<void(T&, nb::handle)> set, const std::string& doc) {
    cls_.def_prop_rw(
        name.c_str(), [get](const T& o) { return get(o); },
        [set](T& o, nb::handle h) { set(o, h); }, doc.c_str());
    table()[name] = {set, get};
    return *this;
  }

  /// `T(**fields)`, `as_dict()`, `__repr__`.
  void finish(const char* cls_name) {
    cls_.def(
        "__init__",
        [](T* self, nb::kwargs kw) {
          new (self) T();
          for (auto [key, value] : kw) {
            const std::string k = nb::cast<std::string>(key);
            auto it = table().find(k);
            if (it == table().end()) throw nb::type_error(("unexpected field '" + k + "'").c_str());
            it->second.set(*self, value);
          }
        },
        "Defaults, overridden by the fields given as keywords.");
    cls_.def(
        "as_dict",
        [](const T& o) {
          nb::dict d;
          for (const auto& [k, f] : table()) d[k.c_str()] = f.get(o);
          return d;
        },
        "Every field and its value.");
    // Plain aggregates: copy, deepcopy and pickle through their fields.
    cls_.def("__copy__", [](const T& o) { return T(o); });
    cls_.def(
        "__deepcopy__", [](const T& o, nb::handle) { return T(o); }, nb::arg("memo"));
    cls_.def("__getstate__", [](const T& o) {
      nb::dict d;
      for (const auto& [k, f] : table()) d[k.c_str()] = f.get(o);
      return d;
    });
    cls_.def("__setstate__", [](T& o, const nb::dict& d) {
      new (&o) T();
      for (auto [key, value] : d) {
        auto it = table().find(nb::cast<std::string>(key));
        if (it != table().end()) it->second.set(o, value);
      }
    });
    cls_.def("__repr__", [cls_name](const T& o) {
      std::string s = std::string(cls_name) + "(";
      bool first = true;
      for (const auto& [k, f] : table()) {
        s += (first ? "" : ", ") + k + "=" + nb::cast<std::string>(nb::repr(f.get(o)));
        first = false;
      }
      return s + ")";
    });
  }

 private:
  struct Field {
    std::function<void(T&, nb::handle)> set;
    std::function<nb::object(const T&)> get;
  };
  static std::map<std::string, Field>& table() {
    static std::map<std::string, Field> t;
    return t;
  }
  nb::class_<T>& cls_;
};

void bind_model(nb::module_& m);    // errors, enums, robots, kinematics, tasks
void bind_summary(nb::module_& m);  // a run's summary as typed records (summary_records.hpp)
void bind_control(nb::module_& m);  // settings, controllers, plants, closed loops

}  // namespace hmpc::python
