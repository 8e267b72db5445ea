// Where the tank's markers stand: every 0.1 m of depth below the waterline,
// down to the deformed bottom.  A model is sampled like them wherever no data
// give the markers (synthetic runs, default study markers, transient marker
// histories); this is the one statement of that rule.
#pragma once

#include <vector>

#include "ancfit/case/case.hpp"

namespace ancfit {

inline constexpr double kMarkerSpacing = 0.1;  // m

// Depths spacing, 2 spacing, ... while not below `deepest` (m below the
// waterline).
std::vector<double> marker_depths(double deepest, double spacing = kMarkerSpacing);

// The deepest depth a marker of case `c` may have when the deformed bottom is
// at bottom_z: above the bottom (by 1 nm, so a marker is never the end point
// itself) and within the submerged length.
double deepest_marker_depth(const Case& c, double bottom_z);

}  // namespace ancfit
