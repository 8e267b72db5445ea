// The ensemble sampler and its diagnostics (ensemble_sampler.hpp,
// chain_diagnostics.hpp; issue 11 part 1) against targets with known
// answers: a linear-Gaussian regression (closed-form posterior), a twisted
// Gaussian banana (known moments), an AR(1) process (known autocorrelation
// time); and the reproducibility the resume and the threads rely on.
// Every Monte-Carlo check uses the error the chain itself reports: the
// estimate of E[g] is within 4 standard errors sd(g) / sqrt(ESS_g), ESS_g
// from the integrated autocorrelation time of g's own chain.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>

#include "ancfit/general/random.hpp"
#include "ancfit/fit/chain_diagnostics.hpp"
#include "ancfit/fit/ensemble_sampler.hpp"

using namespace ancfit;

namespace {

// All states of a run (after burn-in), by iteration.
struct Chain {
  std::vector<Eigen::MatrixXd> positions;
  double acceptance = 0.0;
};

// A start: a small ball around `centre`.
EnsembleState ball(const LogDensity& f, const Eigen::VectorXd& centre, double radius, int walkers, std::uint64_t seed) {
  EnsembleState s;
  s.positions.resize(walkers, centre.size());
  for (int k = 0; k < walkers; ++k) {
    SplitMix64 stream = walker_stream(seed, -1, k);
    for (Eigen::Index j = 0; j < centre.size(); ++j) s.positions(k, j) = centre(j) + radius * stream.standard_normal();
  }
  s.log_density = evaluate_log_density(f, s.positions, 1);
  return s;
}

Chain sample(const LogDensity& f, const Eigen::VectorXd& centre, double radius, int walkers, long steps, long burn_in,
             std::uint64_t seed = 7) {
  EnsembleOptions o;
  o.steps = steps;
  o.seed = seed;
  Chain chain;
  long accepted = 0, moves = 0;
  advance_ensemble(f, ball(f, centre, radius, walkers, seed), o, [&](const EnsembleState& s) {
    if (s.iteration < burn_in) return;
    chain.positions.push_back(s.positions);
    for (char a : s.accepted) accepted += a, ++moves;
  });
  chain.acceptance = double(accepted) / double(moves);
  return chain;
}

// g of each sample: iterations x walkers.
Eigen::MatrixXd series(const Chain& chain, const std::function<double(const Eigen::VectorXd&)>& g) {
  const Eigen::Index walkers = chain.positions.front().rows();
  Eigen::MatrixXd out(chain.positions.size(), walkers);
  for (std::size_t i = 0; i < chain.positions.size(); ++i)
    for (Eigen::Index k = 0; k < walkers; ++k) out(i, k) = g(chain.positions[i].row(k).transpose());
  return out;
}

struct Estimate {
  double mean, standard_error, tau;
};
Estimate estimate(const Eigen::MatrixXd& g) {
  const double mean = g.mean();
  const double sd = std::sqrt((g.array() - mean).square().sum() / double(g.size() - 1));
  const double tau = integrated_autocorrelation_time(g).tau;
  return {mean, sd / std::sqrt(double(g.size()) / tau), tau};
}

}  // namespace

TEST_CASE("ensemble sampler: a linear-Gaussian regression's posterior mean and covariance within Monte-Carlo error",
          "[posterior][sampler]") {
  // y = A theta + noise, flat prior: theta | y ~ N((A^T A)^-1 A^T y, s^2 (A^T A)^-1).
  // Columns nearly collinear (correlation of theta ~ -0.97, like the demo's
  // fy_scale, xi, NR), so the affine invariance is what is tested.
  const int n = 40;
  Eigen::MatrixXd A(n, 3);
  Eigen::VectorXd y(n);
  ancfit::SplitMix64 random(3);
  for (int i = 0; i < n; ++i) {
    const double t = double(i) / (n - 1);
    A.row(i) << 1.0, t, t + 0.05 * std::sin(7.0 * t);
    y(i) = 0.5 + 2.0 * t - 1.0 * A(i, 2) + 0.1 * random.standard_normal();
  }
  const double s2 = 0.01;
  const Eigen::MatrixXd information = A.transpose() * A / s2;
  const Eigen::MatrixXd covariance = information.inverse();
  const Eigen::VectorXd mean = information.ldlt().solve(A.transpose() * y / s2);
  const LogDensity f = [&](int, const Eigen::VectorXd& theta) { return -0.5 * (A * theta - y).squaredNorm() / s2; };

  const Chain chain = sample(f, mean, 0.01, 16, 6000, 1000);
  // Measured: acceptance 0.65, tau of the parameters 42-43 iterations
  // (affine invariance: the same as for an uncorrelated Gaussian).
  CHECK(chain.acceptance > 0.3);
  CHECK(chain.acceptance < 0.8);
  for (int j = 0; j < 3; ++j) {
    const Estimate m = estimate(series(chain, [j](const Eigen::VectorXd& x) { return x(j); }));
    INFO("parameter " << j << ": mean " << m.mean << " truth " << mean(j) << " se " << m.standard_error << " tau "
                      << m.tau);
    CHECK(std::abs(m.mean - mean(j)) < 4.0 * m.standard_error);
    CHECK(m.tau < 100.0);
    for (int l = j; l < 3; ++l) {
      const Estimate c =
          estimate(series(chain, [&, j, l](const Eigen::VectorXd& x) { return (x(j) - mean(j)) * (x(l) - mean(l)); }));
      INFO("covariance " << j << "," << l << ": " << c.mean << " truth " << covariance(j, l) << " se "
                         << c.standard_error);
      CHECK(std::abs(c.mean - covariance(j, l)) < 4.0 * c.standard_error);
    }
  }
}

TEST_CASE("ensemble sampler: a twisted-Gaussian banana's moments within Monte-Carlo error", "[posterior][sampler]") {
  // Haario et al. (1999)'s twisted Gaussian: x1 ~ N(0, s1^2), x2 = u - b (x1^2 - s1^2),
  // u ~ N(0, 1); with s1 = 3, b = 0.1 (a banana 1 wide, bent by 3.6 at 2 s1):
  // E x1 = E x2 = 0, var x1 = 9, var x2 = 1 + 2 b^2 s1^4 = 2.62,
  // E[x1^2 x2] = -b (3 s1^4 - s1^4) = -16.2 (the bend).  (The classic s1 = 10,
  // b = 0.03 has tau ~ 190 iterations: 40000 steps of 32 walkers give its
  // moments to 2 %, too long for the suite.)
  const double b = 0.1, s1 = 3.0;
  const LogDensity f = [b, s1](int, const Eigen::VectorXd& x) {
    const double u = x(1) + b * (x(0) * x(0) - s1 * s1);
    return -x(0) * x(0) / (2.0 * s1 * s1) - 0.5 * u * u;
  };
  const Chain chain = sample(f, Eigen::Vector2d(0.0, 0.0), 0.1, 32, 10000, 1000);
  const struct {
    const char* what;
    std::function<double(const Eigen::VectorXd&)> g;
    double truth;
  } moments[] = {{"E x1", [](const Eigen::VectorXd& x) { return x(0); }, 0.0},
                 {"E x2", [](const Eigen::VectorXd& x) { return x(1); }, 0.0},
                 {"E x1^2", [](const Eigen::VectorXd& x) { return x(0) * x(0); }, 9.0},
                 {"E x2^2", [](const Eigen::VectorXd& x) { return x(1) * x(1); }, 2.62},
                 {"E x1^2 x2", [](const Eigen::VectorXd& x) { return x(0) * x(0) * x(1); }, -16.2}};
  for (const auto& m : moments) {
    const Estimate e = estimate(series(chain, m.g));
    // Measured: tau 30-55 iterations (x1's the longest), the estimates within 2 standard errors.
    INFO(m.what << ": " << e.mean << " truth " << m.truth << " se " << e.standard_error << " tau " << e.tau);
    CHECK(std::abs(e.mean - m.truth) < 4.0 * e.standard_error);
  }
}

TEST_CASE("autocorrelation time: an AR(1) process has tau = (1 + phi) / (1 - phi)", "[posterior][diagnostics]") {
  for (const double phi : {0.5, 0.9}) {
    const double truth = (1.0 + phi) / (1.0 - phi);
    const int n = 20000, walkers = 32;
    Eigen::MatrixXd chains(n, walkers);
    ancfit::SplitMix64 random(11);
    for (int k = 0; k < walkers; ++k) {
      double x = random.standard_normal() / std::sqrt(1.0 - phi * phi);  // stationary start
      for (int i = 0; i < n; ++i) chains(i, k) = x = phi * x + random.standard_normal();
    }
    const AutocorrelationTime t = integrated_autocorrelation_time(chains);
    // Sokal's variance of the estimate: 2 (2M + 1) / (N K) tau^2; for phi =
    // 0.9 (M ~ 95) a relative sd of 2.4 %.  Measured: 0.5 -> 3.005 (truth 3),
    // 0.9 -> 20.05 (truth 19, 2.2 sd).
    const double relative_sd = std::sqrt(2.0 * (2.0 * t.window + 1.0) / (double(n) * walkers));
    INFO("phi " << phi << ": tau " << t.tau << " truth " << truth << " window " << t.window);
    CHECK(t.windowed);
    CHECK(std::abs(t.tau / truth - 1.0) < 4.0 * relative_sd);
    CHECK(t.window >= 5.0 * t.tau);
  }
}

TEST_CASE("split R-hat: 1 for well-mixed chains, large when the walkers disagree", "[posterior][diagnostics]") {
  const int n = 2000, walkers = 16;
  Eigen::MatrixXd mixed(n, walkers), stuck(n, walkers), drifting(n, walkers);
  ancfit::SplitMix64 random(5);
  for (int k = 0; k < walkers; ++k)
    for (int i = 0; i < n; ++i) {
      const double e = random.standard_normal();
      mixed(i, k) = e;
      stuck(i, k) = e + (k % 2 ? 1.0 : -1.0);    // two groups of walkers one sd apart
      drifting(i, k) = e + 2.0 * double(i) / n;  // not stationary: the split catches it
    }
  // Per walker and over 4 groups.  Expected about 1 + 1/(2n) for iid draws;
  // measured 1.0003.
  for (int groups : {walkers, rhat_groups(walkers)}) {
    INFO(groups << " groups");
    CHECK(std::abs(split_rhat(mixed, groups) - 1.0) < 0.005);
    CHECK(split_rhat(stuck, groups) > 1.2);
    CHECK(split_rhat(drifting, groups) > 1.1);
    CHECK(std::isnan(split_rhat(Eigen::MatrixXd::Zero(3, 4), 4)));
    CHECK(split_rhat(Eigen::MatrixXd::Ones(10, 4), 2) == 1.0);
  }
  CHECK(rhat_groups(16) == 4);
  CHECK(rhat_groups(12) == 4);
  CHECK(rhat_groups(6) == 3);
  CHECK(rhat_groups(14) == 2);
  CHECK_THROWS_AS(split_rhat(mixed, 3), std::invalid_argument);
  CHECK(integrated_autocorrelation_time(Eigen::MatrixXd::Ones(10, 4)).tau == 1.0);
}

TEST_CASE("split R-hat of autocorrelated chains: 1 + (tau - 1) / (2 n), n the draws of a sequence",
          "[posterior][diagnostics]") {
  // Independent AR(1) walkers with tau = (1 + phi)/(1 - phi) = 49 (the demo
  // posterior's), N = 5400 iterations, K = 12: per walker n = 2700 draws a
  // sequence, R-hat - 1 ~ 48/5400 = 0.0089 (the demo's 1.009-1.012 at 6000
  // iterations: above the 1.01 threshold with ESS 1300); over 4 groups
  // n = 8100, 0.0030.  The mean over 20 replications against the formula.
  const double phi = 0.96, tau = (1.0 + phi) / (1.0 - phi);
  const int iterations = 5400, walkers = 12, replications = 20;
  ancfit::SplitMix64 random(11);
  double per_walker = 0.0, grouped = 0.0;
  Eigen::MatrixXd series(iterations, walkers);
  for (int r = 0; r < replications; ++r) {
    for (int k = 0; k < walkers; ++k) {
      double x = random.standard_normal() / std::sqrt(1.0 - phi * phi);  // stationary from the start
      for (int i = 0; i < iterations; ++i) series(i, k) = x = phi * x + random.standard_normal();
    }
    per_walker += (split_rhat(series, walkers) - 1.0) / replications;
    grouped += (split_rhat(series, rhat_groups(walkers)) - 1.0) / replications;
  }
  const double n_walker = iterations / 2.0, n_group = n_walker * walkers / rhat_groups(walkers);
  CHECK(per_walker == Approx((tau - 1.0) / (2.0 * n_walker)).epsilon(0.2));
  CHECK(grouped == Approx((tau - 1.0) / (2.0 * n_group)).epsilon(0.35));
}

TEST_CASE("quantile: linear between order statistics", "[posterior][diagnostics]") {
  CHECK(quantile({3.0, 1.0, 2.0, 4.0}, 0.0) == 1.0);
  CHECK(quantile({3.0, 1.0, 2.0, 4.0}, 1.0) == 4.0);
  CHECK(quantile({3.0, 1.0, 2.0, 4.0}, 0.5) == Approx(2.5));
  CHECK(quantile({1.0, 2.0, 3.0, 4.0, 5.0}, 0.25) == Approx(2.0));
  CHECK(quantile({10.0}, 0.975) == 10.0);
}

TEST_CASE("ensemble sampler: bitwise the same on 1 or 3 threads, and continued from any iteration",
          "[posterior][sampler]") {
  const LogDensity f = [](int, const Eigen::VectorXd& x) {
    return -0.5 * (x(0) * x(0) + 4.0 * (x(1) - x(0)) * (x(1) - x(0))) - std::pow(x(2), 4);
  };
  const EnsembleState start = ball(f, Eigen::Vector3d(0.1, 0.2, 0.3), 0.1, 12, 9);
  EnsembleOptions o;
  o.steps = 300;
  o.seed = 9;
  o.threads = 1;
  EnsembleState at_100;
  const EnsembleState one = advance_ensemble(f, start, o, [&](const EnsembleState& s) {
    if (s.iteration == 99) at_100 = s;
  });
  o.threads = 3;
  const EnsembleState three = advance_ensemble(f, start, o);
  CHECK(one.iteration == 299);
  CHECK(three.iteration == 299);
  CHECK(one.positions == three.positions);  // bitwise
  CHECK(one.log_density == three.log_density);
  // Resumed from the state after iteration 99 (what the journal keeps).
  const EnsembleState resumed = advance_ensemble(f, at_100, o);
  CHECK(resumed.positions == one.positions);
  CHECK(resumed.log_density == one.log_density);
  // Another seed, another chain.
  o.seed = 10;
  CHECK(advance_ensemble(f, start, o).positions != one.positions);
}

TEST_CASE("ensemble sampler: refuses an odd ensemble and a start outside the support", "[posterior][sampler]") {
  const LogDensity f = [](int, const Eigen::VectorXd& x) { return x(0) > 0 ? -x(0) : -INFINITY; };
  EnsembleOptions o;
  o.steps = 10;
  EnsembleState s;
  s.positions = Eigen::MatrixXd::Constant(5, 1, 1.0);
  s.log_density = Eigen::VectorXd::Constant(5, -1.0);
  CHECK_THROWS_AS(advance_ensemble(f, s, o), std::invalid_argument);
  s.positions = Eigen::MatrixXd::Constant(4, 1, 1.0);
  s.log_density = Eigen::VectorXd::Constant(4, -1.0);
  s.log_density(2) = -INFINITY;
  CHECK_THROWS_AS(advance_ensemble(f, s, o), std::invalid_argument);
  // Proposals outside the support are rejected, never taken.
  s.positions << 1.0, 2.0, 3.0, 4.0;
  s.log_density = -s.positions.col(0);
  o.steps = 500;
  const EnsembleState end = advance_ensemble(f, s, o);
  CHECK((end.positions.array() > 0.0).all());
}
