#include "apps/cli_common.hpp"

#include <charconv>
#include <cmath>

#include <synergy/io/text_file.hpp>

namespace synergy::cli {

std::vector<double> parse_list(const std::string& text, const std::string& what) {
  std::vector<double> values;
  size_t pos = 0;
  while (pos <= text.size()) {
    size_t comma = text.find(',', pos);
    if (comma == std::string::npos) comma = text.size();
    std::string item = text.substr(pos, comma - pos);
    while (!item.empty() && item.front() == ' ') item.erase(item.begin());
    while (!item.empty() && item.back() == ' ') item.pop_back();
    double v = 0.0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || ec != std::errc() || ptr != item.data() + item.size() || !std::isfinite(v))
      throw UsageError(what + ": '" + item + "' is not a finite number (expected a comma-separated list)");
    values.push_back(v);
    pos = comma + 1;
  }
  return values;
}

void ChainArgs::add(CLI::App& app) {
  app.add_option("--chain", chain_file, "Chain file (synergy chain format); default: the paper's 7-DoF arm")
      ->check(CLI::ExistingFile);
  app.add_option("--arm-lengths", lengths,
                 "Default arm's segment lengths in metres: clavicle,upper_arm,forearm,hand (0.17,0.30,0.26,0.08)");
  app.add_flag("--left", left, "Default arm: left instead of right");
}

Chain ChainArgs::build() const {
  if (!chain_file.empty()) {
    if (!lengths.empty() || left) throw UsageError("--chain cannot be combined with --arm-lengths or --left");
    return parse_chain(io::read_text_file(chain_file, 1u << 20), chain_file);
  }
  ArmDimensions dims;
  dims.right = !left;
  if (!lengths.empty()) {
    const auto v = parse_list(lengths, "--arm-lengths");
    if (v.size() != 4) throw UsageError("--arm-lengths: expected 4 lengths, got " + std::to_string(v.size()));
    dims.clavicle = v[0];
    dims.upper_arm = v[1];
    dims.forearm = v[2];
    dims.hand = v[3];
  }
  if (const std::string e = dims.validate(); !e.empty()) throw UsageError("--arm-lengths: " + e);
  return default_arm_chain(dims);
}

void IkArgs::add(CLI::App& app) {
  app.add_option("--ik", name, "IK optimiser: JT, NJT, SVD, DLS or a registered name")->capture_default_str();
  app.add_option("--jt-gain", options.jt_gain, "JT gain λ")->capture_default_str();
  app.add_option("--njt-speed", options.njt_speed, "NJT joint-space speed ω (rad/s)")->capture_default_str();
  app.add_option("--svd-gain", options.svd_gain, "SVD gain λ (1/s)")->capture_default_str();
  app.add_option("--svd-min-singular", options.svd_min_singular, "SVD truncation σ_min (m/rad)")
      ->capture_default_str();
  app.add_option("--dls-gain", options.dls_gain, "DLS gain λ (1/s)")->capture_default_str();
  app.add_option("--dls-damping", options.dls_damping, "DLS damping μ (m)")->capture_default_str();
}

}  // namespace synergy::cli
