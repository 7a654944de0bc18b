// taylorik._bench: what `taylorik bench` times besides the library itself.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_nr.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>

#include "handwritten_puma.hpp"
#include "legacy_plan.hpp"
#include "taylorik/taylorik.hpp"

namespace py = pybind11;
using namespace taylorik::bench;

PYBIND11_MODULE(_bench, m) {
  m.doc() = "benchmark yardsticks for taylorik bench (not part of the API)";
  m.def(
      "handwritten_puma560_plan",
      [](const Eigen::Ref<const RowMatrix>& P, const Eigen::Ref<const RowMatrix>& Pdot, const Vector6d& q0,
         double sigma, double h) {
        if (P.cols() != 3 || Pdot.rows() != P.rows() || Pdot.cols() != 3 || P.rows() < 6) {
          throw py::value_error("desired and velocity must both be (N+1)x3 with N >= 5");
        }
        HandwrittenResult r;
        {
          py::gil_scoped_release release;
          handwritten_puma560_plan(P, Pdot, q0, sigma, h, r);
        }
        return py::make_tuple(std::move(r.q), std::move(r.error));
      },
      py::arg("desired"), py::arg("velocity"), py::arg("q0"), py::arg("sigma"), py::arg("h"));

  // taylorik 0.1's planning loop (before the stepper), the yardstick of
  // "plan() keeps its speed".
  m.def(
      "legacy_plan",
      [](const py::object& robot_obj, const Eigen::Ref<const RowMatrix>& P,
         const Eigen::Ref<const RowMatrix>& Pdot, const Eigen::VectorXd& q0, double sigma, double h) {
        const auto& robot = robot_obj.attr("_core").cast<const taylorik::Robot&>();
        legacy::LegacyOptions o;
        o.sigma = sigma;
        o.h = h;
        legacy::LegacyResult r;
        {
          py::gil_scoped_release release;
          r = legacy::legacy_plan(robot, P, Pdot, q0, o);
        }
        return py::make_tuple(std::move(r.q), std::move(r.error));
      },
      py::arg("robot"), py::arg("desired"), py::arg("velocity"), py::arg("q0"), py::arg("sigma"),
      py::arg("h"));

  // The online API from C++: a loop over Stepper::step as a controller would
  // call it, one sample per tick, over the same samples plan() takes.
  m.def(
      "stepper_loop",
      [](const py::object& robot_obj, const Eigen::Ref<const RowMatrix>& P,
         const Eigen::Ref<const RowMatrix>& Pdot, const Eigen::VectorXd& q0, const taylorik::PlanOptions& o) {
        const auto& robot = robot_obj.attr("_core").cast<const taylorik::Robot&>();
        RowMatrix q(P.rows(), robot.dof());
        {
          py::gil_scoped_release release;
          taylorik::Stepper st(robot, q0, o);
          taylorik::StepInput in;
          taylorik::StepOutput out = st.make_output();
          const Eigen::Index p = P.cols();
          q.row(0) = q0.transpose();
          for (Eigen::Index k = 0; k + 1 < P.rows(); ++k) {
            in.now.p.head(p) = P.row(k).transpose();
            in.now.pdot.head(p) = Pdot.row(k).transpose();
            if (st.in_startup()) {  // the rk4 start-up reads the next sample
              in.next.p.head(p) = P.row(k + 1).transpose();
              in.next.pdot.head(p) = Pdot.row(k + 1).transpose();
            }
            if (st.step(in, out) != taylorik::Status::ok) throw std::runtime_error(st.message());
            q.row(k + 1) = out.q.transpose();
          }
        }
        return q;
      },
      py::arg("robot"), py::arg("desired"), py::arg("velocity"), py::arg("q0"), py::arg("options"));

  // Newton position IK at every sample with KDL's ChainIkSolverPos_NR, warm
  // started from the previous sample's solution. NR solves for a full frame:
  // the target keeps the warm start's orientation and takes the desired position.
  m.def(
      "newton_ik",
      [](const py::object& robot_obj, const Eigen::Ref<const RowMatrix>& P, const Eigen::VectorXd& q0,
         double eps, int max_iterations) {
        const auto& robot = robot_obj.attr("_core").cast<const taylorik::Robot&>();
        if (P.cols() != 3) throw py::value_error("desired must be (N+1)x3 tip positions");
        KDL::Chain chain = robot.chain();
        KDL::ChainFkSolverPos_recursive fk(chain);
        KDL::ChainIkSolverVel_pinv vel(chain);
        KDL::ChainIkSolverPos_NR ik(chain, fk, vel, max_iterations, eps);
        const int n = robot.dof();
        RowMatrix q(P.rows(), n);
        Eigen::VectorXi status(P.rows());
        {
          py::gil_scoped_release release;
          KDL::JntArray warm(n), out(n);
          warm.data = q0;
          for (Eigen::Index k = 0; k < P.rows(); ++k) {
            KDL::Frame target;
            fk.JntToCart(warm, target);
            target.p = KDL::Vector(P(k, 0), P(k, 1), P(k, 2));
            status(k) = ik.CartToJnt(warm, target, out);
            q.row(k) = out.data.transpose();
            warm = out;
          }
        }
        return py::make_tuple(std::move(q), std::move(status));
      },
      py::arg("robot"), py::arg("desired"), py::arg("q0"), py::arg("eps") = 1e-12,
      py::arg("max_iterations") = 100);
}
