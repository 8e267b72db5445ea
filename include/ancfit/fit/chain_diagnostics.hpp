// Diagnostics of an ensemble's chains (docs/calibration.md, "Posterior
// sampling"): the integrated autocorrelation time, the effective sample size
// and split R-hat.  `series` is one parameter's chain: N iterations (rows)
// by K walkers (columns), burn-in already removed.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace ancfit {

struct AutocorrelationTime {
  double tau = 0.0;     // integrated autocorrelation time, in iterations
  int window = 0;       // the lags summed, M
  bool windowed = false;  // Sokal's condition M >= c tau(M) was met before M reached N - 1
};

// tau = 1 + 2 sum_{t=1}^{M} rho(t), with rho the autocorrelation function of
// each walker's chain (about its own mean, the biased 1/N estimator)
// averaged over the walkers (as emcee's integrated_time does: lower variance
// than the ACF of the walkers' mean chain, which an ensemble's walkers can
// make nearly constant), and M the smallest window with M >= c tau(M)
// (Sokal 1997; Goodman & Weare 2010 use c = 5).  A chain without variance
// gives tau = 1.
AutocorrelationTime integrated_autocorrelation_time(const Eigen::MatrixXd& series, double c = 5.0);

// Split R-hat (Gelman et al., Bayesian Data Analysis 3rd ed., Sec. 11.4):
// each walker's chain cut into its two halves, 2K sequences of floor(N/2)
// (an odd N drops its middle draw), sqrt(((n-1)/n W + B/n) / W).  1 for
// chains without variance; NaN when N < 4.
double split_rhat(const Eigen::MatrixXd& series);

// The q-quantile (0 <= q <= 1) of the values, linear between order
// statistics (Hyndman & Fan type 7, R's and NumPy's default).
double quantile(std::vector<double> values, double q);

}  // namespace ancfit
