// taylorik._bench: what `taylorik bench` times besides the library itself.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include "handwritten_puma.hpp"

namespace py = pybind11;
using namespace taylorik::bench;

PYBIND11_MODULE(_bench, m) {
  m.doc() = "benchmark yardsticks for taylorik bench (not part of the API)";
  m.def(
      "handwritten_puma560_plan",
      [](const Eigen::Ref<const RowMatrix>& P, const Eigen::Ref<const RowMatrix>& Pdot,
         const Vector6d& q0, double sigma, double h) {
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
}
