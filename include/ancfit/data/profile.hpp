// The deformed centreline as a table of (s, x, y, z), top to bottom.
#pragma once

#include <string>
#include <vector>

namespace ancfit {

struct Profile {
  std::vector<double> s, x, y, z;
  std::size_t size() const { return s.size(); }
};

// Writes "s,x,y,z" then one row per point with %.17g, atomically (a temporary
// file next to `path`, then rename).  Throws InputError if it cannot write.
void write_profile_csv(const Profile& p, const std::string& path);

}  // namespace ancfit
