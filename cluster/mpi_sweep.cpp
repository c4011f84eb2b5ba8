#include <synergy/cluster/mpi_sweep.hpp>

#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include <synergy/core/errors.hpp>
#include <synergy/io/archive.hpp>
#include <synergy/study/schedule.hpp>
#include <synergy/study/sources.hpp>
#include <synergy/study/sweep.hpp>

namespace synergy::cluster {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Message tags.
constexpr int kReady = 1;   // worker → 0: give me a job (no payload)
constexpr int kResult = 2;  // worker → 0: a finished job (Result), then wants the next
constexpr int kJob = 3;     // 0 → worker: a job (index + the finished runs it needs)
constexpr int kStop = 4;    // 0 → worker: no more work
constexpr int kError = 5;   // worker → 0: a fatal error (the message)
constexpr int kAck = 6;     // 0 → worker: a run streamed from local disk is committed (its id)

void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw Failure(std::string("MPI: ") + what + " failed");
}

/// A flat message: integers, doubles, strings and byte blocks, bounds-checked on reading.
class Packer {
 public:
  void u64(std::uint64_t v) { raw(&v, sizeof v); }
  void f64(double v) { raw(&v, sizeof v); }
  void str(const std::string& s) {
    u64(s.size());
    raw(s.data(), s.size());
  }
  void vec(const Eigen::VectorXd& v) {
    u64(static_cast<std::uint64_t>(v.size()));
    raw(v.data(), sizeof(double) * static_cast<std::size_t>(v.size()));
  }
  void bytes(const std::vector<char>& b) {
    u64(b.size());
    raw(b.data(), b.size());
  }
  const std::vector<char>& data() const { return buf_; }

 private:
  void raw(const void* p, std::size_t n) {
    const char* c = static_cast<const char*>(p);
    buf_.insert(buf_.end(), c, c + n);
  }
  std::vector<char> buf_;
};

class Unpacker {
 public:
  explicit Unpacker(const std::vector<char>& b) : buf_(b) {}
  std::uint64_t u64() {
    std::uint64_t v;
    raw(&v, sizeof v);
    return v;
  }
  double f64() {
    double v;
    raw(&v, sizeof v);
    return v;
  }
  std::string str() {
    const std::uint64_t n = size();
    std::string s(n, '\0');
    raw(s.data(), n);
    return s;
  }
  Eigen::VectorXd vec() {
    const std::uint64_t n = u64();  // elements
    if (n > (buf_.size() - at_) / sizeof(double)) throw Failure("MPI: a malformed message (a vector beyond its end)");
    Eigen::VectorXd v(static_cast<Eigen::Index>(n));
    raw(v.data(), n * sizeof(double));
    return v;
  }
  std::vector<char> bytes() {
    const std::uint64_t n = size();
    std::vector<char> b(n);
    raw(b.data(), n);
    return b;
  }

 private:
  std::uint64_t size() {
    const std::uint64_t n = u64();
    if (n > buf_.size() - at_) throw Failure("MPI: a malformed message (a length beyond its end)");
    return n;
  }
  void raw(void* p, std::size_t n) {
    if (n > buf_.size() - at_) throw Failure("MPI: a malformed message (shorter than its content)");
    std::memcpy(p, buf_.data() + at_, n);
    at_ += n;
  }
  const std::vector<char>& buf_;
  std::size_t at_ = 0;
};

void send(int to, int tag, const std::vector<char>& payload) {
  if (payload.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw Failure("MPI: a message of " + std::to_string(payload.size()) + " bytes is too large");
  check(MPI_Send(payload.data(), static_cast<int>(payload.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD), "MPI_Send");
}

/// Receives the message `status` describes (after a probe).
std::vector<char> receive(const MPI_Status& probed, int* tag, int* from) {
  int count = 0;
  check(MPI_Get_count(&probed, MPI_BYTE, &count), "MPI_Get_count");
  std::vector<char> buf(static_cast<std::size_t>(count));
  MPI_Status st;
  check(MPI_Recv(buf.data(), count, MPI_BYTE, probed.MPI_SOURCE, probed.MPI_TAG, MPI_COMM_WORLD, &st), "MPI_Recv");
  *tag = st.MPI_TAG;
  *from = st.MPI_SOURCE;
  return buf;
}

std::vector<char> receive_blocking(int source, int* tag, int* from) {
  MPI_Status st;
  check(MPI_Probe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &st), "MPI_Probe");
  return receive(st, tag, from);
}

/// A finished job as a rank reports it.
struct Result {
  std::uint64_t job = 0;
  bool stopped = false;  ///< the stop flag ended it: nothing committed
  bool ok = false;
  bool fit = true;  ///< role fit (counts toward the best distance)
  double distance = 0;
  Eigen::VectorXd parameters;
  double busy = 0;          ///< seconds the rank spent on it
  std::vector<char> file;   ///< local-disk mode: the committed run file
  std::string run_id;
  std::string error;        ///< the job threw (a commit failed): travels as kError, not packed

  std::vector<char> pack() const {
    Packer p;
    p.u64(job);
    p.u64(stopped);
    p.u64(ok);
    p.u64(fit);
    p.f64(distance);
    p.vec(parameters);
    p.f64(busy);
    p.bytes(file);
    p.str(run_id);
    return p.data();
  }
  static Result unpack(const std::vector<char>& b) {
    Unpacker u(b);
    Result r;
    r.job = u.u64();
    r.stopped = u.u64() != 0;
    r.ok = u.u64() != 0;
    r.fit = u.u64() != 0;
    r.distance = u.f64();
    r.parameters = u.vec();
    r.busy = u.f64();
    r.file = u.bytes();
    r.run_id = u.str();
    return r;
  }
};

std::vector<char> pack_job(std::uint64_t job, const study::FinishedRuns& finished) {
  Packer p;
  p.u64(job);
  p.u64(finished.size());
  for (const auto& [id, run] : finished) {
    p.str(id);
    p.u64(run.ok);
    p.vec(run.parameters);
  }
  return p.data();
}

std::uint64_t unpack_job(const std::vector<char>& b, study::FinishedRuns& finished) {
  Unpacker u(b);
  const std::uint64_t job = u.u64();
  const std::uint64_t n = u.u64();
  finished.clear();
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string id = u.str();
    study::FinishedRun r;
    r.ok = u.u64() != 0;
    r.parameters = u.vec();
    finished.emplace(std::move(id), std::move(r));
  }
  return job;
}

/// The finished runs a job reads: those it needs, or every finished run of earlier phases.
study::FinishedRuns needed_runs(const study::SweepJob& job, const study::FinishedRuns& all,
                                const std::map<std::string, int>& phase_of) {
  study::FinishedRuns out;
  if (job.phase == 0) return out;
  if (!job.needs.empty()) {
    for (const std::string& id : job.needs)
      if (const auto it = all.find(id); it != all.end()) out.insert(*it);
    return out;
  }
  for (const auto& [id, run] : all)
    if (const auto p = phase_of.find(id); p != phase_of.end() && p->second < job.phase) out.insert({id, run});
  return out;
}

/// Runs one job on this rank and hands its record to `commit` (which may add the run file's
/// bytes to the result). Never throws for a failed fit (that is a failed record); a commit error
/// propagates.
Result run_job(const study::SweepJob& job, std::uint64_t index, search::Engine& engine,
               const study::FinishedRuns& finished, int rank,
               const std::function<void(io::RunRecord&&, Result&)>& commit) {
  const auto start = Clock::now();
  Result r;
  r.job = index;
  r.run_id = job.run_id;
  io::RunRecord record;
  try {
    if (engine.stop_requested()) throw search::Stopped();
    record = job.run(engine, finished);
  } catch (const search::Stopped&) {
    r.stopped = true;
  }
  if (!r.stopped) {
    record.rank = rank;
    r.ok = record.status == io::RunStatus::Ok && std::isfinite(record.best_distance);
    r.fit = record.cell.role == io::RunRole::Fit;
    r.distance = record.best_distance;
    r.parameters = record.best_parameters;
    commit(std::move(record), r);
  }
  r.busy = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

/// A rank other than 0 commits itself: into the shared ARCHIVE.runs/, or into runs_dir with the
/// file's bytes in the result for rank 0.
Result run_here(const study::StudyConfig& study, const study::SweepJob& job, std::uint64_t index,
                search::Engine& engine, const study::FinishedRuns& finished, const MpiSweepOptions& options,
                int rank) {
  return run_job(job, index, engine, finished, rank, [&](io::RunRecord&& record, Result& r) {
    if (options.runs_dir.empty()) {
      io::commit_run(io::runs_folder(study.output), record);
    } else {
      io::commit_run(options.runs_dir, record);
      r.file = io::read_file_bytes(io::run_file(options.runs_dir, record.run_id));
    }
  });
}

/// Every rank resolves the sources; a failure anywhere is agreed on and reported once by rank 0
/// as "rank R on HOST: message" (the lowest failing rank's), every rank throwing.
std::vector<study::TrainingGroup> resolve_collectively(const MpiSession& s, const study::StudyConfig& study) {
  std::vector<study::TrainingGroup> groups;
  bool failed = false;
  std::string error;
  int kind = 0;  // on the wire: static_cast<int>(ErrorKind)
  try {
    groups = study::resolve_training_groups(study);
  } catch (const std::exception& e) {
    failed = true, error = e.what(), kind = static_cast<int>(error_kind(e));
  } catch (...) {
    // Every rank must reach the collective below, whatever this one threw.
    failed = true, error = "an unknown exception", kind = static_cast<int>(ErrorKind::Internal);
  }
  int mine = failed ? s.rank() : s.size(), first = s.size();
  check(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce");
  if (first == s.size()) return groups;
  // The first failing rank's message and kind go to everyone.
  int len = static_cast<int>(error.size());
  check(MPI_Bcast(&len, 1, MPI_INT, first, MPI_COMM_WORLD), "MPI_Bcast");
  check(MPI_Bcast(&kind, 1, MPI_INT, first, MPI_COMM_WORLD), "MPI_Bcast");
  std::string message = s.rank() == first ? error : std::string(static_cast<std::size_t>(len), '\0');
  check(MPI_Bcast(message.data(), len, MPI_CHAR, first, MPI_COMM_WORLD), "MPI_Bcast");
  const auto error_kind_sent = static_cast<ErrorKind>(kind);
  if (s.rank() != 0) throw QuietExit{exit_code(error_kind_sent)};
  const std::string line = "rank " + std::to_string(first) + " on " + s.hosts()[static_cast<std::size_t>(first)] +
                           ": " + message;
  switch (error_kind_sent) {
    case ErrorKind::Input:
      throw InputError(line);
    case ErrorKind::Failure:
      throw Failure(line);
    case ErrorKind::Internal:
      break;
  }
  throw InternalError(line);
}

/// A rank's job slots: as many jobs at once as its engine has threads, each on a thread of its
/// own that runs it in the shared engine (cells and their members nest there, as in a sweep
/// without MPI). Only the rank's main thread talks MPI; it starts jobs here and collects results.
class Slots {
 public:
  using Run = std::function<Result(std::uint64_t job, const study::FinishedRuns& needs)>;
  Slots(int count, Run run) : run_(std::move(run)) {
    for (int i = 0; i < count; ++i) threads_.emplace_back([this] { loop(); });
  }
  ~Slots() {
    {
      std::lock_guard lock(m_);
      quit_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : threads_) t.join();
  }
  int count() const { return static_cast<int>(threads_.size()); }
  void start(std::uint64_t job, study::FinishedRuns needs) {
    {
      std::lock_guard lock(m_);
      queue_.emplace_back(job, std::move(needs));
      ++busy_;
    }
    cv_.notify_all();
  }
  int busy() const {
    std::lock_guard lock(m_);
    return busy_;
  }
  /// Finished results (waiting up to `wait` for one when there are none yet).
  std::vector<Result> take(std::chrono::microseconds wait) {
    std::unique_lock lock(m_);
    if (done_.empty() && wait.count() > 0) done_cv_.wait_for(lock, wait, [&] { return !done_.empty(); });
    std::vector<Result> out(std::make_move_iterator(done_.begin()), std::make_move_iterator(done_.end()));
    done_.clear();
    busy_ -= static_cast<int>(out.size());
    return out;
  }

 private:
  void loop() {
    for (;;) {
      std::pair<std::uint64_t, study::FinishedRuns> job;
      {
        std::unique_lock lock(m_);
        cv_.wait(lock, [&] { return !queue_.empty() || quit_; });
        if (quit_) return;
        job = std::move(queue_.front());
        queue_.pop_front();
      }
      Result r;
      try {
        r = run_(job.first, job.second);
      } catch (const std::exception& e) {
        r = Result{};
        r.job = job.first;
        r.stopped = true;
        r.error = e.what();
      }
      {
        std::lock_guard lock(m_);
        done_.push_back(std::move(r));
      }
      done_cv_.notify_all();
    }
  }
  Run run_;
  mutable std::mutex m_;
  std::condition_variable cv_, done_cv_;
  std::deque<std::pair<std::uint64_t, study::FinishedRuns>> queue_;
  std::deque<Result> done_;
  int busy_ = 0;
  bool quit_ = false;
  std::vector<std::thread> threads_;
};

/// The work loop of a rank other than 0: its slots run jobs, its main thread talks to rank 0.
void worker(const MpiSession& s, const study::StudyConfig& study, const study::StudyPlan& plan,
            const MpiSweepOptions& options) {
  // One slot per engine thread, each an external caller of the engine: all its slots reserved.
  const int slot_count = search::Engine(options.threads).threads();
  search::Engine engine(options.threads, options.stop, slot_count);
  Slots slots(engine.threads(), [&](std::uint64_t index, const study::FinishedRuns& needs) {
    return run_here(study, plan.jobs[index], index, engine, needs, options, s.rank());
  });
  {
    Packer p;
    p.u64(static_cast<std::uint64_t>(slots.count()));
    send(0, kReady, p.data());
  }
  // Every job's outcome goes back, so rank 0 knows when nothing of ours runs.
  const auto report = [](const Result& r) {
    if (r.error.empty()) {
      send(0, kResult, r.pack());
    } else {
      Packer p;
      p.str(r.error);
      send(0, kError, p.data());  // rank 0 stops the study
    }
  };
  for (;;) {
    for (const Result& r : slots.take(std::chrono::microseconds(0))) report(r);
    int flag = 0;
    MPI_Status st;
    check(MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
    if (!flag) {
      // Nothing from rank 0. With every slot busy, rank 0 owes us nothing until we report (a job
      // comes only in answer to a result), so sleep until a job ends: a waking poller would take
      // CPU from the jobs of this node. Otherwise an answer is due soon: poll briefly.
      if (slots.busy() == slots.count()) {
        for (const Result& r : slots.take(std::chrono::microseconds(50'000))) report(r);
      } else if (slots.busy() > 0) {
        for (const Result& r : slots.take(std::chrono::microseconds(500))) report(r);
      } else {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      continue;
    }
    int tag = 0, from = 0;
    const std::vector<char> msg = receive(st, &tag, &from);
    if (tag == kStop) return;  // rank 0 sends it once no job of ours runs
    if (tag == kAck) {
      std::error_code ec;
      fs::remove(io::run_file(options.runs_dir, Unpacker(msg).str()), ec);  // rank 0 has committed it
      continue;
    }
    if (tag != kJob) throw Failure("MPI: rank " + std::to_string(s.rank()) + " got an unexpected message");
    study::FinishedRuns finished;
    const std::uint64_t index = unpack_job(msg, finished);
    if (index >= plan.jobs.size()) throw Failure("MPI: job index out of range");
    slots.start(index, std::move(finished));
  }
}

}  // namespace

MpiSession::MpiSession() {
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    throw Failure("MPI: this MPI library does not provide MPI_THREAD_FUNNELED");
  }
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "MPI_Comm_size");
  host_ = io::host_name();
  constexpr int kHost = 256;
  std::vector<char> mine(kHost, '\0'), all(static_cast<std::size_t>(kHost) * static_cast<std::size_t>(size_), '\0');
  std::memcpy(mine.data(), host_.data(), std::min<std::size_t>(host_.size(), kHost - 1));
  check(MPI_Allgather(mine.data(), kHost, MPI_CHAR, all.data(), kHost, MPI_CHAR, MPI_COMM_WORLD), "MPI_Allgather");
  for (int r = 0; r < size_; ++r) hosts_.emplace_back(all.data() + static_cast<std::size_t>(r) * kHost);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

namespace {

MpiSweepResult coordinate(MpiSession& s, const study::StudyConfig& study, const study::StudyPlan& plan,
                          const MpiSweepOptions& options, Clock::time_point start, bool& released);

[[noreturn]] void abort_all(const MpiSession& s, const char* what) {
  std::fprintf(stderr, "synergy: internal error on rank %d (%s): %s; ending every rank\n", s.rank(), s.host().c_str(),
               what);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 3);
  std::_Exit(3);
}

}  // namespace

MpiSweepResult run_study_mpi(MpiSession& s, study::StudyConfig study, const MpiSweepOptions& options) {
  const auto start = Clock::now();
  const std::vector<study::TrainingGroup> groups = resolve_collectively(s, study);
  const study::StudyPlan plan = study::plan_study(study, groups);
  if (s.rank() != 0) {
    try {
      worker(s, study, plan, options);
    } catch (const std::exception& e) {
      abort_all(s, e.what());  // rank 0 would wait for this rank forever
    }
    return {};
  }
  bool released = false;  // every other rank got kStop: an exception may propagate normally
  try {
    return coordinate(s, study, plan, options, start, released);
  } catch (const std::exception& e) {
    if (released) throw;
    abort_all(s, e.what());
  }
}

namespace {

MpiSweepResult coordinate(MpiSession& s, const study::StudyConfig& study, const study::StudyPlan& plan,
                          const MpiSweepOptions& options, Clock::time_point start, bool& released) {
  // ---- rank 0: the archive's writer, the coordinator (this thread) and a local worker thread.
  io::ArchiveWriterOptions wo;
  wo.resume = options.resume;
  std::optional<io::ArchiveWriter> writer;
  std::string setup_error;
  try {
    writer.emplace(study.output, study::study_provenance(study), wo);
    if (options.resume) study::check_resume(study, *writer);
    for (const study::TrainingGroup* g : plan.stored)
      for (const study::TrainingMotion& m : g->motions) writer->add_motion({m.id, m.captured});
  } catch (...) {
    // Let the workers go before failing.
    for (int r = 1; r < s.size(); ++r) {
      int tag = 0, from = 0;
      (void)receive_blocking(r, &tag, &from);
      send(r, kStop, {});
    }
    released = true;
    throw;
  }
  const std::vector<std::string> committed_list = writer->committed_runs();
  const std::set<std::string> committed(committed_list.begin(), committed_list.end());
  study::JobQueue queue(plan.jobs, committed);
  std::map<std::string, int> phase_of;
  for (const study::SweepJob& j : plan.jobs) phase_of[j.run_id] = j.phase;
  study::FinishedRuns finished;
  {
    // Runs committed before (--resume) that a later phase reads.
    int phases = 0;
    for (const study::SweepJob& j : plan.jobs) phases = std::max(phases, j.phase + 1);
    if (phases > 1 && !committed.empty()) {
      writer->flush();
      const io::ArchiveReader reader(study.output);
      for (const study::SweepJob& j : plan.jobs)
        if (j.phase + 1 < phases && committed.count(j.run_id)) {
          const io::RunSummary r = reader.summary(j.run_id);
          finished[j.run_id] = {r.status == io::RunStatus::Ok && std::isfinite(r.best_distance), r.best_parameters};
        }
    }
  }

  // Rank 0's own slots: jobs run there and go through the writer.
  // One slot per engine thread, each an external caller of the engine: all its slots reserved.
  const int slot_count = search::Engine(options.threads).threads();
  search::Engine engine(options.threads, options.stop, slot_count);
  Slots local(engine.threads(), [&](std::uint64_t index, const study::FinishedRuns& needs) {
    // Rank 0's own runs go through its writer.
    return run_job(plan.jobs[index], index, engine, needs, 0,
                   [&](io::RunRecord&& record, Result&) { writer->submit(std::move(record)); });
  });

  MpiSweepResult result;
  result.total = static_cast<int>(plan.jobs.size());
  result.skipped = static_cast<int>(queue.skipped());
  result.runs_per_rank.assign(static_cast<std::size_t>(s.size()), 0);
  result.busy_per_rank.assign(static_cast<std::size_t>(s.size()), 0.0);
  std::vector<int> free_slots(static_cast<std::size_t>(s.size()), 0);  // jobs each rank can take now
  int running_remote = 0;
  double work_done = 0, best = std::numeric_limits<double>::infinity();
  std::string fatal;  // a rank's commit failed
  std::int64_t handed = 0;
  const double work_todo = queue.work();
  auto last_progress = Clock::now();

  const auto record_result = [&](int rank, const Result& r) {
    const study::SweepJob& j = plan.jobs[r.job];
    queue.finish(r.job);
    result.busy_per_rank[static_cast<std::size_t>(rank)] += r.busy;
    if (r.stopped) return;
    ++result.done;
    ++result.runs_per_rank[static_cast<std::size_t>(rank)];
    if (!r.ok) ++result.failed;
    if (r.ok && r.fit) best = std::min(best, r.distance);
    work_done += j.cost;
    finished[j.run_id] = {r.ok, r.parameters};
  };
  const auto progress = [&](bool final_line) {
    if (options.quiet) return;
    const double sec = std::chrono::duration<double>(Clock::now() - start).count();
    const double eta = work_done > 0 ? (work_todo - work_done) * sec / work_done : NAN;
    std::string per_rank;
    for (int r = 0; r < s.size() && r < 8; ++r)
      per_rank += (r ? " " : "") + std::to_string(result.runs_per_rank[static_cast<std::size_t>(r)]);
    if (s.size() > 8) per_rank += " …";
    std::fprintf(stderr, "sweep: runs %d/%d (%d resumed), work %.0f%%, ETA %s, best %s cm, runs per rank [%s]%s\n",
                 result.done + result.skipped, result.total, result.skipped,
                 work_todo > 0 ? 100.0 * work_done / work_todo : 100.0, final_line ? "0s" : study::duration_text(eta).c_str(),
                 std::isfinite(best) ? std::to_string(best * 100).substr(0, 6).c_str() : "-", per_rank.c_str(),
                 result.failed ? (", " + std::to_string(result.failed) + " failed").c_str() : "");
  };
  const auto stop_requested = [&] { return (options.stop && options.stop->load()) || !fatal.empty(); };

  double handling = 0;  // seconds the coordinator spent on iterations that did something
  for (;;) {
    bool progressed = false;
    const auto iteration = Clock::now();
    // Results of rank 0's slots.
    for (const Result& r : local.take(std::chrono::microseconds(0))) {
      if (!r.error.empty() && fatal.empty()) fatal = "rank 0 on " + s.host() + ": " + r.error;
      record_result(0, r);
      progressed = true;
    }
    // Messages from the other ranks.
    for (;;) {
      int flag = 0;
      MPI_Status st;
      check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
      if (!flag) break;
      int tag = 0, from = 0;
      const std::vector<char> msg = receive(st, &tag, &from);
      progressed = true;
      if (tag == kReady) {
        free_slots[static_cast<std::size_t>(from)] += static_cast<int>(Unpacker(msg).u64());
      } else if (tag == kResult) {
        Result r = Result::unpack(msg);
        --running_remote;
        if (!r.stopped) {
          try {
            if (options.runs_dir.empty()) {
              writer->adopt(r.run_id);
            } else {
              io::commit_run_bytes(writer->folder(), r.run_id, r.file);
              writer->adopt(r.run_id);
              Packer p;
              p.str(r.run_id);
              send(from, kAck, p.data());
            }
          } catch (const std::exception& e) {
            if (fatal.empty()) fatal = e.what();
          }
        }
        record_result(from, r);
        ++free_slots[static_cast<std::size_t>(from)];
      } else if (tag == kError) {
        // A job whose commit failed: the study stops (its slot is not given back).
        --running_remote;
        if (fatal.empty())
          fatal = "rank " + std::to_string(from) + " on " + s.hosts()[static_cast<std::size_t>(from)] + ": " +
                  Unpacker(msg).str();
      }
    }
    // Hand out work: rank 0's slots first, then the others', largest ready job first.
    if (!stop_requested()) {
      for (int r = 0; r < s.size(); ++r) {
        for (;;) {
          const int room = r == 0 ? local.count() - local.busy() : free_slots[static_cast<std::size_t>(r)];
          if (room <= 0) break;
          const std::optional<std::size_t> next = queue.next();
          if (!next) break;
          study::FinishedRuns needs = needed_runs(plan.jobs[*next], finished, phase_of);
          ++handed;
          progressed = true;
          if (r == 0) {
            local.start(*next, std::move(needs));
          } else {
            send(r, kJob, pack_job(*next, needs));
            --free_slots[static_cast<std::size_t>(r)];
            ++running_remote;
          }
        }
      }
    }
    const bool nothing_running = running_remote == 0 && local.busy() == 0;
    if (nothing_running && (queue.done() || stop_requested())) break;
    if (nothing_running && queue.running() == 0 && queue.waiting() > 0)
      throw std::logic_error("MPI coordinator: " + std::to_string(queue.waiting()) + " jobs wait but none can start");
    if (progressed) handling += std::chrono::duration<double>(Clock::now() - iteration).count();
    if (std::chrono::duration<double>(Clock::now() - last_progress).count() >= options.progress_interval) {
      progress(false);
      last_progress = Clock::now();
    }
    if (!progressed) {
      // Wait a little for rank 0's own results instead of spinning: 1 ms at most, what a rank
      // that reported may wait for its next job (under 1% of a typical fit).
      for (const Result& r : local.take(std::chrono::microseconds(1000))) {
        if (!r.error.empty() && fatal.empty()) fatal = "rank 0 on " + s.host() + ": " + r.error;
        record_result(0, r);
      }
    }
  }
  // Every other rank waits for a job: release them.
  for (int r = 1; r < s.size(); ++r) send(r, kStop, {});
  released = true;
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  result.jobs_per_second = result.seconds > 0 ? static_cast<double>(handed) / result.seconds : 0;
  result.coordinator_seconds_per_job = handed > 0 ? handling / static_cast<double>(handed) : 0;
  double max_busy = 0, sum_busy = 0;
  for (const double b : result.busy_per_rank) max_busy = std::max(max_busy, b), sum_busy += b;
  result.balance = sum_busy > 0 ? max_busy / (sum_busy / s.size()) : 1.0;

  if (!fatal.empty()) {
    writer->flush();
    throw Failure(fatal + "; the runs committed so far stay, finish with --resume");
  }
  if (options.stop && options.stop->load()) {
    writer->flush();
    throw Failure("sweep stopped by a signal: " + std::to_string(result.done + result.skipped) + " of " +
                  std::to_string(result.total) + " runs committed; finish with --resume");
  }
  writer->set_cluster(s.size(), s.hosts());
  writer->finish();
  progress(true);
  return result;
}

}  // namespace

}  // namespace synergy::cluster
