#include <synergy/study/view.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include <synergy/build_info.hpp>
#include <synergy/core/distance.hpp>
#include <synergy/core/errors.hpp>

namespace synergy::study {
namespace {

using nlohmann::json;

std::string floats(const std::vector<float>& v) { return base64(v.data(), v.size() * sizeof(float)); }

/// Positions frame-major (frame, point, xyz) as float32.
std::string positions_b64(const Motion& m) {
  std::vector<float> v;
  v.reserve(static_cast<std::size_t>(m.positions.size()));
  for (Eigen::Index c = 0; c < m.positions.cols(); ++c)
    for (int i = 0; i < 3; ++i) v.push_back(static_cast<float>(m.positions(i, c)));
  return floats(v);
}

std::string vector_b64(const Eigen::VectorXd& x) {
  std::vector<float> v(static_cast<std::size_t>(x.size()));
  for (Eigen::Index i = 0; i < x.size(); ++i) v[static_cast<std::size_t>(i)] = static_cast<float>(x[i]);
  return floats(v);
}

json roles_json(const Motion& m) {
  json r = json::array();
  for (const Role role : m.roles) r.push_back(std::string(role_name(role)));
  return r;
}

json motion_json(const Motion& m) {
  json j;
  j["name"] = m.name;
  j["rate_hz"] = m.rate_hz;
  j["frames"] = m.frames();
  j["roles"] = roles_json(m);
  j["positions"] = positions_b64(m);
  if (m.has_role(Role::EndEffector) && m.frames() > 1) j["speed"] = vector_b64(end_effector_speed(m));
  json tags = json::object();
  for (const auto& [k, v] : m.tags) tags[k] = v;
  j["tags"] = tags;
  return j;
}

}  // namespace

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string script_safe_json(std::string_view in) {
  std::string out;
  out.reserve(in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    const char c = in[i];
    if (c == '<') out += "\\u003c";
    else if (c == '>') out += "\\u003e";
    else if (c == '&') out += "\\u0026";
    else if (c == '\xE2' && i + 2 < in.size() && in[i + 1] == '\x80' && (in[i + 2] == '\xA8' || in[i + 2] == '\xA9')) {
      out += in[i + 2] == '\xA8' ? "\\u2028" : "\\u2029";
      i += 2;
    } else {
      out += c;
    }
  }
  return out;
}

std::string base64(const void* data, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (std::uint32_t{p[i]} << 16) | (std::uint32_t{p[i + 1]} << 8) | p[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i < size) {
    std::uint32_t v = std::uint32_t{p[i]} << 16;
    if (i + 1 < size) v |= std::uint32_t{p[i + 1]} << 8;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += i + 1 < size ? kAlphabet[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

ViewPage build_view_page(const archive::ArchiveReader& reader, const std::string& title, const ViewSelection& sel,
                         const std::string& bundle) {
  if (sel.max_runs < 1) throw InputError("--max-runs must be at least 1, got " + std::to_string(sel.max_runs));
  std::vector<std::string> ids = sel.runs;
  if (ids.empty()) ids = reader.run_ids();
  for (const std::string& id : ids)
    if (!reader.has_run(id)) throw InputError(title + ": no run '" + id + "' (see: synergy archive list)");
  const auto keep = [](const std::vector<std::string>& allowed, const std::string& v) {
    return allowed.empty() || std::find(allowed.begin(), allowed.end(), v) != allowed.end();
  };
  std::vector<std::string> chosen;
  for (const std::string& id : ids) {
    const archive::RunSummary s = reader.summary(id);
    if (keep(sel.models, s.cell.model) && keep(sel.iks, s.cell.ik)) chosen.push_back(id);
  }
  if (chosen.empty()) throw InputError(title + ": no run matches the selection");
  if (static_cast<int>(chosen.size()) > sel.max_runs)
    throw InputError(title + ": " + std::to_string(chosen.size()) + " runs selected, more than --max-runs " +
                     std::to_string(sel.max_runs) +
                     ": name runs (synergy archive list), narrow with --model, --ik or --motion, or raise --max-runs");
  std::vector<archive::RunRecord> runs;
  std::map<std::string, Motion> captured;
  for (const std::string& id : chosen) {
    runs.push_back(reader.run(id));
    for (const archive::SynthesisRecord& s : runs.back().syntheses)
      if (!captured.count(s.motion_id) && reader.has_motion(s.motion_id))
        captured.emplace(s.motion_id, reader.motion(s.motion_id).motion);
  }
  return build_view_page(runs, captured, title, sel, bundle);
}

ViewPage build_view_page(const std::vector<archive::RunRecord>& runs, const std::map<std::string, Motion>& captured_motions,
                         const std::string& title, const ViewSelection& sel, const std::string& bundle) {
  if (bundle.find("</script") != std::string::npos)
    throw InputError("viewer bundle contains \"</script\" and cannot be inlined");
  if (!(sel.max_megabytes > 0.0)) throw InputError("--max-mb must be > 0");
  if (runs.empty()) throw InputError(title + ": no run to show");

  ViewPage page;
  json doc;
  doc["format"] = "synergy-view-1";
  doc["title"] = title;
  doc["generator"] = std::string("synergy ") + build_info::kVersion;
  json runs_json = json::array();
  json motions = json::object();
  std::set<std::string> motion_ids;
  for (const archive::RunRecord& r : runs) {
    json j;
    j["id"] = r.run_id;
    j["model"] = r.cell.model;
    j["ik"] = r.cell.ik;
    j["searcher"] = r.cell.searcher;
    j["seed"] = r.cell.seed;
    j["training_set"] = r.cell.training_set;
    j["role"] = std::string(archive::run_role_name(r.cell.role));
    j["status"] = std::string(archive::run_status_name(r.status));
    j["message"] = r.message;
    if (std::isfinite(r.best_distance)) j["distance_m"] = r.best_distance;
    j["evaluations"] = r.evaluations;
    json params = json::array();
    for (Eigen::Index k = 0; k < r.best_parameters.size(); ++k) {
      const std::string name = static_cast<std::size_t>(k) < r.parameter_names.size()
                                   ? r.parameter_names[static_cast<std::size_t>(k)]
                                   : "p" + std::to_string(k + 1);
      params.push_back(json::array({name, r.best_parameters[k]}));
    }
    j["parameters"] = params;
    json syn = json::array();
    for (const archive::SynthesisRecord& s : r.syntheses) {
      if (!sel.motion.empty() && s.motion_id != sel.motion) continue;
      json sj = motion_json(s.motion);
      sj["motion"] = s.motion_id;
      if (std::isfinite(s.distance)) sj["distance_m"] = s.distance;
      sj["stop_reason"] = s.stop_reason;
      sj["held_from_frame"] = s.held_from_frame;
      json targets = json::array();
      for (const SubMovement& t : s.task.targets)
        targets.push_back({{"target", {t.target.x(), t.target.y(), t.target.z()}}, {"begin_frame", t.begin_frame}});
      sj["targets"] = targets;
      if (const auto c = captured_motions.find(s.motion_id); c != captured_motions.end()) {
        const Motion& captured = c->second;
        if (motion_ids.insert(s.motion_id).second) motions[s.motion_id] = motion_json(captured);
        try {
          sj["frame_distance"] = vector_b64(frame_distances(s.motion, captured));
        } catch (const InputError&) {
          // no common role: the page shows no distance curve for this synthesis
        }
      }
      syn.push_back(std::move(sj));
      ++page.syntheses;
    }
    j["syntheses"] = syn;
    runs_json.push_back(std::move(j));
  }
  doc["runs"] = runs_json;
  doc["motions"] = motions;
  page.runs = static_cast<int>(runs.size());
  page.motions = static_cast<int>(motion_ids.size());

  const std::string data = script_safe_json(doc.dump(-1, ' ', false, json::error_handler_t::replace));
  page.data_bytes = data.size();
  page.bundle_bytes = bundle.size();
  const std::string t = html_escape(title);
  page.html.reserve(data.size() + bundle.size() + 1024);
  page.html += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
               "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
               "<title>synergy view: " + t + "</title>\n</head>\n<body>\n"
               "<noscript>This page needs JavaScript (it draws the arms with WebGL).</noscript>\n"
               "<script id=\"synergy-data\" type=\"application/json\">";
  page.html += data;
  page.html += "</script>\n<script>\n";
  page.html += bundle;
  page.html += "\n</script>\n</body>\n</html>\n";
  const double mb = static_cast<double>(page.html.size()) / 1e6;
  if (mb > sel.max_megabytes) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MB", mb);
    throw InputError(title + ": the page would be " + buf + " for " + std::to_string(page.runs) + " runs and " +
                     std::to_string(page.syntheses) + " syntheses, more than --max-mb " +
                     std::to_string(static_cast<int>(sel.max_megabytes)) +
                     ": select fewer runs, or one motion with --motion");
  }
  return page;
}

}  // namespace synergy::study
