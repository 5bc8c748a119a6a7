// The paper's target and group terms for one perception, in float64: the reference that other
// implementations of them (the numpy examples) are checked against.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>

#include <stdexcept>
#include <vector>

#include "swarmnav/control/behaviours.hpp"

namespace py = pybind11;
using namespace swarmnav;

namespace {
using Rows = Eigen::Ref<const Eigen::Matrix<double, Eigen::Dynamic, 2, Eigen::RowMajor>>;
}

void register_terms(py::module_& m) {
  m.def("target_term", [](const Vec2& position, const Vec2& target, double u_max) {
        return targetForce(position, target, u_max);
      }, py::arg("position"), py::arg("target"), py::arg("u_max") = 10.0, "sat(q_target − q, u_max) (eq. 2).");
  m.def("group_term",
        [](const Rows& offsets, const Rows& relative_velocities, const Eigen::Ref<const Eigen::VectorXd>& distances,
           double d_formation, double c1, double a, double b, double c, const std::string& law) {
          if (offsets.rows() != relative_velocities.rows() || offsets.rows() != distances.size())
            throw std::invalid_argument("group_term: offsets, relative_velocities and distances need one row per neighbour");
          GroupLaw l = law == "signed" ? GroupLaw::Signed : law == "derivative" ? GroupLaw::Derivative
                     : law == "literal" ? GroupLaw::Literal
                     : throw std::invalid_argument("group_term: law is signed, derivative or literal");
          std::vector<NeighbourReading> nb(static_cast<std::size_t>(offsets.rows()));
          for (Eigen::Index k = 0; k < offsets.rows(); ++k)
            nb[k] = {Vec2(offsets(k, 0), offsets(k, 1)), Vec2(relative_velocities(k, 0), relative_velocities(k, 1)),
                     distances[k]};
          return groupForce({nb.data(), nb.size()}, PhiShape{a, b, c}, d_formation, c1, l);
        },
        py::arg("offsets"), py::arg("relative_velocities"), py::arg("distances"), py::arg("d_formation") = 4.0,
        py::arg("c1") = 0.3, py::arg("a") = 3.0, py::arg("b") = 45.0, py::arg("c") = 1.807, py::arg("law") = "signed",
        "Σ_j [ law(‖q_j − q_i‖ − d)·n̂_ij + c1·(p_j − p_i) ] over one robot's neighbours (eq. 3).");
}
