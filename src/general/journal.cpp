// The run journal: JSON Lines appended with write + fsync, read back on resume.
#include "ancfit/general/journal.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "ancfit/general/errors.hpp"
#include "ancfit/general/text_file.hpp"

namespace ancfit {
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr int kFormat = 1;

[[noreturn]] void fail(const fs::path& path, const std::string& what) { throw InputError(path.string() + ": " + what); }

void sync_directory(const fs::path& file) {
  const fs::path directory = file.has_parent_path() ? file.parent_path() : fs::path(".");
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;  // best effort: the file itself is synced
  ::fsync(fd);
  ::close(fd);
}

// "key: journal X, now Y" for every field where the headers differ.
std::string header_differences(const json& journal, const json& now) {
  std::string text;
  auto add = [&](const std::string& key, const json* a, const json* b) {
    if (!text.empty()) text += "; ";
    text += key + ": journal " + (a ? a->dump() : std::string("(none)")) + ", now " +
            (b ? b->dump() : std::string("(none)"));
  };
  for (auto it = now.begin(); it != now.end(); ++it) {
    const auto other = journal.find(it.key());
    if (other == journal.end())
      add(it.key(), nullptr, &it.value());
    else if (*other != it.value())
      add(it.key(), &*other, &it.value());
  }
  for (auto it = journal.begin(); it != journal.end(); ++it)
    if (!now.contains(it.key())) add(it.key(), &it.value(), nullptr);
  return text;
}

}  // namespace

RunJournal::State::~State() {
  if (fd >= 0) ::close(fd);
}

void RunJournal::write_line(const std::string& line) {
  // Caller holds the mutex.  One write for the whole line, then fsync: a
  // kill leaves the line whole or without its newline (ignored on resume).
  const char* data = line.data();
  std::size_t remaining = line.size();
  while (remaining > 0) {
    const ssize_t written = ::write(state_->fd, data, remaining);
    if (written < 0) {
      if (errno == EINTR) continue;
      fail(state_->path, std::string("cannot append to the journal (") + std::strerror(errno) + ")");
    }
    data += written;
    remaining -= static_cast<std::size_t>(written);
  }
  if (::fsync(state_->fd) != 0)
    fail(state_->path, std::string("cannot sync the journal (") + std::strerror(errno) + ")");
}

RunJournal RunJournal::start(const fs::path& path, const json& header) {
  auto state = std::make_shared<State>();
  state->path = path;
  state->fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0666);
  if (state->fd < 0) fail(path, std::string("cannot create the journal (") + std::strerror(errno) + ")");
  RunJournal journal(std::move(state));
  {
    std::lock_guard lock(journal.state_->mutex);
    journal.write_line(json{{"ancfit_journal", kFormat}, {"header", header}}.dump() + "\n");
  }
  sync_directory(path);
  return journal;
}

RunJournal RunJournal::resume(const fs::path& path, const json& header, std::vector<json>& records,
                              const std::vector<std::string>& may_differ) {
  records.clear();
  if (!fs::exists(path))
    fail(path,
         "no journal to resume (the directory holds no run of this ancfit that can be resumed); "
         "run without --resume to start one");
  const std::string text = read_text_file(path);
  // Complete lines only: what follows the last newline is a torn write.
  const std::size_t complete = text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1;
  bool finished = false;
  std::size_t begin = 0, end_offset = 0;
  for (int line = 1; begin < complete; ++line) {
    const std::size_t line_begin = begin;
    const std::size_t end = text.find('\n', begin);
    const std::string content = text.substr(begin, end - begin);
    begin = end + 1;
    json value = json::parse(content, nullptr, false);
    if (value.is_discarded() || !value.is_object())
      fail(path, "line " + std::to_string(line) +
                     ": not a journal record (the file is damaged); "
                     "run with --force instead of --resume to start over");
    if (line == 1) {
      const auto format = value.find("ancfit_journal");
      if (format == value.end() || !format->is_number_integer() || format->get<int>() != kFormat ||
          !value.contains("header"))
        fail(path, "line 1: not an ancfit journal header");
      // A header of another type has no fields to compare (its items have no key()).
      if (!value["header"].is_object())
        fail(path, "line 1: expected the header an object of named fields, got " +
                       std::string(value["header"].type_name()) +
                       "; run with --force instead of --resume to start over");
      json journal_header = value["header"], compared = header;
      for (const std::string& field : may_differ) journal_header.erase(field), compared.erase(field);
      const std::string differences = header_differences(journal_header, compared);
      if (!differences.empty())
        fail(path, "the journal is of a run with other inputs (" + differences +
                       "); --resume continues only the same run: run with --force to start over");
      continue;
    }
    if (const auto end_mark = value.find("end");
        end_mark != value.end() && end_mark->is_boolean() && end_mark->get<bool>()) {
      finished = true;
      end_offset = line_begin;
      continue;
    }
    records.push_back(std::move(value));
  }
  if (complete == 0) fail(path, "no complete header line: run with --force instead of --resume to start over");

  auto state = std::make_shared<State>();
  state->path = path;
  state->finished = finished;
  state->end_offset = end_offset;
  state->fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  if (state->fd < 0) fail(path, std::string("cannot open the journal (") + std::strerror(errno) + ")");
  if (complete < text.size()) {
    if (::ftruncate(state->fd, static_cast<off_t>(complete)) != 0 || ::fsync(state->fd) != 0)
      fail(path, std::string("cannot cut off the torn last line (") + std::strerror(errno) + ")");
  }
  return RunJournal(std::move(state));
}

bool RunJournal::finished_at(const fs::path& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return false;
  std::string text;
  try {
    text = read_text_file(path);
  } catch (const std::exception&) {
    return false;
  }
  const std::size_t last = text.rfind('\n');
  if (last == std::string::npos) return false;
  const std::size_t before = text.rfind('\n', last == 0 ? 0 : last - 1);
  const std::size_t begin = before == std::string::npos || before == last ? 0 : before + 1;
  const json value = json::parse(text.substr(begin, last - begin), nullptr, false);
  // Not value("end", false): that throws on an "end" that is not a boolean.
  if (!value.is_object()) return false;
  const auto end_mark = value.find("end");
  return end_mark != value.end() && end_mark->is_boolean() && end_mark->get<bool>();
}

void RunJournal::append(const json& record) {
  // Failure reasons are exception texts (paths included): bytes that are not
  // UTF-8 are replaced rather than ending the run.
  const std::string line = record.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
  std::lock_guard lock(state_->mutex);
  write_line(line);
  // Testing hook (docs/journal.md): a real SIGKILL right after the N-th
  // record this process wrote, so that tests kill at a known point.
  static const long kill_after = [] {
    const char* text = std::getenv("ANCFIT_KILL_AFTER_RECORDS");
    return text ? std::strtol(text, nullptr, 10) : 0L;
  }();
  if (kill_after > 0 && ++state_->appended == kill_after) std::raise(SIGKILL);
}

void RunJournal::finish() {
  std::lock_guard lock(state_->mutex);
  if (state_->finished) return;
  const off_t end = ::lseek(state_->fd, 0, SEEK_END);
  write_line(json{{"end", true}}.dump() + "\n");
  state_->end_offset = end < 0 ? 0 : static_cast<std::size_t>(end);
  state_->finished = true;
}

void RunJournal::reopen() {
  std::lock_guard lock(state_->mutex);
  if (!state_->finished) return;
  if (state_->end_offset == 0 || ::ftruncate(state_->fd, static_cast<off_t>(state_->end_offset)) != 0 ||
      ::fsync(state_->fd) != 0)
    fail(state_->path, std::string("cannot cut off the end record to continue the run (") + std::strerror(errno) + ")");
  state_->finished = false;
}

std::string exact_double(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char text[40];
  std::snprintf(text, sizeof text, "%a", value);
  return text;
}

double parse_exact_double(const json& text, const std::string& where) {
  if (!text.is_string()) throw InputError(where + ": expected a number as exact text, got " + text.dump());
  const std::string& s = text.get_ref<const std::string&>();
  if (s == "nan") return NAN;
  char* end = nullptr;
  const double value = std::strtod(s.c_str(), &end);
  if (s.empty() || end != s.c_str() + s.size())
    throw InputError(where + ": expected a number as exact text, got \"" + s + "\"");
  return value;
}

json exact_doubles(const std::vector<double>& values) {
  json out = json::array();
  for (double v : values) out.push_back(exact_double(v));
  return out;
}

std::vector<double> parse_exact_doubles(const json& texts, const std::string& where) {
  if (!texts.is_array()) throw InputError(where + ": expected an array, got " + texts.dump());
  std::vector<double> out;
  out.reserve(texts.size());
  for (const json& t : texts) out.push_back(parse_exact_double(t, where));
  return out;
}

bool is_integer_in(const json& value, long long lower, long long upper) {
  if (value.is_number_unsigned()) {
    const unsigned long long number = value.get<unsigned long long>();
    return (lower <= 0 || number >= static_cast<unsigned long long>(lower)) &&
           (upper >= 0 && number <= static_cast<unsigned long long>(upper));
  }
  if (!value.is_number_integer()) return false;
  const long long number = value.get<long long>();
  return number >= lower && number <= upper;
}

JournalRecord::JournalRecord(const fs::path& journal, const json& record)
    : journal_(journal), record_(record), where_(journal.string()) {}

int JournalRecord::index(const char* key, int limit) {
  const auto it = record_.find(key);
  if (it == record_.end() || !it->is_number_integer() || it->get<long long>() < 0 || it->get<long long>() >= limit)
    throw InputError(journal_.string() + ": record " + record_.dump().substr(0, 80) + ": expected \"" + key +
                     "\" an integer in [0, " + std::to_string(limit) + ")");
  const int index = it->get<int>();
  where_ = journal_.string() + ": " + key + " " + std::to_string(index);
  return index;
}

double JournalRecord::exact_double(const char* key) const {
  return parse_exact_double(record_.value(key, json()), where_ + ": " + key);
}

std::vector<double> JournalRecord::exact_doubles(const char* key) const {
  return parse_exact_doubles(record_.value(key, json()), where_ + ": " + key);
}

}  // namespace ancfit
