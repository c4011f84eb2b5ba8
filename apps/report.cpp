#include "apps/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <tuple>
#include <set>

#include "apps/json.hpp"

namespace synergy::app {

using cli::JsonObject;
using cli::json_number;

namespace {

int model_rank(const std::string& m) {
  static const std::vector<std::string> paper{"SA", "SB", "SC", "SD"};
  const auto it = std::find(paper.begin(), paper.end(), m);
  return it == paper.end() ? 100 : static_cast<int>(it - paper.begin());
}

bool model_less(const std::string& a, const std::string& b) {
  return model_rank(a) != model_rank(b) ? model_rank(a) < model_rank(b) : a < b;
}

using Key = std::tuple<std::string, std::string, std::string>;  // model, ik, searcher

/// Paired reduction between two models on the training sets both have.
std::optional<Reduction> reduce(const std::map<Key, std::map<std::string, double>>& by_set, const std::string& ik,
                                const std::string& searcher, const std::string& from, const std::string& to) {
  const auto a = by_set.find({from, ik, searcher}), b = by_set.find({to, ik, searcher});
  if (a == by_set.end() || b == by_set.end()) return std::nullopt;
  Reduction r;
  r.from = from;
  r.to = to;
  r.ik = ik;
  double sa = 0, sb = 0;
  for (const auto& [set, d] : a->second) {
    const auto it = b->second.find(set);
    if (it == b->second.end()) continue;
    sa += d;
    sb += it->second;
    ++r.paired;
  }
  if (r.paired == 0 || sa <= 0) return std::nullopt;
  r.mean_from = sa / r.paired;
  r.mean_to = sb / r.paired;
  r.percent = 100.0 * (1.0 - r.mean_to / r.mean_from);
  return r;
}

std::string cm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", metres * 100.0);
  return buf;
}

std::string pct(double p) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.1f%%", -p);  // shown as the change: a reduction is negative
  return buf;
}

}  // namespace

Report build_report(const std::vector<io::RunSummary>& runs, const std::string& versus) {
  Report rep;
  std::map<Key, std::vector<double>> values;
  std::map<Key, int> failures;
  std::map<Key, std::map<std::string, double>> by_set;  // mean over seeds per training set
  std::map<Key, std::map<std::string, int>> by_set_n;
  for (const io::RunSummary& r : runs) {
    const Key key{r.cell.model, r.cell.ik, r.cell.searcher};
    ++rep.runs;
    if (r.status != io::RunStatus::Ok || !std::isfinite(r.best_distance)) {
      ++failures[key];
      ++rep.failed;
      values[key];
      continue;
    }
    values[key].push_back(r.best_distance);
    by_set[key][r.cell.training_set] += r.best_distance;
    ++by_set_n[key][r.cell.training_set];
  }
  for (auto& [key, sets] : by_set)
    for (auto& [set, total] : sets) total /= by_set_n[key][set];
  for (const auto& [key, v] : values) {
    DistanceStats s;
    std::tie(s.model, s.ik, s.searcher) = key;
    s.runs = static_cast<int>(v.size());
    s.failed = failures[key];
    if (!v.empty()) {
      s.min = *std::min_element(v.begin(), v.end());
      s.max = *std::max_element(v.begin(), v.end());
      double t = 0;
      for (const double x : v) t += x;
      s.mean = t / static_cast<double>(v.size());
    }
    rep.cells.push_back(s);
  }
  std::sort(rep.cells.begin(), rep.cells.end(), [](const DistanceStats& a, const DistanceStats& b) {
    if (a.searcher != b.searcher) return a.searcher < b.searcher;
    if (a.ik != b.ik) return a.ik < b.ik;
    return model_less(a.model, b.model);
  });
  std::set<std::pair<std::string, std::string>> ik_searchers;
  for (const auto& s : rep.cells) ik_searchers.insert({s.ik, s.searcher});
  for (const auto& [ik, searcher] : ik_searchers) {
    if (versus != "SA")
      if (auto r = reduce(by_set, ik, searcher, "SA", versus)) {
        r->label = ik + " (" + searcher + "): SA -> " + versus;
        rep.raw_vs_model.push_back(*r);
      }
    std::vector<std::string> models;
    for (const auto& s : rep.cells)
      if (s.ik == ik && s.searcher == searcher && s.runs > 0) models.push_back(s.model);
    for (size_t i = 1; i < models.size(); ++i)
      if (auto r = reduce(by_set, ik, searcher, models[i - 1], models[i])) {
        r->label = ik + " (" + searcher + "): " + models[i - 1] + " -> " + models[i];
        rep.model_sequence.push_back(*r);
      }
  }
  return rep;
}

void write_report_text(std::ostream& out, const Report& rep) {
  out << "runs: " << rep.runs << " (" << rep.failed << " failed)\n\n";
  out << "distance per model and optimiser (cm)\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-10s %-6s %-10s %5s %10s %10s %10s\n", "model", "ik", "searcher", "runs", "mean",
                "min", "max");
  out << line;
  for (const DistanceStats& s : rep.cells) {
    std::snprintf(line, sizeof line, "  %-10s %-6s %-10s %5d %10s %10s %10s%s\n", s.model.c_str(), s.ik.c_str(),
                  s.searcher.c_str(), s.runs, cm(s.mean).c_str(), cm(s.min).c_str(), cm(s.max).c_str(),
                  s.failed ? (" (" + std::to_string(s.failed) + " failed)").c_str() : "");
    out << line;
  }
  const auto table = [&](const char* title, const std::vector<Reduction>& rs) {
    if (rs.empty()) return;
    out << "\n" << title << " (paired training sets; change = mean(B)/mean(A) - 1)\n";
    for (const Reduction& r : rs) {
      std::snprintf(line, sizeof line, "  %-32s n=%-4d %9s -> %9s cm  %s\n", r.label.c_str(), r.paired,
                    cm(r.mean_from).c_str(), cm(r.mean_to).c_str(), pct(r.percent).c_str());
      out << line;
    }
  };
  table("raw IK (SA) against the synergy model", rep.raw_vs_model);
  table("each model against the previous one", rep.model_sequence);
}

void write_report_csv(std::ostream& out, const Report& rep) {
  out << "table,model,ik,searcher,runs,failed,mean_m,min_m,max_m,from,to,paired,mean_from_m,mean_to_m,reduction_percent\n";
  for (const DistanceStats& s : rep.cells)
    out << "distance," << s.model << ',' << s.ik << ',' << s.searcher << ',' << s.runs << ',' << s.failed << ','
        << json_number(s.mean) << ',' << json_number(s.min) << ',' << json_number(s.max) << ",,,,,,\n";
  const auto rows = [&](const char* name, const std::vector<Reduction>& rs) {
    for (const Reduction& r : rs)
      out << name << ",," << r.ik << ",,,,,,," << r.from << ',' << r.to << ',' << r.paired << ','
          << json_number(r.mean_from) << ',' << json_number(r.mean_to) << ',' << json_number(r.percent) << '\n';
  };
  rows("raw_vs_model", rep.raw_vs_model);
  rows("model_sequence", rep.model_sequence);
}

void write_report_json(std::ostream& out, const Report& rep) {
  std::string cells = "[", raw = "[", seq = "[";
  for (size_t i = 0; i < rep.cells.size(); ++i) {
    const DistanceStats& s = rep.cells[i];
    cells += (i ? "," : "") + JsonObject()
                                  .str("model", s.model)
                                  .str("ik", s.ik)
                                  .str("searcher", s.searcher)
                                  .integer("runs", s.runs)
                                  .integer("failed", s.failed)
                                  .num("mean_m", s.mean)
                                  .num("min_m", s.min)
                                  .num("max_m", s.max)
                                  .dump();
  }
  const auto list = [](std::string& dst, const std::vector<Reduction>& rs) {
    for (size_t i = 0; i < rs.size(); ++i)
      dst += (i ? "," : "") + JsonObject()
                                  .str("label", rs[i].label)
                                  .str("ik", rs[i].ik)
                                  .str("from", rs[i].from)
                                  .str("to", rs[i].to)
                                  .integer("paired", rs[i].paired)
                                  .num("mean_from_m", rs[i].mean_from)
                                  .num("mean_to_m", rs[i].mean_to)
                                  .num("reduction_percent", rs[i].percent)
                                  .dump();
  };
  list(raw, rep.raw_vs_model);
  list(seq, rep.model_sequence);
  out << JsonObject()
             .integer("runs", rep.runs)
             .integer("failed", rep.failed)
             .raw("distances", cells + "]")
             .raw("raw_vs_model", raw + "]")
             .raw("model_sequence", seq + "]")
             .dump()
      << "\n";
}

}  // namespace synergy::app
