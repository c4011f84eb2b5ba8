#include <synergy/io/archive_commit.hpp>

#include <fcntl.h>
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

#include <synergy/io/archive_layout.hpp>

namespace synergy::io {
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

struct EnvKill {
  std::string step;
  long at = 0;
  long seen = 0;
};
EnvKill& env_kill() {
  static EnvKill k = [] {
    EnvKill e;
    if (const char* v = std::getenv("SYNERGY_ARCHIVE_KILL_AT")) {
      const std::string s = v;
      const size_t colon = s.rfind(':');
      if (colon != std::string::npos && colon > 0) {
        e.step = s.substr(0, colon);
        e.at = std::strtol(s.c_str() + colon + 1, nullptr, 10);
      }
    }
    return e;
  }();
  return k;
}

/// Writes FOLDER/final_name through a temporary file: write, close, fsync, rename, fsync FOLDER.
template <typename WriteFn>
void commit_file(const std::string& folder, const std::string& final_name, const std::string& step,
                 const CommitOptions& options, WriteFn&& write) {
  fault(step + ":begin");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder + ": cannot create the folder: " + ec.message());
  const std::string tmp = temporary_name(folder, final_name);
  try {
    {
      h5::File f = h5::File::create(tmp, true);
      fault(step + ":open");
      write(f);
      f.close();
    }
    fault(step + ":written");
    if (options.sync) sync_path(tmp, false);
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

void sync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw IoError(path + ": cannot open to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw IoError(path + ": fsync failed: " + std::strerror(err));
}

std::string temporary_name(const std::string& folder, const std::string& final_name) {
  static std::atomic<long> counter{0};
  return (fs::path(folder) / (".tmp~" + host_name() + "~" + std::to_string(getpid()) + "~" +
                              std::to_string(counter.fetch_add(1)) + "~" + final_name))
      .string();
}

void rename_into_place(const std::string& from, const std::string& to) {
  if (std::rename(from.c_str(), to.c_str()) != 0)
    throw IoError(to + ": cannot rename " + from + " into place: " + std::strerror(errno));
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
  if (const std::string e = validate(run); !e.empty()) throw IoError(folder + ": " + e);
  commit_file(folder, "run-" + run.run_id + ".h5", "run", options, [&](const h5::File& f) {
    f.set_attr("format", "synergy-run");
    f.set_attr("format_version", kArchiveFormatVersion);
    write_run(f.create_group("runs"), run, options.datasets);
  });
}

void commit_motion(const std::string& folder, const ReferenceMotion& motion, const CommitOptions& options) {
  if (const std::string e = validate_id(motion.id); !e.empty()) throw IoError(folder + ": motion " + e);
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
  if (!in) throw IoError(path + ": cannot open: " + std::strerror(errno));
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw IoError(path + ": cannot read");
  return bytes;
}

void commit_run_bytes(const std::string& folder, const std::string& id, const std::vector<char>& bytes,
                      const CommitOptions& options) {
  if (const std::string e = validate_id(id); !e.empty()) throw IoError(folder + ": run " + e);
  const std::string final_name = "run-" + id + ".h5";
  fault("run:begin");
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw IoError(folder + ": cannot create the folder: " + ec.message());
  const std::string tmp = temporary_name(folder, final_name);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw IoError(tmp + ": cannot create: " + std::strerror(errno));
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      out.close();
      if (!out) throw IoError(tmp + ": cannot write " + std::to_string(bytes.size()) + " bytes: " + std::strerror(errno));
    }
    fault("run:written");
    {
      // The bytes came from another process: they must be a run file of exactly this run.
      const h5::File f = h5::File::open_read(tmp);
      if (!f.has_attr("format") || f.attr_string("format") != "synergy-run" || !f.has_group("runs"))
        throw IoError(tmp + ": the received bytes are not a synergy run file");
      const std::vector<std::string> runs = f.open_group("runs").children();
      if (runs.size() != 1 || runs.front() != id)
        throw IoError(tmp + ": the received run file does not hold exactly run '" + id + "'");
    }
    if (options.sync) sync_path(tmp, false);
    fault("run:synced");
    rename_into_place(tmp, (fs::path(folder) / final_name).string());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fault("run:renamed");
  if (options.sync) sync_path(folder, true);
  fault("run:committed");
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

}  // namespace synergy::io
