// taylorik._core: thin pybind11 bindings of the C++ core. The options cross
// as one bound struct and are validated once, in C++ (PlanOptions::validate);
// Python checks only types. C++ exceptions become the classes of taylorik.errors.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/LU>
#include <cstring>
#include <optional>

#include "taylorik/objectives/joint_limits.hpp"
#include "taylorik/objectives/manipulability.hpp"
#include "taylorik/objectives/obstacles.hpp"
#include "taylorik/objectives/repetitive_motion.hpp"
#include "taylorik/taylorik.hpp"

namespace py = pybind11;
using namespace taylorik;

namespace {

py::dict to_dict(PlanResult&& r) {
  py::dict d;
  d["q"] = py::cast(std::move(r.q));
  d["actual"] = py::cast(std::move(r.actual));
  d["error"] = py::cast(std::move(r.error));
  d["qdot"] = py::cast(std::move(r.qdot));
  d["min_singular_value"] = r.min_singular_value;
  d["min_singular_step"] = r.min_singular_step;
  return d;
}

// errors.<name>(message) with extra attributes set on the instance.
py::object make_error(const char* name, const char* what, const py::dict& attrs = py::dict()) {
  py::object cls = py::module_::import("taylorik.errors").attr(name);
  // A message may quote a path that is not valid UTF-8: replace, never fail.
  py::object message = py::reinterpret_steal<py::object>(
      PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "replace"));
  py::object exc = cls(message);
  for (auto item : attrs) py::setattr(exc, item.first, item.second);
  return exc;
}

void raise(const char* name, const char* what, const py::dict& attrs = py::dict()) {
  py::object exc = make_error(name, what, attrs);
  PyErr_SetObject(exc.get_type().ptr(), exc.ptr());
}

using Vector3 = Eigen::Vector3d;
using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

Backend backend_of(const std::string& name) {
  if (name == "onepass") return Backend::onepass;
  if (name == "kdl") return Backend::kdl;
  throw InvalidArgument("backend = '" + name + "': accepted are 'onepass' and 'kdl'");
}

// Samples of one instant from Python into a Reference, shapes checked.
void load_reference(const Task& task, const VectorRef& p, const VectorRef& pdot, const py::object& R,
                    const py::object& omega, Reference& ref, const char* which) {
  const int rows = task.position_rows();
  if (p.size() != rows || pdot.size() != rows) {
    throw InvalidArgument(std::string(which) + "p and pdot must have " + std::to_string(rows) +
                          " entries (the position rows of " + task.name() + "), not " +
                          std::to_string(p.size()) + " and " + std::to_string(pdot.size()));
  }
  if (!p.allFinite() || !pdot.allFinite()) {
    throw InvalidArgument(std::string(which) + "p and pdot must be finite");
  }
  ref.p.head(rows) = p;
  ref.pdot.head(rows) = pdot;
  if (!task.needs_rotation()) {
    if (!R.is_none() || !omega.is_none()) {
      throw InvalidArgument(task.name() + " has no orientation rows: pass no R or omega");
    }
    return;
  }
  if (R.is_none() || omega.is_none()) {
    throw InvalidArgument(std::string(which) + task.name() +
                          " needs the desired orientation: step(p, pdot, R, omega)" +
                          (*which ? ", next=(p, pdot, R, omega)" : ""));
  }
  using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  const Array Ra = Array::ensure(R), wa = Array::ensure(omega);
  if (!Ra || Ra.ndim() != 2 || Ra.shape(0) != 3 || Ra.shape(1) != 3) {
    PyErr_Clear();  // ensure() leaves a conversion error set
    throw InvalidArgument(std::string(which) + "R must be a 3x3 rotation matrix");
  }
  if (!wa || wa.ndim() != 1 || wa.shape(0) != 3) {
    PyErr_Clear();
    throw InvalidArgument(std::string(which) + "omega must have 3 entries (rad/s)");
  }
  ref.R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(Ra.data());
  ref.omega = Eigen::Map<const Vector3>(wa.data());
  const double off = (ref.R * ref.R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!ref.R.allFinite() || !(off <= 1e-9) || !(std::abs(ref.R.determinant() - 1.0) <= 1e-9)) {
    throw InvalidArgument(std::string(which) +
                          "R is not a rotation matrix (orthonormal with determinant 1, to 1e-9)");
  }
  if (!ref.omega.allFinite()) throw InvalidArgument(std::string(which) + "omega must be finite");
}

// The Stepper as Python sees it: step() returns q_{k+1} and raises on failure.
struct PyStepper {
  Stepper stepper;
  StepInput in;
  StepOutput out;

  PyStepper(const Robot& robot, const VectorRef& q0, const PlanOptions& o)
      : stepper(robot, q0, o), out(stepper.make_output()) {}

  py::object step(const VectorRef& p, const VectorRef& pdot, const py::object& R, const py::object& omega,
                  const py::object& q_measured, const py::object& next, const py::object& out_array) {
    const Task& task = *stepper.options().task;
    load_reference(task, p, pdot, R, omega, in.now, "");
    const bool lookahead = stepper.options().startup == Startup::rk4 && stepper.in_startup();
    if (lookahead) {
      if (next.is_none()) {
        throw InvalidArgument("startup = 'rk4' needs the next sample during the start-up (step " +
                              std::to_string(stepper.steps()) + " of " +
                              std::to_string(stepper.options().formula.steps() - 1) +
                              "): step(p, pdot, ..., next=(p_next, pdot_next[, R_next, omega_next]))");
      }
      const py::tuple t = next.cast<py::tuple>();
      if (t.size() != 2 && t.size() != 4)
        throw InvalidArgument("next must be (p, pdot) or (p, pdot, R, omega)");
      load_reference(task, t[0].cast<Eigen::VectorXd>(), t[1].cast<Eigen::VectorXd>(),
                     t.size() == 4 ? py::object(t[2]) : py::none(),
                     t.size() == 4 ? py::object(t[3]) : py::none(), in.next, "next: ");
    }
    // out is checked before stepping: a refused out must not cost a step
    const bool into = !out_array.is_none();
    if (into) {
      const bool fits = py::isinstance<py::array>(out_array) &&
                        py::array(out_array.cast<py::array>()).dtype().is(py::dtype::of<double>());
      const py::array a = fits ? out_array.cast<py::array>() : py::array();
      if (!fits || a.ndim() != 1 || a.shape(0) != out.q.size() || !(a.flags() & py::array::c_style) ||
          !a.writeable()) {
        throw InvalidArgument("out must be a writeable, contiguous float64 array of shape (" +
                              std::to_string(out.q.size()) + ",)");
      }
    }
    Status status;
    if (q_measured.is_none()) {
      status = stepper.step(in, out);
    } else {
      status = stepper.step(in, q_measured.cast<Eigen::VectorXd>(), out);
    }
    if (status != Status::ok) throw_failure();
    if (!into) return py::cast(out.q);
    py::array a = out_array.cast<py::array>();
    std::memcpy(a.mutable_data(), out.q.data(), sizeof(double) * out.q.size());
    return out_array;
  }

  [[noreturn]] void throw_failure() {
    py::dict a;
    a["step"] = stepper.steps();
    a["time"] = double(stepper.steps()) * stepper.options().sigma;
    a["q"] = py::cast(stepper.q());
    const char* cls = stepper.status() == Status::singular ? "SingularityError"
                      : stepper.status() == Status::limits ? "JointLimitError"
                                                           : "DivergenceError";
    raise(cls, stepper.message().c_str(), a);
    throw py::error_already_set();
  }
};

}  // namespace

PYBIND11_MODULE(_core, m) {
  m.doc() = "taylorik native core (use the taylorik package, not this module)";

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const UrdfFileNotFound& e) {
      raise("URDFNotFoundError", e.what());
    } catch (const UrdfError& e) {
      raise("URDFError", e.what());
    } catch (const InvalidArgument& e) {
      raise("InvalidInputError", e.what());
    } catch (SingularityError& e) {
      py::dict a;
      a["step"] = e.step;
      a["time"] = e.time;
      a["q"] = py::cast(e.q);
      a["value"] = e.value;
      a["partial_arrays"] = to_dict(std::move(e.partial));
      raise("SingularityError", e.what(), a);
    } catch (JointLimitError& e) {
      py::dict a;
      a["step"] = e.step;
      a["partial_arrays"] = to_dict(std::move(e.partial));
      raise("JointLimitError", e.what(), a);
    } catch (DivergenceError& e) {
      py::dict a;
      a["step"] = e.step;
      a["partial_arrays"] = to_dict(std::move(e.partial));
      raise("DivergenceError", e.what(), a);
    } catch (const Error& e) {
      raise("TaylorIKError", e.what());
    }
  });

  py::enum_<Backend>(m, "Backend").value("onepass", Backend::onepass).value("kdl", Backend::kdl);
  py::enum_<Startup>(m, "Startup").value("euler", Startup::euler).value("rk4", Startup::rk4);

  py::class_<Robot>(m, "Robot")
      .def_static("from_urdf_file", &Robot::from_urdf_file, py::arg("path"), py::arg("base"), py::arg("tip"))
      .def_static("from_urdf_string", &Robot::from_urdf_string, py::arg("xml"), py::arg("base"),
                  py::arg("tip"))
      .def_property_readonly("dof", &Robot::dof)
      .def_property_readonly("joint_names", &Robot::joint_names)
      .def_property_readonly("lower", &Robot::lower)
      .def_property_readonly("upper", &Robot::upper)
      .def_property_readonly("max_velocity", &Robot::max_velocity)
      .def_property_readonly("base", &Robot::base)
      .def_property_readonly("tip", &Robot::tip)
      .def_property_readonly("source", &Robot::source)
      .def(
          "pose",
          [](const Robot& r, const VectorRef& q, const std::string& b) { return r.pose(q, backend_of(b)); },
          py::arg("q"), py::arg("backend") = "onepass")
      .def(
          "jacobian",
          [](const Robot& r, const VectorRef& q, const std::string& b) {
            return r.jacobian(q, backend_of(b));
          },
          py::arg("q"), py::arg("backend") = "onepass")
      .def("link_positions", &Robot::link_positions, py::arg("q"));

  using Pair = std::pair<std::int64_t, std::int64_t>;
  auto rationals = [](const std::vector<Pair>& v) {
    std::vector<Rational> out;
    for (const Pair& p : v) out.push_back({p.first, p.second});
    return out;
  };
  auto exact = [](const Formula& f) -> py::object {
    if (!f.exact_c()) return py::none();
    py::list c;
    for (const Rational& r : *f.exact_c()) c.append(py::make_tuple(r.num, r.den));
    return py::make_tuple(c, py::make_tuple(f.exact_b()->num, f.exact_b()->den));
  };
  py::class_<Formula>(m, "Formula")
      .def(py::init<std::string, std::vector<double>, double>(), py::arg("name"), py::arg("c"), py::arg("b"))
      // Exact: c and b as (numerator, denominator) pairs.
      .def(py::init([rationals](const std::string& name, const std::vector<Pair>& c, const Pair& b) {
             return Formula(name, rationals(c), Rational{b.first, b.second});
           }),
           py::arg("name"), py::arg("c"), py::arg("b"))
      .def_static("by_name", &Formula::by_name, py::arg("name"))
      .def_static("names", &Formula::names)
      .def_property_readonly_static("max_steps", [](py::object) { return Formula::kMaxSteps; })
      // Pickles as (name, c, b, exact), so sweeps with a custom formula run in process pools.
      .def(py::pickle([exact](const Formula& f) { return py::make_tuple(f.name(), f.c(), f.b(), exact(f)); },
                      [rationals](const py::tuple& t) {
                        if (t.size() != 4)
                          throw InvalidArgument("a pickled Formula holds (name, c, b, exact)");
                        const auto name = t[0].cast<std::string>();
                        if (!t[3].is_none()) {
                          const auto e = t[3].cast<std::pair<std::vector<Pair>, Pair>>();
                          return Formula(name, rationals(e.first), Rational{e.second.first, e.second.second});
                        }
                        return Formula(name, t[1].cast<std::vector<double>>(), t[2].cast<double>());
                      }))
      .def_property_readonly("name", &Formula::name)
      .def_property_readonly("c", &Formula::c)
      .def_property_readonly("b", &Formula::b)
      .def_property_readonly("exact", exact)
      .def_property_readonly("steps", &Formula::steps)
      .def_property_readonly("order", &Formula::order)
      .def_property_readonly("convergent_h", &Formula::convergent_h)
      .def("spectral_radius", &Formula::spectral_radius, py::arg("h"));

  py::class_<Task, std::shared_ptr<Task>>(m, "Task",
                                          "What the tip must do: its error e_k and Jacobian rows at q_k.\n\n"
                                          "The base of PositionTask and PoseTask.")
      .def_property_readonly("rows", &Task::rows, "Rows m of e_k and of the task Jacobian.")
      .def_property_readonly("position_rows", &Task::position_rows,
                             "Rows of e_k that are tip position (m); the rest are orientation (rad).")
      .def_property_readonly("position_axes", &Task::position_axes,
                             "Base axes (0 = x, 1 = y, 2 = z) of the position rows, in order.")
      .def_property_readonly("needs_rotation", &Task::needs_rotation,
                             "True when the task needs desired orientations (a PoseTask).")
      .def_property_readonly("name", &Task::name, "The task's name in results and messages.")
      .def("__repr__", &Task::name);
  py::class_<PositionTask, Task, std::shared_ptr<PositionTask>>(
      m, "PositionTask",
      "Track the tip position on some base axes: e_k = f(q_k) − p_k (m).\n\n"
      "Parameters\n----------\naxes : str\n    1 to 3 of \"x\", \"y\", \"z\", each once (default \"xyz\").")
      .def(py::init<const std::string&>(), py::arg("axes") = "xyz")
      .def_property_readonly("axes", &PositionTask::axes, "The tracked base axes (0 = x, 1 = y, 2 = z).")
      .def(py::pickle([](const PositionTask& t) { return py::make_tuple(t.name().substr(14, t.rows())); },
                      [](const py::tuple& s) { return PositionTask(s[0].cast<std::string>()); }));
  py::class_<PoseTask, Task, std::shared_ptr<PoseTask>>(
      m, "PoseTask",
      "Track the tip pose: position (m) and orientation (rad).\n\n"
      "Six rows: e = (f(q) − p, log(R(q) R_dᵀ)), the orientation error a rotation vector in the\n"
      "base frame, exact up to angles near π. With free_axis, five rows: position and the\n"
      "direction of that tool axis; the rotation about it is left free.\n\n"
      "Parameters\n----------\nfree_axis : {\"x\", \"y\", \"z\"} or None\n"
      "    The tool axis whose direction is held and about which the tool may turn.")
      .def(py::init([](const py::object& free_axis) {
             if (!free_axis.is_none() && !py::isinstance<py::str>(free_axis)) {
               throw InvalidArgument("free_axis = " + py::repr(free_axis).cast<std::string>() +
                                     ": accepted are 'x', 'y', 'z' (the tool axis left free) or None");
             }
             return PoseTask(free_axis.is_none() ? std::string() : free_axis.cast<std::string>());
           }),
           py::arg("free_axis") = py::none())
      .def_property_readonly(
          "free_axis",
          [](const PoseTask& t) -> py::object {
            if (t.free_axis() < 0) return py::object(py::none());
            return py::object(py::str(std::string(1, "xyz"[t.free_axis()])));
          },
          "The tool axis left free (\"x\", \"y\" or \"z\"), or None for the full pose.")
      .def(py::pickle(
          [](const PoseTask& t) {
            return py::make_tuple(t.free_axis() < 0 ? std::string() : std::string(1, "xyz"[t.free_axis()]));
          },
          [](const py::tuple& s) { return PoseTask(s[0].cast<std::string>()); }));

  namespace ob = taylorik::objectives;
  py::class_<Objective, std::shared_ptr<Objective>>(m, "Objective")
      .def_property_readonly("name", &Objective::name)
      .def("__repr__", &Objective::name);
  py::class_<ob::RepetitiveMotion, Objective, std::shared_ptr<ob::RepetitiveMotion>>(m, "RepetitiveMotion")
      .def(py::init<double, std::optional<Eigen::VectorXd>>(), py::arg("gain") = 5.0,
           py::arg("q_home") = py::none())
      .def_property_readonly("gain", &ob::RepetitiveMotion::gain)
      .def_property_readonly("q_home", &ob::RepetitiveMotion::q_home);
  py::enum_<ob::JointLimits::Infeasible>(m, "Infeasible")
      .value("stop", ob::JointLimits::Infeasible::stop)
      .value("relax", ob::JointLimits::Infeasible::relax);
  py::class_<ob::JointLimits, Objective, std::shared_ptr<ob::JointLimits>>(m, "JointLimits")
      .def(py::init<double, double, bool, ob::JointLimits::Infeasible>(), py::arg("margin") = 0.2,
           py::arg("gain") = 20.0, py::arg("hard") = true,
           py::arg("infeasible") = ob::JointLimits::Infeasible::stop)
      .def_property_readonly("margin", &ob::JointLimits::margin)
      .def_property_readonly("gain", &ob::JointLimits::gain)
      .def_property_readonly("hard", &ob::JointLimits::hard);
  py::class_<ob::Obstacles, Objective, std::shared_ptr<ob::Obstacles>>(m, "Obstacles")
      .def(py::init([](const std::vector<std::pair<Eigen::Vector3d, double>>& spheres, double margin,
                       double gain, double link_radius, double influence) {
             std::vector<ob::Sphere> s;
             for (const auto& [c, r] : spheres) s.push_back({c, r});
             return ob::Obstacles(std::move(s), margin, gain, link_radius, influence);
           }),
           py::arg("spheres"), py::arg("margin") = 0.05, py::arg("gain") = 1.0, py::arg("link_radius") = 0.0,
           py::arg("influence") = 0.2)
      .def(
          "clearance",
          [](const ob::Obstacles& o, const py::object& robot, const VectorRef& q) {
            const auto& r = robot.attr("_core").cast<const Robot&>();
            r.check_configuration(q, "q");
            return o.clearance(r, q.data());
          },
          py::arg("robot"), py::arg("q"), "Smallest clearance (m) between the links and the spheres at q.")
      .def(
          "clearances",
          [](const ob::Obstacles& o, const py::object& robot, const Eigen::Ref<const RowMatrix>& Q) {
            const auto& r = robot.attr("_core").cast<const Robot&>();
            if (Q.cols() != r.dof()) throw InvalidArgument("q must have a column per joint");
            Eigen::VectorXd out(Q.rows());
            for (Eigen::Index k = 0; k < Q.rows(); ++k) {
              out(k) = Q.row(k).allFinite() ? o.clearance(r, Q.row(k).data())
                                            : std::numeric_limits<double>::quiet_NaN();
            }
            return out;
          },
          py::arg("robot"), py::arg("q"), "The clearance (m) at every row of q.")
      .def_property_readonly("spheres",
                             [](const ob::Obstacles& o) {
                               py::list out;
                               for (const auto& s : o.spheres())
                                 out.append(py::make_tuple(s.center, s.radius));
                               return out;
                             })
      .def_property_readonly("margin", &ob::Obstacles::margin)
      .def_property_readonly("link_radius", &ob::Obstacles::link_radius);
  py::class_<ob::Manipulability, Objective, std::shared_ptr<ob::Manipulability>>(m, "Manipulability")
      .def(py::init<double, bool>(), py::arg("gain") = 1.0, py::arg("orientation") = false)
      .def(
          "value",
          [](const ob::Manipulability& o, const py::object& robot, const VectorRef& q) {
            const auto& r = robot.attr("_core").cast<const Robot&>();
            r.check_configuration(q, "q");
            return o.value(r, q.data());
          },
          py::arg("robot"), py::arg("q"), "√det(J Jᵀ) at q.");
  py::class_<ob::Custom, Objective, std::shared_ptr<ob::Custom>>(m, "CustomObjective")
      .def(py::init([](const std::string& name, py::function fn, int dof) {
             // called with the GIL released (inside plan): take it for the Python call
             return ob::Custom(name, [fn, dof](const double* q, double t, double* u) {
               py::gil_scoped_acquire gil;
               py::array_t<double> qa(dof, q);
               const py::array_t<double> r = fn(qa, t).cast<py::array_t<double>>();
               for (int i = 0; i < dof; ++i) u[i] += r.data()[i];
             });
           }),
           py::arg("name"), py::arg("fn"), py::arg("dof"));

  py::class_<PlanOptions>(m, "PlanOptions")
      .def(py::init<>())
      .def_readwrite("sigma", &PlanOptions::sigma)
      .def_readwrite("h", &PlanOptions::h)
      .def_readwrite("formula", &PlanOptions::formula)
      .def_property(
          "task", [](const PlanOptions& o) { return std::const_pointer_cast<Task>(o.task); },
          [](PlanOptions& o, std::shared_ptr<Task> t) { o.task = std::move(t); })
      .def_readwrite("damping", &PlanOptions::damping)
      .def_readwrite("singular_threshold", &PlanOptions::singular_threshold)
      .def_readwrite("check_h", &PlanOptions::check_h)
      .def_readwrite("max_error_growth", &PlanOptions::max_error_growth)
      .def_readwrite("max_joint_step", &PlanOptions::max_joint_step)
      .def_readwrite("backend", &PlanOptions::backend)
      .def_readwrite("startup", &PlanOptions::startup)
      .def_property(
          "objectives",
          [](const PlanOptions& o) {
            std::vector<std::shared_ptr<Objective>> out;
            for (const auto& p : o.objectives) out.push_back(std::const_pointer_cast<Objective>(p));
            return out;
          },
          [](PlanOptions& o, const std::vector<std::shared_ptr<Objective>>& v) {
            o.objectives.assign(v.begin(), v.end());
          })
      .def("validate", &PlanOptions::validate, py::arg("robot"));

  m.def(
      "plan",
      [](const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
         const Eigen::Ref<const RowMatrix>& velocity,
         const std::optional<Eigen::Ref<const RowMatrix>>& rotation,
         const std::optional<Eigen::Ref<const RowMatrix>>& angular_velocity, const VectorRef& q0,
         const PlanOptions& o, bool interruptible,
         const std::optional<Eigen::Ref<const RowMatrix>>& start_up) {
        // Ctrl-C: Python's handler only sets a flag, which PyErr_CheckSignals
        // (with the GIL, in the main thread) turns into KeyboardInterrupt; the
        // loop polls it every kInterruptInterval steps and stops with the
        // rows done so far. Other threads are not polled (Python delivers
        // signals to the main thread only).
        std::optional<py::error_already_set> pending;
        Interrupt interrupt;
        if (interruptible) {
          interrupt = [&pending]() {
            py::gil_scoped_acquire gil;
            if (PyErr_CheckSignals() == 0) return false;
            pending.emplace();  // takes the raised exception (KeyboardInterrupt)
            return true;
          };
        }
        PlanResult r;
        try {
          py::gil_scoped_release release;
          if (rotation.has_value() != angular_velocity.has_value()) {
            throw InvalidArgument("give both rotation and angular_velocity, or neither");
          }
          const Eigen::Ref<const RowMatrix>* given = start_up ? &*start_up : nullptr;
          r = rotation ? plan(robot, desired, velocity, *rotation, *angular_velocity, q0, o, interrupt, given)
                       : plan(robot, desired, velocity, q0, o, interrupt, given);
        } catch (Interrupted& e) {
          if (!pending) throw;
          py::setattr(pending->value(), "partial_arrays", to_dict(std::move(e.partial)));
          throw std::move(*pending);
        }
        return to_dict(std::move(r));
      },
      py::arg("robot"), py::arg("desired"), py::arg("velocity"), py::arg("rotation"),
      py::arg("angular_velocity"), py::arg("q0"), py::arg("options"), py::arg("interruptible") = false,
      py::arg("start_up") = py::none());
  m.def("plan_result_bytes", &plan_result_bytes, py::arg("rows"), py::arg("dof"), py::arg("p"), py::arg("m"));

  py::class_<PyStepper>(m, "Stepper")
      .def(py::init<const Robot&, const VectorRef&, const PlanOptions&>(), py::arg("robot"), py::arg("q0"),
           py::arg("options"))
      .def("step", &PyStepper::step, py::arg("p"), py::arg("pdot"), py::arg("R") = py::none(),
           py::arg("omega") = py::none(), py::kw_only(), py::arg("q_measured") = py::none(),
           py::arg("next") = py::none(), py::arg("out") = py::none(),
           "Advance one step from q_k; returns q_{k+1}. p, pdot: the desired position (m) and velocity "
           "(m/s) at t_k on the task's position rows; R (3x3), omega (3,) rad/s: desired orientation "
           "and angular velocity for pose tasks; q_measured: measured joints replacing q_k (closed "
           "loop); next: the sample at t_{k+1}, needed by the rk4 start-up; out: write q_{k+1} there "
           "instead of a new array.")
      .def(
          "reset", [](PyStepper& s, const VectorRef& q0) { s.stepper.reset(q0); }, py::arg("q0"))
      .def_property_readonly("error", [](const PyStepper& s) { return Eigen::VectorXd(s.stepper.error()); })
      .def_property_readonly("status",
                             [](const PyStepper& s) {
                               const Status st = s.stepper.status();
                               return st == Status::ok         ? "ok"
                                      : st == Status::singular ? "singular"
                                      : st == Status::limits   ? "limits"
                                                               : "diverged";
                             })
      .def_property_readonly("message", [](const PyStepper& s) { return s.stepper.message(); })
      .def_property_readonly("steps", [](const PyStepper& s) { return s.stepper.steps(); })
      .def_property_readonly("in_startup", [](const PyStepper& s) { return s.stepper.in_startup(); })
      .def_property_readonly("q", [](const PyStepper& s) { return s.stepper.q(); })
      .def_property_readonly("position", [](const PyStepper& s) { return Eigen::Vector3d(s.out.position); })
      .def_property_readonly(
          "qdot", [](const PyStepper& s) { return Eigen::VectorXd(s.out.qdot); },
          "q̇_k of the last step: J⁺(v_k − (h/σ) e_k) (rad/s or m/s)")
      .def_property_readonly("min_singular_value",
                             [](const PyStepper& s) { return s.stepper.min_singular_value(); })
      .def_property_readonly("min_singular_time",
                             [](const PyStepper& s) {
                               return double(s.stepper.min_singular_step()) * s.stepper.options().sigma;
                             })
      .def_property_readonly("options", [](const PyStepper& s) { return s.stepper.options(); });
}
