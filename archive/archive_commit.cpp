#include <synergy/archive/archive_commit.hpp>

#include <fcntl.h>
#include <sys/statvfs.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <mutex>
#include <utility>

#include <synergy/archive/archive_layout.hpp>
#include <synergy/archive/integrity.hpp>

namespace synergy::archive {
namespace fs = std::filesystem;
namespace {

std::mutex& hook_mutex() {
  static std::mutex m;
  return m;
}
// Shared, so that a stateful hook (counting steps) keeps its state across calls.
std::shared_ptr<std::function<void(std::string_view)>>& hook() {
  static std::shared_ptr<std::function<void(std::string_view)>> h;
  return h;
}

/// "STEP:N" from environment variable `name`: {STEP, N}, or {"", 0} when unset or malformed.
std::pair<std::string, long> env_step_count(const char* name) {
  const char* v = std::getenv(name);
  if (!v) return {};
  const std::string s = v;
  const size_t colon = s.rfind(':');
  if (colon == std::string::npos || colon == 0) return {};
  return {s.substr(0, colon), std::strtol(s.c_str() + colon + 1, nullptr, 10)};
}

struct EnvKill {
  std::string step;
  long at = 0;
  long seen = 0;
};
EnvKill& env_kill() {
  static EnvKill k = [] {
    auto [step, at] = env_step_count("SYNERGY_ARCHIVE_KILL_AT");
    return EnvKill{std::move(step), at, 0};
  }();
  return k;
}

struct WriteFailure {
  std::string step;
  long from = 0;  ///< the first write that fails; every later one fails too (a full disk stays full)
  int error = 0;
  long seen = 0;
};
WriteFailure& write_failure() {
  static WriteFailure w = [] {
    auto [step, from] = env_step_count("SYNERGY_ARCHIVE_ENOSPC_AT");
    return WriteFailure{std::move(step), from, from > 0 ? ENOSPC : 0, 0};
  }();
  return w;
}

/// The errno an injected failure gives the write of STEP, or 0.
int injected_write_error(const std::string& step) {
  std::lock_guard lock(hook_mutex());
  WriteFailure& w = write_failure();
  if (w.from <= 0 || w.step != step) return 0;
  return ++w.seen >= w.from ? w.error : 0;
}

/// Writes all of `bytes` to a new file `path`, checking every write, the fsync and the close.
/// Errors name `final_path`, the file the user knows, and the temporary file written.
void write_bytes(const std::string& path, const std::string& final_path, const std::vector<char>& bytes,
                 const std::string& step, bool sync) {
  const std::string temp = " (its temporary file " + fs::path(path).filename().string() + ")";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw io::WriteError(final_path + ": cannot create" + temp + ": " + std::strerror(errno));
  auto fail = [&](const std::string& what, int e) {
    ::close(fd);
    throw io::WriteError(final_path + ": " + what + temp + ": " + std::strerror(e));
  };
  if (const int e = injected_write_error(step)) fail("cannot write " + std::to_string(bytes.size()) + " bytes", e);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("cannot write " + std::to_string(bytes.size()) + " bytes", errno);
    if (n == 0) fail("cannot write " + std::to_string(bytes.size()) + " bytes", EIO);
    done += static_cast<std::size_t>(n);
  }
  if (sync && ::fsync(fd) != 0) fail("fsync failed", errno);
  if (::close(fd) != 0) throw io::WriteError(final_path + ": close failed" + temp + ": " + std::strerror(errno));
}

/// Commits the file image `bytes` as FOLDER/final_name: free space checked, a temporary file
/// written with checked writes, fsync'd, renamed into place, and FOLDER fsync'd.
void commit_image(const std::string& folder, const std::string& final_name, const std::vector<char>& bytes,
                  const std::string& step, const CommitOptions& options) {
  check_free_space(folder, bytes.size());
  const std::string tmp = temporary_name(folder, final_name);
  std::error_code ec;
  try {
    write_bytes(tmp, (fs::path(folder) / final_name).string(), bytes, step, options.sync);
    fault(step + ":written");
    fault(step + ":synced");
    rename_into_place(tmp, (fs::path(folder) / final_name).string());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fault(step + ":renamed");
  if (options.sync) sync_path(folder, true);
  fault(step + ":committed");
}

/// Builds FOLDER/final_name in memory with `write` and commits it (commit_image).
template <typename WriteFn>
void commit_file(const std::string& folder, const std::string& final_name, const std::string& step,
                 const CommitOptions& options, WriteFn&& write, std::string_view fingerprint = {}) {
  fault(step + ":begin");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw io::IoError(folder + ": cannot create the folder: " + ec.message());
  std::vector<char> image;
  {
    h5::File f = h5::File::create_image((fs::path(folder) / final_name).string());
    fault(step + ":open");
    write(f);
    image = f.close_to_image(fingerprint);
  }
  commit_image(folder, final_name, image, step, options);
}

std::vector<std::string> ids_with(const std::string& folder, const std::string& prefix) {
  std::vector<std::string> ids;
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return ids;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + 3 || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - 3, 3, ".h5") != 0)
      continue;
    std::string id = name.substr(prefix.size(), name.size() - prefix.size() - 3);
    if (validate_id(id).empty()) ids.push_back(std::move(id));
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

}  // namespace

void fault(std::string_view step) {
  std::shared_ptr<std::function<void(std::string_view)>> h;
  {
    std::lock_guard lock(hook_mutex());
    h = hook();
    EnvKill& e = env_kill();
    if (e.at > 0 && step == e.step && ++e.seen == e.at) raise(SIGKILL);
  }
  if (h && *h) (*h)(step);
}

void check_free_space(const std::string& folder, std::size_t bytes) {
  struct statvfs st {};
  if (::statvfs(folder.c_str(), &st) != 0) return;  // no figure: the checked writes still catch a full disk
  const unsigned long long free_bytes = static_cast<unsigned long long>(st.f_bavail) * st.f_frsize;
  const unsigned long long need = bytes + kFreeSpaceMarginBytes;
  if (free_bytes < need)
    throw io::WriteError(folder + ": disk full: " + std::to_string(free_bytes / 1024) + " KiB free, " +
                  std::to_string(need / 1024) + " KiB needed to commit " + std::to_string(bytes / 1024) +
                  " KiB with a margin (free some space and resume)");
}

void set_archive_write_failure(const std::string& step, long from, int error) {
  std::lock_guard lock(hook_mutex());
  WriteFailure& w = write_failure();
  w = WriteFailure{step, from, error, 0};
}

void write_image(const std::string& folder, const std::string& final_name, const std::vector<char>& image,
                 const std::string& step, const CommitOptions& options) {
  commit_image(folder, final_name, image, step, options);
}

void sync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw io::WriteError(path + ": cannot open to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw io::WriteError(path + ": fsync failed: " + std::strerror(err));
}

std::string temporary_name(const std::string& folder, const std::string& final_name) {
  static std::atomic<long> counter{0};
  return (fs::path(folder) / (".tmp~" + host_name() + "~" + std::to_string(getpid()) + "~" +
                              std::to_string(counter.fetch_add(1)) + "~" + final_name))
      .string();
}

void rename_into_place(const std::string& from, const std::string& to) {
  if (std::rename(from.c_str(), to.c_str()) != 0)
    throw io::WriteError(to + ": cannot rename " + from + " into place: " + std::strerror(errno));
}

std::string run_file(const std::string& folder, const std::string& id) {
  return (fs::path(folder) / ("run-" + id + ".h5")).string();
}
std::string motion_file(const std::string& folder, const std::string& id) {
  return (fs::path(folder) / ("motion-" + id + ".h5")).string();
}
std::string provenance_file(const std::string& folder) { return (fs::path(folder) / "provenance.h5").string(); }

void set_archive_fault_hook(std::function<void(std::string_view)> h) {
  std::lock_guard lock(hook_mutex());
  hook() = h ? std::make_shared<std::function<void(std::string_view)>>(std::move(h)) : nullptr;
}

std::string runs_folder(const std::string& archive_path) { return archive_path + ".runs"; }

void commit_run(const std::string& folder, const RunRecord& run, const CommitOptions& options) {
  if (const std::string e = validate(run); !e.empty()) throw io::IoError(folder + ": " + e);
  commit_file(folder, "run-" + run.run_id + ".h5", "run", options, [&](const h5::File& f) {
    f.set_attr("format", "synergy-run");
    f.set_attr("format_version", kArchiveFormatVersion);
    write_run(f.create_group("runs"), run, options.datasets);
  }, run.fingerprint.text());
}

void commit_motion(const std::string& folder, const ReferenceMotion& motion, const CommitOptions& options) {
  if (const std::string e = validate_id(motion.id); !e.empty()) throw io::IoError(folder + ": motion " + e);
  commit_file(folder, "motion-" + motion.id + ".h5", "motion", options, [&](const h5::File& f) {
    f.set_attr("format", "synergy-motion");
    f.set_attr("format_version", kArchiveFormatVersion);
    write_motion(f.create_group("motions"), motion, options.datasets);
  });
}

void commit_provenance(const std::string& folder, const Provenance& provenance, const CommitOptions& options) {
  commit_file(folder, "provenance.h5", "provenance", options, [&](const h5::File& f) {
    write_provenance(f, provenance);
    f.set_attr("format", "synergy-provenance");
  });
}

std::vector<char> read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::IoError(path + ": cannot open: " + std::strerror(errno));
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw io::IoError(path + ": cannot read");
  return bytes;
}

void commit_run_bytes(const std::string& folder, const std::string& id, const std::vector<char>& bytes,
                      const CommitOptions& options) {
  if (const std::string e = validate_id(id); !e.empty()) throw io::IoError(folder + ": run " + e);
  const std::string final_name = "run-" + id + ".h5";
  const std::string name = (fs::path(folder) / final_name).string() + " (received)";
  fault("run:begin");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw io::IoError(folder + ": cannot create the folder: " + ec.message());
  // The bytes came from another process: they must be a sealed run file of exactly this run.
  if (const IntegrityCheck c = check_image(bytes); c.state != Integrity::kVerified)
    throw io::IoError(name + ": the received bytes are not a sealed synergy run file" +
                  (c.problem.empty() ? std::string() : " (" + c.problem + ")"));
  {
    const h5::File f = h5::File::open_image(name, bytes);
    if (!f.has_attr("format") || f.attr_string("format") != "synergy-run" || !f.has_group("runs"))
      throw io::IoError(name + ": the received bytes are not a synergy run file");
    const std::vector<std::string> runs = f.open_group("runs").children();
    if (runs.size() != 1 || runs.front() != id)
      throw io::IoError(name + ": the received run file does not hold exactly run '" + id + "'");
  }
  commit_image(folder, final_name, bytes, "run", options);
}

std::vector<std::string> committed_run_ids(const std::string& folder) { return ids_with(folder, "run-"); }
std::vector<std::string> committed_motion_ids(const std::string& folder) { return ids_with(folder, "motion-"); }

int remove_stale_temporaries(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return 0;
  const std::string host = host_name();
  int removed = 0;
  std::vector<fs::path> stale;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(".tmp~", 0) != 0) continue;
    const size_t a = name.find('~'), b = name.find('~', a + 1), c = name.find('~', b + 1);
    if (b == std::string::npos || c == std::string::npos || name.substr(a + 1, b - a - 1) != host) continue;
    const long pid = std::strtol(name.substr(b + 1, c - b - 1).c_str(), nullptr, 10);
    const bool alive = pid > 0 && pid != getpid() && (kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
    if (!alive) stale.push_back(entry.path());
  }
  for (const fs::path& p : stale)
    if (fs::remove(p, ec)) ++removed;
  return removed;
}

}  // namespace synergy::archive
