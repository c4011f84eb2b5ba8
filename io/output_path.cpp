#include <synergy/io/output_path.hpp>

#include <filesystem>
#include <utility>

#include <sys/stat.h>

namespace synergy::io {

namespace fs = std::filesystem;

namespace {

std::string canonical_of(const fs::path& p) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(p, ec);
  if (ec) return p.lexically_normal().string();
  fs::path c = fs::weakly_canonical(absolute, ec);
  if (ec) c = absolute.lexically_normal();
  std::string s = c.string();
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

/// The directory entry a rename into `path` replaces: its folder resolved, its name not.
std::string entry_of(const std::string& path) {
  const fs::path p(path);
  const fs::path name = p.filename();
  if (name.empty() || name == "." || name == "..") return canonical_of(p);
  return canonical_of(p.parent_path().empty() ? fs::path(".") : p.parent_path()) + "/" + name.string();
}

bool inside(const std::string& path, const std::string& folder) {
  return path == folder || (path.size() > folder.size() && path.compare(0, folder.size(), folder) == 0 &&
                            (folder == "/" || path[folder.size()] == '/'));
}

}  // namespace

OutputGuard::OutputGuard(std::string command, bool replace) : command_(std::move(command)), replace_(replace) {}

OutputGuard::Entry OutputGuard::describe(const std::string& path, bool tree, const std::string& what) {
  Entry e;
  e.path = path;
  e.canonical = canonical_of(path);
  e.tree = tree;
  e.what = what;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    e.exists = true;
    e.dev = static_cast<unsigned long long>(st.st_dev);
    e.ino = static_cast<unsigned long long>(st.st_ino);
  }
  return e;
}

void OutputGuard::input(const std::string& path, const std::string& what) {
  if (!path.empty()) inputs_.push_back(describe(path, false, what));
}

void OutputGuard::input_tree(const std::string& folder, const std::string& what) {
  if (!folder.empty()) inputs_.push_back(describe(folder, true, what));
}

void OutputGuard::refuse(const std::string& flag, const std::string& path, const std::string& problem) const {
  throw IoError(command_ + ": " + (flag.empty() ? "" : flag + " ") + path + ": " + problem);
}

void OutputGuard::check_inputs(const std::string& flag, const std::string& path) const {
  if (path.empty()) refuse(flag, path, "an empty file name");
  const Entry out = describe(path, false, "");
  const std::string entry = entry_of(path);
  const auto same = [&](const Entry& e) {
    return (e.exists && out.exists && e.dev == out.dev && e.ino == out.ino) || e.canonical == out.canonical ||
           e.canonical == entry;
  };
  for (const Entry& e : inputs_) {
    if (same(e)) refuse(flag, path, "is " + e.what + " (" + e.path + "); choose another output");
    if (e.tree && (inside(out.canonical, e.canonical) || inside(entry, e.canonical)))
      refuse(flag, path, "is inside " + e.what + " (" + e.path + "); choose another output");
  }
  for (const Entry& o : outputs_)
    if (same(o)) refuse(flag, path, "is also the " + (o.what.empty() ? std::string("other") : o.what) + " output");
}

void OutputGuard::output(const std::string& flag, const std::string& path) {
  check_inputs(flag, path);
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    struct stat target {};
    const bool resolves = ::stat(path.c_str(), &target) == 0;
    if (resolves && S_ISDIR(target.st_mode)) refuse(flag, path, "is a folder, expected a file");
    if (resolves && !S_ISREG(target.st_mode))
      refuse(flag, path, "exists and is not a regular file; choose another output");
    if (!replace_) refuse(flag, path, "exists already; pass --force to replace it");
  }
  outputs_.push_back(describe(path, false, flag.empty() ? std::string("OUT") : flag));
}

void OutputGuard::output_folder(const std::string& flag, const std::string& path) {
  check_inputs(flag, path);
  std::error_code ec;
  const fs::file_status s = fs::status(path, ec);
  if (fs::exists(s)) {
    if (!fs::is_directory(s)) refuse(flag, path, "is a file, expected a folder (the figures are written into it)");
    if (!replace_ && !fs::is_empty(path, ec))
      refuse(flag, path, "is a folder that is not empty; pass --force to replace the files written there");
  } else if (fs::is_symlink(fs::symlink_status(path, ec))) {
    refuse(flag, path, "is a dangling symbolic link, expected a folder");
  }
  Entry e = describe(path, true, flag);
  outputs_.push_back(std::move(e));
}

void OutputGuard::output_allowing_existing(const std::string& flag, const std::string& path) {
  check_inputs(flag, path);
  outputs_.push_back(describe(path, false, flag));
}

}  // namespace synergy::io
