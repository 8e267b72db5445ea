// `--resume` and the run journal of a result directory (general/journal.hpp),
// shared by the commands that run many independent units of work: `fit`
// (the starts of a multistart) and `sensitivity` (the runs of oat, morris,
// sobol).
#pragma once

#include <boost/program_options.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ancfit/case/case.hpp"
#include "ancfit/general/journal.hpp"

namespace ancfit::cli {

void add_resume_option(boost::program_options::options_description& visible, const char* units);

// UsageError when both --resume and --force are given (continue or start over).
void check_resume_or_force(bool resume, bool force);

// The start of a journaled command on FIT.toml (fit, posterior): FIT.toml and
// -o DIR required, --resume and --force not both; on rank 0 (`root`) an
// existing DIR/`result` refused without --force (unless resuming) and DIR
// checked creatable.  Returns DIR.
std::filesystem::path journaled_output_directory(const boost::program_options::variables_map& args, const char* command,
                                                 const char* result, bool root);

// "<journal>: the journal of an unfinished run; use --resume to continue it
// or --force to start over".
std::string unfinished_journal_message(const std::filesystem::path& journal);

// The header fields every journal has: the toolkit version and the command.
nlohmann::json journal_header(const std::string& command);
// Adds "<role> file" (file_hash of the file) and, for a case reading a CFD
// force table, "<role> table": what the runs read from disk.
void add_case_files(nlohmann::json& header, const std::string& role, const std::filesystem::path& case_file,
                    const Case& c);

// The journal of the run writing into `directory` (created).
//   resume:  continues DIR/journal.jsonl (InputError naming it when it is
//            missing or written for other inputs); `records` gets its records.
//   else:    InputError when DIR holds the journal of an unfinished run and
//            not `force` (resume it or start over), then a new journal.
// `may_differ`: header fields a resume does not compare (RunJournal::resume).
RunJournal open_journal(const std::filesystem::path& directory, const nlohmann::json& header, bool resume, bool force,
                        std::vector<nlohmann::json>& records, const std::vector<std::string>& may_differ = {});

// After an interruption, on stderr: "<command>: interrupted: the finished
// <units> are kept in <journal>; run the same command with --resume to
// continue (--force would start over)".
void say_how_to_resume(const char* command, const std::filesystem::path& journal, const char* units);

// "resumed: N of M <units> from PATH" on stderr.
void say_resumed(const RunJournal& journal, std::size_t done, std::size_t total, const char* units);

}  // namespace ancfit::cli
