// Secant predictor of the steady solver's continuation (steady_solver.hpp).
#pragma once

#include <Eigen/Core>

#include "ancfit/model/boundary.hpp"

namespace ancfit {

// The start of the next continuation step from the last two solutions on
// the path: `ratio` = (next - last) / (last - previous) in path length.
// Positions are extrapolated linearly; each node's gradient frame
// (r_x, r_y, r_z) is turned on by `ratio` times the rotation that carries the
// previous frame onto the last one (Kabsch fit), plus `ratio` times the
// change of its stretch.  So a frame that turns rigidly is extrapolated
// exactly, with its lengths kept: a linear extrapolation of turning
// gradients would stretch them by angle^2 / 2 (0.3 rad of damping twist on
// the 1423 m pipe: 4 % section strain to start Newton from; measured 1387
// Newton iterations with the linear predictor, 669 with this one, at 240
// elements).  Prescribed coordinates are taken from `last`.
Eigen::VectorXd predict_on_path(const Constraints& constraints, const Eigen::VectorXd& last,
                                const Eigen::VectorXd& previous, double ratio);

}  // namespace ancfit

namespace ancfit {

// e += full_step (all coordinates; zero on the prescribed ones), with each
// node's gradient frame turned by the skew part of the step's
// dF F^-1 exactly instead of linearly (a linear update by an angle theta
// stretches the frame by theta^2 / 2), and stretched by its symmetric part.
// Nodes with a prescribed gradient take the linear update.
double apply_turning_step(const Constraints& constraints, Eigen::VectorXd& e, const Eigen::VectorXd& full_step,
                          double max_angle);

}  // namespace ancfit
