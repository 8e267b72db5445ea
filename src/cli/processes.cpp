#include "processes.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <list>
#include <string>

#include "ancfit/general/errors.hpp"
#include "common.hpp"

#ifdef ANCFIT_WITH_MPI
#include <mpi.h>
#endif

namespace ancfit::cli {

Processes::Processes() {
#ifdef ANCFIT_WITH_MPI
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK")) {
    int initialized = 0;
    MPI_Initialized(&initialized);
    int provided = MPI_THREAD_SINGLE;
    if (initialized)
      MPI_Query_thread(&provided);
    else
      MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &size_);
    active_ = true;
    // The worker threads never call MPI, but they exist while the main
    // thread does: an MPI without MPI_THREAD_FUNNELED does not allow that.
    if (provided < MPI_THREAD_FUNNELED)
      abort("this MPI provides thread support level " + std::to_string(provided) +
                ", below MPI_THREAD_FUNNELED, which ancfit needs (run without mpirun, or with an MPI "
                "built with thread support)",
            kExitInternal);
  }
#endif
}

Processes::~Processes() {
#ifdef ANCFIT_WITH_MPI
  if (active_) MPI_Finalize();
#endif
}

void Processes::abort(const std::string& message, int status) const {
  print_error(message);
#ifdef ANCFIT_WITH_MPI
  if (active_) MPI_Abort(MPI_COMM_WORLD, status);
#endif
  std::exit(status);
}

int exit_status_of(const std::exception& error) {
  if (dynamic_cast<const UsageError*>(&error) || dynamic_cast<const InputError*>(&error) ||
      dynamic_cast<const boost::program_options::error*>(&error))
    return kExitBadInput;
  if (dynamic_cast<const SolverError*>(&error)) return kExitSolverFailed;
  return kExitInternal;
}

int Processes::agree(const std::string& command, const std::function<void()>& body) const {
  std::string message;
  int status = kExitOk;
  try {
    body();
  } catch (const std::exception& error) {
    // The message as run_guarded prints it.
    status = exit_status_of(error);
    if (dynamic_cast<const UsageError*>(&error))
      message = std::string(error.what()) + " (try 'ancfit " + command + " --help')";
    else if (dynamic_cast<const boost::program_options::error*>(&error))
      message = command + ": " + error.what() + " (try 'ancfit " + command + " --help')";
    else if (status == kExitInternal)
      message = std::string("internal error: ") + error.what();
    else
      message = error.what();
  }
  if (size_ == 1) {
    if (status != kExitOk) print_error(message);
    return status;
  }
  std::vector<int> statuses(static_cast<std::size_t>(size_), kExitOk);
#ifdef ANCFIT_WITH_MPI
  MPI_Allgather(&status, 1, MPI_INT, statuses.data(), 1, MPI_INT, MPI_COMM_WORLD);
#endif
  const int worst = *std::max_element(statuses.begin(), statuses.end());
  if (worst == kExitOk) return kExitOk;
  if (statuses[0] != kExitOk) {
    if (rank_ == 0) print_error(message);
    return statuses[0];
  }
  if (status != kExitOk) print_error("rank " + std::to_string(rank_) + ": " + message);
  return worst;
}

#ifdef ANCFIT_WITH_MPI

namespace {

// MPI counts are ints: a longer record cannot be sent in one piece.
int count_of(const Processes& processes, std::size_t bytes, const std::string& what) {
  if (bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    processes.abort(what + " is too large to send to the other ranks (" + std::to_string(bytes) + " bytes)",
                    kExitInternal);
  return static_cast<int>(bytes);
}

// Every rank's record, gathered on `root` (or on all, root < 0).
std::vector<std::string> gather_records(const Processes& processes, const std::string& mine, const std::string& what,
                                        int root) {
  const int size = processes.size(), rank = processes.rank();
  const int length = count_of(processes, mine.size(), what);
  std::vector<int> lengths(static_cast<std::size_t>(size)), starts(static_cast<std::size_t>(size));
  if (root < 0)
    MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
  else
    MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, root, MPI_COMM_WORLD);
  std::size_t total = 0;
  for (int r = 0; r < size; ++r) {
    starts[static_cast<std::size_t>(r)] = count_of(processes, total, what);
    total += static_cast<std::size_t>(lengths[static_cast<std::size_t>(r)]);
  }
  const bool receives = root < 0 || rank == root;
  std::string all(receives ? total : 0, '\0');
  if (receives) count_of(processes, total, what);
  if (root < 0)
    MPI_Allgatherv(mine.data(), length, MPI_BYTE, all.data(), lengths.data(), starts.data(), MPI_BYTE, MPI_COMM_WORLD);
  else
    MPI_Gatherv(mine.data(), length, MPI_BYTE, all.data(), lengths.data(), starts.data(), MPI_BYTE, root,
                MPI_COMM_WORLD);
  std::vector<std::string> records;
  if (!receives) return records;
  for (int r = 0; r < size; ++r)
    records.push_back(all.substr(static_cast<std::size_t>(starts[static_cast<std::size_t>(r)]),
                                 static_cast<std::size_t>(lengths[static_cast<std::size_t>(r)])));
  return records;
}

constexpr int kRecordTag = 12;

}  // namespace

std::vector<std::string> Processes::gather(const std::string& mine, const std::string& what) const {
  return gather_records(*this, mine, what, 0);
}

std::vector<std::string> Processes::all_gather(const std::string& mine, const std::string& what) const {
  return gather_records(*this, mine, what, -1);
}

void Processes::broadcast(std::string& text, const std::string& what) const {
  unsigned long long length = text.size();
  MPI_Bcast(&length, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  text.resize(static_cast<std::size_t>(length));
  MPI_Bcast(text.data(), count_of(*this, text.size(), what), MPI_CHAR, 0, MPI_COMM_WORLD);
}

std::vector<std::uint64_t> Processes::all_max(const std::vector<std::uint64_t>& mine) const {
  std::vector<unsigned long long> local(mine.begin(), mine.end()), agreed(mine.size());
  MPI_Allreduce(local.data(), agreed.data(), static_cast<int>(local.size()), MPI_UNSIGNED_LONG_LONG, MPI_MAX,
                MPI_COMM_WORLD);
  return {agreed.begin(), agreed.end()};
}

struct RecordStream::Pending {
  std::list<std::string> outgoing;  // alive until their sends complete
  std::vector<MPI_Request> requests;
};

RecordStream::RecordStream(const Processes& processes) : processes_(processes), pending_(std::make_unique<Pending>()) {}

// Sends still pending would read freed buffers: wait for them.
RecordStream::~RecordStream() {
  if (!pending_->requests.empty())
    MPI_Waitall(static_cast<int>(pending_->requests.size()), pending_->requests.data(), MPI_STATUSES_IGNORE);
}

void RecordStream::post(std::string record) {
  pending_->outgoing.push_back(std::move(record));
  const std::string& bytes = pending_->outgoing.back();
  pending_->requests.emplace_back();
  MPI_Isend(bytes.data(), count_of(processes_, bytes.size(), "a record"), MPI_BYTE, 0, kRecordTag, MPI_COMM_WORLD,
            &pending_->requests.back());
}

void RecordStream::finish() {
  MPI_Waitall(static_cast<int>(pending_->requests.size()), pending_->requests.data(), MPI_STATUSES_IGNORE);
  pending_->requests.clear();
  pending_->outgoing.clear();
}

std::optional<std::string> RecordStream::receive(bool wait) {
  MPI_Status status;
  int ready = 1;
  if (wait)
    MPI_Probe(MPI_ANY_SOURCE, kRecordTag, MPI_COMM_WORLD, &status);
  else
    MPI_Iprobe(MPI_ANY_SOURCE, kRecordTag, MPI_COMM_WORLD, &ready, &status);
  if (!ready) return std::nullopt;
  int length = 0;
  MPI_Get_count(&status, MPI_BYTE, &length);
  std::string bytes(static_cast<std::size_t>(length), '\0');
  MPI_Recv(bytes.data(), length, MPI_BYTE, status.MPI_SOURCE, kRecordTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return bytes;
}

#else

namespace {

[[noreturn]] void no_mpi(const Processes& processes) {
  processes.abort("built without MPI, yet asked to exchange records between processes", kExitInternal);
}

}  // namespace

std::vector<std::string> Processes::gather(const std::string&, const std::string&) const { no_mpi(*this); }
std::vector<std::string> Processes::all_gather(const std::string&, const std::string&) const { no_mpi(*this); }
void Processes::broadcast(std::string&, const std::string&) const { no_mpi(*this); }
std::vector<std::uint64_t> Processes::all_max(const std::vector<std::uint64_t>&) const { no_mpi(*this); }

struct RecordStream::Pending {};
RecordStream::RecordStream(const Processes& processes) : processes_(processes) {}
RecordStream::~RecordStream() = default;
void RecordStream::post(std::string) { no_mpi(processes_); }
void RecordStream::finish() { no_mpi(processes_); }
std::optional<std::string> RecordStream::receive(bool) { no_mpi(processes_); }

#endif

}  // namespace ancfit::cli
