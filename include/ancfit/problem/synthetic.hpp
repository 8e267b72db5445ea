// Synthetic tank runs: the model at a case's values, sampled like the tank
// (markers every kMarkerSpacing = 0.1 m of depth below the waterline), plus
// Gaussian noise.
#pragma once

#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/data/tank_data.hpp"

namespace ancfit {

// noise: standard deviation (m) of the noise on x and y (0: exact, and no
// sigma columns); the run's metadata says `synthetic = true` and records
// the seed, the noise, the case file, every `--set` override and the values
// of the calibration parameters used.
TankRun synthesize_run(const Case& c, double noise, unsigned seed, const std::vector<std::string>& overrides = {},
                       double spacing = kMarkerSpacing);

}  // namespace ancfit
