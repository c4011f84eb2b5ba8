#include <synergy/io/load_motion.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <utility>

#include <synergy/io/capture_format.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::io {

namespace fs = std::filesystem;

std::string file_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string find_skeleton_for_amc(const std::string& amc_path) {
  const fs::path amc(amc_path);
  const fs::path folder = amc.has_parent_path() ? amc.parent_path() : fs::path(".");
  const std::string stem = amc.stem().string();
  // HDM05 naming: HDM_<actor>_<motion>_<n>_<rate>.amc → HDM_<actor>.asf
  std::string hdm;
  if (stem.rfind("HDM_", 0) == 0) {
    const auto us = stem.find('_', 4);
    if (us != std::string::npos) hdm = stem.substr(0, us) + ".asf";
  }
  std::vector<fs::path> dirs{folder, folder / ".." / "asf"};
  std::error_code ec;
  for (const fs::path& d : dirs) {
    if (!hdm.empty() && fs::is_regular_file(d / hdm, ec)) return (d / hdm).lexically_normal().string();
  }
  for (const fs::path& d : dirs) {
    std::vector<fs::path> found;
    if (!fs::is_directory(d, ec)) continue;
    for (const auto& entry : fs::directory_iterator(d, ec))
      if (entry.is_regular_file(ec) && file_extension(entry.path().string()) == ".asf") found.push_back(entry.path());
    if (found.size() == 1) return found[0].lexically_normal().string();
    if (found.size() > 1)
      throw IoError(where(amc_path, 0, std::to_string(found.size()) + " ASF files in " + d.lexically_normal().string() +
                                           " and none named " + (hdm.empty() ? "after the AMC" : hdm) +
                                           ": give the skeleton with --skeleton FILE.asf"));
  }
  throw IoError(where(amc_path, 0, "no ASF skeleton found beside it or in ../asf/: give it with --skeleton FILE.asf"));
}

namespace {

/// The formats whose extensions include `ext`, in name order.
std::vector<std::pair<std::string, CaptureFormat>> formats_of(const std::string& ext) {
  std::vector<std::pair<std::string, CaptureFormat>> out;
  for (const std::string& name : capture_format_names()) {
    CaptureFormat f = capture_format(name);
    if (std::find(f.extensions.begin(), f.extensions.end(), ext) != f.extensions.end())
      out.emplace_back(name, std::move(f));
  }
  return out;
}

}  // namespace

std::optional<LoadedCapture> load_capture(const std::string& path, const LoadOptions& o) {
  for (const auto& [name, format] : formats_of(file_extension(path)))
    if (format.capture) return format.capture(path, o);
  return std::nullopt;
}

std::vector<std::string> motion_formats() { return capture_format_names(); }

std::string motion_file_format(const std::string& path) {
  const std::string ext = file_extension(path);
  const auto candidates = formats_of(ext);
  if (candidates.empty()) {
    std::vector<std::string> known;
    for (const std::string& name : capture_format_names())
      for (const std::string& e : capture_format(name).extensions)
        if (std::find(known.begin(), known.end(), e) == known.end()) known.push_back(e);
    std::sort(known.begin(), known.end());
    std::string list;
    for (size_t i = 0; i < known.size(); ++i)
      list += (i == 0 ? "" : i + 1 == known.size() ? " or " : ", ") + known[i];
    throw IoError(where(path, 0, "unknown motion file type '" + ext + "' (expected " + list + ")"));
  }
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw IoError(where(path, 0, "not found (or not a file)"));
  // A format that sniffs claims the files it recognises; one that does not, the rest.
  std::string head, fallback, tried;
  bool read = false;
  for (const auto& [name, format] : candidates) {
    if (!format.sniff) {
      if (fallback.empty()) fallback = name;
      continue;
    }
    if (!read) {
      head = read_text_file(path).substr(0, 4096);
      read = true;
    }
    if (format.sniff(head)) return name;
    tried += (tried.empty() ? "" : "; ") + name + " (" + format.summary + ")";
  }
  if (!fallback.empty()) return fallback;
  throw IoError(where(path, 1, "not a file of any format read from " + ext + " files: " + tried));
}

std::vector<Motion> load_any_motion(const std::string& path, const LoadOptions& options) {
  const std::string name = motion_file_format(path);
  const CaptureFormat format = capture_format(name);
  check_format_options(name, format, options.format_options);
  return format.read(path, options);
}

}  // namespace synergy::io
