// The run journal read by --resume (general/journal.hpp) on arbitrary bytes,
// then each record it keeps through the three record readers: a fit's
// start, a posterior's iteration and a sensitivity study's run.
#include "ancfit/fit/ensemble_sampler.hpp"
#include "ancfit/fit/fit_solve.hpp"
#include "ancfit/general/journal.hpp"
#include "ancfit/sensitivity/sample_runner.hpp"
#include "fuzz_support.hpp"

namespace {

// The header the journal itself gives, so that resume() gets past the
// header comparison to the records; a fixed one when it gives none.
nlohmann::json own_header(const std::string& text) {
  const auto first_line = nlohmann::json::parse(text.substr(0, text.find('\n')), nullptr, false);
  if (first_line.is_object() && first_line.contains("header")) return first_line["header"];
  return {{"command", "fit"}};
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = ancfit::fuzz::as_text(data, size);
  const auto path = ancfit::fuzz::as_file(data, size, "journal.jsonl");
  return ancfit::fuzz::run_reader([&] {
    ancfit::RunJournal::finished_at(path);
    std::vector<nlohmann::json> records;
    ancfit::RunJournal::resume(path, own_header(text), records);
    // Sizes of a small run: 4 starts or walkers, 2 parameters, 8 steps or rows, 3 outputs.
    long iteration = 0;
    for (const nlohmann::json& record : records) {
      ancfit::fuzz::run_reader([&] {
        ancfit::JournalRecord start(path, record);
        ancfit::read_finished_start(start, 4, 2);
      });
      ancfit::fuzz::run_reader([&] {
        ancfit::JournalRecord state(path, record);
        long failed = 0;
        ancfit::read_ensemble_state(state, iteration++, 8, 4, 2, failed);
      });
      ancfit::fuzz::run_reader([&] {
        ancfit::JournalRecord run(path, record);
        ancfit::read_sample_outcome(run, 8, 3);
      });
    }
  });
}
