// The journal of a long run (a multistart fit, a sensitivity study): one
// line of JSON per finished unit of work, appended and synced to disk as
// soon as it is done, so that a run killed at any moment (even by SIGKILL)
// can be resumed without redoing what it finished (`--resume`).
//
// File format (JSON Lines, `DIR/journal.jsonl`):
//   line 1   {"ancfit_journal": 1, "header": {...}}   what the run is: the
//            caller's flat object of named fields (toolkit version, method,
//            seed, a hash of every input file, ...); a resume must match it
//   then     one record per finished unit, the caller's JSON object
//   last     {"end": true} once the run's outputs are written (a finished run)
// A line is written with one write(2) and fsync(2); a last line without its
// newline (killed mid-write) is not a record: resume() cuts it off.
//
// Doubles go in as exact_double() text ("%a" hex floats, "inf", "nan"), so
// a record read back gives the bits that were written.
#pragma once

#include <filesystem>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ancfit {

class RunJournal {
 public:
  // Starts a new journal at `path` (replacing any file there): writes the
  // header line and syncs.  InputError naming the file when it cannot.
  static RunJournal start(const std::filesystem::path& path, const nlohmann::json& header);

  // Continues the journal at `path`.  InputError naming the file when it does
  // not exist, has no complete header, has a corrupt line before the last, or
  // its header differs from `header` (naming every differing field, with the
  // journal's value and the current one): runs of other inputs are never
  // mixed.  `records` receives the complete records in file order (neither
  // the header nor an end record nor a truncated last line, which is cut off
  // the file so that appends start on a fresh line).
  // Fields named in `may_differ` are not compared (the posterior's "steps":
  // a chain extended to more iterations).
  static RunJournal resume(const std::filesystem::path& path, const nlohmann::json& header,
                           std::vector<nlohmann::json>& records, const std::vector<std::string>& may_differ = {});

  // True when the file at `path` is a journal whose last complete line is the
  // end record (a finished run); false for anything else, a missing file too.
  // Reads only.
  static bool finished_at(const std::filesystem::path& path);

  // Appends one record (an object) as one line, flushed and fsynced.
  // Thread-safe.  InputError naming the file when the write fails.
  void append(const nlohmann::json& record);
  // The end record: every output of the run is written.  Once (again after reopen()).
  void finish();
  // A finished journal continued (a chain extended): its end record cut
  // off the file, so that records follow the last one.  No-op otherwise.
  void reopen();
  // True when the journal has its end record (read by resume() or written).
  bool finished() const { return state_->finished; }
  const std::filesystem::path& path() const { return state_->path; }

 private:
  struct State {
    std::filesystem::path path;
    int fd = -1;
    bool finished = false;
    std::size_t end_offset = 0;  // where the end record read by resume() begins
    long appended = 0;           // records this process wrote (the testing hook's count)
    std::mutex mutex;
    ~State();
  };
  explicit RunJournal(std::shared_ptr<State> state) : state_(std::move(state)) {}
  void write_line(const std::string& line);
  std::shared_ptr<State> state_;
};

// The name of the journal in a result directory.
inline constexpr const char* kJournalName = "journal.jsonl";

// Exact text of a double ("%a": "0x1.8p+0"; "inf", "-inf", "nan") and back.
// parse_exact_double throws InputError naming `where` on anything else.
std::string exact_double(double value);
double parse_exact_double(const nlohmann::json& text, const std::string& where);
nlohmann::json exact_doubles(const std::vector<double>& values);
std::vector<double> parse_exact_doubles(const nlohmann::json& texts, const std::string& where);

// True for a JSON integer within [lower, upper] (lower <= 0 <= upper): a
// record's count read with get<int>() or get<long>() must be one; a float
// or a number out of range would be cast past the type's range.
bool is_integer_in(const nlohmann::json& value, long long lower, long long upper);

// One record read back: its errors name the journal and the record.  Each
// command declares its records beside its result type (FinishedStart in
// fit_solve.hpp, EnsembleState in ensemble_sampler.hpp, SampleOutcome in
// sample_runner.hpp) and reads them through this.
class JournalRecord {
 public:
  JournalRecord(const std::filesystem::path& journal, const nlohmann::json& record);
  // The integer `key` in [0, limit), the record's index (InputError naming
  // the journal and the record otherwise); where() then says
  // "<journal>: <key> <index>".
  int index(const char* key, int limit);
  const std::string& where() const { return where_; }
  const nlohmann::json& fields() const { return record_; }
  // A field written by exact_double(s), back (InputError naming where() and the key).
  double exact_double(const char* key) const;
  std::vector<double> exact_doubles(const char* key) const;

 private:
  std::filesystem::path journal_;
  const nlohmann::json& record_;
  std::string where_;
};

}  // namespace ancfit
