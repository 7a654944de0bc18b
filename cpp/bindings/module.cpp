// taylorik._core: thin pybind11 bindings of the C++ core. The options cross
// as one bound struct and are validated once, in C++ (PlanOptions::validate);
// Python checks only types. C++ exceptions become the classes of taylorik.errors.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "piecewise.hpp"
#include "result_pool.hpp"
#include "row_bounds.hpp"
#include "shapes.hpp"
#include "taylorik/objectives/joint_limits.hpp"
#include "taylorik/objectives/manipulability.hpp"
#include "taylorik/objectives/obstacles.hpp"
#include "taylorik/objectives/repetitive_motion.hpp"
#include "taylorik/taylorik.hpp"

namespace py = pybind11;
using namespace taylorik;

namespace {

// The tip, desired + e_k's position rows (as C++ plan()'s PlanResult::actual),
// into `actual` (rows × p), and ‖e_k‖ over those rows into `norm`: the sum of
// squares in row order, as Result computes it from the error (the same bits).
void tip_and_error_norm(const Eigen::Ref<const RowMatrix>& desired, const double* error, Eigen::Index rows,
                        int m, double* actual) {
  const Eigen::Index p = desired.cols();
  double* norm = actual + rows * p;
  if (p == 3 && m == 3 && desired.outerStride() == 3) {  // x, y, z: the common case, unrolled
    const double* d = desired.data();
    for (Eigen::Index k = 0; k < 3 * rows; k += 3) {
      const double e0 = error[k], e1 = error[k + 1], e2 = error[k + 2];
      actual[k] = d[k] + e0;
      actual[k + 1] = d[k + 1] + e1;
      actual[k + 2] = d[k + 2] + e2;
      norm[k / 3] = std::sqrt(e0 * e0 + e1 * e1 + e2 * e2);
    }
    return;
  }
  for (Eigen::Index k = 0; k < rows; ++k) {
    const double* e = error + k * m;
    const double* d = desired.row(k).data();
    double sum = p > 0 ? e[0] * e[0] : 0.0;
    for (Eigen::Index i = 1; i < p; ++i) sum += e[i] * e[i];
    for (Eigen::Index i = 0; i < p; ++i) actual[k * p + i] = d[i] + e[i];
    norm[k] = std::sqrt(sum);
  }
}

// A block of the result pool, given back when the last array on it is gone.
struct PoolOwner {
  bindings::ResultPool::Block block;
  ~PoolOwner() { bindings::ResultPool::instance().give(std::move(block)); }
};

py::capsule pool_capsule(std::unique_ptr<PoolOwner> owner) {
  return py::capsule(owner.release(), [](void* p) { delete static_cast<PoolOwner*>(p); });
}

// An uninitialised rows × cols C-ordered array on a block of the result pool.
py::array_t<double> pooled_rows(Eigen::Index rows, Eigen::Index cols) {
  auto owner = std::make_unique<PoolOwner>();
  owner->block = bindings::ResultPool::instance().take(std::size_t(std::max<Eigen::Index>(1, rows * cols)));
  double* at = owner->block.data.get();
  return py::array_t<double>({rows, cols},
                             {Eigen::Index(cols * sizeof(double)), Eigen::Index(sizeof(double))}, at,
                             pool_capsule(std::move(owner)));
}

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

  py::enum_<Backend>(m, "Backend", "How kinematics are computed (PlanOptions.backend).")
      .value("onepass", Backend::onepass, "taylorik's one-pass solver (the default, the fast one).")
      .value("kdl", Backend::kdl, "KDL's own solvers (kept as the reference).");
  py::enum_<Startup>(m, "Startup",
                     "How the first s − 1 steps, before the formula has its s past values, are made.")
      .value("euler", Startup::euler,
             "The paper's Eq. 9 (O(σ²) error near t = 0 where the path starts with an acceleration).")
      .value("rk4", Startup::rk4,
             "Classical Runge-Kutta on Eq. 4 with Eq. 9's gain; needs the next sample (the default).");

  py::class_<Robot>(m, "Robot",
                    "The native serial chain from a base link to a tip link of a URDF model.\n\n"
                    "taylorik.Robot wraps it (as its _core). Joints in rad (revolute) or m (prismatic), "
                    "positions in m in the base frame.")
      .def_static("from_urdf_file", &Robot::from_urdf_file, py::arg("path"), py::arg("base"), py::arg("tip"),
                  "Read a URDF file and take the chain from base to tip.\n\n"
                  "Parameters\n----------\npath : str\n    The URDF file.\nbase : str\n"
                  "    Name of the chain's base link.\ntip : str\n"
                  "    Name of the chain's tip link (a descendant of base).\n\n"
                  "Returns\n-------\nRobot\n\n"
                  "Raises\n------\nURDFNotFoundError, URDFError")
      .def_static("from_urdf_string", &Robot::from_urdf_string, py::arg("xml"), py::arg("base"),
                  py::arg("tip"),
                  "The same as from_urdf_file, from URDF XML held in a string.\n\n"
                  "Parameters\n----------\nxml : str\n    The URDF text.\nbase : str\n"
                  "    Name of the chain's base link.\ntip : str\n"
                  "    Name of the chain's tip link (a descendant of base).\n\n"
                  "Returns\n-------\nRobot")
      .def_property_readonly("dof", &Robot::dof, "Number of movable joints on the chain (the paper's n).")
      .def_property_readonly("joint_names", &Robot::joint_names, "The movable joints' names, base to tip.")
      .def_property_readonly("lower", &Robot::lower,
                             "Lower joint limits (rad or m); -inf for continuous joints.")
      .def_property_readonly("upper", &Robot::upper,
                             "Upper joint limits (rad or m); +inf for continuous joints.")
      .def_property_readonly("max_velocity", &Robot::max_velocity,
                             "Joint speed limits from the URDF (rad/s or m/s); +inf where it gives none.")
      .def_property_readonly("base", &Robot::base, "Name of the chain's base link.")
      .def_property_readonly("tip", &Robot::tip, "Name of the chain's tip link.")
      .def_property_readonly("source", &Robot::source,
                             "The URDF file it was read from; empty when read from a string.")
      .def(
          "pose",
          [](const Robot& r, const VectorRef& q, const std::string& b) { return r.pose(q, backend_of(b)); },
          py::arg("q"), py::arg("backend") = "onepass",
          "Tip frame in the base frame, a homogeneous 4×4 matrix (translation in m).\n\n"
          "Parameters\n----------\nq : numpy.ndarray, shape (dof,)\n    Joints (rad or m).\n"
          "backend : {\"onepass\", \"kdl\"}\n    How to compute it.\n\n"
          "Returns\n-------\nnumpy.ndarray, shape (4, 4)")
      .def(
          "jacobian",
          [](const Robot& r, const VectorRef& q, const std::string& b) {
            return r.jacobian(q, backend_of(b));
          },
          py::arg("q"), py::arg("backend") = "onepass",
          "Geometric Jacobian of the tip: rows vx vy vz, wx wy wz in the base frame.\n\n"
          "The reference point is the tip origin (KDL's convention); position rows in m/rad for a\n"
          "revolute joint.\n\n"
          "Parameters\n----------\nq : numpy.ndarray, shape (dof,)\n    Joints (rad or m).\n"
          "backend : {\"onepass\", \"kdl\"}\n    How to compute it.\n\n"
          "Returns\n-------\nnumpy.ndarray, shape (6, dof)")
      .def("link_positions", &Robot::link_positions, py::arg("q"),
           "Origins of the base frame and of every segment's tip frame along the chain (m, base frame).\n\n"
           "Parameters\n----------\nq : numpy.ndarray, shape (dof,)\n    Joints (rad or m).\n\n"
           "Returns\n-------\nnumpy.ndarray, shape (segments + 1, 3)\n"
           "    The arm as a stick figure, fixed joints' segments included.");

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
  py::class_<Formula>(
      m, "Formula",
      "An s-step formula q_{k+1} = Σ c_j q_{k−j} + J⁺(b σ ṗ_k − h e_k) as data (paper Eq. 4).\n\n"
      "Euler (Eq. 6) has c = (1), b = 1; Taylor (Eq. 8) c = (5/24, 1/2, 1/4, 1/6, −1/8),\n"
      "b = 2. taylorik.Formula is the Python front end.\n\n"
      "Parameters\n----------\nname : str\n    Short name (\"euler\", \"taylor\" or a user's own).\n"
      "c : sequence of float, or of (numerator, denominator) pairs\n"
      "    Coefficients c_0 … c_{s−1} of q_k … q_{k−s+1}: 1 to max_steps numbers summing to 1\n"
      "    (to rounding). Given as pairs, the formula keeps them exactly (exact).\n"
      "b : float, or a (numerator, denominator) pair\n    Weight of σ ṗ_k.")
      .def(py::init<std::string, std::vector<double>, double>(), py::arg("name"), py::arg("c"), py::arg("b"))
      // Exact: c and b as (numerator, denominator) pairs.
      .def(py::init([rationals](const std::string& name, const std::vector<Pair>& c, const Pair& b) {
             return Formula(name, rationals(c), Rational{b.first, b.second});
           }),
           py::arg("name"), py::arg("c"), py::arg("b"))
      .def_static(
          "by_name", &Formula::by_name, py::arg("name"),
          "The built-in formula of that name.\n\n"
          "Parameters\n----------\nname : str\n    One of names().\n\n"
          "Returns\n-------\nFormula\n\n"
          "Raises\n------\nInvalidInputError\n    For an unknown name; the message lists the built-in ones.")
      .def_static("names", &Formula::names,
                  "Names of the built-in formulas, by order.\n\n"
                  "Returns\n-------\nlist of str\n    euler, taylor, taylor5, taylor6, taylor7.")
      .def_property_readonly_static(
          "max_steps", [](py::object) { return Formula::kMaxSteps; },
          "Most past values s a formula may use (16).")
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
      .def_property_readonly("name", &Formula::name, "The formula's short name (Result.scheme).")
      .def_property_readonly("c", &Formula::c, "Coefficients c_0 … c_{s−1} of q_k … q_{k−s+1}, as floats.")
      .def_property_readonly("b", &Formula::b, "Weight b of σ ṗ_k, as a float.")
      .def_property_readonly("exact", exact,
                             "(c, b) as (numerator, denominator) pairs when the formula was made from "
                             "exact rationals, else None.")
      .def_property_readonly("steps", &Formula::steps,
                             "Number s of past values the recurrence uses; the first s − 1 steps are the "
                             "start-up.")
      .def_property_readonly("order", &Formula::order,
                             "Order p of the tracking error O(σ^p): the Taylor conditions met in a row "
                             "(each to 1e-10 relative).")
      .def_property_readonly("convergent_h", &Formula::convergent_h,
                             "The open interval (0, h_max) of step lengths h (dimensionless) for which every "
                             "root of the error polynomial lies inside the unit circle: Euler (0, 2), "
                             "Taylor (0, 2/3).")
      .def("spectral_radius", &Formula::spectral_radius, py::arg("h"),
           "Largest root modulus of the error polynomial z^s − Σ_j (c_j − h[j=0]) z^{s−1−j}.\n\n"
           "Parameters\n----------\nh : float\n    Step length (dimensionless).\n\n"
           "Returns\n-------\nfloat\n    Below 1 inside convergent_h.");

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
  py::class_<Objective, std::shared_ptr<Objective>>(
      m, "Objective",
      "A null-space objective of the paper's Eq. 3: q̇ = J⁺(ṗ − μ e) + (I − J⁺J) u.\n\n"
      "Each adds its joint velocity u(q_k, t_k) (rad/s or m/s); the objectives of a run add up.\n"
      "The base of the classes in taylorik.objectives.")
      .def_property_readonly("name", &Objective::name,
                             "Short description with its settings, e.g. \"RepetitiveMotion(gain=5)\".")
      .def("__repr__", &Objective::name);
  py::class_<ob::RepetitiveMotion, Objective, std::shared_ptr<ob::RepetitiveMotion>>(
      m, "RepetitiveMotion",
      "u = −κ (q − q_home): a closed path brings the joints back home.\n\n"
      "Parameters\n----------\ngain : float\n    κ ≥ 0 (1/s).\n"
      "q_home : numpy.ndarray, shape (dof,), or None\n    Home joints (rad or m); None: the run's q0.")
      .def(py::init<double, std::optional<Eigen::VectorXd>>(), py::arg("gain") = 5.0,
           py::arg("q_home") = py::none())
      .def_property_readonly("gain", &ob::RepetitiveMotion::gain, "κ (1/s).")
      .def_property_readonly("q_home", &ob::RepetitiveMotion::q_home,
                             "Home joints (rad or m), or None for the run's q0.");
  py::enum_<ob::JointLimits::Infeasible>(
      m, "Infeasible", "What JointLimits does when no step keeps both the limits and the task.")
      .value("stop", ob::JointLimits::Infeasible::stop,
             "The run stops with JointLimitError, naming the joint and the time.")
      .value("relax", ob::JointLimits::Infeasible::relax,
             "The limits win: the task's accuracy is given up for that step.");
  py::class_<ob::JointLimits, Objective, std::shared_ptr<ob::JointLimits>>(
      m, "JointLimits",
      "Keep every joint inside its URDF limits (continuous joints are ignored).\n\n"
      "A smooth push back within margin of a limit and, with hard, saturation in the null\n"
      "space (SNS) so that a limit is never crossed while the task can be held.\n\n"
      "Parameters\n----------\nmargin : float\n    ≥ 0: the push starts this far from a limit (rad or m).\n"
      "gain : float\n    ≥ 0: strength of the push (1/s).\nhard : bool\n    Saturate at the limits.\n"
      "infeasible : Infeasible\n    What to do when a limit and the task cannot both hold.")
      .def(py::init<double, double, bool, ob::JointLimits::Infeasible>(), py::arg("margin") = 0.2,
           py::arg("gain") = 20.0, py::arg("hard") = true,
           py::arg("infeasible") = ob::JointLimits::Infeasible::stop)
      .def_property_readonly("margin", &ob::JointLimits::margin,
                             "Distance from a limit at which the push starts (rad or m).")
      .def_property_readonly("gain", &ob::JointLimits::gain, "Strength of the push (1/s).")
      .def_property_readonly("hard", &ob::JointLimits::hard,
                             "True when the joints saturate at their limits (SNS).");
  py::class_<ob::Obstacles, Objective, std::shared_ptr<ob::Obstacles>>(
      m, "Obstacles",
      "Keep every link at least margin away from spheres.\n\n"
      "The links are the segments between consecutive joint origins, base to tip; a repulsion\n"
      "acts at each segment's point closest to a sphere, from 0 at clearance margin + influence,\n"
      "growing without bound as the clearance nears margin.\n\n"
      "Parameters\n----------\nspheres : sequence of (center, radius)\n"
      "    Centre, shape (3,), in the base frame (m) and radius > 0 (m).\n"
      "margin : float\n    Clearance to keep (m), ≥ 0.\ngain : float\n    Strength (m/s), ≥ 0.\n"
      "link_radius : float\n    The links' radius (m), ≥ 0.\n"
      "influence : float\n    Width (m), > 0, of the band beyond the margin where the push acts.")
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
          py::arg("robot"), py::arg("q"),
          "Smallest clearance between the links' surfaces and the spheres at q.\n\n"
          "Parameters\n----------\nrobot : taylorik.Robot\n    The arm.\n"
          "q : numpy.ndarray, shape (dof,)\n    Joints (rad or m).\n\n"
          "Returns\n-------\nfloat\n    The clearance (m).")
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
          py::arg("robot"), py::arg("q"),
          "The clearance at every row of q.\n\n"
          "Parameters\n----------\nrobot : taylorik.Robot\n    The arm.\n"
          "q : numpy.ndarray, shape (N, dof)\n    A configuration per row (rad or m).\n\n"
          "Returns\n-------\nnumpy.ndarray, shape (N,)\n"
          "    The clearance (m) of each row; NaN for a row with a non-finite value.")
      .def_property_readonly(
          "spheres",
          [](const ob::Obstacles& o) {
            py::list out;
            for (const auto& s : o.spheres()) out.append(py::make_tuple(s.center, s.radius));
            return out;
          },
          "The spheres as a list of (center (3,) in the base frame, radius), in m.")
      .def_property_readonly("margin", &ob::Obstacles::margin, "Clearance to keep (m).")
      .def_property_readonly("link_radius", &ob::Obstacles::link_radius, "The links' radius (m).");
  py::class_<ob::Manipulability, Objective, std::shared_ptr<ob::Manipulability>>(
      m, "Manipulability",
      "Ascend the manipulability w = √det(J Jᵀ): u = gain ∇w.\n\n"
      "Of the tip's position rows (and angular rows with orientation), by central differences:\n"
      "2·dof kinematics evaluations per step.\n\n"
      "Parameters\n----------\ngain : float\n    ≥ 0 (1/s per unit of manipulability).\n"
      "orientation : bool\n    Include the angular rows of J (6×dof instead of 3×dof).")
      .def(py::init<double, bool>(), py::arg("gain") = 1.0, py::arg("orientation") = false)
      .def(
          "value",
          [](const ob::Manipulability& o, const py::object& robot, const VectorRef& q) {
            const auto& r = robot.attr("_core").cast<const Robot&>();
            r.check_configuration(q, "q");
            return o.value(r, q.data());
          },
          py::arg("robot"), py::arg("q"),
          "The manipulability √det(J Jᵀ) at q, of the rows the objective uses.\n\n"
          "Parameters\n----------\nrobot : taylorik.Robot\n    The arm.\n"
          "q : numpy.ndarray, shape (dof,)\n    Joints (rad or m).\n\n"
          "Returns\n-------\nfloat");
  py::class_<ob::Custom, Objective, std::shared_ptr<ob::Custom>>(
      m, "CustomObjective",
      "An objective u = fn(q, t) from Python (taylorik.objectives.Custom makes it).\n\n"
      "The run takes the GIL to call fn at every step.\n\n"
      "Parameters\n----------\nname : str\n    Its name in messages.\nfn : callable\n"
      "    fn(q, t) with q (dof,) joints (rad or m) and t the time (s); returns u, shape (dof,),\n"
      "    in rad/s or m/s.\ndof : int\n    The arm's number of joints.")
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

  py::class_<PlanOptions>(
      m, "PlanOptions",
      "The settings of a run, shared by plan() and Stepper (taylorik.planner.make_options "
      "fills them).\n\n"
      "Checked by validate(), not on assignment.")
      .def(py::init<>())
      .def_readwrite("sigma", &PlanOptions::sigma, "Sampling time σ (s), > 0; default 0.01.")
      .def_readwrite("h", &PlanOptions::h,
                     "Step length h (dimensionless), inside formula.convergent_h; default 0.1.")
      .def_readwrite("formula", &PlanOptions::formula, "The discrete scheme (a Formula); default taylor.")
      .def_property(
          "task", [](const PlanOptions& o) { return std::const_pointer_cast<Task>(o.task); },
          [](PlanOptions& o, std::shared_ptr<Task> t) { o.task = std::move(t); },
          "What the tip must do (a PositionTask or PoseTask); default its position on x, y, z.")
      .def_readwrite("damping", &PlanOptions::damping,
                     "λ (m) ≥ 0. With λ > 0, J⁺ = Jᵀ(JJᵀ + λ²I)⁻¹ (damped least squares) and the run "
                     "carries on through singularities; with λ = 0 it stops at one.")
      .def_readwrite("singular_threshold", &PlanOptions::singular_threshold,
                     "Smallest singular value of the task Jacobian (m/rad) below which an undamped run "
                     "stops with SingularityError; default 1e-4.")
      .def_readwrite("check_h", &PlanOptions::check_h,
                     "Refuse an h outside formula.convergent_h (False to explore instability).")
      .def_readwrite("max_error_growth", &PlanOptions::max_error_growth,
                     "Divergence guard: the run stops once ‖e_k‖ exceeds ‖e_0‖ + max_error_growth (m); "
                     "default 1.")
      .def_readwrite("max_joint_step", &PlanOptions::max_joint_step,
                     "Divergence guard: the run stops once a joint moves more than this in one step "
                     "(rad or m); default π.")
      .def_readwrite("backend", &PlanOptions::backend, "Kinematics backend (Backend); default onepass.")
      .def_readwrite("startup", &PlanOptions::startup,
                     "Start-up of the first s − 1 steps (Startup); default rk4.")
      .def_property(
          "objectives",
          [](const PlanOptions& o) {
            std::vector<std::shared_ptr<Objective>> out;
            for (const auto& p : o.objectives) out.push_back(std::const_pointer_cast<Objective>(p));
            return out;
          },
          [](PlanOptions& o, const std::vector<std::shared_ptr<Objective>>& v) {
            o.objectives.assign(v.begin(), v.end());
          },
          "Eq. 3's null-space objectives (list of Objective), whose velocities add up; empty: u = 0 "
          "(Eq. 4).")
      .def("validate", &PlanOptions::validate, py::arg("robot"),
           "Check the options for robot; raise InvalidInputError naming the first one out of range.\n\n"
           "Parameters\n----------\nrobot : taylorik._core.Robot\n"
           "    The arm the options are for (a task needs at most dof rows).\n\n"
           "Raises\n------\nInvalidInputError");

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
        // The arrays live in one block of the result pool (result_pool.hpp); it
        // goes back there when the last of them is gone (or at once on an error).
        // After q, e_k and q̇ the block holds what the Result needs from them at
        // once, made here in one pass over rows already in cache: the tip and ‖e‖.
        auto owner = std::make_unique<PoolOwner>();
        Eigen::Index rows = 0;
        int cols[5] = {0, 0, 0, 0, 1};  // q, error, qdot, actual, error_norm
        const PlanAllocator allocate = [&](Eigen::Index n, int dof, int p, int m) {
          rows = n;
          cols[0] = cols[2] = dof;
          cols[1] = m;
          cols[3] = p;
          owner->block =
              bindings::ResultPool::instance().take(std::size_t(n) * std::size_t(2 * dof + m + p + 1));
          double* at = owner->block.data.get();
          return PlanRows{{at, n, dof}, {at + n * dof, n, m}, {at + n * (dof + m), n, dof}};
        };
        PlanWatch watch{};
        try {
          py::gil_scoped_release release;
          const Eigen::Ref<const RowMatrix>* given = start_up ? &*start_up : nullptr;
          watch =
              plan_into(robot, desired, velocity, rotation ? &*rotation : nullptr,
                        angular_velocity ? &*angular_velocity : nullptr, q0, o, interrupt, given, allocate);
          double* block = owner->block.data.get();
          tip_and_error_norm(desired, block + rows * cols[0], rows, cols[1],
                             block + rows * (cols[0] + cols[1] + cols[2]));
        } catch (Interrupted& e) {
          if (!pending) throw;
          py::setattr(pending->value(), "partial_arrays", to_dict(std::move(e.partial)));
          throw std::move(*pending);
        }
        double* at = owner->block.data.get();
        py::capsule base = pool_capsule(std::move(owner));
        py::dict d;
        const char* names[5] = {"q", "error", "qdot", "actual", "error_norm"};
        for (int i = 0; i < 4; ++i) {
          d[names[i]] = py::array_t<double>(
              {rows, Eigen::Index(cols[i])},
              {Eigen::Index(cols[i] * sizeof(double)), Eigen::Index(sizeof(double))}, at, base);
          at += rows * cols[i];
        }
        d[names[4]] = py::array_t<double>({rows}, {Eigen::Index(sizeof(double))}, at, base);
        d["min_singular_value"] = watch.min_singular_value;
        d["min_singular_step"] = watch.min_singular_step;
        return d;
      },
      py::arg("robot"), py::arg("desired"), py::arg("velocity"), py::arg("rotation"),
      py::arg("angular_velocity"), py::arg("q0"), py::arg("options"), py::arg("interruptible") = false,
      py::arg("start_up") = py::none(),
      "Run the recurrence over a sampled path, one step per row (row k at t = kσ).\n\n"
      "The native loop of taylorik.plan_samples, with the GIL released.\n\n"
      "Parameters\n----------\nrobot : Robot\n    The arm (the native one, taylorik.Robot._core).\n"
      "desired : numpy.ndarray, shape (N+1, p)\n    Desired positions p_k on the task's position rows (m).\n"
      "velocity : numpy.ndarray, shape (N+1, p)\n    Their time derivatives ṗ_k (m/s).\n"
      "rotation : numpy.ndarray, shape (N+1, 9), or None\n"
      "    Desired tool orientations, each row a rotation matrix in row-major order (pose tasks).\n"
      "angular_velocity : numpy.ndarray, shape (N+1, 3), or None\n"
      "    Desired angular velocities (rad/s, base frame); given with rotation or not at all.\n"
      "q0 : numpy.ndarray, shape (dof,)\n    Initial joints (rad or m).\n"
      "options : PlanOptions\n    σ, h, formula, task, damping, guards, backend, start-up, objectives.\n"
      "interruptible : bool\n"
      "    Poll for Ctrl-C every 4096 steps; KeyboardInterrupt then carries partial_arrays.\n"
      "start_up : numpy.ndarray, shape (s−1, dof), or None\n"
      "    Rows q_1 … q_{s−1} (rad or m) to use instead of the start-up steps.\n\n"
      "Returns\n-------\ndict\n"
      "    q (N+1, dof) joints (rad or m); error (N+1, m) e_k (m, rad); qdot (N+1, dof) the\n"
      "    scheme's joint velocity (rad/s or m/s); actual (N+1, p) the tip, desired plus e_k's\n"
      "    position rows (m); error_norm (N+1,) their norm (m);\n"
      "    min_singular_value (m/rad) and min_singular_step, the smallest singular value of the task\n"
      "    Jacobian met and its step.\n\n"
      "Raises\n------\nInvalidInputError, SingularityError, DivergenceError, JointLimitError");
  m.def(
      "empty_rows",
      [](Eigen::Index rows, Eigen::Index cols) {
        if (rows < 0 || cols < 1) {
          throw InvalidArgument("empty_rows(" + std::to_string(rows) + ", " + std::to_string(cols) +
                                "): rows must be >= 0 and cols >= 1");
        }
        return pooled_rows(rows, cols);
      },
      py::arg("rows"), py::arg("cols"),
      "An uninitialised C-ordered float64 array of rows × cols on memory kept from freed arrays.\n\n"
      "plan()'s path samples are written into these: a fresh array of some 100 kB is faulted in\n"
      "page by page on first write (cpp/bindings/result_pool.hpp).\n\n"
      "Parameters\n----------\nrows : int\n    Rows (>= 0).\ncols : int\n    Columns (>= 1).\n\n"
      "Returns\n-------\nnumpy.ndarray, shape (rows, cols)");
  m.def(
      "piecewise_rows",
      [](const py::array_t<double, py::array::c_style | py::array::forcecast>& x,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& c,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& dc,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& t, double end) {
        if (x.ndim() != 1 || x.shape(0) < 2)
          throw InvalidArgument("piecewise_rows: x must have shape (n,), n >= 2");
        const Eigen::Index n = x.shape(0);
        if (c.ndim() != 3 || c.shape(0) < 2 || c.shape(0) > bindings::kMaxPieceOrder || c.shape(1) != n - 1 ||
            c.shape(2) < 1) {
          throw InvalidArgument("piecewise_rows: c must have shape (k, n - 1, cols) with 2 <= k <= " +
                                std::to_string(bindings::kMaxPieceOrder));
        }
        const Eigen::Index k = c.shape(0), cols = c.shape(2);
        if (dc.ndim() != 3 || dc.shape(0) != k - 1 || dc.shape(1) != n - 1 || dc.shape(2) != cols) {
          throw InvalidArgument("piecewise_rows: dc must have shape (k - 1, n - 1, cols), c's derivative");
        }
        if (t.ndim() != 1) throw InvalidArgument("piecewise_rows: t must have shape (rows,)");
        const Eigen::Index rows = t.shape(0);
        py::array_t<double> value = pooled_rows(rows, cols), rate = pooled_rows(rows, cols);
        bindings::evaluate_piecewise(c.data(), dc.data(), k, x.data(), n, cols, t.data(), rows, end,
                                     value.mutable_data(), rate.mutable_data());
        return py::make_tuple(value, rate);
      },
      py::arg("x"), py::arg("c"), py::arg("dc"), py::arg("t"), py::arg("end"),
      "A piecewise polynomial's values and derivatives at the times t, clipped to [0, end].\n\n"
      "The arithmetic of scipy.interpolate.PPoly(c, x)(t) and of PPoly.derivative() (the same\n"
      "bits), in one pass (cpp/bindings/piecewise.hpp); the derivative is 0 where t was outside\n"
      "[0, end], and a NaN time gives NaN rows.\n\n"
      "Parameters\n----------\nx : numpy.ndarray, shape (n,)\n    Ascending breakpoints.\n"
      "c : numpy.ndarray, shape (k, n - 1, cols)\n    Coefficients, highest power first.\n"
      "dc : numpy.ndarray, shape (k - 1, n - 1, cols)\n    Those of the derivative.\n"
      "t : numpy.ndarray, shape (rows,)\n    Times.\nend : float\n    The last time.\n\n"
      "Returns\n-------\n(numpy.ndarray, numpy.ndarray), shape (rows, cols) each, on kept memory");
  m.def(
      "sample_shape",
      [](const std::string& kind, const std::vector<double>& params, const std::string& timing, double period,
         const py::array_t<double, py::array::c_style | py::array::forcecast>& t) {
        struct Known {
          const char* name;
          bindings::ShapeKind kind;
          std::size_t params;
        };
        static const Known kinds[] = {{"tricuspid", bindings::ShapeKind::tricuspid, 1},
                                      {"astroid", bindings::ShapeKind::astroid, 1},
                                      {"circle", bindings::ShapeKind::circle, 1},
                                      {"arc", bindings::ShapeKind::arc, 3},
                                      {"line", bindings::ShapeKind::line, 6}};
        const auto it =
            std::find_if(std::begin(kinds), std::end(kinds), [&](const Known& k) { return kind == k.name; });
        if (it == std::end(kinds)) {
          throw InvalidArgument("sample_shape: kind = '" + kind +
                                "': accepted are tricuspid, astroid, circle, arc, line");
        }
        if (params.size() != it->params) {
          throw InvalidArgument("sample_shape: " + kind + " takes " + std::to_string(it->params) +
                                " parameters, not " + std::to_string(params.size()));
        }
        if (timing != "warp" && timing != "min_jerk") {
          throw InvalidArgument("sample_shape: timing = '" + timing + "': accepted are warp and min_jerk");
        }
        if (t.ndim() != 1) throw InvalidArgument("sample_shape: t must have shape (rows,)");
        const Eigen::Index rows = t.shape(0);
        py::array_t<double> pos = pooled_rows(rows, 3), vel = pooled_rows(rows, 3);
        bindings::Shape shape{it->kind, {0, 0, 0, 0, 0, 0}};
        std::copy(params.begin(), params.end(), shape.param);
        const bindings::Phase phase{timing == "warp" ? bindings::Timing::warp : bindings::Timing::min_jerk,
                                    period};
        bindings::sample_shape(shape, phase, t.data(), rows, pos.mutable_data(), vel.mutable_data());
        return py::make_tuple(pos, vel);
      },
      py::arg("kind"), py::arg("params"), py::arg("timing"), py::arg("period"), py::arg("t"),
      "A built-in shape's points and velocities at the times t, in one pass (cpp/bindings/shapes.hpp).\n\n"
      "The bits of taylorik.paths' shape(φ) and dshape(φ)·φ̇ with Path.phase's φ, φ̇.\n\n"
      "Parameters\n----------\nkind : {'tricuspid', 'astroid', 'circle', 'arc', 'line'}\n"
      "params : sequence of float\n    a (m) for tricuspid and astroid; r (m) for circle; r (m), start "
      "angle,\n    angle swept (rad) for arc; start x, y, z, end − start (m) for line.\n"
      "timing : {'warp', 'min_jerk'}\nperiod : float\n    T (s).\n"
      "t : numpy.ndarray, shape (rows,)\n    Times (s).\n\n"
      "Returns\n-------\n(numpy.ndarray, numpy.ndarray), shape (rows, 3) each, on kept memory");
  m.def(
      "shift_and_bound",
      [](py::array position, std::optional<Eigen::Vector3d> tip, const std::vector<int>& cols) {
        // untyped, so never a converted copy: the shift must land in the caller's array
        if (!position.dtype().is(py::dtype::of<double>()) || position.ndim() != 2 || position.shape(1) != 3 ||
            !(position.flags() & py::array::c_style) || !position.writeable()) {
          throw InvalidArgument(
              "shift_and_bound: position must be a writeable C-ordered (K, 3) float64 array");
        }
        bool use[3] = {false, false, false};
        for (int c : cols) {
          if (c < 0 || c > 2) throw InvalidArgument("shift_and_bound: cols must be 0, 1 or 2");
          use[c] = true;
        }
        const bindings::RowBounds b =
            bindings::shift_and_bound(static_cast<double*>(position.mutable_data()), position.shape(0),
                                      tip ? tip->data() : nullptr, use);
        return py::make_tuple(py::make_tuple(b.lo[0], b.lo[1], b.lo[2]),
                              py::make_tuple(b.hi[0], b.hi[1], b.hi[2]), b.distance);
      },
      py::arg("position"), py::arg("tip"), py::arg("cols"),
      "Move the path samples in place so that row 0 lands on tip, then bound them, in one pass\n"
      "(cpp/bindings/row_bounds.hpp).\n\n"
      "Parameters\n----------\nposition : numpy.ndarray, shape (K, 3)\n    Points (m), C-ordered, "
      "written in place.\ntip : array_like, shape (3,), or None\n    Where row 0 goes (m); None: no "
      "move.\ncols : list of int\n    The columns of the distance (the task's axes).\n\n"
      "Returns\n-------\n(lo, hi, distance)\n    Each column's smallest and largest finite value "
      "(0, 0 without one),\n    and the largest distance from the origin on cols over the rows finite "
      "there (m; NaN when none is).");
  m.def("plan_result_bytes", &plan_result_bytes, py::arg("rows"), py::arg("dof"), py::arg("p"), py::arg("m"),
        "Bytes of C++ plan()'s PlanResult: rows · (2 dof + p + m) doubles (q, q̇, the error and\n"
        "the tip, desired + error). plan() from Python holds one more double a row, ‖e_k‖.\n\n"
        "Parameters\n----------\nrows : int\n    N + 1 samples.\ndof : int\n    Joints.\n"
        "p : int\n    Position rows of the task.\nm : int\n    Rows of the task.\n\n"
        "Returns\n-------\nfloat\n    The size (bytes).");

  py::class_<PyStepper>(
      m, "Stepper",
      "The scheme one control tick at a time: the step plan() loops over.\n\n"
      "taylorik.Stepper is the Python front end. A failed step raises SingularityError,\n"
      "JointLimitError or DivergenceError; later steps raise InvalidInputError until reset.\n\n"
      "Parameters\n----------\nrobot : Robot\n"
      "    The arm (the native one, taylorik.Robot._core).\n"
      "q0 : numpy.ndarray, shape (dof,)\n    Initial joints (rad or m).\n"
      "options : PlanOptions\n    The run's settings (copied).")
      .def(py::init<const Robot&, const VectorRef&, const PlanOptions&>(), py::arg("robot"), py::arg("q0"),
           py::arg("options"))
      .def("step", &PyStepper::step, py::arg("p"), py::arg("pdot"), py::arg("R") = py::none(),
           py::arg("omega") = py::none(), py::kw_only(), py::arg("q_measured") = py::none(),
           py::arg("next") = py::none(), py::arg("out") = py::none(),
           "Advance one step from q_k and return q_{k+1}.\n\n"
           "Parameters\n----------\np : numpy.ndarray, shape (p,)\n"
           "    Desired position at t_k on the task's position rows (m).\n"
           "pdot : numpy.ndarray, shape (p,)\n    Desired velocity at t_k (m/s).\n"
           "R : numpy.ndarray, shape (3, 3), optional\n"
           "    Desired tool orientation in the base frame (pose tasks only).\n"
           "omega : numpy.ndarray, shape (3,), optional\n"
           "    Desired angular velocity (rad/s, base frame; pose tasks only).\n"
           "q_measured : numpy.ndarray, shape (dof,), optional\n"
           "    Measured joints (rad or m) that replace q_k first (closed loop).\n"
           "next : tuple, optional\n"
           "    (p, pdot) or (p, pdot, R, omega) at t_{k+1}: needed while in_startup with the rk4\n"
           "    start-up, ignored otherwise.\n"
           "out : numpy.ndarray, shape (dof,), optional\n"
           "    A writeable, contiguous float64 array to write q_{k+1} into instead of a new one.\n\n"
           "Returns\n-------\nnumpy.ndarray, shape (dof,)\n    q_{k+1} (rad or m); out when given.\n\n"
           "Raises\n------\nSingularityError, JointLimitError, DivergenceError\n"
           "    The step failed (status says which).\nInvalidInputError\n"
           "    A bad argument, or a step after a failed one.")
      .def(
          "reset", [](PyStepper& s, const VectorRef& q0) { s.stepper.reset(q0); }, py::arg("q0"),
          "Start again from q0: step count, history, singularity watch and status cleared.\n\n"
          "Parameters\n----------\nq0 : numpy.ndarray, shape (dof,)\n    Initial joints (rad or m).")
      .def_property_readonly(
          "error", [](const PyStepper& s) { return Eigen::VectorXd(s.stepper.error()); },
          "e_k of the last step on the task's rows (position m, orientation rad); zero before the first.")
      .def_property_readonly(
          "status",
          [](const PyStepper& s) {
            const Status st = s.stepper.status();
            return st == Status::ok         ? "ok"
                   : st == Status::singular ? "singular"
                   : st == Status::limits   ? "limits"
                                            : "diverged";
          },
          "What the last step ended in: \"ok\", \"singular\", \"limits\" or \"diverged\".")
      .def_property_readonly(
          "message", [](const PyStepper& s) { return s.stepper.message(); },
          "Why the last step failed (\"\" while status is \"ok\").")
      .def_property_readonly(
          "steps", [](const PyStepper& s) { return s.stepper.steps(); },
          "Steps k taken since construction or reset.")
      .def_property_readonly(
          "in_startup", [](const PyStepper& s) { return s.stepper.in_startup(); },
          "True while the next step is a start-up step (k < s − 1).")
      .def_property_readonly(
          "q", [](const PyStepper& s) { return s.stepper.q(); }, "The current joints q_k (rad or m).")
      .def_property_readonly(
          "position", [](const PyStepper& s) { return Eigen::Vector3d(s.out.position); },
          "Tip position f(q_k) at the last step's q_k (m, base frame); zero until the first step.")
      .def_property_readonly(
          "qdot", [](const PyStepper& s) { return Eigen::VectorXd(s.out.qdot); },
          "The scheme's joint velocity q̇_k at the last step (rad/s or m/s); zero until the first.\n\n"
          "q̇_k = J⁺(v_k − μ e_k) + (I − J⁺J) u_k with μ = h/(bσ): the formula's step is\n"
          "q_{k+1} = Σ c_j q_{k−j} + bσ q̇_k. In the start-up b = 1 (μ = h/σ), and an rk4 step is\n"
          "not q_k + σ q̇_k (q̇_k is Eq. 4's velocity at q_k).")
      .def_property_readonly(
          "min_singular_value", [](const PyStepper& s) { return s.stepper.min_singular_value(); },
          "Smallest singular value of the task Jacobian met so far (m/rad); inf before the first step.")
      .def_property_readonly(
          "min_singular_time",
          [](const PyStepper& s) {
            return double(s.stepper.min_singular_step()) * s.stepper.options().sigma;
          },
          "The time t_k = kσ (s) of the step where min_singular_value was met.")
      .def_property_readonly(
          "options", [](const PyStepper& s) { return s.stepper.options(); },
          "A copy of the run's PlanOptions (changing it does not change the stepper).");
}
