#include <synergy/study/runner.hpp>
#include <synergy/study/fingerprint.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <oneapi/tbb/task_group.h>

#include <synergy/core/errors.hpp>
#include <synergy/search/parallel.hpp>
#include <synergy/study/schedule.hpp>

namespace synergy::study {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// The board of one run_jobs call: the queue, the results later jobs read, the counters progress
/// reports, and the writer every finished run goes to.
class Board final : public JobBoard {
 public:
  Board(const std::vector<SweepJob>& jobs, const std::set<std::string>& committed, FinishedRuns finished,
        archive::ArchiveWriter* writer, const SweepOptions& options)
      : jobs_(jobs), queue_(jobs, committed), finished_(std::move(finished)), writer_(writer), options_(options),
        start_(Clock::now()) {
    for (const SweepJob& j : jobs) phase_of_[j.run_id] = j.phase;
    const std::size_t ranks = static_cast<std::size_t>(std::max(1, options.ranks));
    runs_per_rank_.assign(ranks, 0);
    busy_per_rank_.assign(ranks, 0.0);
    progress_.total = static_cast<int>(jobs.size());
    progress_.skipped = static_cast<int>(queue_.skipped());
    progress_.work_todo = queue_.work();
    progress_.best_distance = std::numeric_limits<double>::infinity();
  }

  const std::vector<SweepJob>& jobs() const override { return jobs_; }
  /// Progress also counts the evaluations of running jobs begun in `engine` (local runs only).
  void count_evaluations(const search::Engine* engine) { engine_ = engine; }

  std::optional<Assignment> next() override {
    std::lock_guard lock(mutex_);
    if (stopping_locked()) return std::nullopt;
    const std::optional<std::size_t> job = queue_.next();
    if (!job) return std::nullopt;
    ++handed_;
    running_.insert(*job);
    return Assignment{*job, needed_runs(jobs_[*job])};
  }

  bool complete(JobResult r) override {
    if (r.index >= jobs_.size()) {
      fail(std::make_exception_ptr(std::logic_error("JobBoard::complete: job " + std::to_string(r.index) + " of " +
                                                    std::to_string(jobs_.size()))));
      return false;
    }
    // What the run evaluated, for the progress of the runs still going (snapshot).
    const double evaluations = r.record ? static_cast<double>(r.record->evaluations) : jobs_[r.index].evaluations;
    // The commit runs outside the board's lock: the writer's queue may make it wait.
    bool committed = false;
    if (!r.stopped && r.error.empty()) {
      try {
        if (r.record) {
          if (options_.on_record) {
            std::lock_guard lock(record_mutex_);
            options_.on_record(*r.record);
          }
          if (writer_) writer_->submit(std::move(*r.record));
        } else if (writer_ && !r.file.empty()) {
          writer_->adopt(r.outcome.run_id, r.file);
        } else if (writer_) {
          writer_->adopt(r.outcome.run_id);
        }
        committed = true;
      } catch (...) {
        fail(std::current_exception());
      }
    }
    std::lock_guard lock(mutex_);
    queue_.finish(r.index);
    running_.erase(r.index);
    credited_ += evaluations;
    const std::size_t rank = static_cast<std::size_t>(std::clamp(r.rank, 0, static_cast<int>(runs_per_rank_.size()) - 1));
    busy_per_rank_[rank] += r.busy_seconds;
    if (!r.error.empty() && !error_)
      error_ = std::make_exception_ptr(Failure(r.error + "; the runs committed so far stay, finish with --resume"));
    if (r.stopped || !r.error.empty()) return false;
    ++progress_.done;
    ++runs_per_rank_[rank];
    if (!r.outcome.ok) ++progress_.failed;
    if (r.outcome.ok && r.outcome.fit) progress_.best_distance = std::min(progress_.best_distance, r.outcome.distance);
    progress_.work_done += jobs_[r.index].cost;
    finished_[jobs_[r.index].run_id] = {r.outcome.ok, std::move(r.outcome.parameters)};
    return committed;
  }

  void fail(std::exception_ptr error) override {
    std::lock_guard lock(mutex_);
    if (!error_) error_ = std::move(error);
  }

  bool stopping() const override {
    std::lock_guard lock(mutex_);
    return stopping_locked();
  }

  bool finished() const override {
    std::lock_guard lock(mutex_);
    return queue_.running() == 0 && (queue_.done() || stopping_locked());
  }

  std::size_t running() const override {
    std::lock_guard lock(mutex_);
    return queue_.running();
  }

  SweepProgress snapshot() const {
    std::lock_guard lock(mutex_);
    SweepProgress p = progress_;
    p.seconds = seconds_since(start_);
    if (engine_) {
      // The runs going here: the evaluations they began, at their cost per evaluation, so the
      // work and ETA move within a long run (a fit is one run).
      double evaluations = 0, cost = 0;
      for (const std::size_t i : running_) evaluations += jobs_[i].evaluations, cost += jobs_[i].cost;
      if (evaluations > 0) {
        const double begun = static_cast<double>(engine_->evaluations()) - credited_;
        p.work_done = std::min(p.work_todo, p.work_done + std::clamp(begun, 0.0, evaluations) * cost / evaluations);
      }
    }
    if (runs_per_rank_.size() > 1) p.runs_per_rank = runs_per_rank_;
    return p;
  }
  std::exception_ptr error() const {
    std::lock_guard lock(mutex_);
    return error_;
  }
  std::size_t waiting() const {
    std::lock_guard lock(mutex_);
    return queue_.waiting();
  }
  std::int64_t handed() const {
    std::lock_guard lock(mutex_);
    return handed_;
  }
  std::vector<double> busy_per_rank() const {
    std::lock_guard lock(mutex_);
    return busy_per_rank_;
  }

 private:
  bool stopping_locked() const { return error_ || (options_.stop && options_.stop->load()); }

  /// The finished runs a job reads: those it needs, or every finished run of earlier phases.
  FinishedRuns needed_runs(const SweepJob& job) const {
    FinishedRuns out;
    if (job.phase == 0 && job.needs.empty()) return out;
    if (!job.needs.empty()) {
      for (const std::string& id : job.needs)
        if (const auto it = finished_.find(id); it != finished_.end()) out.insert(*it);
      return out;
    }
    for (const auto& [id, run] : finished_)
      if (const auto p = phase_of_.find(id); p != phase_of_.end() && p->second < job.phase) out.insert({id, run});
    return out;
  }

  const std::vector<SweepJob>& jobs_;
  mutable std::mutex mutex_;  // everything below, except the writer (thread-safe itself)
  std::mutex record_mutex_;   // on_record is called by one thread at a time
  JobQueue queue_;
  FinishedRuns finished_;
  std::map<std::string, int> phase_of_;
  archive::ArchiveWriter* writer_;
  const SweepOptions& options_;
  Clock::time_point start_;
  SweepProgress progress_;
  std::vector<int> runs_per_rank_;
  std::vector<double> busy_per_rank_;
  std::int64_t handed_ = 0;
  std::exception_ptr error_;
  const search::Engine* engine_ = nullptr;  // the local engine whose evaluations progress counts
  std::set<std::size_t> running_;           // jobs handed out and not yet complete
  double credited_ = 0;                     // evaluations of the completed ones
};

/// Reports progress from a thread of its own while the executor runs.
class Monitor {
 public:
  Monitor(const SweepOptions& options, const Board& board) {
    if (!options.progress) return;
    thread_ = std::thread([this, &options, &board] {
      std::unique_lock lock(mutex_);
      while (!cv_.wait_for(lock, std::chrono::duration<double>(options.progress_interval), [this] { return done_; }))
        options.progress(board.snapshot());
    });
  }
  ~Monitor() { stop(); }
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;
  void stop() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;
};

/// Resume and append: the captures the archive recorded must be unchanged, and every committed run
/// this study would make again must carry the fingerprint the study gives it now; such a run is
/// never taken as committed (nor a warm start) otherwise. Records the study's captures.
void check_fingerprints(const StudyConfig& study, const std::vector<SweepJob>& jobs,
                        const std::vector<io::FileDigest>& captures, archive::ArchiveWriter& writer,
                        const SweepOptions& options) {
  const std::vector<std::string> committed = writer.committed_runs();
  if (committed.empty()) return;
  const auto warn = [&](const std::string& line) {
    if (options.warning) options.warning(line);
    else std::cerr << line << "\n";
  };
  const std::vector<io::FileDigest>& recorded = writer.provenance().captures;
  if (!writer.provenance_missing() && !recorded.empty())
    if (const std::string change = capture_change(recorded, captures); !change.empty())
      throw io::IoError(study.output + ": --resume would mix runs made from different data: " + change +
                        "; resume with the captures the archive was made from, or write a new archive with --out");
  const std::set<std::string> ids(committed.begin(), committed.end());
  int unchecked = 0;
  for (const SweepJob& j : jobs) {
    if (!ids.count(j.run_id)) continue;
    const archive::Fingerprint f = writer.recorded_fingerprint(j.run_id);
    if (f.empty()) {
      ++unchecked;
      continue;
    }
    if (f == j.fingerprint) continue;
    const bool settings = f.settings != j.fingerprint.settings;
    throw io::IoError(writer.recorded_place(j.run_id) + ": committed under this run id, but made " +
                      (settings ? "under other run settings" : "from other captures") + " than this study's (" +
                      (settings ? "settings" : "data") + " fingerprint " +
                      (settings ? f.settings : f.data).substr(0, 12) + "…, this study's " +
                      (settings ? j.fingerprint.settings : j.fingerprint.data).substr(0, 12) +
                      "…): it is not taken as committed; move it away to run it again, or write a new archive with --out");
  }
  if (writer.provenance_missing() && unchecked > 0)
    throw io::IoError(archive::provenance_file(writer.folder()) + ": missing, and " + std::to_string(unchecked) +
                      " committed run" + (unchecked == 1 ? "" : "s") +
                      " carry no fingerprint to check them by (written before fingerprints): cannot tell which "
                      "settings they were made under; restore the file, or write a new archive with --out");
  if (unchecked > 0 || (recorded.empty() && !writer.provenance_missing()))
    warn(study.output + ": warning: written before study fingerprints: " +
         (unchecked > 0 ? std::to_string(unchecked) + " committed runs were resumed" : std::string("resumed")) +
         " without checking that their captures are unchanged");
  // Record what this study read: the recorded files, then any new ones.
  std::vector<io::FileDigest> all = writer.provenance_missing() ? std::vector<io::FileDigest>{} : recorded;
  std::set<std::string> seen;
  for (const io::FileDigest& f : all) seen.insert(f.path);
  for (const io::FileDigest& f : captures)
    if (seen.insert(f.path).second) all.push_back(f);
  writer.set_captures(std::move(all));
}

/// The results of committed runs (--resume) that jobs of this study read.
FinishedRuns committed_results(const StudyConfig& study, const std::vector<SweepJob>& jobs,
                               const std::set<std::string>& committed, archive::ArchiveWriter& writer) {
  FinishedRuns out;
  int phases = 0;
  std::set<std::string> needed;
  for (const SweepJob& j : jobs) {
    phases = std::max(phases, j.phase + 1);
    needed.insert(j.needs.begin(), j.needs.end());
  }
  std::vector<std::string> read;
  for (const SweepJob& j : jobs)
    if (committed.count(j.run_id) && (needed.count(j.run_id) || j.phase + 1 < phases)) read.push_back(j.run_id);
  if (read.empty()) return out;
  writer.flush();
  const archive::ArchiveReader reader(study.output);
  for (const std::string& id : read) {
    const archive::RunSummary r = reader.summary(id);
    out[id] = {r.status == archive::RunStatus::Ok && std::isfinite(r.best_distance), r.best_parameters};
  }
  return out;
}

}  // namespace

RunOutcome RunOutcome::of(const archive::RunRecord& record) {
  RunOutcome o;
  o.run_id = record.run_id;
  o.ok = record.status == archive::RunStatus::Ok && std::isfinite(record.best_distance);
  o.fit = record.cell.role == archive::RunRole::Fit;
  o.distance = record.best_distance;
  o.parameters = record.best_parameters;
  return o;
}

JobResult run_job(const std::vector<SweepJob>& jobs, const Assignment& a, search::Engine& engine, int rank) {
  const auto start = Clock::now();
  JobResult r;
  r.index = a.index;
  r.rank = rank;
  try {
    if (engine.stop_requested()) throw search::Stopped();
    r.record = jobs.at(a.index).run(engine, a.needs);
  } catch (const search::Stopped&) {
    r.stopped = true;
  }
  if (r.record) {
    r.record->rank = rank;
    r.record->fingerprint = jobs.at(a.index).fingerprint;
    r.outcome = RunOutcome::of(*r.record);
  }
  r.busy_seconds = seconds_since(start);
  return r;
}

void LocalExecutor::execute(JobBoard& board) {
  const std::size_t slots = static_cast<std::size_t>(std::max(1, engine_->threads()));
  engine_->execute([&] {
    oneapi::tbb::task_group group;
    std::mutex mutex;  // guards in_flight, so at most `slots` jobs run at once
    std::size_t in_flight = 0;
    std::function<void()> dispatch = [&] {
      for (;;) {
        std::shared_ptr<Assignment> a;
        {
          std::lock_guard lock(mutex);
          if (in_flight >= slots) return;
          std::optional<Assignment> next = board.next();
          if (!next) return;
          a = std::make_shared<Assignment>(std::move(*next));
          ++in_flight;
        }
        // oneTBB's own synchronisation is invisible to ThreadSanitizer: the edges spawn → task and
        // task → wait are told to it as parallel_indices tells them (search/parallel.hpp). The task
        // is made first (defer writes its captures), then published, then spawned.
        auto task = group.defer([&, a] {
          search::detail::happens_after(&search::detail::tsan_token);
          const search::detail::PublishOnExit publish;
          try {
            board.complete(run_job(board.jobs(), *a, *engine_, rank_));
          } catch (...) {
            board.fail(std::current_exception());  // a job that threw: a bug, the study stops
          }
          {
            std::lock_guard lock(mutex);
            --in_flight;
          }
          dispatch();  // the jobs this one made ready
        });
        search::detail::happens_before(&search::detail::tsan_token);
        group.run(std::move(task));
      }
    };
    dispatch();
    const search::detail::AcquireOnExit join;  // the tasks' writes are visible here, also on a throw
    group.wait();
  });
}

SweepResult run_jobs(const StudyConfig& study, const std::vector<const TrainingGroup*>& groups,
                     const std::vector<SweepJob>& jobs, const SweepOptions& options, JobExecutor* executor) {
  std::unique_ptr<search::Engine> engine;
  std::unique_ptr<LocalExecutor> local;
  if (!executor) {
    engine = std::make_unique<search::Engine>(options.threads, options.stop);
    local = std::make_unique<LocalExecutor>(*engine);
    executor = local.get();
  }
  // The executor's remote workers are let go however this ends.
  struct Release {
    JobExecutor* executor;
    ~Release() { executor->release(); }
  } release{executor};

  {
    std::set<std::string> ids;
    for (const SweepJob& j : jobs)
      if (!ids.insert(j.run_id).second) throw InputError("two jobs share the run id '" + j.run_id + "'");
  }
  std::unique_ptr<archive::ArchiveWriter> writer;
  std::set<std::string> committed;
  FinishedRuns finished;
  if (options.write_archive) {
    archive::ArchiveWriterOptions wo;
    wo.resume = options.resume || options.append;
    const std::vector<io::FileDigest> captures = study_captures(study, groups);
    archive::Provenance provenance = study_provenance(study);
    provenance.captures = captures;
    writer = std::make_unique<archive::ArchiveWriter>(study.output, provenance, wo);
    // The settings first (their refusal names the setting), then the runs themselves; only then is
    // anything recorded, so a refused resume leaves the archive's records as they were.
    const std::string extended = options.resume && !options.append ? check_resume(study, *writer) : std::string();
    check_fingerprints(study, jobs, captures, *writer, options);
    if (!extended.empty()) writer->set_resolved_config(extended);
    if (writer->provenance_missing()) writer->set_resolved_config(study.resolved_toml());
    for (const std::string& id : writer->committed_runs()) committed.insert(id);
    finished = committed_results(study, jobs, committed, *writer);
    for (const TrainingGroup* g : groups)
      for (const TrainingMotion& m : g->motions) writer->add_motion({m.id, m.captured});
  }

  Board board(jobs, committed, std::move(finished), writer.get(), options);
  board.count_evaluations(engine.get());
  {
    Monitor monitor(options, board);
    try {
      executor->execute(board);
    } catch (...) {
      board.fail(std::current_exception());
    }
    monitor.stop();
  }
  const SweepProgress progress = board.snapshot();
  if (const std::exception_ptr error = board.error()) {
    if (writer) try {
        writer->flush();  // what was committed stays
      } catch (...) {
      }
    std::rethrow_exception(error);
  }
  if (progress.done + progress.skipped < progress.total) {
    if (options.stop && options.stop->load()) {
      if (writer) writer->flush();
      throw search::Stopped("stopped: " + std::to_string(progress.done + progress.skipped) + " of " +
                            std::to_string(progress.total) + " runs committed; finish with --resume");
    }
    throw std::logic_error("run_jobs: " + std::to_string(board.waiting()) + " jobs wait but none can start");
  }

  SweepResult result;
  if (writer) {
    if (options.ranks > 0) writer->set_cluster(options.ranks, options.hosts);
    const auto merge_start = Clock::now();
    result.merge = writer->finish();
    result.merge_seconds = seconds_since(merge_start);
    result.archive_seconds = writer->stats().commit_seconds;
  }
  result.progress = board.snapshot();
  result.busy_per_rank = board.busy_per_rank();
  double max_busy = 0, sum_busy = 0;
  for (const double b : result.busy_per_rank) max_busy = std::max(max_busy, b), sum_busy += b;
  result.balance = sum_busy > 0 ? max_busy / (sum_busy / static_cast<double>(result.busy_per_rank.size())) : 1.0;
  result.jobs_per_second =
      result.progress.seconds > 0 ? static_cast<double>(board.handed()) / result.progress.seconds : 0.0;
  if (options.progress) options.progress(result.progress);
  return result;
}

std::string progress_line(const SweepProgress& p) {
  const double rate = p.seconds > 0 ? p.done / p.seconds : 0.0;
  const int todo = p.total - p.skipped;
  const double eta = p.work_done > 0 ? (p.work_todo - p.work_done) * p.seconds / p.work_done
                     : rate > 0      ? (todo - p.done) / rate
                                     : NAN;
  std::string line = "runs " + std::to_string(p.done + p.skipped) + "/" + std::to_string(p.total);
  if (p.skipped) line += " (" + std::to_string(p.skipped) + " resumed)";
  char buf[160];
  std::snprintf(buf, sizeof buf, ", %.2f runs/s, work %.0f%%, ETA %s, best ", rate,
                p.work_todo > 0 ? 100.0 * p.work_done / p.work_todo : 100.0,
                p.done == todo ? "0s" : duration_text(eta).c_str());
  line += buf;
  line += std::isfinite(p.best_distance) ? std::to_string(p.best_distance * 100).substr(0, 6) : "-";
  line += " cm";
  if (!p.runs_per_rank.empty()) {
    line += ", runs per rank [";
    for (std::size_t r = 0; r < p.runs_per_rank.size() && r < 8; ++r)
      line += (r ? " " : "") + std::to_string(p.runs_per_rank[r]);
    if (p.runs_per_rank.size() > 8) line += " …";
    line += "]";
  }
  if (p.failed) line += ", " + std::to_string(p.failed) + " failed";
  return line;
}

std::string check_resume(const StudyConfig& study, const archive::ArchiveWriter& writer) {
  const std::string& recorded = writer.provenance().resolved_config;
  const std::string current = study.resolved_toml();
  if (recorded == current) return {};
  StudyConfig previous;
  try {
    previous = parse_recorded_study(recorded, study.output + " (its recorded configuration)");
  } catch (const std::exception& e) {
    throw io::IoError(study.output + ": cannot compare this study's settings with those the archive recorded (" +
                      e.what() + "); resume it with the program that started it, or write a new archive with --out");
  }
  if (const std::string change = run_settings_change(previous, study); !change.empty())
    throw io::IoError(study.output + ": --resume would mix runs made under different settings: " + change +
                      "; resume with the settings the archive recorded, or write a new archive with --out");
  // The same runs, maybe more of them: record the extension (and keep the earlier records).
  std::string history;
  std::istringstream in(recorded);
  for (std::string line; std::getline(in, line) && line.rfind("# ", 0) == 0;) history += line + "\n";
  std::string added;
  for (const SweepAxis& axis : sweep_axes()) {
    const std::vector<AxisValue> before = axis_values(previous, axis);
    for (const AxisValue& v : axis_values(study, axis))
      if (std::find(before.begin(), before.end(), v) == before.end())
        added += std::string(added.empty() ? "" : ", ") + axis.attribute + " " + v.text;
  }
  std::string note = "resumed " + archive::utc_now();
  for (const std::string& o : study.overrides) note += "; " + o;
  if (!added.empty()) note += "; cells added: " + added;
  StudyConfig extended = study;
  extended.overrides.clear();
  return history + "# " + note + "\n" + extended.resolved_toml();
}

archive::Provenance study_provenance(const StudyConfig& study) {
  archive::Provenance p = archive::current_provenance();
  p.study_file = study.text;
  p.resolved_config = study.resolved_toml();
  p.master_seed = study.seed;
  if (!study.data_root_origin.empty()) {  // a fit has none: its files are given one by one
    p.data_root = study.data_root;
    p.data_root_origin = study.data_root_origin;
  }
  return p;
}

std::string duration_text(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600, static_cast<int>(s) / 60 % 60);
  return buf;
}

}  // namespace synergy::study
