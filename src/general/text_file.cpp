#include "ancfit/general/text_file.hpp"

#include <fstream>
#include <sstream>
#include <system_error>

#include "ancfit/general/errors.hpp"

namespace ancfit {

std::string read_text_file(const std::filesystem::path& path) {
  std::error_code error;
  std::ifstream in;
  // A directory opens on Linux and reads as nothing: refused by name instead.
  if (!std::filesystem::is_directory(path, error)) in.open(path, std::ios::binary);
  if (!in.is_open() || !in) throw InputError(path.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path.string() + ": cannot read");
  return text.str();
}

}  // namespace ancfit
