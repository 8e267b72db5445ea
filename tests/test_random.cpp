// The project's generator against SplitMix64's published outputs, and its
// Gaussian draws against the normal distribution.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "ancfit/general/random.hpp"

using ancfit::SplitMix64;

TEST_CASE("SplitMix64 gives the published outputs of seed 1234567", "[random]") {
  // Rosetta Code, "Pseudo-random numbers/Splitmix64" (Vigna's splitmix64.c).
  SplitMix64 generator(1234567);
  CHECK(generator.next() == 6457827717110365317ULL);
  CHECK(generator.next() == 3203168211198807973ULL);
  CHECK(generator.next() == 9817491932198370423ULL);
  CHECK(generator.next() == 4593380528125082431ULL);
  CHECK(generator.next() == 16408922859458223821ULL);
}

TEST_CASE("SplitMix64's uniforms are the top 53 bits, at least 0 and below 1", "[random]") {
  SplitMix64 a(1234567);
  CHECK(a.uniform() == double(6457827717110365317ULL >> 11) / 9007199254740992.0);
  SplitMix64 b(99);
  double smallest = 1.0, largest = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double u = b.uniform();
    smallest = std::min(smallest, u), largest = std::max(largest, u);
  }
  CHECK(smallest >= 0.0);
  CHECK(largest < 1.0);
  CHECK(smallest < 1e-4);  // 100000 draws: P(min > 1e-4) = e^-10
  CHECK(largest > 1.0 - 1e-4);
}

TEST_CASE("SplitMix64's Gaussian draws follow the standard normal distribution", "[random]") {
  // 20 seeds of 20000 draws: each seed's Kolmogorov-Smirnov distance against
  // Phi, and the moments over all 400000 draws.
  constexpr int kSeeds = 20, kDraws = 20000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  int ks_rejections = 0;
  double largest_ks = 0.0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    SplitMix64 generator(static_cast<std::uint64_t>(seed));
    std::vector<double> z(kDraws);
    for (double& v : z) v = generator.standard_normal();
    for (double v : z) sum += v, sum2 += v * v, sum4 += v * v * v * v;
    std::sort(z.begin(), z.end());
    double distance = 0.0;
    for (int i = 0; i < kDraws; ++i) {
      const double phi = 0.5 * std::erfc(-z[i] / std::sqrt(2.0));
      distance = std::max({distance, phi - double(i) / kDraws, double(i + 1) / kDraws - phi});
    }
    largest_ks = std::max(largest_ks, distance);
    // The 1 % critical value of the KS distance, 1.628 / sqrt(n).
    if (distance * std::sqrt(double(kDraws)) > 1.628) ++ks_rejections;
  }
  const double n = double(kSeeds) * kDraws;
  const double mean = sum / n, variance = sum2 / n - mean * mean, kurtosis = sum4 / n;
  INFO("mean " << mean << ", variance " << variance << ", E z^4 " << kurtosis << ", largest KS sqrt(n) D "
               << largest_ks * std::sqrt(double(kDraws)) << ", rejections at 1 %: " << ks_rejections);
  // Standard errors: mean 1/sqrt(n) = 0.0016, variance sqrt(2/n) = 0.0022,
  // E z^4 sqrt(96/n) = 0.015; 4 of them each.
  CHECK(std::abs(mean) < 4.0 / std::sqrt(n));
  CHECK(std::abs(variance - 1.0) < 4.0 * std::sqrt(2.0 / n));
  CHECK(std::abs(kurtosis - 3.0) < 4.0 * std::sqrt(96.0 / n));
  // 20 tests at the 1 % level: 2 or more rejections has probability 0.017.
  CHECK(ks_rejections <= 1);
}
