// synergy._synergy: the compiled half of the Python package (the pure-Python half is
// python/synergy/__init__.py). docs/python.md shows it in use.
#include "common.hpp"

#include <synergy/build_info.hpp>
#include <synergy/core/errors.hpp>

namespace synergy::python {

namespace {

PyObject* error_type = nullptr;
PyObject* input_error_type = nullptr;
PyObject* failure_type = nullptr;
PyObject* internal_error_type = nullptr;

PyObject* new_type(py::module_& m, const char* name, py::tuple bases, const char* doc) {
  const std::string qualified = std::string("synergy.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases.ptr(), nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

}  // namespace

void register_exceptions(py::module_& m) {
  error_type = new_type(m, "Error", py::make_tuple(py::handle(PyExc_Exception)),
                        "Base class of every error the synergy library raises.");
  input_error_type = new_type(m, "InputError", py::make_tuple(py::handle(error_type), py::handle(PyExc_ValueError)),
                              "Bad input: a name, value, file or study the caller got wrong (the CLI's exit code 2).");
  failure_type = new_type(m, "Failure", py::make_tuple(py::handle(error_type), py::handle(PyExc_RuntimeError)),
                          "The work ran and failed: a fit that failed, a replay that differs, an archive another "
                          "process is writing (the CLI's exit code 1).");
  internal_error_type = new_type(m, "InternalError", py::make_tuple(py::handle(error_type)),
                                 "A broken invariant inside the library (the CLI's exit code 3): please report it.");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::error_already_set&) {
      throw;
    } catch (const py::builtin_exception&) {
      throw;
    } catch (const std::exception& e) {
      // The one mapping (core/errors.hpp): each kind has its Python class.
      switch (error_kind(e)) {
        case ErrorKind::Input:
          PyErr_SetString(input_error_type, e.what());
          return;
        case ErrorKind::Failure:
          PyErr_SetString(failure_type, e.what());
          return;
        case ErrorKind::Internal:
          break;
      }
      PyErr_SetString(internal_error_type, (std::string("internal error: ") + e.what()).c_str());
    }
  });
}

py::array readonly_view(const double* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                        py::handle owner) {
  for (py::ssize_t& s : strides) s *= static_cast<py::ssize_t>(sizeof(double));
  py::array a(py::dtype::of<double>(), std::move(shape), std::move(strides), data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array to_numpy(const Eigen::VectorXd& v) {
  py::array_t<double> a(v.size());
  std::copy(v.data(), v.data() + v.size(), a.mutable_data());
  return a;
}

OptionValues option_dict(const py::handle& d, const std::string& what) {
  OptionValues out;
  if (d.is_none()) return out;
  if (!py::isinstance<py::dict>(d)) throw InputError(what + ": expected a dict of option values");
  for (const auto& [k, v] : py::reinterpret_borrow<py::dict>(d)) {
    const std::string key = py::str(k);
    if (py::isinstance<py::bool_>(v)) out[key] = v.cast<bool>();
    else if (py::isinstance<py::int_>(v)) out[key] = v.cast<std::int64_t>();
    else if (py::isinstance<py::float_>(v)) out[key] = v.cast<double>();
    else if (py::isinstance<py::str>(v)) out[key] = v.cast<std::string>();
    else throw InputError(what + "." + key + ": expected a number, bool or string");
  }
  return out;
}

std::vector<Eigen::Vector3d> targets_from(const py::handle& targets) {
  const auto t = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(targets);
  if (!t || !((t.ndim() == 1 && t.shape(0) == 3) || (t.ndim() == 2 && t.shape(1) == 3)))
    throw InputError("targets: expected (3,) or (k, 3) in metres");
  const py::ssize_t k = t.ndim() == 1 ? 1 : t.shape(0);
  std::vector<Eigen::Vector3d> out;
  for (py::ssize_t i = 0; i < k; ++i) out.emplace_back(t.data()[3 * i], t.data()[3 * i + 1], t.data()[3 * i + 2]);
  return out;
}

}  // namespace synergy::python

PYBIND11_MODULE(_synergy, m) {
  m.doc() = "synergy: learn and synthesise arm joint synergies (Aubry, Julliard & Gibet). See docs/python.md.";
  m.attr("__version__") = synergy::build_info::kVersion;
  m.attr("git_commit") = synergy::build_info::kGitCommit;
  synergy::python::register_exceptions(m);
  synergy::python::bind_core(m);
  synergy::python::bind_study(m);
}
