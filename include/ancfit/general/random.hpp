// The project's random numbers: SplitMix64 and the draws made from it.
// std::normal_distribution and the other std::*_distribution classes are
// not specified bit for bit, so a twin's noise, a synthetic run or a chain
// would differ between standard libraries; these do not (the transcendental
// functions aside, which glibc rounds correctly for log, cos and sin).
#pragma once

#include <cstdint>

namespace ancfit {

// SplitMix64 (Steele, Lea & Flood 2014; Vigna's splitmix64.c): a tiny
// generator that is good from any seed, so one can be started per
// (iteration, walker) or per replicate at no cost.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next();
  double uniform();          // in [0, 1), 53 random bits
  double standard_normal();  // Box–Muller from two uniforms (one of the pair)

 private:
  std::uint64_t state_;
};

}  // namespace ancfit
