#include <synergy/io/load_motion.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>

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

std::optional<LoadedCapture> load_capture(const std::string& path, const LoadOptions& o) {
  const std::string ext = file_extension(path);
  LoadedCapture out;
  if (ext == ".bvh") {
    out.format = "BVH";
    out.skeleton_path = path;
    out.capture = read_bvh(path, o.bvh);
  } else if (ext == ".amc") {
    out.format = "ASF/AMC";
    out.skeleton_path = o.skeleton.empty() ? find_skeleton_for_amc(path) : o.skeleton;
    const AsfSkeleton asf = read_asf(out.skeleton_path, o.asf);
    out.capture = read_amc(path, asf, o.amc);
  } else {
    return std::nullopt;
  }
  if (out.capture.motion.frames() < 1) throw IoError(where(path, 0, "no frames"));
  out.arm = find_arm(out.capture.skeleton, o.arm);
  return out;
}

std::vector<std::string> motion_formats() { return {"bvh", "amc", "hugmp", "synthetic", "csv"}; }

std::string motion_file_format(const std::string& path) {
  const std::string ext = file_extension(path);
  if (ext != ".bvh" && ext != ".amc" && ext != ".csv")
    throw IoError(where(path, 0, "unknown motion file type '" + ext + "' (expected .bvh, .amc or .csv)"));
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw IoError(where(path, 0, "not found (or not a file)"));
  if (ext == ".bvh") return "bvh";
  if (ext == ".amc") return "amc";
  if (ext == ".csv") {
    const std::string head = read_text_file(path).substr(0, 4096);
    if (looks_like_hugmp_csv(head)) return "hugmp";
    if (looks_like_synthetic_reaching(head)) return "synthetic";
    if (head.rfind("frame,time_s", 0) == 0) return "csv";
  }
  throw IoError(where(path, 1, "CSV is neither a synergy motion CSV, HuG-MP joint angles nor a synthetic reaching set"));
}

std::vector<Motion> load_any_motion(const std::string& path, const LoadOptions& options) {
  const std::string format = motion_file_format(path);
  if (format == "bvh" || format == "amc") {
    const auto c = load_capture(path, options);
    Motion m = extract_arm(c->capture, c->arm);
    m.tags["format"] = c->format;
    if (c->format == "ASF/AMC") m.tags["asf"] = c->skeleton_path;
    return {std::move(m)};
  }
  // Extension point: one branch per further format.
  if (format == "hugmp") return read_hugmp_file(path, options.hugmp);
  if (format == "synthetic") {
    std::vector<Motion> out;
    for (SegmentedMotion& t : read_synthetic_reaching_csv(path)) out.push_back(std::move(t.motion));
    return out;
  }
  Motion m = read_motion_csv(path);
  if (m.name.empty()) m.name = fs::path(path).stem().string();
  return {std::move(m)};
}

}  // namespace synergy::io
