// The continuation's secant predictor (path_predictor.hpp): nodal gradient
// frames that turn rigidly along the path are extrapolated by rotation, so
// their lengths are kept; stretch and positions are extrapolated linearly.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include "solvers/path_predictor.hpp"
#include "support.hpp"

using namespace ancfit;
using namespace ancfit::test;

namespace {

// Each node's frame turned about its own axis by an angle of its own, the
// positions shifted: `amount` = 1 is the last state, 2 the one after it.
Eigen::VectorXd turned_state(const Eigen::VectorXd& reference, double amount) {
  Eigen::VectorXd state = reference;
  const Eigen::Index nodes = reference.size() / 12;
  for (Eigen::Index node = 0; node < nodes; ++node) {
    const double angle = amount * (0.05 + 0.2 * static_cast<double>(node));
    const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.2 * node, 1.0).normalized();
    const Eigen::Matrix3d turn = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    state.segment<3>(12 * node) += amount * Eigen::Vector3d(0.01 * node, -0.02, 0.003);
    for (int g = 3; g < 12; g += 3) state.segment<3>(12 * node + g) = turn * reference.segment<3>(12 * node + g);
  }
  return state;
}

}  // namespace

TEST_CASE("path predictor extrapolates turning gradient frames by rotation", "[steady]") {
  Case c = bare_pipe(4);
  c.boundary = {EndCondition::Clamped, EndCondition::Free};
  const Model model(c);
  const Eigen::VectorXd previous = model.mesh().reference_coordinates();
  const Eigen::VectorXd last = turned_state(previous, 1.0);
  for (double ratio : {0.5, 1.0, 2.5}) {
    const Eigen::VectorXd predicted = predict_on_path(model.constraints(), last, previous, ratio);
    const Eigen::VectorXd expected = turned_state(previous, 1.0 + ratio);
    double worst = 0.0, linear_stretch = 0.0;
    for (int node = 1; node <= c.mesh.elements; ++node) {  // node 0 is prescribed
      worst =
          std::max(worst, (predicted.segment<12>(12 * node) - expected.segment<12>(12 * node)).cwiseAbs().maxCoeff());
      const Eigen::Vector3d linear = last.segment<3>(12 * node + 6) +
                                     ratio * (last.segment<3>(12 * node + 6) - previous.segment<3>(12 * node + 6));
      linear_stretch = std::max(linear_stretch, linear.norm() - 1.0);
    }
    INFO("ratio " << ratio << ": worst coordinate error " << worst << "; a linear predictor would stretch r_y by "
                  << linear_stretch);
    CHECK(worst < 1e-13);          // measured 1.1e-15 of unit gradients (was 1e-12)
    CHECK(linear_stretch > 1e-2);  // the case is one where the difference matters
    // Prescribed coordinates (the clamped top) come from the last state.
    CHECK((predicted.segment<12>(0) - last.segment<12>(0)).norm() == 0.0);
  }
}

TEST_CASE("path predictor extrapolates the stretch of a frame that does not turn", "[steady]") {
  Case c = bare_pipe(2);
  c.boundary = {EndCondition::Free, EndCondition::Free};
  const Model model(c);
  const Eigen::VectorXd previous = model.mesh().reference_coordinates();
  Eigen::VectorXd last = previous;
  for (int node = 0; node <= 2; ++node) {
    last.segment<3>(12 * node + 3) *= 1.001;   // axial stretch
    last.segment<3>(12 * node + 6) *= 0.9997;  // section contraction
    last.segment<3>(12 * node + 9) *= 0.9997;
  }
  const Eigen::VectorXd predicted = predict_on_path(model.constraints(), last, previous, 2.0);
  const Eigen::VectorXd linear = last + 2.0 * (last - previous);
  CHECK((predicted - linear).cwiseAbs().maxCoeff() < 1e-14);
}

TEST_CASE("turning Newton update applies a rigid rotation step exactly", "[steady]") {
  // The linearized rigid rotation by theta about y through the top of a
  // free pipe: added linearly it stretches every chord and frame by
  // sqrt(1 + theta^2); the turning update must land on the exactly rotated
  // pipe.  (A node with a prescribed gradient, as at a pinned end, takes
  // the linear update.)
  Case c = bare_pipe(6);
  c.boundary = {EndCondition::Free, EndCondition::Free};
  const Model model(c);
  const Eigen::VectorXd e0 = model.mesh().reference_coordinates();
  const double theta = 0.3;
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitY();
  Eigen::VectorXd step = Eigen::VectorXd::Zero(e0.size());
  for (Eigen::Index node = 0; node < e0.size() / 12; ++node)
    for (int g = 0; g < 12; g += 3) {
      const Eigen::Vector3d v =
          e0.segment<3>(12 * node + g) - (g == 0 ? Eigen::Vector3d(e0.segment<3>(0)) : Eigen::Vector3d::Zero());
      step.segment<3>(12 * node + g) = theta * axis.cross(v);
    }
  for (int i = 0; i < e0.size(); ++i)
    if (model.constraints().prescribed(i)) step(i) = 0.0;
  Eigen::VectorXd turned = e0;
  const double scale = apply_turning_step(model.constraints(), turned, step, 10.0);
  CHECK(scale == 1.0);
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(theta, axis).toRotationMatrix();
  double error = 0.0, linear_stretch = 0.0;
  for (Eigen::Index node = 0; node < e0.size() / 12; ++node)
    for (int g = 0; g < 12; g += 3) {
      const Eigen::Vector3d origin = g == 0 ? Eigen::Vector3d(e0.segment<3>(0)) : Eigen::Vector3d::Zero();
      const Eigen::Vector3d exact = origin + rotation * (e0.segment<3>(12 * node + g) - origin);
      error = std::max(error, (turned.segment<3>(12 * node + g) - exact).norm());
      if (g == 3) linear_stretch = std::max(linear_stretch, (e0 + step).segment<3>(12 * node + g).norm() - 1.0);
    }
  INFO("turning update error " << error << ", linear update stretches by " << linear_stretch);
  CHECK(linear_stretch == Approx(std::sqrt(1.0 + theta * theta) - 1.0).epsilon(1e-12));
  CHECK(error < 1e-14 * c.pipe.length);

  // Limited to 0.1 rad: the step is shortened to a third and still exact.
  Eigen::VectorXd limited = e0;
  CHECK(apply_turning_step(model.constraints(), limited, step, 0.1) == Approx(1.0 / 3.0).epsilon(1e-14));
  const Eigen::Matrix3d third = Eigen::AngleAxisd(0.1, axis).toRotationMatrix();
  const Eigen::Vector3d tip = e0.segment<3>(12 * 6) - e0.segment<3>(0);
  CHECK((limited.segment<3>(12 * 6) - e0.segment<3>(0) - third * tip).norm() < 1e-14 * c.pipe.length);
}
