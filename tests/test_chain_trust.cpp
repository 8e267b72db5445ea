// The posterior's chain diagnostics and trust decision (chain_diagnostics.hpp,
// issue 23 item 3) on AR(1) chains of known autocorrelation time: x_t = phi
// x_{t-1} + sqrt(1 - phi^2) e_t from a stationary N(0, 1) start has
// rho(t) = phi^t and tau = (1 + phi) / (1 - phi).  The estimator of tau and
// split R-hat against those values over replicates, then one chain per
// reason for "too short to trust", built so that that reason alone fires,
// and a chain long enough to be trusted.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "ancfit/fit/chain_diagnostics.hpp"
#include "ancfit/general/random.hpp"

using namespace ancfit;

// Everything in a namespace of its own: unity-safe beside the other test
// files' helpers.
namespace chain_trust_test {

// K independent AR(1) walkers of N iterations with autocorrelation time
// tau (phi = (tau - 1) / (tau + 1)), stationary from the first draw, unit
// variance; walker k's values plus offset[k] when given.
Eigen::MatrixXd ar1_chains(double tau, long iterations, int walkers, std::uint64_t seed,
                           const std::vector<double>& offset = {}) {
  const double phi = (tau - 1.0) / (tau + 1.0), innovation = std::sqrt(1.0 - phi * phi);
  SplitMix64 draws(seed);
  Eigen::MatrixXd chains(iterations, walkers);
  for (int k = 0; k < walkers; ++k) {
    double x = draws.standard_normal();
    for (long i = 0; i < iterations; ++i) {
      if (i > 0) x = phi * x + innovation * draws.standard_normal();
      chains(i, k) = x + (offset.empty() ? 0.0 : offset[k]);
    }
  }
  return chains;
}

struct Spread {
  double mean = 0.0, sd = 0.0, largest = 0.0;  // over the replicates; largest |value|
};

Spread spread(const std::vector<double>& values) {
  Spread s;
  for (double v : values) s.mean += v / double(values.size()), s.largest = std::max(s.largest, std::abs(v));
  for (double v : values) s.sd += (v - s.mean) * (v - s.mean) / double(values.size() - 1);
  s.sd = std::sqrt(s.sd);
  return s;
}

// The decision on a one-parameter chain: its kept iterations `chains`
// after a burn-in of `burn_in` (the chains are stationary from the start,
// so the burn-in is only the count the rules read).
ChainTrust decide(const Eigen::MatrixXd& chains, long burn_in, bool interrupted = false) {
  return decide_trust({diagnose_chain("x", chains)}, burn_in, burn_in + chains.rows(), interrupted);
}

std::string reasons_of(const ChainTrust& trust) {
  std::string text;
  for (const std::string& r : trust.reasons) text += "[" + r + "] ";
  return text;
}

constexpr int kReplicates = 24;

TEST_CASE("autocorrelation time of AR(1) chains: tau = (1 + phi) / (1 - phi) over 24 seeds",
          "[posterior][diagnostics][trust]") {
  // N = 1000 tau, 12 walkers (the demo's).  Sokal's relative sd of the
  // estimate, sqrt(2 (2M + 1) / (N K)) at M ~ 5 tau, is 4 %.  Centring each
  // walker on its own mean lowers each rho(t) by about var(mean) = tau/N,
  // a relative bias of about -2M/N (-1 %, as large as the standard error of
  // 24 seeds): the mean error is checked against it.  Measured over 200
  // seeds: mean error -1.3 %, -1.2 %, -0.4 % (48 seeds) at tau 3, 10, 30,
  // sd 3.2-3.8 %, the largest 10.8 %: each replicate to 15 %, 4 sd.
  for (const double tau : {3.0, 10.0, 30.0}) {
    const long iterations = static_cast<long>(1000 * tau);
    const int walkers = 12;
    std::vector<double> errors;
    double sokal = 0.0, bias = 0.0;
    for (int seed = 0; seed < kReplicates; ++seed) {
      const AutocorrelationTime t = integrated_autocorrelation_time(ar1_chains(tau, iterations, walkers, seed));
      INFO("tau " << tau << " seed " << seed << ": estimate " << t.tau << " window " << t.window);
      CHECK(t.windowed);
      CHECK(t.window >= 5.0 * t.tau);
      errors.push_back(t.tau / tau - 1.0);
      sokal += std::sqrt(2.0 * (2.0 * t.window + 1.0) / (double(iterations) * walkers)) / kReplicates;
      bias -= 2.0 * t.window / double(iterations) / kReplicates;
      CHECK(std::abs(errors.back()) < 0.15);
    }
    const Spread e = spread(errors);
    const double standard_error = e.sd / std::sqrt(double(kReplicates));
    WARN("tau " << tau << ", N " << iterations << ": relative error mean " << e.mean << " (expected bias " << bias
                << ", standard error " << standard_error << ") sd " << e.sd << " largest " << e.largest
                << " (Sokal's sd " << sokal << "; per-replicate tolerance 0.15)");
    CHECK(std::abs(e.mean - bias) < 4.0 * standard_error);
    // The spread as Sokal's formula says: measured 0.83-0.93 of it over 200
    // seeds, 0.5-0.9 over sets of 24 (the error's distribution is skewed).
    CHECK(e.sd > sokal / 3.0);
    CHECK(e.sd < 1.5 * sokal);
  }
}

TEST_CASE("split R-hat of stationary AR(1) chains: R-hat - 1 ~ (tau - 1) / (2 n) over 48 seeds",
          "[posterior][diagnostics][trust]") {
  // At N = 50 tau, where the trust decision works: 12 walkers, per walker
  // (n = N/2 draws a sequence) and over rhat_groups(12) = 4 groups (n = N/2
  // x 3).  Measured: the mean excess within 10 % of the formula, its sd
  // about half the mean, so 48 seeds give the mean to ~7 %.
  const int walkers = 12;
  for (const double tau : {3.0, 10.0, 30.0}) {
    const long iterations = static_cast<long>(50 * tau);
    for (const int groups : {walkers, rhat_groups(walkers)}) {
      std::vector<double> excess;
      for (int seed = 0; seed < 2 * kReplicates; ++seed)
        excess.push_back(split_rhat(ar1_chains(tau, iterations, walkers, 1000 + seed), groups) - 1.0);
      const double n = double(iterations / 2) * walkers / groups, expected = (tau - 1.0) / (2.0 * n);
      const Spread e = spread(excess);
      WARN("tau " << tau << ", " << groups << " groups: R-hat - 1 mean " << e.mean << " sd " << e.sd
                  << ", (tau - 1)/(2n) = " << expected);
      CHECK(std::abs(e.mean - expected) < 4.0 * e.sd / std::sqrt(double(excess.size())));
    }
  }
}

TEST_CASE("trust: a long stationary chain is trusted with nothing to suggest", "[posterior][diagnostics][trust]") {
  // tau 10, N = 200 tau after a burn-in of 50 tau, 12 walkers: kept is 4
  // times 50 tau, R-hat - 1 ~ 0.0015 (measured at most 0.0042 over the seeds).
  for (int seed = 0; seed < kReplicates; ++seed) {
    const ChainTrust trust = decide(ar1_chains(10.0, 2000, 12, seed), 500);
    INFO("seed " << seed << ": " << reasons_of(trust));
    CHECK(trust.trusted);
    CHECK(trust.reasons.empty());
    CHECK(trust.suggested_steps == 0);
  }
}

TEST_CASE("trust: kept < 50 tau alone and a suggestion of at least 50 tau after the same burn-in share",
          "[posterior][diagnostics][trust]") {
  // tau 20, N = 30 tau after a burn-in of 10 tau.  On so short a chain the
  // estimate is low (centring: measured 0.69-0.79 of tau with 192 walkers,
  // whose R-hat stays below 1.0014), but 50 of it is still above N.  The
  // suggestion, 1.5 x 50 tau-hat / (kept share) in hundreds, then covers 50
  // true tau (measured 1.05-1.2 of it).
  const double tau = 20.0;
  const long kept = 600, burn_in = 200;
  for (int seed = 0; seed < kReplicates; ++seed) {
    const Eigen::MatrixXd chains = ar1_chains(tau, kept, 192, seed);
    const ChainTrust trust = decide(chains, burn_in);
    INFO("seed " << seed << ": " << reasons_of(trust));
    CHECK_FALSE(trust.trusted);
    REQUIRE(trust.reasons.size() == 1);
    CHECK_THAT(trust.reasons[0], Catch::StartsWith("x: 600 iterations after burn-in < 50 tau = "));
    const double share = double(kept) / double(kept + burn_in);
    CHECK(double(trust.suggested_steps) * share >= 50.0 * tau);
    CHECK(trust.suggested_steps % 100 == 0);
    CHECK(trust.suggested_burn_in == static_cast<long>(std::ceil(trust.suggested_steps * (1.0 - share))));
    CHECK(trust.longest_tau == diagnose_chain("x", chains).tau);
  }
}

TEST_CASE("trust: a chain shorter than tau still closes its window and is caught by kept < 50 tau",
          "[posterior][diagnostics][trust]") {
  // The biased ACF of a centred walker sums to -1/2 over all its lags, so
  // tau(N - 1) = 0 and the window closes on any chain with variance; the
  // short chain shows as an underestimated tau (measured 0.047-0.051 of it
  // at N = tau/2, 0.17-0.18 at 2 tau), still more than N/50.  1600 walkers
  // keep R-hat below 1.01 (measured at most 1.0021) so that the rule on N
  // is the one that fires.
  const double tau = 50.0;
  for (const long kept : {25L, 100L}) {
    for (int seed = 0; seed < kReplicates; ++seed) {
      const Eigen::MatrixXd chains = ar1_chains(tau, kept, 1600, seed);
      const AutocorrelationTime t = integrated_autocorrelation_time(chains);
      const ChainTrust trust = decide(chains, 1000);
      INFO("N " << kept << " seed " << seed << ": tau " << t.tau << " " << reasons_of(trust));
      CHECK(t.windowed);
      CHECK(t.tau < 0.5 * tau);
      CHECK_FALSE(trust.trusted);
      REQUIRE(trust.reasons.size() == 1);
      CHECK_THAT(trust.reasons[0], Catch::Contains("iterations after burn-in < 50 tau"));
    }
  }
}

TEST_CASE("trust: an unclosed window is a reason of its own and asks for at least twice the chain",
          "[posterior][diagnostics][trust]") {
  // No chain with variance leaves the window open (above), so the diagnostics
  // are given: tau 12.5 as far as the window went over 300 kept iterations.
  ParameterChainDiagnostics open{"x", 12.5, false, 1.001};
  const ChainTrust trust = decide_trust({open}, 100, 400, false);
  CHECK_FALSE(trust.trusted);
  REQUIRE(trust.reasons.size() == 1);
  CHECK(trust.reasons[0] == "x: the autocorrelation window did not close (tau > 12.5 of 300 iterations)");
  // 1.5 x 50 x 12.5 / 0.75 = 1250 -> 1300, then at least 2 x 400.
  CHECK(trust.suggested_steps == 1300);
  open.tau = 2.0;  // 200 -> at least 2 x 400 = 800
  CHECK(decide_trust({open}, 100, 400, false).suggested_steps == 800);
}

TEST_CASE("trust: split R-hat > 1.01 alone when one walker group is shifted by a standard deviation",
          "[posterior][diagnostics][trust]") {
  // tau 10, N = 100 tau, 12 walkers in 4 groups (walker k in group k mod 4);
  // group 0 shifted by 1 sd: R-hat measured 1.08-1.13 over 24 seeds (1.015
  // at the least for half a sd).  A second parameter, unshifted, has no
  // reason.  The shift does not change tau (each walker is centred on its own).
  std::vector<double> offset(12, 0.0);
  for (int k = 0; k < 12; k += 4) offset[k] = 1.0;
  for (int seed = 0; seed < kReplicates; ++seed) {
    const ParameterChainDiagnostics shifted = diagnose_chain("shifted", ar1_chains(10.0, 1000, 12, seed, offset));
    const ParameterChainDiagnostics mixed = diagnose_chain("mixed", ar1_chains(10.0, 1000, 12, 100 + seed));
    const ChainTrust trust = decide_trust({mixed, shifted}, 100, 1100, false);
    INFO("seed " << seed << ": R-hat " << shifted.rhat << " " << reasons_of(trust));
    CHECK(shifted.rhat > 1.02);
    CHECK_FALSE(trust.trusted);
    REQUIRE(trust.reasons.size() == 1);
    CHECK_THAT(trust.reasons[0], Catch::StartsWith("shifted: split R-hat ") && Catch::EndsWith(" > 1.01"));
    CHECK(trust.suggested_steps >= 1100 + 100);  // not trusted: at least 100 more
  }
}

TEST_CASE("trust: a burn-in shorter than 3 tau alone", "[posterior][diagnostics][trust]") {
  // tau 10, N = 200 tau kept after a burn-in of 1 tau: the chains are
  // stationary, but the rule cannot know it.  tau-hat measured 0.84-1.1 tau.
  for (int seed = 0; seed < kReplicates; ++seed) {
    const ChainTrust trust = decide(ar1_chains(10.0, 2000, 12, seed), 10);
    INFO("seed " << seed << ": " << reasons_of(trust));
    CHECK_FALSE(trust.trusted);
    REQUIRE(trust.reasons.size() == 1);
    CHECK_THAT(trust.reasons[0], Catch::StartsWith("x: burn-in 10 < 3 tau = "));
    CHECK(trust.suggested_steps >= 2010 + 100);
  }
}

TEST_CASE("trust: an interrupted chain alone with no suggestion", "[posterior][diagnostics][trust]") {
  // The trusted chain above, flagged interrupted: the one reason, and no
  // suggestion (--resume finishes the run asked for).
  for (int seed = 0; seed < kReplicates; ++seed) {
    const ChainTrust trust = decide(ar1_chains(10.0, 2000, 12, seed), 500, true);
    INFO("seed " << seed << ": " << reasons_of(trust));
    CHECK_FALSE(trust.trusted);
    REQUIRE(trust.reasons.size() == 1);
    CHECK(trust.reasons[0] == "interrupted after 2500 iterations");
    CHECK(trust.suggested_steps == 0);
  }
  // Fewer than 4 kept: that reason, and the interruption after it.
  const ChainTrust few = decide_trust({ParameterChainDiagnostics{"x", 0.0, false, 0.0}}, 7, 10, true);
  CHECK(few.reasons == std::vector<std::string>{"only 3 iterations after burn-in", "interrupted after 10 iterations"});
  CHECK(few.suggested_steps == 0);
}

}  // namespace chain_trust_test
