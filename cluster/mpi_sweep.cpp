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
#include <synergy/archive/archive.hpp>
#include <synergy/study/runner.hpp>
#include <synergy/study/sources.hpp>
#include <synergy/study/sweep.hpp>

namespace synergy::cluster {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Message tags.
constexpr int kReady = 1;   // worker → 0: its slot count (it wants that many jobs)
constexpr int kResult = 2;  // worker → 0: a finished job (pack_result), then wants the next
constexpr int kJob = 3;     // 0 → worker: a job (index + the finished runs it needs)
constexpr int kStop = 4;    // 0 → worker: no more work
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

/// A finished job on the wire: what the runner needs of it (study::JobResult less the record,
/// which stays on the rank that committed it).
std::vector<char> pack_result(const study::JobResult& r) {
  Packer p;
  p.u64(r.index);
  p.u64(r.stopped);
  p.f64(r.busy_seconds);
  p.str(r.outcome.run_id);
  p.u64(r.outcome.ok);
  p.u64(r.outcome.fit);
  p.f64(r.outcome.distance);
  p.vec(r.outcome.parameters);
  p.bytes(r.file);
  p.str(r.error);
  return p.data();
}

study::JobResult unpack_result(const std::vector<char>& b, int rank) {
  Unpacker u(b);
  study::JobResult r;
  r.index = u.u64();
  r.stopped = u.u64() != 0;
  r.busy_seconds = u.f64();
  r.outcome.run_id = u.str();
  r.outcome.ok = u.u64() != 0;
  r.outcome.fit = u.u64() != 0;
  r.outcome.distance = u.f64();
  r.outcome.parameters = u.vec();
  r.file = u.bytes();
  r.error = u.str();
  r.rank = rank;
  return r;
}

std::vector<char> pack_job(const study::Assignment& a) {
  Packer p;
  p.u64(a.index);
  p.u64(a.needs.size());
  for (const auto& [id, run] : a.needs) {
    p.str(id);
    p.u64(run.ok);
    p.vec(run.parameters);
  }
  return p.data();
}

study::Assignment unpack_job(const std::vector<char>& b) {
  Unpacker u(b);
  study::Assignment a;
  a.index = u.u64();
  const std::uint64_t n = u.u64();
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string id = u.str();
    study::FinishedRun r;
    r.ok = u.u64() != 0;
    r.parameters = u.vec();
    a.needs.emplace(std::move(id), std::move(r));
  }
  return a;
}

/// Runs `body` on every rank; a failure anywhere is agreed on and reported once by rank 0 as
/// "rank R on HOST: message" (the lowest failing rank's, with its kind), every rank throwing
/// (QuietExit on ranks other than 0).
template <class F>
void collectively(const MpiSession& s, F&& body) {
  std::string error;
  int kind = 0;  // ErrorKind + 1; 0: none
  try {
    body();
  } catch (const std::exception& e) {
    error = e.what();
    kind = static_cast<int>(error_kind(e)) + 1;
  } catch (...) {
    // Every rank must reach the collective below, whatever this one threw.
    error = "an unknown exception";
    kind = static_cast<int>(ErrorKind::Internal) + 1;
  }
  int mine = kind == 0 ? s.size() : s.rank(), first = s.size();
  check(MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD), "MPI_Allreduce");
  if (first == s.size()) return;
  // The first failing rank's message and kind go to everyone.
  int len = static_cast<int>(error.size());
  check(MPI_Bcast(&len, 1, MPI_INT, first, MPI_COMM_WORLD), "MPI_Bcast");
  check(MPI_Bcast(&kind, 1, MPI_INT, first, MPI_COMM_WORLD), "MPI_Bcast");
  std::string message = s.rank() == first ? error : std::string(static_cast<std::size_t>(len), '\0');
  check(MPI_Bcast(message.data(), len, MPI_CHAR, first, MPI_COMM_WORLD), "MPI_Bcast");
  const auto k = static_cast<ErrorKind>(kind - 1);
  if (s.rank() != 0) throw QuietExit{exit_code(k)};
  const std::string line = "rank " + std::to_string(first) + " on " + s.hosts()[static_cast<std::size_t>(first)] +
                           ": " + message;
  if (k == ErrorKind::Input) throw InputError(line);
  if (k == ErrorKind::Failure) throw Failure(line);
  throw InternalError(line);
}

/// A rank's job slots: as many jobs at once as its engine has threads, each on a thread of its
/// own that runs it in the shared engine (cells and their members nest there, as in a sweep
/// without MPI). Only the rank's main thread talks MPI; it starts jobs here and collects results.
class Slots {
 public:
  using Run = std::function<study::JobResult(const study::Assignment&)>;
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
  Slots(const Slots&) = delete;
  Slots& operator=(const Slots&) = delete;
  int count() const { return static_cast<int>(threads_.size()); }
  void start(study::Assignment a) {
    {
      std::lock_guard lock(m_);
      queue_.push_back(std::move(a));
      ++busy_;
    }
    cv_.notify_all();
  }
  int busy() const {
    std::lock_guard lock(m_);
    return busy_;
  }
  /// Finished jobs, waiting up to `wait` for one when none is there.
  std::vector<study::JobResult> take(std::chrono::microseconds wait) {
    std::unique_lock lock(m_);
    if (done_.empty() && wait.count() > 0) done_cv_.wait_for(lock, wait, [this] { return !done_.empty(); });
    std::vector<study::JobResult> out(std::make_move_iterator(done_.begin()), std::make_move_iterator(done_.end()));
    done_.clear();
    busy_ -= static_cast<int>(out.size());
    return out;
  }

 private:
  void loop() {
    for (;;) {
      study::Assignment a;
      {
        std::unique_lock lock(m_);
        cv_.wait(lock, [this] { return quit_ || !queue_.empty(); });
        if (queue_.empty()) return;
        a = std::move(queue_.front());
        queue_.pop_front();
      }
      study::JobResult r;
      try {
        r = run_(a);
      } catch (const std::exception& e) {
        r = study::JobResult{};
        r.index = a.index;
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
  std::deque<study::Assignment> queue_;
  std::deque<study::JobResult> done_;
  int busy_ = 0;
  bool quit_ = false;
  std::vector<std::thread> threads_;
};

/// Slots of one engine of `threads` threads, each slot an external caller of the engine (all its
/// arena's slots reserved for them).
int slot_count(int threads) { return search::Engine(threads).threads(); }

/// Rank 0's executor: hands the runner's jobs to its own slots and to the other ranks, and gives
/// their results back to the runner. Only transport: the runner commits, counts and orders.
class MpiExecutor final : public study::JobExecutor {
 public:
  MpiExecutor(const MpiSession& s, const std::vector<study::SweepJob>& jobs, const MpiSweepOptions& options)
      : s_(s),
        engine_(options.sweep.threads, options.sweep.stop, slot_count(options.sweep.threads)),
        local_(engine_.threads(), [this, &jobs](const study::Assignment& a) { return study::run_job(jobs, a, engine_, 0); }),
        free_(static_cast<std::size_t>(s.size()), 0),
        heard_(static_cast<std::size_t>(s.size()), false),
        released_(static_cast<std::size_t>(s.size()), false) {
    heard_[0] = released_[0] = true;
  }

  void execute(study::JobBoard& board) override {
    for (;;) {
      bool progressed = false;
      const auto iteration = Clock::now();
      for (study::JobResult& r : local_.take(std::chrono::microseconds(0))) {
        progressed = true;
        finish_local(board, std::move(r));
      }
      progressed |= receive_all(board);
      if (!board.stopping()) progressed |= hand_out(board);
      // The board counts every job handed out, here and remote: none running after handing out
      // means done, stopped, or jobs that wait but none can start (run_jobs then says so).
      if (board.running() == 0) break;
      if (progressed) handling_ += std::chrono::duration<double>(Clock::now() - iteration).count();
      if (!progressed)
        // Wait a little for rank 0's own results instead of spinning: 1 ms at most, what a rank
        // that reported may wait for its next job (under 1% of a typical fit).
        for (study::JobResult& r : local_.take(std::chrono::microseconds(1000))) finish_local(board, std::move(r));
    }
  }

  /// Every other rank waits for a job or has not asked yet: let it go. Clean only when none runs
  /// a job (else run_study_mpi ends every rank).
  void release() noexcept override {
    try {
      for (int r = 1; r < s_.size(); ++r) {
        const auto i = static_cast<std::size_t>(r);
        if (released_[i]) continue;
        if (!heard_[i]) {
          int tag = 0, from = 0;
          (void)receive_blocking(r, &tag, &from);  // its kReady
        }
        send(r, kStop, {});
        released_[i] = true;
      }
      clean_ = running_remote_ == 0;
    } catch (...) {
      clean_ = false;
    }
  }

  bool released_cleanly() const { return clean_; }
  double coordinator_seconds() const { return handling_; }
  std::int64_t handed() const { return handed_; }

 private:
  void finish_local(study::JobBoard& board, study::JobResult r) {
    if (!r.error.empty()) r.error = "rank 0 on " + s_.host() + ": " + r.error;
    board.complete(std::move(r));
  }

  bool receive_all(study::JobBoard& board) {
    bool any = false;
    for (;;) {
      int flag = 0;
      MPI_Status st;
      check(MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
      if (!flag) return any;
      int tag = 0, from = 0;
      const std::vector<char> msg = receive(st, &tag, &from);
      any = true;
      const auto i = static_cast<std::size_t>(from);
      if (tag == kReady) {
        heard_[i] = true;
        free_[i] += static_cast<int>(Unpacker(msg).u64());
      } else if (tag == kResult) {
        study::JobResult r = unpack_result(msg, from);
        if (!r.error.empty()) r.error = "rank " + std::to_string(from) + " on " + s_.hosts()[i] + ": " + r.error;
        const bool streamed = !r.file.empty();
        const std::string id = r.outcome.run_id;
        --running_remote_;
        if (board.complete(std::move(r)) && streamed) {
          Packer p;
          p.str(id);
          send(from, kAck, p.data());
        }
        ++free_[i];
      } else {
        throw Failure("MPI: rank 0 got an unexpected message (tag " + std::to_string(tag) + ") from rank " +
                      std::to_string(from));
      }
    }
  }

  /// Rank 0's slots first, then the others', each job the runner's next.
  bool hand_out(study::JobBoard& board) {
    bool any = false;
    for (int r = 0; r < s_.size(); ++r) {
      const auto i = static_cast<std::size_t>(r);
      while ((r == 0 ? local_.count() - local_.busy() : free_[i]) > 0) {
        std::optional<study::Assignment> a = board.next();
        if (!a) return any;
        any = true;
        ++handed_;
        if (r == 0) {
          local_.start(std::move(*a));
        } else {
          send(r, kJob, pack_job(*a));
          --free_[i];
          ++running_remote_;
        }
      }
    }
    return any;
  }

  const MpiSession& s_;
  search::Engine engine_;
  Slots local_;
  std::vector<int> free_;     // jobs each rank can take now
  std::vector<bool> heard_;   // its kReady came
  std::vector<bool> released_;
  int running_remote_ = 0;
  double handling_ = 0;  // seconds of coordinator iterations that did something
  std::int64_t handed_ = 0;
  bool clean_ = true;
};

/// The work loop of a rank other than 0: its slots run jobs and commit them, its main thread
/// talks to rank 0.
void worker(const MpiSession& s, const study::StudyPlan& plan, const MpiSweepOptions& options,
            const archive::RankCommitter& committer) {
  search::Engine engine(options.sweep.threads, options.sweep.stop, slot_count(options.sweep.threads));
  Slots slots(engine.threads(), [&](const study::Assignment& a) {
    study::JobResult r = study::run_job(plan.jobs, a, engine, s.rank());
    if (r.record) {
      r.file = committer.commit(*r.record);  // a failure travels as the result's error
      r.record.reset();
    }
    return r;
  });
  {
    Packer p;
    p.u64(static_cast<std::uint64_t>(slots.count()));
    send(0, kReady, p.data());
  }
  // Every job's outcome goes back, so rank 0 knows when nothing of ours runs.
  const auto report = [](const study::JobResult& r) { send(0, kResult, pack_result(r)); };
  for (;;) {
    for (const study::JobResult& r : slots.take(std::chrono::microseconds(0))) report(r);
    int flag = 0;
    MPI_Status st;
    check(MPI_Iprobe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
    if (!flag) {
      // Nothing from rank 0. With every slot busy, rank 0 owes us nothing until we report (a job
      // comes only in answer to a result), so sleep until a job ends: a waking poller would take
      // CPU from the jobs of this node. Otherwise an answer is due soon: poll briefly.
      if (slots.busy() == slots.count()) {
        for (const study::JobResult& r : slots.take(std::chrono::microseconds(50'000))) report(r);
      } else if (slots.busy() > 0) {
        for (const study::JobResult& r : slots.take(std::chrono::microseconds(500))) report(r);
      } else {
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      continue;
    }
    int tag = 0, from = 0;
    const std::vector<char> msg = receive(st, &tag, &from);
    if (tag == kStop) return;  // rank 0 sends it once no job of ours runs
    if (tag == kAck) {
      committer.release(Unpacker(msg).str());  // rank 0 has committed it
      continue;
    }
    if (tag != kJob) throw Failure("MPI: rank " + std::to_string(s.rank()) + " got an unexpected message");
    study::Assignment a = unpack_job(msg);
    if (a.index >= plan.jobs.size()) throw Failure("MPI: job index out of range");
    slots.start(std::move(a));
  }
}

[[noreturn]] void abort_all(const MpiSession& s, const char* what) {
  std::fprintf(stderr, "synergy: internal error on rank %d (%s): %s; ending every rank\n", s.rank(), s.host().c_str(),
               what);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 3);
  std::_Exit(3);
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
  host_ = archive::host_name();
  constexpr int kHost = 256;
  std::vector<char> mine(kHost, '\0'), all(static_cast<std::size_t>(kHost) * static_cast<std::size_t>(size_), '\0');
  std::memcpy(mine.data(), host_.data(), std::min<std::size_t>(host_.size(), kHost - 1));
  check(MPI_Allgather(mine.data(), kHost, MPI_CHAR, all.data(), kHost, MPI_CHAR, MPI_COMM_WORLD), "MPI_Allgather");
  for (int r = 0; r < size_; ++r) hosts_.emplace_back(all.data() + static_cast<std::size_t>(r) * kHost);
}

MpiSession::~MpiSession() { MPI_Finalize(); }

MpiSweepResult run_study_mpi(MpiSession& s, study::StudyConfig study, const MpiSweepOptions& options) {
  std::vector<study::TrainingGroup> groups;
  collectively(s, [&] { groups = study::resolve_training_groups(study); });
  const study::StudyPlan plan = study::plan_study(study, groups);
  std::optional<archive::RankCommitter> committer;
  collectively(s, [&] {
    if (s.rank() != 0) committer.emplace(study.output, options.runs_dir);
  });
  if (s.rank() != 0) {
    try {
      worker(s, plan, options, *committer);
    } catch (const std::exception& e) {
      abort_all(s, e.what());  // rank 0 would wait for this rank forever
    }
    return {};
  }
  study::SweepOptions o = options.sweep;
  o.write_archive = true;
  o.append = false;
  o.ranks = s.size();
  o.hosts = s.hosts();
  MpiExecutor executor(s, plan.jobs, options);
  MpiSweepResult result;
  try {
    result.sweep = study::run_study(study, plan, o, &executor);
  } catch (const std::exception& e) {
    if (!executor.released_cleanly()) abort_all(s, e.what());  // a rank still runs a job
    throw;
  }
  result.coordinator_seconds_per_job =
      executor.handed() > 0 ? executor.coordinator_seconds() / static_cast<double>(executor.handed()) : 0.0;
  return result;
}

}  // namespace synergy::cluster
