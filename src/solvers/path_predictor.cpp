#include "solvers/path_predictor.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include "ancfit/fem/element.hpp"

namespace ancfit {

Eigen::VectorXd predict_on_path(const Constraints& constraints, const Eigen::VectorXd& last,
                                const Eigen::VectorXd& previous, double ratio) {
  Eigen::VectorXd predicted = last + ratio * (last - previous);
  const Eigen::Index nodes = last.size() / kCoordinatesPerNode;
  for (Eigen::Index node = 0; node < nodes; ++node) {
    const Eigen::Index o = kCoordinatesPerNode * node;
    Eigen::Matrix3d correlation = Eigen::Matrix3d::Zero();
    for (int g = 3; g < kCoordinatesPerNode; g += 3)
      correlation += last.segment<3>(o + g) * previous.segment<3>(o + g).transpose();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(correlation,
                                                Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d sign = Eigen::Matrix3d::Identity();
    sign(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0 ? -1.0 : 1.0;
    const Eigen::Matrix3d turn = svd.matrixU() * sign * svd.matrixV().transpose();
    const Eigen::AngleAxisd turn_axis(turn);
    const Eigen::Matrix3d extrapolated_turn =
        Eigen::AngleAxisd(ratio * turn_axis.angle(), turn_axis.axis()).toRotationMatrix();
    for (int g = 3; g < kCoordinatesPerNode; g += 3) {
      const Eigen::Vector3d now = last.segment<3>(o + g);
      const Eigen::Vector3d stretch_change = now - turn * previous.segment<3>(o + g);
      predicted.segment<3>(o + g) = extrapolated_turn * now + ratio * stretch_change;
    }
  }
  // Prescribed coordinates belong to the path's end state, not the fit.
  for (Eigen::Index i = 0; i < last.size(); ++i)
    if (constraints.prescribed(static_cast<int>(i))) predicted(i) = last(i);
  return predicted;
}

}  // namespace ancfit
