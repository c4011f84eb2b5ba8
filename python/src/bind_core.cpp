// Motions, chains, loading, synthesis, the distance, and synergy models written in Python.
#include "common.hpp"

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <synergy/core/arguments.hpp>
#include <synergy/core/chain.hpp>
#include <synergy/core/controller.hpp>
#include <synergy/core/distance.hpp>
#include <synergy/core/errors.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/options.hpp>
#include <synergy/core/registry.hpp>
#include <synergy/core/speed_profile.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/core/tabulated_model.hpp>
#include <synergy/core/validation.hpp>
#include <synergy/io/capture_format.hpp>
#include <synergy/io/load_motion.hpp>
#include <synergy/study/config.hpp>
#include <synergy/study/sources.hpp>

namespace synergy::python {

namespace {

using MotionPtr = std::shared_ptr<Motion>;

template <class T>
T options_from(const py::object& d, const char* what) {
  T o;
  if (const std::string e = assign_options(o, option_dict(d, what)); !e.empty())
    throw InputError(std::string(what) + "." + e);
  if (const std::string e = o.validate(); !e.empty()) throw InputError(std::string(what) + ": " + e);
  return o;
}

std::vector<std::string> role_names(const std::vector<Role>& roles) {
  std::vector<std::string> out;
  for (Role r : roles) out.emplace_back(role_name(r));
  return out;
}

Eigen::VectorXd vector_from(const py::object& o, const char* what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(o);
  if (!a || a.ndim() != 1) throw InputError(std::string(what) + ": expected a one-dimensional array of numbers");
  Eigen::VectorXd v(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) v[i] = a.at(i);
  if (!v.allFinite()) throw InputError(std::string(what) + ": values must be finite");
  return v;
}

MotionPtr motion_from_arrays(const py::object& positions, const std::vector<std::string>& roles, double rate_hz,
                             const std::string& name, const py::object& angles,
                             const std::vector<std::string>& dof_names, const std::map<std::string, std::string>& tags) {
  const auto p = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(positions);
  if (!p || p.ndim() != 3 || p.shape(2) != 3)
    throw InputError("positions: expected an array of shape (frames, points, 3) in metres");
  const auto frames = static_cast<int>(p.shape(0)), points = static_cast<int>(p.shape(1));
  if (static_cast<int>(roles.size()) != points)
    throw InputError("roles: " + std::to_string(roles.size()) + " names for " + std::to_string(points) + " points");
  std::vector<Role> parsed;
  for (const std::string& r : roles) {
    const auto role = parse_role(r);
    if (!role) throw InputError("roles: '" + r + "': not one of clavicle, shoulder, elbow, wrist, end_effector");
    parsed.push_back(*role);
  }
  auto m = std::make_shared<Motion>();
  m->name = name;
  m->rate_hz = rate_hz;
  m->resize(frames, parsed);
  std::copy(p.data(), p.data() + p.size(), m->positions.data());
  if (!angles.is_none()) {
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(angles);
    if (!a || a.ndim() != 2 || a.shape(0) != frames)
      throw InputError("angles: expected an array of shape (frames, dofs) in radians");
    m->angles.resize(a.shape(1), frames);
    for (int f = 0; f < frames; ++f)
      for (py::ssize_t d = 0; d < a.shape(1); ++d) m->angles(d, f) = a.at(f, d);
    m->dof_names = dof_names;
  }
  m->tags = tags;
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) throw InputError("rate_hz: must be a positive number");
  if (const std::string e = m->validate(); !e.empty()) throw InputError("motion '" + name + "': " + e);
  return m;
}

/// One Python model's functions; the references are dropped with the GIL held, or leaked when
/// the interpreter has already gone (a registry outliving it).
struct PythonModelFunctions {
  py::object parameters, gains, phi;
  ~PythonModelFunctions() {
    if (Py_IsInitialized()) {
      py::gil_scoped_acquire gil;
      parameters = py::object();
      gains = py::object();
      phi = py::object();
    } else {
      parameters.release();
      gains.release();
      phi.release();
    }
  }
};

std::mutex python_models_mutex;
std::set<std::string> python_models;  // names registered from Python (dropped at exit)

Eigen::MatrixXd matrix_result(const py::object& r, const std::string& model, const char* what) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
  if (!a) throw InputError("model " + model + ": " + what + " did not return numbers");
  if (a.ndim() == 0) return Eigen::MatrixXd::Constant(1, 1, *a.data());
  if (a.ndim() == 1) return Eigen::Map<const Eigen::MatrixXd>(a.data(), a.shape(0), 1);
  if (a.ndim() == 2)
    return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a.data(), a.shape(0),
                                                                                                   a.shape(1));
  throw InputError("model " + model + ": " + what + " returned a " + std::to_string(a.ndim()) + "-dimensional array");
}

ModelCallbacks python_callbacks(const std::string& name, std::shared_ptr<PythonModelFunctions> f) {
  ModelCallbacks cb;
  cb.parameters = [name, f](int n) {
    py::gil_scoped_acquire gil;
    py::object spec = f->parameters;
    if (PyCallable_Check(spec.ptr())) spec = spec(n);
    ParameterSpec s;
    std::vector<double> lo, hi, neutral;
    for (const py::handle item : spec) {
      const auto t = py::reinterpret_borrow<py::sequence>(item);
      if (t.size() != 4)
        throw InputError("model " + name + ": each parameter is (name, lower, upper, neutral), got " +
                         std::string(py::repr(item)));
      s.names.push_back(t[0].cast<std::string>());
      lo.push_back(t[1].cast<double>());
      hi.push_back(t[2].cast<double>());
      neutral.push_back(t[3].cast<double>());
    }
    s.lower = Eigen::Map<Eigen::VectorXd>(lo.data(), static_cast<Eigen::Index>(lo.size()));
    s.upper = Eigen::Map<Eigen::VectorXd>(hi.data(), static_cast<Eigen::Index>(hi.size()));
    s.neutral = Eigen::Map<Eigen::VectorXd>(neutral.data(), static_cast<Eigen::Index>(neutral.size()));
    return s;
  };
  cb.gains = [name, f](const Params& p, int /*n*/) {
    py::gil_scoped_acquire gil;
    return matrix_result(f->gains(to_numpy(p)), name, "gains(p)");
  };
  cb.phi = [name, f](const Params& p, const Eigen::VectorXd& t, int /*n*/) -> Eigen::MatrixXd {
    py::gil_scoped_acquire gil;
    const Eigen::MatrixXd r = matrix_result(f->phi(to_numpy(p), to_numpy(t)), name, "phi(p, t)");
    // Python gives (T,) or (T, n); the tables are 1×T or n×T.
    return r.transpose();
  };
  return cb;
}

}  // namespace

py::object motion_object(Motion motion) { return py::cast(std::make_shared<Motion>(std::move(motion))); }

namespace {

void bind_motion(py::module_& m) {
  py::class_<Motion, MotionPtr>(m, "Motion",
                                "Positions of an arm's points per frame (metres, trunk or chain frame) at a fixed rate, "
                                "with the joint angles that produced them where known.")
      .def(py::init(&motion_from_arrays), py::arg("positions"), py::arg("roles"), py::arg("rate_hz") = 100.0,
           py::arg("name") = "", py::arg("angles") = py::none(), py::arg("dof_names") = std::vector<std::string>{},
           py::arg("tags") = std::map<std::string, std::string>{},
           "A motion from arrays: positions (frames, points, 3) in metres, one role name per point "
           "(clavicle, shoulder, elbow, wrist, end_effector), optional angles (frames, dofs) in radians.")
      .def_readonly("name", &Motion::name)
      .def_readonly("rate_hz", &Motion::rate_hz, "Frame rate (Hz)")
      .def_property_readonly("frames", &Motion::frames)
      .def_property_readonly("points", &Motion::points)
      .def_property_readonly("duration", &Motion::duration, "Seconds from the first to the last frame")
      .def_property_readonly("roles", [](const Motion& x) { return role_names(x.roles); })
      .def_readonly("dof_names", &Motion::dof_names)
      .def_readonly("tags", &Motion::tags)
      .def_property_readonly(
          "positions",
          [](py::object self) {
            const Motion& x = self.cast<const Motion&>();
            const py::ssize_t p = x.points();
            return readonly_view(x.positions.data(), {x.frames(), p, 3}, {p * 3, 3, 1}, self);
          },
          "Read-only view (no copy) of shape (frames, points, 3), metres")
      .def_property_readonly(
          "angles",
          [](py::object self) -> py::object {
            const Motion& x = self.cast<const Motion&>();
            if (x.angles.size() == 0) return py::none();
            const py::ssize_t d = x.angles.rows();
            return readonly_view(x.angles.data(), {x.angles.cols(), d}, {d, 1}, self);
          },
          "Read-only view (no copy) of shape (frames, dofs), radians; None when the source has none")
      .def("hand_speed", [](const Motion& x) { return to_numpy(hand_speed_profile(x)); },
           "Hand (end-effector) speed per frame, m/s (central differences)")
      .def("slice", &Motion::slice, py::arg("first"), py::arg("last"), "Frames [first, last] as a new motion")
      .def("__repr__", [](const Motion& x) {
        return "<synergy.Motion '" + x.name + "': " + std::to_string(x.frames()) + " frames at " +
               exact_number(x.rate_hz) + " Hz, " + std::to_string(x.points()) + " points>";
      });
}

/// The Chain class and the two ways to make one.
void bind_chain(py::module_& m) {
  py::class_<Chain, std::shared_ptr<Chain>>(m, "Chain", "A kinematic arm chain: joints, revolute DoFs and limits.")
      .def_property_readonly("name", &Chain::name)
      .def_property_readonly("dofs", &Chain::num_dofs)
      .def_property_readonly("dof_names",
                             [](const Chain& c) {
                               std::vector<std::string> out;
                               for (int k = 0; k < c.num_dofs(); ++k) out.push_back(c.dof(k).name);
                               return out;
                             })
      .def_property_readonly("lower",
                             [](const Chain& c) {
                               Eigen::VectorXd v(c.num_dofs());
                               for (int k = 0; k < c.num_dofs(); ++k) v[k] = c.dof(k).lower;
                               return to_numpy(v);
                             }, "Lower joint limits (rad)")
      .def_property_readonly("upper",
                             [](const Chain& c) {
                               Eigen::VectorXd v(c.num_dofs());
                               for (int k = 0; k < c.num_dofs(); ++k) v[k] = c.dof(k).upper;
                               return to_numpy(v);
                             }, "Upper joint limits (rad)")
      .def_property_readonly("text", [](const Chain& c) { return format_chain(c); }, "The chain in synergy's text format")
      .def(
          "end_effector",
          [](const Chain& c, const py::object& theta) {
            const Eigen::VectorXd q = vector_from(theta, "theta");
            if (q.size() != c.num_dofs())
              throw InputError("theta: " + std::to_string(q.size()) + " angles for " + std::to_string(c.num_dofs()) +
                               " DoFs");
            KinematicsWorkspace ws(c);
            forward_kinematics(c, ws, VectorQ(q));
            return to_numpy(ws.end_effector);
          },
          py::arg("theta"), "Hand position (m) at posture theta (rad)")
      .def("__repr__", [](const Chain& c) {
        return "<synergy.Chain '" + c.name() + "': " + std::to_string(c.num_dofs()) + " DoFs>";
      });

  m.def(
      "arm_chain",
      [](double clavicle, double upper_arm, double forearm, double hand, bool right) {
        ArmDimensions d;
        d.clavicle = clavicle;
        d.upper_arm = upper_arm;
        d.forearm = forearm;
        d.hand = hand;
        d.right = right;
        if (const std::string e = d.validate(); !e.empty()) throw InputError(e);
        return std::make_shared<Chain>(default_arm_chain(d));
      },
      py::arg("clavicle") = ArmDimensions{}.clavicle, py::arg("upper_arm") = ArmDimensions{}.upper_arm,
      py::arg("forearm") = ArmDimensions{}.forearm, py::arg("hand") = ArmDimensions{}.hand, py::arg("right") = true,
      "The paper's 7-DoF synthesis arm (4 joints) with these segment lengths in metres.");
  m.def(
      "parse_chain", [](const std::string& text) { return std::make_shared<Chain>(parse_chain(text, "<python>")); },
      py::arg("text"), "A chain from synergy's chain text format (docs/cli.md).");
}

/// Motions from capture files, selected as a study source selects them.
void bind_loading(py::module_& m) {
  m.def(
      "formats",
      [] {
        std::map<std::string, std::string> out;
        for (const std::string& name : io::capture_format_names()) out[name] = io::capture_format(name).summary;
        return out;
      },
      "The registered capture formats (io/capture_format.hpp), name → one-line summary: what load's and a "
      "study source's format may name.");
  m.def(
      "load",
      [](const std::string& path, const std::optional<std::string>& format, const std::string& skeleton, bool left,
         const std::vector<std::string>& subjects, const std::vector<int>& tasks, const std::vector<int>& repetitions,
         const std::vector<int>& motion_ids, const std::vector<std::string>& kinds,
         const std::vector<std::string>& targets, int limit, const py::object& options) {
        if (const std::string e = check_argument_value(argument_spec("limit"), limit, "limit"); !e.empty())
          throw InputError(e);
        study::StudyConfig c;
        c.file = "synergy.load";
        study::MotionSource s;
        s.path = std::filesystem::absolute(path).lexically_normal().string();
        s.format = format ? *format : io::motion_file_format(path);
        s.skeleton = skeleton;
        s.right_arm = !left;
        s.select.subjects = subjects;
        s.select.tasks = tasks;
        s.select.repetitions = repetitions;
        s.select.motion_ids = motion_ids;
        s.select.kinds = kinds;
        s.select.targets = targets;
        s.select.limit = limit;
        s.format_options = option_dict(options, "options");
        std::vector<SegmentedMotion> loaded;
        {
          py::gil_scoped_release release;
          loaded = study::load_source(c, s);
        }
        py::list out;
        for (SegmentedMotion& sm : loaded) out.append(motion_object(std::move(sm.motion)));
        return out;
      },
      py::arg("path"), py::kw_only(), py::arg("format") = py::none(), py::arg("skeleton") = "",
      py::arg("left") = false, py::arg("subjects") = std::vector<std::string>{},
      py::arg("tasks") = std::vector<int>{}, py::arg("repetitions") = std::vector<int>{},
      py::arg("motion_ids") = std::vector<int>{}, py::arg("kinds") = std::vector<std::string>{},
      py::arg("targets") = std::vector<std::string>{}, py::arg("limit") = 0, py::arg("options") = py::none(),
      "Arm motions of a capture file in any registered format (formats(): BVH, ASF/AMC, HuG-MP S0i_trajs.csv, "
      "the synthetic set, synergy CSV; options: the format's options, docs/options.md), "
      "selected as a study source selects them (docs/study.md). Positions in the trunk frame (m).");
}

/// Synthesis from a posture toward targets, without the GIL while it runs.
void bind_synthesis(py::module_& m) {
  m.def(
      "synthesize",
      [](const Chain& chain, const py::object& theta0, const py::object& targets, const std::string& model,
         const py::object& params, const std::string& ik, const py::object& ik_options, double rate_hz, int frames,
         const py::object& begin_frames, const py::object& controller) {
        const Eigen::VectorXd q = vector_from(theta0, "theta0");
        const std::vector<Eigen::Vector3d> points = targets_from(targets);
        Task task;
        const auto k = static_cast<py::ssize_t>(points.size());
        std::vector<int> begins(static_cast<size_t>(k), -1);
        if (!begin_frames.is_none()) begins = begin_frames.cast<std::vector<int>>();
        if (static_cast<py::ssize_t>(begins.size()) != k)
          throw InputError("begin_frames: " + std::to_string(begins.size()) + " values for " + std::to_string(k) +
                           " targets");
        for (py::ssize_t i = 0; i < k; ++i)
          task.targets.push_back({points[static_cast<size_t>(i)],
                                  begins[static_cast<size_t>(i)]});
        auto mod = make_synergy_model(model);
        const Params p = params.is_none() ? mod->neutral(chain.num_dofs()) : vector_from(params, "params");
        auto opt = make_ik_optimiser(ik, options_from<IkOptions>(ik_options, "ik_options"));
        ControllerOptions co = options_from<ControllerOptions>(controller, "controller");
        co.rate_hz = rate_hz;
        if (const std::string e = co.validate(); !e.empty()) throw InputError("controller: " + e);
        if (frames < 0) throw InputError("frames: must be >= 0 (0: until the target is reached)");
        Motion out;
        {
          py::gil_scoped_release release;  // a Python model takes it back for its tables
          out = frames > 0 ? synthesize_frames(chain, VectorQ(q), task, *opt, *mod, p, co, frames)
                           : synthesize(chain, VectorQ(q), task, *opt, *mod, p, co);
        }
        return motion_object(std::move(out));
      },
      py::arg("chain"), py::arg("theta0"), py::arg("targets"), py::kw_only(), py::arg("model") = "SC",
      py::arg("params") = py::none(), py::arg("ik") = "JT", py::arg("ik_options") = py::none(),
      py::arg("rate_hz") = 100.0, py::arg("frames") = 0, py::arg("begin_frames") = py::none(),
      py::arg("controller") = py::none(),
      "Synthesise a motion from posture theta0 (rad) toward the target(s) (m). frames > 0: exactly that many "
      "frames (scoring mode); 0: until the last target is reached, a stall or the frame limit. params None: "
      "the model's neutral parameters.");
}

/// The paper's distance and its per-frame terms.
void bind_distance(py::module_& m) {
  m.def(
      "distance",
      [](const Motion& a, const Motion& b) {
        py::gil_scoped_release release;
        return distance(a, b);
      },
      py::arg("a"), py::arg("b"),
      "The paper's distance (m): per frame the mean distance over the shared points, averaged over the frames "
      "of the shorter motion after resampling to a common rate.");
  m.def(
      "frame_distances", [](const Motion& a, const Motion& b) { return to_numpy(frame_distances(a, b)); },
      py::arg("a"), py::arg("b"), "The per-frame distances behind distance() (m).");
}

/// What the model and IK registries hold, and a model's parameters.
void bind_model_queries(py::module_& m) {
  m.def("model_names", &synergy_model_names, "Built-in and registered synergy models (any GAIN-TIME pair also works)");
  m.def("ik_names", &ik_optimiser_names, "IK optimisers");
  m.def(
      "model_parameters",
      [](const std::string& model, int dofs) {
        const auto mod = make_synergy_model(model);
        Eigen::VectorXd lo, hi;
        mod->bounds(dofs, lo, hi);
        py::dict d;
        d["names"] = mod->parameter_names(dofs);
        d["lower"] = to_numpy(lo);
        d["upper"] = to_numpy(hi);
        d["neutral"] = to_numpy(mod->neutral(dofs));
        return d;
      },
      py::arg("model"), py::arg("dofs") = 7, "Names, bounds and neutral values of a model's parameters");
}

/// Synergy models written in Python, dropped at exit while the interpreter still runs.
void bind_python_models(py::module_& m) {
  m.def(
      "register_model",
      [](const std::string& name, py::object parameters, py::object gains, py::object phi) {
        if (!PyCallable_Check(gains.ptr()) || !PyCallable_Check(phi.ptr()))
          throw InputError("register_model: gains and phi must be callables");
        // The name's characters are checked before the callbacks run; register_synergy_model
        // refuses built-in names (SA–SD, MJ, every GAIN-TIME).
        check_registered_name("register_model", name, false);
        auto f = std::make_shared<PythonModelFunctions>();
        f->parameters = std::move(parameters);
        f->gains = std::move(gains);
        f->phi = std::move(phi);
        const ModelCallbacks cb = python_callbacks(name, f);
        // Checks the parameter table now (for the 7-DoF arm), so a bad one fails here.
        { (void)CallbackModel(name, cb).parameter_count(7); }
        register_synergy_model(name, [name, cb] { return std::make_unique<CallbackModel>(name, cb); });
        std::lock_guard lock(python_models_mutex);
        python_models.insert(name);
      },
      py::arg("name"), py::arg("parameters"), py::arg("gains"), py::arg("phi"),
      "Registers a synergy model written in Python under `name` (docs/python.md).");
  m.def(
      "unregister_model",
      [](const std::string& name) {
        std::lock_guard lock(python_models_mutex);
        python_models.erase(name);
        return unregister_synergy_model(name);
      },
      py::arg("name"), "Removes a model registered with register_model; False when there was none.");
  // Python models hold Python objects: drop them while the interpreter still runs.
  py::module_::import("atexit").attr("register")(py::cpp_function([] {
    std::lock_guard lock(python_models_mutex);
    for (const std::string& n : python_models) unregister_synergy_model(n);
    python_models.clear();
  }));
}

}  // namespace

// In this order: a docstring's signature names a Python class only if it was bound before (Motion, Chain).
void bind_core(py::module_& m) {
  bind_motion(m);
  bind_chain(m);
  bind_loading(m);
  bind_synthesis(m);
  bind_distance(m);
  bind_model_queries(m);
  bind_python_models(m);
}

}  // namespace synergy::python
