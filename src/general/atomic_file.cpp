// Temporary file + fsync + rename: the POSIX way to replace a file atomically.
#include "ancfit/general/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <random>

#include "ancfit/general/errors.hpp"

namespace ancfit {
namespace {

[[noreturn]] void fail_writing(const std::filesystem::path& path, int error_number) {
  throw InputError(path.string() + ": cannot write (" + std::strerror(error_number) + ")");
}

// Creates "<dir>/.<name>.<random>.tmp" exclusively (mode 0666 less the umask,
// as for the final file); returns the descriptor and fills `temporary`.
int create_temporary(const std::filesystem::path& path, std::filesystem::path& temporary) {
  const std::filesystem::path directory = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::random_device entropy;
  for (int attempt = 0; attempt < 16; ++attempt) {
    char suffix[24];
    std::snprintf(suffix, sizeof suffix, ".%08x.tmp", static_cast<unsigned>(entropy()));
    std::string name = path.filename().string();
    name.insert(0, 1, '.').append(suffix);
    temporary = directory / name;
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) return fd;
    if (errno != EEXIST) fail_writing(path, errno);
  }
  fail_writing(path, EEXIST);
}

// The temporaries create_temporary made for `path` in earlier runs that a
// kill stopped before their rename: ".<name>.<8 hex digits>.tmp".  Best
// effort: a directory that cannot be listed is left as it is.
void remove_stale_temporaries(const std::filesystem::path& path) {
  const std::filesystem::path directory = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  std::string prefix = path.filename().string();
  prefix.insert(0, 1, '.').push_back('.');  // not "." + name: gcc 12's false -Wrestrict
  std::error_code error;
  for (std::filesystem::directory_iterator it(directory, error), end; !error && it != end; it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.size() != prefix.size() + 12 || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - 4, 4, ".tmp") != 0)
      continue;
    const std::string digits = name.substr(prefix.size(), 8);
    if (digits.find_first_not_of("0123456789abcdef") != std::string::npos) continue;
    std::error_code ignored;
    std::filesystem::remove(it->path(), ignored);
  }
}

}  // namespace

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  if (path.empty() || !path.has_filename()) fail_writing(path, EISDIR);
  std::filesystem::path temporary;
  const int fd = create_temporary(path, temporary);
  const auto give_up = [&](int error_number) {
    ::close(fd);
    ::unlink(temporary.c_str());
    fail_writing(path, error_number);
  };

  const char* data = content.data();
  std::size_t remaining = content.size();
  while (remaining > 0) {
    const ssize_t written = ::write(fd, data, remaining);
    if (written < 0) {
      if (errno == EINTR) continue;
      give_up(errno);
    }
    data += written;
    remaining -= static_cast<std::size_t>(written);
  }
  if (::fsync(fd) != 0) give_up(errno);
  if (::close(fd) != 0) {
    const int error_number = errno;
    ::unlink(temporary.c_str());
    fail_writing(path, error_number);
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    const int error_number = errno;
    ::unlink(temporary.c_str());
    fail_writing(path, error_number);
  }
  remove_stale_temporaries(path);
}

}  // namespace ancfit
