// The discretization error of a fit's forward model, per case and in units
// of the data's sigma: the model at the markers on the case's mesh against
// a coarser mesh, Richardson-scaled (solvers/mesh_error.hpp).  The sigma is
// the data's; without one in the data the caller converts max_m to the
// estimated residual standard deviation (fit_solve.cpp).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/problem/forward_model.hpp"

namespace ancfit {

// A fit warns when a case's estimated mesh error passes this many sigma at a
// marker; mesh.elements = "auto" in a fit aims below kDefaultFitMeshTolerance.
inline constexpr double kFitMeshWarning = 0.2;
inline constexpr double kDefaultFitMeshTolerance = 0.1;

struct CaseMeshError {
  int elements = 0, coarse_elements = 0;
  double max_sigma = 0.0;  // largest estimated |error| / sigma over the markers, x and y
  double max_m = 0.0;      // the largest estimated |error| in m
  std::string note;        // set when no estimate could be made (the coarse solve failed)
  bool estimated() const { return note.empty(); }
};

// `c` is the case at the parameter values (mesh.elements resolved), `table`
// its force table already read (ForwardModel::force_table()).
CaseMeshError case_mesh_error(const Case& c, const std::shared_ptr<const ForceTable>& table,
                              const std::vector<MarkerLocation>& markers, const Eigen::VectorXd& sigma_x,
                              const Eigen::VectorXd& sigma_y);

// mesh.elements = "auto" in a fit: the smallest mesh of the auto sequence
// whose estimated error at the markers is under `tolerance` sigma at `c`
// (the starting values); a trial mesh whose solve fails is passed over.
// Throws SolverError past 4096 elements.
int choose_fit_mesh(const Case& c, const std::shared_ptr<const ForceTable>& table,
                    const std::vector<MarkerLocation>& markers, const Eigen::VectorXd& sigma_x,
                    const Eigen::VectorXd& sigma_y, double tolerance);

}  // namespace ancfit
