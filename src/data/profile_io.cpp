// The profile CSV of interfaces.md: "s,x,y,z", then %.17g rows, top to bottom.
#include <cstdio>
#include <stdexcept>

#include "ancfit/general/atomic_file.hpp"
#include "ancfit/data/profile.hpp"

namespace ancfit {

void write_profile_csv(const Profile& p, const std::string& path) {
  if (p.x.size() != p.size() || p.y.size() != p.size() || p.z.size() != p.size())
    throw std::invalid_argument("write_profile_csv: s, x, y, z differ in length");
  std::string text = "s,x,y,z\n";
  text.reserve(text.size() + p.size() * 4 * 26);
  char row[4 * 32];
  for (std::size_t i = 0; i < p.size(); ++i) {
    std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g,%.17g\n", p.s[i], p.x[i], p.y[i], p.z[i]);
    text += row;
  }
  write_file_atomically(path, text);
}

}  // namespace ancfit
