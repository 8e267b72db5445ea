// Diagnostics of an ensemble's chains (docs/calibration.md, "Posterior
// sampling"): the integrated autocorrelation time, the effective sample size
// and split R-hat, and the decision whether a chain is long enough to trust.
// `series` is one parameter's chain: N iterations (rows) by K walkers
// (columns), burn-in already removed.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ancfit {

struct AutocorrelationTime {
  double tau = 0.0;       // integrated autocorrelation time, in iterations
  int window = 0;         // the lags summed, M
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

// Split R-hat (Gelman et al., Bayesian Data Analysis 3rd ed., Sec. 11.4)
// over `groups` groups of walkers (walker k in group k mod groups; groups
// divides K): each group's draws of the first and of the last floor(N/2)
// iterations (an odd N drops its middle one) are a sequence, 2 G sequences
// of n = floor(N/2) K/G draws, and R-hat = sqrt(((n-1)/n W + B/n) / W).
// groups = K is the classic per-walker split R-hat.  For stationary chains
// with integrated autocorrelation time tau, B/n ~ tau W / n, so R-hat - 1
// ~ (tau - 1) / (2 n): per walker that is (tau - 1)/N whatever K is, which
// asks a well-mixed ensemble for N >= 100 tau before R-hat <= 1.01; over G
// groups it falls with the ensemble's size (docs/calibration.md).  1 for
// chains without variance; NaN when N < 4.  std::invalid_argument when
// groups does not divide K.
double split_rhat(const Eigen::MatrixXd& series, int groups);

// The walker groups ancfit's diagnostics use: the largest divisor of K in
// [1, 4] (4 groups of 3 for the demo's 12 walkers).
int rhat_groups(int walkers);

// One parameter's chain as the trust decision reads it.
struct ParameterChainDiagnostics {
  std::string label;
  double tau = 1.0;           // integrated_autocorrelation_time(series).tau
  bool tau_windowed = false;  // and its .windowed
  double rhat = 1.0;          // split_rhat(series, rhat_groups(K))
};

// The diagnostics above of one parameter's series, as `ancfit posterior`
// reports them.
ParameterChainDiagnostics diagnose_chain(std::string label, const Eigen::MatrixXd& series);

struct ChainTrust {
  bool trusted = false;
  std::vector<std::string> reasons;  // why not, one sentence each; empty when trusted
  // When not trusted, not interrupted and kept >= 4: a chain length that
  // would be (a multiple of 100), its burn-in of the same share, and the
  // largest tau they were computed from; 0 otherwise.
  long suggested_steps = 0, suggested_burn_in = 0;
  double longest_tau = 0.0;
};

// The trust decision of `ancfit posterior` on a chain of `completed`
// iterations of which the first `burn_in` are left out (kept = completed -
// burn_in), the diagnostics computed on the kept ones.  The reasons, in
// this order: kept < 4 (then no other but the interruption); per parameter
// the window did not close, or else kept < 50 tau (emcee's rule), split
// R-hat > 1.01 or NaN (Vehtari et al. 2021), burn-in < 3 tau; interrupted.
// Trusted iff there is none.  The suggestion: 1.5 x 50 tau_max / (kept /
// completed) iterations (half again for tau's growth; tau is biased low on
// a short chain), at least twice `completed` if a window is open and at
// least completed + 100, rounded up to hundreds.  Since the biased ACF of a
// centred walker sums to -1/2 over all its lags, tau(N - 1) = 0 and the
// window always closes on a chain with variance: a chain short against tau
// shows as kept < 50 tau, its tau underestimated.
ChainTrust decide_trust(const std::vector<ParameterChainDiagnostics>& parameters, long burn_in, long completed,
                        bool interrupted);

// The q-quantile (0 <= q <= 1) of the values, linear between order
// statistics (Hyndman & Fan type 7, R's and NumPy's default).
double quantile(std::vector<double> values, double q);

}  // namespace ancfit
