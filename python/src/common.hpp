// Shared pieces of the bindings: the exception types, the interruptible runner that releases the
// GIL while C++ works, and numpy views of Eigen storage.
#pragma once

#include <chrono>
#include <exception>
#include <future>
#include <thread>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <synergy/core/motion.hpp>
#include <synergy/core/options.hpp>
#include <synergy/search/engine.hpp>

namespace synergy::python {

namespace py = pybind11;

/// Registers synergy.Error, InputError (also a ValueError), Failure (also a RuntimeError) and
/// InternalError, and the translator from the library's exceptions (the CLI's exit codes 2, 1, 3).
void register_exceptions(py::module_& m);

/// Runs `work` on a separate thread with the GIL released; meanwhile the calling thread checks for
/// signals every 100 ms. On Ctrl-C it sets `stop` (the work ends within one evaluation per worker)
/// and raises KeyboardInterrupt. The work's own exception is rethrown here.
template <class F>
auto run_interruptible(search::StopFlag& stop, F&& work) -> decltype(work()) {
  using R = decltype(work());
  std::packaged_task<R()> task(std::forward<F>(work));
  std::future<R> done = task.get_future();
  std::thread worker;
  {
    py::gil_scoped_release release;
    worker = std::thread(std::move(task));
  }
  for (;;) {
    bool ready = false;
    {
      py::gil_scoped_release release;
      ready = done.wait_for(std::chrono::milliseconds(100)) == std::future_status::ready;
    }
    if (ready) break;
    if (PyErr_CheckSignals() != 0) {
      // The Python error (KeyboardInterrupt) is set: stop the work, wait for it, raise.
      stop.store(true);
      {
        py::gil_scoped_release release;
        worker.join();
      }
      try {
        (void)done.get();
      } catch (...) {
        // search::Stopped, or whatever the work was doing when it stopped
      }
      throw py::error_already_set();
    }
  }
  {
    py::gil_scoped_release release;
    worker.join();
  }
  return done.get();
}

/// The Motion class object (for returning motions from any binding file).
py::object motion_object(Motion motion);

/// A read-only numpy view of `count` doubles at `data` with the given shape and strides (in
/// elements), kept alive by `owner`.
py::array readonly_view(const double* data, std::vector<py::ssize_t> shape, std::vector<py::ssize_t> strides,
                        py::handle owner);

/// A copy of an Eigen vector or matrix as numpy (row-major for matrices).
py::array to_numpy(const Eigen::VectorXd& v);

/// A Python dict of options → OptionValues (bool before int: a Python bool is an int); None is
/// empty. `what` names the argument in errors.
OptionValues option_dict(const py::handle& d, const std::string& what);

/// Targets given as (3,) or (k, 3) in metres.
std::vector<Eigen::Vector3d> targets_from(const py::handle& targets);

void bind_core(py::module_& m);
void bind_study(py::module_& m);

}  // namespace synergy::python
