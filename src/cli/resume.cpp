// --resume: opening, checking and continuing the journal of a result directory.
#include "resume.hpp"

#include <cstdio>

#include "ancfit/general/errors.hpp"
#include "ancfit/general/file_hash.hpp"
#include "ancfit/version.hpp"
#include "common.hpp"

namespace ancfit::cli {
namespace fs = std::filesystem;
using json = nlohmann::json;

void add_resume_option(boost::program_options::options_description& visible, const char* units) {
  static std::string help;  // Program_options keeps the pointer
  help = std::string("continue the run killed or stopped in DIR from DIR/") + kJournalName + " (the " + units +
         " it finished are not run again; the inputs must be unchanged)";
  visible.add_options()("resume", help.c_str());
}

void check_resume_or_force(bool resume, bool force) {
  if (resume && force)
    throw UsageError("--resume continues the run in DIR and --force starts it over: give one of them");
}

std::filesystem::path journaled_output_directory(const boost::program_options::variables_map& args, const char* command,
                                                 const char* result, bool root) {
  require(args, "fit", command, "FIT.toml");
  require(args, "output", command, "-o DIR");
  const std::filesystem::path directory = args["output"].as<std::string>();
  const bool force = args.count("force") > 0, resume = args.count("resume") > 0;
  check_resume_or_force(resume, force);
  if (root) {
    refuse_other_command_outputs(directory, command, force);
    // An interrupted run is continued, not overwritten: say so before "exists".
    const std::filesystem::path journal = directory / kJournalName;
    std::error_code error;
    if (!resume && !force && std::filesystem::exists(journal, error) && !RunJournal::finished_at(journal))
      throw InputError(unfinished_journal_message(journal));
    if (!resume) refuse_overwrite(directory / result, force, kOverwriteResult);
    require_creatable_directory(directory);
  }
  return directory;
}

std::string unfinished_journal_message(const std::filesystem::path& journal) {
  return journal.string() +
         ": the journal of an unfinished run; use --resume to continue it "
         "or --force to start over";
}

json journal_header(const std::string& command) { return {{"ancfit", kVersion}, {"command", command}}; }

void add_case_files(json& header, const std::string& role, const fs::path& case_file, const Case& c) {
  header[role + " file"] = file_hash(case_file);
  if (c.hydro.model == HydroModel::Table) header[role + " table"] = file_hash(c.hydro.table);
}

RunJournal open_journal(const fs::path& directory, const json& header, bool resume, bool force,
                        std::vector<json>& records, const std::vector<std::string>& may_differ) {
  const fs::path path = directory / kJournalName;
  records.clear();
  if (resume) return RunJournal::resume(path, header, records, may_differ);
  std::error_code error;
  if (!force && fs::exists(path, error) && !RunJournal::finished_at(path))
    throw InputError(unfinished_journal_message(path));
  fs::create_directories(directory, error);
  if (error) throw InputError(directory.string() + ": cannot create (" + error.message() + ")");
  return RunJournal::start(path, header);
}

void say_how_to_resume(const char* command, const std::filesystem::path& journal, const char* units) {
  std::fprintf(stderr,
               "%s: interrupted: the finished %s are kept in %s; run the same command with --resume to continue "
               "(--force would start over)\n",
               command, units, journal.string().c_str());
  std::fflush(stderr);
}

void say_resumed(const RunJournal& journal, std::size_t done, std::size_t total, const char* units) {
  std::fprintf(stderr, "resumed: %zu of %zu %s from %s\n", done, total, units, journal.path().string().c_str());
  std::fflush(stderr);
}

}  // namespace ancfit::cli
