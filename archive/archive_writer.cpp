#include <synergy/archive/archive_writer.hpp>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <set>

#include <sys/stat.h>

#include <synergy/archive/archive_layout.hpp>
#include <synergy/archive/integrity.hpp>
#include <synergy/core/errors.hpp>

namespace synergy::archive {
namespace fs = std::filesystem;

std::string ArchiveWriterOptions::validate() const {
  if (queue_capacity < 1) return "queue_capacity: 0: must be >= 1";
  if (const std::string e = commit.datasets.validate(); !e.empty()) return "commit.datasets." + e;
  return {};
}

ArchiveWriter::ArchiveWriter(std::string archive_path, Provenance provenance, ArchiveWriterOptions options)
    : archive_(resolve_archive_path(archive_path)),
      folder_(runs_folder(archive_)),
      lock_(archive_),
      provenance_(std::move(provenance)),
      options_(std::move(options)) {
  if (const std::string e = options_.validate(); !e.empty()) throw io::IoError(archive_ + ": writer options: " + e);
  std::error_code ec;
  const bool have_archive = fs::is_regular_file(archive_, ec);
  if (!options_.resume) {
    if (fs::exists(archive_, ec)) throw io::IoError(archive_ + ": exists (resume it or choose another output)");
    if (!committed_run_ids(folder_).empty())
      throw io::IoError(folder_ + ": holds committed runs of an earlier study (resume it or choose another output)");
  }
  created_folder_ = !fs::exists(folder_, ec);
  fs::create_directories(folder_, ec);
  if (ec) throw io::IoError(folder_ + ": cannot create the folder: " + ec.message());
  remove_stale_temporaries(folder_);
  for (const std::string& id : committed_run_ids(folder_)) {
    committed_.insert(id);
    recorded_[id] = Fingerprint::parse(archive::recorded_fingerprint(run_file(folder_, id)));
  }
  for (const std::string& id : committed_motion_ids(folder_)) motions_.insert(id);
  bool keep = false;
  if (options_.resume) {
    if (have_archive) {
      const h5::File f = h5::File::open_read(archive_, h5::StaleFiles::kProbe);
      if (f.has_group("runs")) {
        const h5::Group runs = f.open_group("runs");
        for (const std::string& id : runs.children())
          if (committed_.insert(id).second) {
            recorded_[id] = read_run_fingerprint(runs, id);
            in_archive_.insert(id);
          }
      }
      if (f.has_group("motions"))
        for (const std::string& id : f.open_group("motions").children()) motions_.insert(id);
      provenance_ = read_provenance(f);
      keep = true;
    }
    if (fs::is_regular_file(provenance_file(folder_), ec)) {
      provenance_ = read_provenance(h5::File::open_read(provenance_file(folder_)));
      keep = true;
    }
  }
  provenance_.end_time.clear();
  // Runs without their study's record: the caller checks them by their fingerprints before any
  // provenance is written (one written now would let a later resume trust them unchecked).
  provenance_missing_ = options_.resume && !keep && !committed_.empty();
  if (!keep && !provenance_missing_) commit_provenance(folder_, provenance_, options_.commit);
  if (options_.merge_on_finish && !have_archive) stage_ = std::make_unique<MergeStage>(archive_);
  thread_ = std::thread([this] { loop(); });
}

void ArchiveWriter::set_resolved_config(std::string resolved_config) {
  std::lock_guard lock(mutex_);
  provenance_.resolved_config = std::move(resolved_config);
  lock_.check();
  commit_provenance(folder_, provenance_, options_.commit);
  provenance_missing_ = false;
}

void ArchiveWriter::set_captures(std::vector<io::FileDigest> captures) {
  std::lock_guard lock(mutex_);
  provenance_.captures = std::move(captures);
}

Fingerprint ArchiveWriter::recorded_fingerprint(const std::string& run_id) const {
  const auto it = recorded_.find(run_id);
  return it == recorded_.end() ? Fingerprint{} : it->second;
}

std::string ArchiveWriter::recorded_place(const std::string& run_id) const {
  return in_archive_.count(run_id) ? archive_ + ", run " + run_id : run_file(folder_, run_id);
}

void ArchiveWriter::adopt(const std::string& run_id) {
  std::error_code ec;
  if (!fs::is_regular_file(run_file(folder_, run_id), ec))
    throw io::IoError(run_file(folder_, run_id) + ": a rank reported this run committed, but the file is not there "
                                              "(is ARCHIVE.runs/ on a filesystem every rank shares? else use --runs-dir)");
  std::lock_guard lock(mutex_);
  committed_.insert(run_id);
  ++stats_.runs;
}

void ArchiveWriter::adopt(const std::string& run_id, const std::vector<char>& file_bytes) {
  lock_.check();
  commit_run_bytes(folder_, run_id, file_bytes, options_.commit);
  adopt(run_id);
}

void ArchiveWriter::set_cluster(int ranks, const std::vector<std::string>& hosts) {
  std::lock_guard lock(mutex_);
  provenance_.ranks = std::max(provenance_.ranks, ranks);
  std::set<std::string> all(provenance_.hosts.begin(), provenance_.hosts.end());
  all.insert(hosts.begin(), hosts.end());
  provenance_.hosts.assign(all.begin(), all.end());
  lock_.check();
  commit_provenance(folder_, provenance_, options_.commit);
}

ArchiveWriter::~ArchiveWriter() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  if (thread_.joinable()) thread_.join();
  // A command refused before it committed a run (a resume that would mix runs, say) leaves no
  // runs folder of its own behind: what is in it (motions, provenance) it wrote itself.
  if (created_folder_ && !finished_ && stats_.runs == 0 && committed_run_ids(folder_).empty()) {
    std::error_code ec;
    fs::remove_all(folder_, ec);
  }
}

void ArchiveWriter::loop() {
  std::unique_lock lock(mutex_);
  for (;;) {
    changed_.wait(lock, [&] { return !queue_.empty() || stopping_; });
    if (queue_.empty()) return;
    Item item = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    changed_.notify_all();  // room in the queue
    std::exception_ptr error;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      lock_.check();  // a removed or replaced lock file: another writer may run, so stop
      if (item.is_run)
        commit_run(folder_, item.run, options_.commit);
      else
        commit_motion(folder_, item.motion, options_.commit);
    } catch (...) {
      error = std::current_exception();
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double staging = 0.0;
    if (!error && stage_) {
      // A cache of the consolidation: if it cannot take the record, finish() merges from the files.
      const auto s0 = std::chrono::steady_clock::now();
      try {
        if (item.is_run)
          stage_->add_run(item.run, options_.commit.datasets);
        else
          stage_->add_motion(item.motion, options_.commit.datasets);
      } catch (const std::exception&) {
        stage_.reset();
      }
      staging = std::chrono::duration<double>(std::chrono::steady_clock::now() - s0).count();
    }
    lock.lock();
    busy_ = false;
    if (error) {
      if (!error_) error_ = error;
      queue_.clear();
    } else if (item.is_run) {
      committed_.insert(item.run.run_id);
      ++stats_.runs;
      stats_.commit_seconds += seconds;
      stats_.max_commit_seconds = std::max(stats_.max_commit_seconds, seconds);
      stats_.stage_seconds += staging;
    } else {
      stats_.stage_seconds += staging;
      ++stats_.motions;
    }
    changed_.notify_all();
  }
}

void ArchiveWriter::rethrow_locked() const {
  if (error_) std::rethrow_exception(error_);
}

std::vector<std::string> ArchiveWriter::committed_runs() const {
  std::lock_guard lock(mutex_);
  return {committed_.begin(), committed_.end()};
}

bool ArchiveWriter::is_committed(const std::string& run_id) const {
  std::lock_guard lock(mutex_);
  return committed_.count(run_id) > 0;
}

void ArchiveWriter::add_motion(ReferenceMotion motion) {
  if (const std::string e = validate_id(motion.id); !e.empty()) throw io::IoError(folder_ + ": motion " + e);
  if (const std::string e = motion.motion.validate(); !e.empty())
    throw io::IoError(folder_ + ": motion '" + motion.id + "': " + e);
  std::unique_lock lock(mutex_);
  rethrow_locked();
  if (finished_) throw std::logic_error("ArchiveWriter::add_motion after finish()");
  if (!motions_.insert(motion.id).second) return;
  changed_.wait(lock, [&] { return queue_.size() < options_.queue_capacity || error_; });
  rethrow_locked();
  Item item;
  item.is_run = false;
  item.motion = std::move(motion);
  queue_.push_back(std::move(item));
  changed_.notify_all();
}

void ArchiveWriter::submit(RunRecord run) {
  if (const std::string e = validate(run); !e.empty()) throw io::IoError(folder_ + ": " + e);
  std::unique_lock lock(mutex_);
  rethrow_locked();
  if (finished_) throw std::logic_error("ArchiveWriter::submit after finish()");
  changed_.wait(lock, [&] { return queue_.size() < options_.queue_capacity || error_; });
  rethrow_locked();
  Item item;
  item.run = std::move(run);
  queue_.push_back(std::move(item));
  changed_.notify_all();
}

void ArchiveWriter::flush() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && !busy_) || error_; });
  rethrow_locked();
}

MergeSummary ArchiveWriter::finish() {
  flush();
  {
    std::lock_guard lock(mutex_);
    finished_ = true;
  }
  provenance_.end_time = utc_now();
  lock_.check();
  commit_provenance(folder_, provenance_, options_.commit);
  if (!options_.merge_on_finish) return {};
  MergeSummary merged = merge_archive(archive_, {}, options_.commit, stage_.get());
  stage_.reset();
  // Nothing is reported as done that is not stored.
  std::lock_guard lock(mutex_);
  const auto check = [&](const std::set<std::string>& known, const std::set<std::string>& stored, const char* what) {
    std::size_t missing = 0;
    std::string first;
    for (const std::string& id : known)
      if (!stored.count(id) && missing++ == 0) first = id;
    if (missing > 0)
      throw Failure(archive_ + ": " + std::to_string(missing) + " committed " + what + (missing == 1 ? "" : "s") +
                    " missing from the consolidated archive (first: " + first + "); was " + folder_ +
                    " changed while the study ran? The archive holds " + std::to_string(merged.runs) + " runs and " +
                    std::to_string(merged.motions) + " motions");
  };
  check(committed_, merged.run_ids, "run");
  check(motions_, merged.motion_ids, "motion");
  return merged;
}

ArchiveWriter::Stats ArchiveWriter::stats() const {
  std::lock_guard lock(mutex_);
  return stats_;
}

RankCommitter::RankCommitter(std::string archive_path, std::string own_folder, CommitOptions options)
    : shared_(runs_folder(archive_path)), own_(std::move(own_folder)), options_(std::move(options)) {
  if (own_.empty()) return;
  const auto resolved = [](const std::string& p) {  // symlinks, "..", a trailing "/" all resolved
    std::error_code ec;
    fs::path r = fs::weakly_canonical(fs::absolute(p), ec);
    if (!r.has_filename()) r = r.parent_path();
    return r;
  };
  // Equal, inside or holding it (the header says "by any name"): either way a rank's removal of
  // its copies would reach committed runs.
  const fs::path own = resolved(own_), shared = resolved(shared_);
  // By name, and by device and inode (a bind mount or another mount of the same folder has
  // another name): `inner` is `outer` or lies inside it when `outer` is `inner` or an ancestor.
  const auto same_inode = [](const fs::path& a, const fs::path& b) {
    struct stat sa {}, sb {};
    return ::stat(a.c_str(), &sa) == 0 && ::stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
  };
  const auto within = [&](const fs::path& inner, const fs::path& outer) {
    const auto [o, i] = std::mismatch(outer.begin(), outer.end(), inner.begin(), inner.end());
    if (o == outer.end()) return true;
    for (fs::path p = inner; !p.empty(); p = p.parent_path()) {
      if (same_inode(p, outer)) return true;
      if (p == p.parent_path()) break;
    }
    return false;
  };
  if (own == shared || same_inode(own, shared))
    throw io::IoError("--runs-dir " + own_ + ": is the archive's own runs folder " + shared_ +
                  " (a rank removes its copies once committed): give each rank a folder of its own");
  if (within(own, shared) || within(shared, own))
    throw io::IoError("--runs-dir " + own_ + ": " + (within(own, shared) ? "is inside" : "contains") +
                  " the archive's runs folder " + shared_ +
                  " (a rank removes its copies once committed): give each rank a folder of its own, apart from it");
}

std::vector<char> RankCommitter::commit(const RunRecord& run) const {
  if (own_.empty()) {
    commit_run(shared_, run, options_);
    return {};
  }
  commit_run(own_, run, options_);
  return read_file_bytes(run_file(own_, run.run_id));
}

void RankCommitter::release(const std::string& run_id) const {
  if (own_.empty()) return;
  std::error_code ec;
  fs::remove(run_file(own_, run_id), ec);
}

}  // namespace synergy::archive
