#include "solvers/path_predictor.hpp"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <vector>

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
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(correlation, Eigen::ComputeFullU | Eigen::ComputeFullV);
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

namespace ancfit {

double apply_turning_step(const Constraints& constraints, Eigen::VectorXd& e, const Eigen::VectorXd& full_step_in,
                          double max_angle) {
  const Eigen::Index nodes = e.size() / kCoordinatesPerNode;
  std::vector<Eigen::Vector3d> rotation(static_cast<std::size_t>(nodes), Eigen::Vector3d::Zero());
  std::vector<Eigen::Matrix3d> stretch(static_cast<std::size_t>(nodes), Eigen::Matrix3d::Zero());
  std::vector<char> turns(static_cast<std::size_t>(nodes), 0);
  double largest = 0.0;
  for (Eigen::Index node = 0; node < nodes; ++node) {
    const Eigen::Index o = kCoordinatesPerNode * node;
    bool all_free = true;
    for (int g = 3; g < kCoordinatesPerNode; ++g)
      all_free = all_free && !constraints.prescribed(static_cast<int>(o + g));
    Eigen::Matrix3d frame, change;
    for (int g = 0; g < 3; ++g) {
      frame.col(g) = e.segment<3>(o + 3 + 3 * g);
      change.col(g) = full_step_in.segment<3>(o + 3 + 3 * g);
    }
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(frame);
    if (!all_free || !lu.isInvertible()) continue;
    // The step's velocity gradient A = dF F^-1: its skew part turns the
    // frame (applied exactly), its symmetric part stretches it (linearly).
    const Eigen::Matrix3d a = change * lu.inverse();
    rotation[node] = Eigen::Vector3d(a(2, 1) - a(1, 2), a(0, 2) - a(2, 0), a(1, 0) - a(0, 1)) * 0.5;
    stretch[node] = 0.5 * (a + a.transpose());
    turns[node] = 1;
    largest = std::max(largest, rotation[node].norm());
  }
  const double scale = largest > max_angle ? max_angle / largest : 1.0;
  const Eigen::VectorXd full_step = scale * full_step_in;
  const Eigen::VectorXd before = e;
  for (Eigen::Index node = 0; node < nodes; ++node) {
    const Eigen::Index o = kCoordinatesPerNode * node;
    e.segment<3>(o) += full_step.segment<3>(o);
    if (!turns[node]) {
      for (int g = 3; g < kCoordinatesPerNode; ++g) e(o + g) += full_step(o + g);
      continue;
    }
    rotation[node] *= scale;
    Eigen::Matrix3d frame;
    for (int g = 0; g < 3; ++g) frame.col(g) = e.segment<3>(o + 3 + 3 * g);
    const double angle = rotation[node].norm();
    const Eigen::Matrix3d turn =
        angle > 0.0 ? Eigen::AngleAxisd(angle, rotation[node] / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d updated = turn * (frame + scale * stretch[node] * frame);
    for (int g = 0; g < 3; ++g) e.segment<3>(o + 3 + 3 * g) = updated.col(g);
  }
  // Chords: the second-order part of turning each element's chord by the
  // mean rotation of its nodes, summed from the top node.
  std::vector<Eigen::Vector3d> correction(static_cast<std::size_t>(nodes), Eigen::Vector3d::Zero());
  for (Eigen::Index node = 0; node + 1 < nodes; ++node) {
    const Eigen::Vector3d mean = 0.5 * (rotation[node] + rotation[node + 1]);
    const Eigen::Vector3d chord =
        before.segment<3>(kCoordinatesPerNode * (node + 1)) - before.segment<3>(kCoordinatesPerNode * node);
    const double angle = mean.norm();
    Eigen::Vector3d second_order = Eigen::Vector3d::Zero();
    if (angle > 0.0) second_order = Eigen::AngleAxisd(angle, mean / angle) * chord - chord - mean.cross(chord);
    correction[node + 1] = correction[node] + second_order;
  }
  const Eigen::Index last = kCoordinatesPerNode * (nodes - 1);
  for (int j = 0; j < 3; ++j) {
    const bool top = constraints.prescribed(j), bottom = constraints.prescribed(static_cast<int>(last + j));
    for (Eigen::Index node = 0; node < nodes; ++node) {
      double c = correction[node](j);
      if (bottom && top)
        c -= correction[nodes - 1](j) * double(node) / double(nodes - 1);
      else if (bottom)
        c -= correction[nodes - 1](j);
      if (!constraints.prescribed(static_cast<int>(kCoordinatesPerNode * node + j)))
        e(kCoordinatesPerNode * node + j) += c;
    }
  }
  return scale;
}

}  // namespace ancfit
