// taylorik._core: thin pybind11 bindings of the C++ core. Inputs are checked
// (and converted) by the Python layer and again by the core; C++ exceptions
// become the classes of taylorik.errors.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <optional>

#include "taylorik/taylorik.hpp"

namespace py = pybind11;
using namespace taylorik;

namespace {

py::dict to_dict(PlanResult&& r) {
  py::dict d;
  d["q"] = py::cast(std::move(r.q));
  d["actual"] = py::cast(std::move(r.actual));
  d["error"] = py::cast(std::move(r.error));
  d["min_singular_value"] = r.min_singular_value;
  d["min_singular_step"] = r.min_singular_step;
  return d;
}

// Raise errors.<name>(message) with extra attributes set on the instance.
void raise(const char* name, const char* what, const py::dict& attrs = py::dict()) {
  py::object cls = py::module_::import("taylorik.errors").attr(name);
  // A message may quote a path that is not valid UTF-8: replace, never fail.
  py::object message = py::reinterpret_steal<py::object>(
      PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "replace"));
  py::object exc = cls(message);
  for (auto item : attrs) py::setattr(exc, item.first, item.second);
  PyErr_SetObject(cls.ptr(), exc.ptr());
}

Backend backend_of(const std::string& name) {
  if (name == "onepass") return Backend::onepass;
  if (name == "kdl") return Backend::kdl;
  throw InvalidArgument("backend = '" + name + "': accepted are 'onepass' and 'kdl'");
}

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
    } catch (const SingularityError& e) {
      py::dict a;
      a["step"] = e.step;
      a["time"] = e.time;
      a["q"] = py::cast(e.q);
      a["value"] = e.value;
      a["partial_arrays"] = to_dict(PlanResult(e.partial));
      raise("SingularityError", e.what(), a);
    } catch (DivergenceError& e) {
      py::dict a;
      a["step"] = e.step;
      a["partial_arrays"] = to_dict(std::move(e.partial));
      raise("DivergenceError", e.what(), a);
    } catch (const Error& e) {
      raise("TaylorIKError", e.what());
    }
  });

  py::class_<Robot>(m, "Robot")
      .def_static("from_urdf_file", &Robot::from_urdf_file, py::arg("path"), py::arg("base"),
                  py::arg("tip"))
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
      .def("pose", [](const Robot& r, const Eigen::Ref<const Eigen::VectorXd>& q,
                      const std::string& backend) { return r.pose(q, backend_of(backend)); },
           py::arg("q"), py::arg("backend") = "onepass")
      .def("jacobian", [](const Robot& r, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const std::string& backend) { return r.jacobian(q, backend_of(backend)); },
           py::arg("q"), py::arg("backend") = "onepass")
      .def("link_positions", &Robot::link_positions, py::arg("q"));

  py::class_<Formula>(m, "Formula")
      .def(py::init<std::string, std::vector<double>, double>(), py::arg("name"), py::arg("c"),
           py::arg("b"))
      .def_static("by_name", &Formula::by_name, py::arg("name"))
      // Pickles as (name, c, b), so sweeps with a custom formula run in process pools.
      .def(py::pickle(
          [](const Formula& f) { return py::make_tuple(f.name(), f.c(), f.b()); },
          [](const py::tuple& t) {
            if (t.size() != 3) throw InvalidArgument("a pickled Formula holds (name, c, b)");
            return Formula(t[0].cast<std::string>(), t[1].cast<std::vector<double>>(),
                           t[2].cast<double>());
          }))
      .def_property_readonly("name", &Formula::name)
      .def_property_readonly("c", &Formula::c)
      .def_property_readonly("b", &Formula::b)
      .def_property_readonly("steps", &Formula::steps)
      .def_property_readonly("order", &Formula::order)
      .def_property_readonly("convergent_h", &Formula::convergent_h)
      .def("spectral_radius", &Formula::spectral_radius, py::arg("h"));

  m.def(
      "plan",
      [](const Robot& robot, const Eigen::Ref<const RowMatrix>& desired,
         const Eigen::Ref<const RowMatrix>& velocity, const Eigen::Ref<const Eigen::VectorXd>& q0,
         const Formula& formula, double sigma, double h, std::vector<int> axes, double damping,
         double singular_threshold, bool check_h, double max_error_growth,
         double max_joint_step, const std::string& backend, const std::string& startup,
         bool interruptible) {
        PlanOptions o;
        o.formula = formula;
        o.sigma = sigma;
        o.h = h;
        o.axes = std::move(axes);
        o.damping = damping;
        o.singular_threshold = singular_threshold;
        o.check_h = check_h;
        o.max_error_growth = max_error_growth;
        o.max_joint_step = max_joint_step;
        o.backend = backend_of(backend);
        if (startup != "euler" && startup != "rk4") {
          throw InvalidArgument("startup = '" + startup + "': accepted are 'euler' (Eq. 9) and 'rk4'");
        }
        o.startup = startup == "rk4" ? Startup::rk4 : Startup::euler;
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
          r = plan(robot, desired, velocity, q0, o, interrupt);
        } catch (Interrupted& e) {
          if (!pending) throw;
          py::setattr(pending->value(), "partial_arrays", to_dict(std::move(e.partial)));
          throw std::move(*pending);
        }
        return to_dict(std::move(r));
      },
      py::arg("robot"), py::arg("desired"), py::arg("velocity"), py::arg("q0"),
      py::arg("formula"), py::arg("sigma"), py::arg("h"), py::arg("axes"), py::arg("damping"),
      py::arg("singular_threshold"), py::arg("check_h"), py::arg("max_error_growth"),
      py::arg("max_joint_step"), py::arg("backend") = "onepass", py::arg("startup") = "euler",
      py::arg("interruptible") = false);
}
