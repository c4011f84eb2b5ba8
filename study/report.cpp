#include <synergy/study/report.hpp>

#include <synergy/study/bounds.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <set>
#include <tuple>

#include <nlohmann/json.hpp>

#include <synergy/core/controller.hpp>
#include <synergy/core/synergy_model.hpp>
#include <synergy/core/validation.hpp>
#include <synergy/io/csv_field.hpp>

namespace synergy::study {

namespace {

using Json = nlohmann::ordered_json;

/// A CSV field: the shortest text that reads back to the same double; null for non-finite values.
std::string csv_number(double x) { return std::isfinite(x) ? exact_number(x) : std::string("null"); }
/// A name as a CSV field (RFC 4180: quoted where it holds a comma, quote or line break).
std::string csv_text(std::string_view x) { return io::csv_field(x); }

int model_rank(const std::string& m) {
  static const std::vector<std::string> paper{"SA", "SB", "SC", "SD"};
  const auto it = std::find(paper.begin(), paper.end(), m);
  return it == paper.end() ? 100 : static_cast<int>(it - paper.begin());
}

/// A model label of speed-weighted fits ("SC+w0.05"), not the distance-only fits of a model.
bool speed_weighted(const std::string& label) { return label.find("+w") != std::string::npos; }

/// Models in the paper's order, then the others by name; a speed-weighted label ("SC+w0.05")
/// right after its model, by weight.
bool model_less(const std::string& a, const std::string& b) {
  const auto pa = a.find("+w"), pb = b.find("+w");
  const std::string ma = a.substr(0, pa), mb = b.substr(0, pb);
  if (ma != mb) return model_rank(ma) != model_rank(mb) ? model_rank(ma) < model_rank(mb) : ma < mb;
  const double wa = pa == std::string::npos ? 0.0 : std::strtod(a.c_str() + pa + 2, nullptr);
  const double wb = pb == std::string::npos ? 0.0 : std::strtod(b.c_str() + pb + 2, nullptr);
  return wa < wb;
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
  r.searcher = searcher;
  double sa = 0, sb = 0;
  std::vector<double> va, vb;
  for (const auto& [set, d] : a->second) {
    const auto it = b->second.find(set);
    if (it == b->second.end()) continue;
    sa += d;
    sb += it->second;
    va.push_back(d);
    vb.push_back(it->second);
    ++r.paired;
  }
  if (r.paired == 0 || sa <= 0) return std::nullopt;
  r.mean_from = sa / r.paired;
  r.mean_to = sb / r.paired;
  r.percent = 100.0 * (1.0 - r.mean_to / r.mean_from);
  r.test = stats::wilcoxon_signed_rank(va, vb);
  r.change = stats::bca_ratio_change(va, vb, 0.95, kBootstrapResamples, kBootstrapSeed);
  r.p_holm = r.test.p;
  return r;
}

/// Whether both models have runs under (ik, searcher) but on no common training set.
bool unpaired(const std::map<Key, std::map<std::string, double>>& by_set, const std::string& ik,
              const std::string& searcher, const std::string& from, const std::string& to) {
  const auto a = by_set.find({from, ik, searcher}), b = by_set.find({to, ik, searcher});
  if (a == by_set.end() || b == by_set.end() || a->second.empty() || b->second.empty()) return false;
  for (const auto& entry : a->second)
    if (b->second.count(entry.first)) return false;
  return true;
}

/// Whether model label `larger` contains `smaller` (SynergyModel::embed; labels of the same speed
/// weight), for a chain whose DoF count gives `larger` `count` parameters; false for models this
/// process does not know.
bool contains(const std::string& larger, const std::string& smaller, Eigen::Index count) {
  const auto plus_l = larger.find("+w"), plus_s = smaller.find("+w");
  const std::string wl = plus_l == std::string::npos ? "" : larger.substr(plus_l);
  const std::string ws = plus_s == std::string::npos ? "" : smaller.substr(plus_s);
  if (wl != ws) return false;
  try {
    const auto a = make_synergy_model(larger.substr(0, plus_l)), b = make_synergy_model(smaller.substr(0, plus_s));
    for (int n = 1; n <= 64; ++n)
      if (a->parameter_count(n) == count) return model_contains(*a, *b, n);
  } catch (const std::exception&) {
  }
  return false;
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

/// A p-value as text: two significant digits, "< 1e-300" where it underflows.
std::string p_text(double p) {
  if (p < 1e-300) return "< 1e-300";
  char buf[32];
  std::snprintf(buf, sizeof buf, "= %.2g", p);
  return buf;
}

/// "95% CI [-60.2%, -48.9%], Wilcoxon p = 0.0012 (Holm), r = -0.91: significant" (or "not
/// significant at 0.05"; "too few pairs for a test" under stats::kMinPairs).
std::string significance_text(const stats::Interval& change, const stats::Wilcoxon& test, double p_holm,
                              double alpha) {
  char buf[200];
  std::string out;
  if (std::isfinite(change.lo) && std::isfinite(change.hi)) {
    std::snprintf(buf, sizeof buf, "95%% CI [%+.1f%%, %+.1f%%]", 100 * change.lo, 100 * change.hi);
    out = buf;
  }
  if (test.too_few) return out + (out.empty() ? "" : ", ") + "too few pairs for a test";
  std::snprintf(buf, sizeof buf, "%sWilcoxon p %s (Holm), r = %+.2f: ", out.empty() ? "" : ", ", p_text(p_holm).c_str(),
                test.rank_biserial);
  out += buf;
  if (p_holm < alpha) return out + "significant";
  std::snprintf(buf, sizeof buf, "not significant at %g", alpha);
  return out + buf;
}
std::string significance_text(const Reduction& r, double alpha) {
  return significance_text(r.change, r.test, r.p_holm, alpha);
}

/// The test's name in CSV and JSON.
const char* test_name(const stats::Wilcoxon& t) {
  return t.too_few ? "too few pairs" : t.exact ? "wilcoxon exact" : "wilcoxon normal";
}
bool significant(const stats::Wilcoxon& t, double p_holm, double alpha) { return !t.too_few && p_holm < alpha; }

/// Holm over each family of p-values: `members` are (family key, p-value slot) pairs.
template <class K>
void holm_by_family(std::vector<std::pair<K, std::pair<double, double*>>> members) {
  std::map<K, std::vector<std::pair<double, double*>>> families;
  for (auto& [key, slot] : members) families[key].push_back(slot);
  for (auto& [key, slots] : families) {
    std::vector<double> p;
    for (const auto& slot : slots) p.push_back(slot.first);
    const std::vector<double> adjusted = stats::holm(p);
    for (std::size_t i = 0; i < slots.size(); ++i) *slots[i].second = adjusted[i];
  }
}

/// Holm over a table's comparisons of one (scheme,) optimiser and searcher.
void holm_by_table_family(std::vector<Reduction>& table) {
  std::vector<std::pair<std::tuple<std::string, std::string, std::string>, std::pair<double, double*>>> family;
  for (Reduction& r : table) family.push_back({{r.scheme, r.ik, r.searcher}, {r.test.p, &r.p_holm}});
  holm_by_family(std::move(family));
}

}  // namespace

template <class Fits>
void nesting_diagnostics(const Fits& fits, Report& rep) {
  // Nesting pairs: every larger model against every model it contains, per optimiser and searcher.
  for (const auto& [big, big_fits] : fits)
    for (const auto& [small, small_fits] : fits) {
      const auto& [bm, bik, bs] = big;
      const auto& [sm, sik, ss] = small;
      if (bik != sik || bs != ss || bm == sm || big_fits.empty()) continue;
      if (!contains(bm, sm, big_fits.begin()->second.parameters)) continue;
      NestingCheck c;
      c.larger = bm;
      c.smaller = sm;
      c.ik = bik;
      c.searcher = bs;
      double violation_sum = 0;
      for (const auto& [where, b] : big_fits) {
        const auto it = small_fits.find(where);
        if (it == small_fits.end()) continue;
        const auto& sf = it->second;
        ++c.paired;
        const bool warm = !b.warm_start.empty();
        warm ? ++c.warm : ++c.cold;
        const double excess = b.distance - sf.distance;
        if (excess > 1e-6 * sf.distance) {
          (warm ? c.warm_violations : c.cold_violations)++;
          violation_sum += excess;
          if (excess > c.worst_violation) {
            c.worst_violation = excess;
            c.worst_violation_percent = sf.distance > 0 ? 100.0 * excess / sf.distance : std::nan("");
          }
        }
        const std::vector<std::string> sources = archive::split_ids(b.warm_start);
        const bool from_this = std::find(sources.begin(), sources.end(), sf.run_id) != sources.end();
        if (warm && from_this && sf.distance - b.distance < 0.01 * sf.distance) ++c.barely_improved;
      }
      const int violations = c.cold_violations + c.warm_violations;
      c.mean_violation = violations > 0 ? violation_sum / violations : 0.0;
      if (c.paired > 0) rep.nesting.push_back(c);
    }
  std::sort(rep.nesting.begin(), rep.nesting.end(), [](const NestingCheck& a, const NestingCheck& b) {
    if (a.searcher != b.searcher) return a.searcher < b.searcher;
    if (a.ik != b.ik) return a.ik < b.ik;
    if (a.larger != b.larger) return model_less(a.larger, b.larger);
    return model_less(a.smaller, b.smaller);
  });
  // The spread over seeds, and per-seed model steps.
  std::map<std::uint64_t, std::map<Key, std::map<std::string, double>>> by_seed;
  for (const auto& [key, entries] : fits) {
    std::map<std::string, std::vector<double>> per_set;
    std::set<std::uint64_t> seeds;
    for (const auto& [where, f] : entries) {
      per_set[where.first].push_back(f.distance);
      seeds.insert(where.second);
      by_seed[where.second][key][where.first] = f.distance;
    }
    if (seeds.size() < 2) continue;
    SeedSpread sp;
    std::tie(sp.model, sp.ik, sp.searcher) = key;
    sp.seeds = static_cast<int>(seeds.size());
    double range_sum = 0, pct_sum = 0;
    for (const auto& [set, v] : per_set) {
      if (v.size() < 2) continue;
      const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
      double mean = 0;
      for (const double x : v) mean += x;
      mean /= static_cast<double>(v.size());
      ++sp.sets;
      range_sum += *hi - *lo;
      pct_sum += mean > 0 ? 100.0 * (*hi - *lo) / mean : 0.0;
      sp.max_range = std::max(sp.max_range, *hi - *lo);
    }
    if (sp.sets == 0) continue;
    sp.mean_range = range_sum / sp.sets;
    sp.mean_range_percent = pct_sum / sp.sets;
    rep.spread.push_back(sp);
  }
  std::sort(rep.spread.begin(), rep.spread.end(), [](const SeedSpread& a, const SeedSpread& b) {
    if (a.searcher != b.searcher) return a.searcher < b.searcher;
    if (a.ik != b.ik) return a.ik < b.ik;
    return model_less(a.model, b.model);
  });
  const auto sign = [](double percent) { return percent > 0 ? 1 : (percent < 0 ? -1 : 0); };
  if (by_seed.size() > 1)
    for (const Reduction& step : rep.model_sequence) {
      const auto open = step.label.find('(') + 1;
      const std::string searcher = step.label.substr(open, step.label.find(')') - open);
      std::string signs;
      std::set<int> seen;
      for (const auto& [seed, sets] : by_seed)
        if (const auto r = reduce(sets, step.ik, searcher, step.from, step.to)) {
          seen.insert(sign(r->percent));
          char buf[64];
          std::snprintf(buf, sizeof buf, "%sseed %llu %+.1f%%", signs.empty() ? "" : ", ",
                        static_cast<unsigned long long>(seed), -r->percent);
          signs += buf;
        }
      if (seen.size() > 1)
        rep.warnings.push_back("report: the sign of " + step.label + " is not stable across seeds (" + signs + ")");
    }
  std::map<std::tuple<std::string, std::string, std::string>, std::vector<const Reduction*>> across;
  for (const Reduction& step : rep.model_sequence) across[{step.ik, step.from, step.to}].push_back(&step);
  for (const auto& [what, steps] : across) {
    std::set<int> seen;
    std::string signs;
    for (const Reduction* r : steps) {
      seen.insert(sign(r->percent));
      signs += (signs.empty() ? "" : ", ") + r->label + " " + pct(r->percent);
    }
    if (seen.size() > 1)
      rep.warnings.push_back("report: the sign of " + std::get<1>(what) + " -> " + std::get<2>(what) + " (" +
                             std::get<0>(what) + ") differs between searchers (" + signs + ")");
  }
}

namespace {

/// A warning for each model step and raw-vs-model line whose sign differs between subjects (the
/// runs' `subject` coordinate), with each subject's change.
void subject_sign_warnings(const std::map<Key, std::map<std::string, double>>& by_set,
                           const std::map<std::string, std::string>& subject_of, Report& rep) {
  std::map<std::string, std::map<Key, std::map<std::string, double>>> by_subject;
  for (const auto& [key, sets] : by_set)
    for (const auto& [set, d] : sets)
      if (const auto it = subject_of.find(set); it != subject_of.end()) by_subject[it->second][key][set] = d;
  if (by_subject.size() < 2) return;
  for (const std::vector<Reduction>* table : {&rep.raw_vs_model, &rep.model_sequence})
    for (const Reduction& step : *table) {
      std::set<int> seen;
      std::string signs;
      for (const auto& [subject, sets] : by_subject)
        if (const auto r = reduce(sets, step.ik, step.searcher, step.from, step.to)) {
          seen.insert(r->percent > 0 ? 1 : (r->percent < 0 ? -1 : 0));
          signs += (signs.empty() ? "" : ", ") + subject + " " + pct(r->percent) + " (n=" + std::to_string(r->paired) +
                   ")";
        }
      if (seen.size() > 1)
        rep.warnings.push_back("report: the sign of " + step.label + " differs between subjects (" + signs + ")");
    }
}

/// Friedman ranks of every (ik, searcher) with three or more distance-only models, over the
/// training sets that have all of them.
void rankings(const std::map<Key, std::map<std::string, double>>& by_set, Report& rep) {
  std::map<std::pair<std::string, std::string>, std::vector<std::string>> models;
  for (const DistanceStats& s : rep.cells)
    if (s.runs > 0 && !speed_weighted(s.model)) models[{s.ik, s.searcher}].push_back(s.model);
  for (const auto& [where, names] : models) {
    if (names.size() < 3) continue;
    Ranking r;
    std::tie(r.ik, r.searcher) = where;
    r.models = names;
    const std::size_t k = names.size();
    std::vector<const std::map<std::string, double>*> columns;
    for (const std::string& m : names) columns.push_back(&by_set.at({m, r.ik, r.searcher}));
    std::vector<std::string> blocks;
    for (const auto& [set, d] : *columns.front()) {
      bool everywhere = true;
      for (const auto* c : columns) everywhere = everywhere && c->count(set);
      if (everywhere) blocks.push_back(set);
    }
    r.blocks = static_cast<int>(blocks.size());
    r.too_few = r.blocks < stats::kMinPairs;
    if (r.blocks >= 2) {
      Eigen::MatrixXd values(r.blocks, static_cast<Eigen::Index>(k));
      for (Eigen::Index i = 0; i < values.rows(); ++i)
        for (std::size_t j = 0; j < k; ++j) values(i, static_cast<Eigen::Index>(j)) = columns[j]->at(blocks[static_cast<std::size_t>(i)]);
      r.test = stats::friedman(values);
      r.critical_difference = stats::nemenyi_critical_difference(static_cast<int>(k), r.blocks, rep.alpha);
      for (std::size_t a = 0; a < k; ++a)
        for (std::size_t b = a + 1; b < k; ++b) {
          Ranking::Pair p;
          p.a = names[a];
          p.b = names[b];
          std::vector<double> va, vb;
          for (const std::string& set : blocks) {
            va.push_back(columns[a]->at(set));
            vb.push_back(columns[b]->at(set));
          }
          p.test = stats::wilcoxon_signed_rank(va, vb);
          p.p_holm = p.test.p;
          p.rank_gap = r.test.mean_ranks[b] - r.test.mean_ranks[a];
          r.pairs.push_back(p);
        }
      std::vector<double> p;
      for (const Ranking::Pair& x : r.pairs) p.push_back(x.test.p);
      const std::vector<double> adjusted = stats::holm(p);
      for (std::size_t i = 0; i < r.pairs.size(); ++i) r.pairs[i].p_holm = adjusted[i];
    }
    rep.rankings.push_back(std::move(r));
  }
}

}  // namespace

Report build_report(const std::vector<archive::RunSummary>& runs, const std::string& versus, double alpha) {
  if (!(alpha > 0 && alpha <= 0.5))
    throw InputError("report: the significance level must be in (0, 0.5], got " + exact_number(alpha));
  Report rep;
  rep.alpha = alpha;
  std::map<std::string, std::string> subject_of;  // training set → its runs' subject coordinate
  std::map<Key, std::vector<double>> values;
  std::map<Key, int> failures;
  std::map<Key, std::map<std::string, double>> by_set;  // mean over seeds per training set
  std::map<Key, std::map<std::string, int>> by_set_n;
  using TKey = std::tuple<std::string, std::string, std::string, std::string>;  // scheme, model, ik, searcher
  std::map<TKey, std::map<std::string, std::pair<double, int>>> transfer_sets;
  std::map<TKey, int> transfer_failures;
  struct Fit {
    double distance;
    std::string run_id, warm_start;
    Eigen::Index parameters;
  };
  std::map<Key, std::map<std::pair<std::string, std::uint64_t>, Fit>> fits;  // per (training set, seed)
  for (const archive::RunSummary& r : runs) {
    const Key key{model_label(r), r.cell.ik, r.cell.searcher};
    ++rep.runs;
    if (r.cell.role == archive::RunRole::Fold) {
      ++rep.fold_fits;
      if (r.status != archive::RunStatus::Ok) ++rep.failed;
      continue;
    }
    if (r.cell.role == archive::RunRole::Transfer) {
      // By model label: the transfers of a speed-weighted fit ("SC+w0.1") are its own row.
      const TKey tk{r.cell.transfer.scheme.empty() ? "?" : r.cell.transfer.scheme, std::get<0>(key), r.cell.ik,
                    r.cell.searcher};
      if (r.status != archive::RunStatus::Ok || !std::isfinite(r.best_distance)) {
        ++transfer_failures[tk];
        ++rep.failed;
        transfer_sets[tk];
        continue;
      }
      auto& [total, n] = transfer_sets[tk][r.cell.training_set];
      total += r.best_distance;
      ++n;
      continue;
    }
    if (r.status != archive::RunStatus::Ok || !std::isfinite(r.best_distance)) {
      ++failures[key];
      ++rep.failed;
      values[key];
      continue;
    }
    values[key].push_back(r.best_distance);
    if (const auto subject = r.cell.extra.find("subject"); subject != r.cell.extra.end())
      subject_of[r.cell.training_set] = subject->second;
    by_set[key][r.cell.training_set] += r.best_distance;
    ++by_set_n[key][r.cell.training_set];
    fits[key][{r.cell.training_set, r.cell.seed}] = {r.best_distance, r.run_id, r.warm_start,
                                                      r.best_parameters.size()};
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
    if (versus != "SA") {
      const std::string label = ik + " (" + searcher + "): SA -> " + versus;
      if (auto r = reduce(by_set, ik, searcher, "SA", versus)) {
        r->label = label;
        rep.raw_vs_model.push_back(*r);
      } else if (unpaired(by_set, ik, searcher, "SA", versus)) {
        rep.raw_vs_model_unpaired.push_back(label);
      }
    }
    std::vector<std::string> models;
    for (const auto& s : rep.cells)  // speed-weighted fits are compared in the speed table, not here
      if (s.ik == ik && s.searcher == searcher && s.runs > 0 && !speed_weighted(s.model))
        models.push_back(s.model);
    for (size_t i = 1; i < models.size(); ++i) {
      const std::string label = ik + " (" + searcher + "): " + models[i - 1] + " -> " + models[i];
      if (auto r = reduce(by_set, ik, searcher, models[i - 1], models[i])) {
        r->label = label;
        rep.model_sequence.push_back(*r);
      } else if (unpaired(by_set, ik, searcher, models[i - 1], models[i])) {
        rep.model_sequence_unpaired.push_back(label);
      }
    }
  }
  // Holm over each table's comparisons of one optimiser and searcher.
  holm_by_table_family(rep.raw_vs_model);
  holm_by_table_family(rep.model_sequence);
  nesting_diagnostics(fits, rep);
  subject_sign_warnings(by_set, subject_of, rep);
  rankings(by_set, rep);
  for (const auto& [tk, sets] : transfer_sets) {
    TransferStats t;
    std::tie(t.scheme, t.model, t.ik, t.searcher) = tk;
    t.failed = transfer_failures[tk];
    const auto ceiling = by_set.find({t.model, t.ik, t.searcher}), floor = by_set.find({"SA", t.ik, t.searcher});
    double st = 0, sc = 0, sf = 0;
    std::vector<double> vt, vc, vf;
    if (ceiling != by_set.end() && floor != by_set.end())
      for (const auto& [set, v] : sets) {
        const auto c = ceiling->second.find(set), f = floor->second.find(set);
        if (c == ceiling->second.end() || f == floor->second.end()) continue;
        st += v.first / v.second;
        sc += c->second;
        sf += f->second;
        vt.push_back(v.first / v.second);
        vc.push_back(c->second);
        vf.push_back(f->second);
        ++t.paired;
      }
    t.vs_floor_test = stats::wilcoxon_signed_rank(vf, vt);
    t.vs_ceiling_test = stats::wilcoxon_signed_rank(vc, vt);
    t.vs_floor_change = stats::bca_ratio_change(vf, vt, 0.95, kBootstrapResamples, kBootstrapSeed);
    t.vs_ceiling_change = stats::bca_ratio_change(vc, vt, 0.95, kBootstrapResamples, kBootstrapSeed);
    t.p_holm_floor = t.vs_floor_test.p;
    t.p_holm_ceiling = t.vs_ceiling_test.p;
    if (t.paired > 0) {
      t.transfer = st / t.paired;
      t.ceiling = sc / t.paired;
      t.floor = sf / t.paired;
      t.vs_floor_percent = t.floor > 0 ? 100.0 * (1.0 - t.transfer / t.floor) : std::nan("");
      t.gain_kept_percent =
          t.floor - t.ceiling > 1e-12 ? 100.0 * (t.floor - t.transfer) / (t.floor - t.ceiling) : std::nan("");
    }
    rep.transfers.push_back(t);
  }
  std::sort(rep.transfers.begin(), rep.transfers.end(), [](const TransferStats& a, const TransferStats& b) {
    if (a.searcher != b.searcher) return a.searcher < b.searcher;
    if (a.ik != b.ik) return a.ik < b.ik;
    if (a.scheme != b.scheme) return a.scheme < b.scheme;
    return model_less(a.model, b.model);
  });
  // Each model's transfers against the previous model's, per scheme, over the held-out motions.
  std::map<std::string, std::map<Key, std::map<std::string, double>>> transfer_by_set;  // scheme → …
  for (const auto& [tk, sets] : transfer_sets)
    for (const auto& [set, v] : sets)
      transfer_by_set[std::get<0>(tk)][{std::get<1>(tk), std::get<2>(tk), std::get<3>(tk)}][set] = v.first / v.second;
  for (const auto& [scheme, by_model] : transfer_by_set)
    for (const auto& [ik, searcher] : ik_searchers) {
      std::vector<std::string> models;
      for (const auto& [key, sets] : by_model)  // speed-weighted fits are compared in the speed table, as above
        if (std::get<1>(key) == ik && std::get<2>(key) == searcher && !sets.empty() &&
            !speed_weighted(std::get<0>(key)))
          models.push_back(std::get<0>(key));
      std::sort(models.begin(), models.end(), model_less);
      for (std::size_t i = 1; i < models.size(); ++i)
        if (auto r = reduce(by_model, ik, searcher, models[i - 1], models[i])) {
          r->scheme = scheme;
          r->label = ik + " (" + searcher + "), " + scheme + ": " + models[i - 1] + " -> " + models[i];
          rep.transfer_sequence.push_back(*r);
        }
    }
  holm_by_table_family(rep.transfer_sequence);
  // Holm over the transfer table's comparisons of one optimiser and searcher (floor and ceiling).
  std::vector<std::pair<std::pair<std::string, std::string>, std::pair<double, double*>>> transfer_family;
  for (TransferStats& t : rep.transfers) {
    transfer_family.push_back({{t.ik, t.searcher}, {t.vs_floor_test.p, &t.p_holm_floor}});
    transfer_family.push_back({{t.ik, t.searcher}, {t.vs_ceiling_test.p, &t.p_holm_ceiling}});
  }
  holm_by_family(std::move(transfer_family));
  for (std::string& w : run_bound_warnings(runs)) rep.warnings.push_back(std::move(w));
  return rep;
}

namespace {

/// Mean ranks per optimiser and searcher, the Friedman and Iman–Davenport tests, the critical
/// difference and the pairs whose Holm-corrected post-hoc test is significant.
void write_rankings_text(std::ostream& out, const Report& rep) {
  if (rep.rankings.empty()) return;
  char line[256];
  out << "\nranks of the models over the training sets that have all of them (1 = smallest distance; Friedman,"
         " Iman-Davenport F, Nemenyi CD and Holm-corrected pairwise Wilcoxon at "
      << rep.alpha << ")\n";
  for (const Ranking& r : rep.rankings) {
    out << "  " << r.ik << " (" << r.searcher << "), " << r.blocks << " training sets:";
    if (r.blocks < 2) {
      out << " too few training sets with every model\n";
      continue;
    }
    for (std::size_t i = 0; i < r.models.size(); ++i) {
      std::snprintf(line, sizeof line, " %s %.2f", r.models[i].c_str(), r.test.mean_ranks[i]);
      out << line;
    }
    if (r.too_few) {
      out << "; too few training sets for a test\n";
      continue;
    }
    std::snprintf(line, sizeof line, "\n    Friedman chi2 = %.2f, p %s; Iman-Davenport F(%g, %g) = %.2f, p %s; CD = %.2f",
                  r.test.chi2, p_text(r.test.chi2_p).c_str(), r.test.df1, r.test.df2, r.test.f,
                  p_text(r.test.f_p).c_str(), r.critical_difference);
    out << line << (r.test.f_p < rep.alpha ? ": the ranks differ" : ": no difference in ranks shown") << "\n";
    std::string differ, same;
    for (const Ranking::Pair& p : r.pairs) {
      const std::string pair = p.a + "-" + p.b;
      (significant(p.test, p.p_holm, rep.alpha) ? differ : same) += (pair + " ");
    }
    if (!differ.empty()) differ.pop_back();
    if (!same.empty()) same.pop_back();
    out << "    pairs that differ (Wilcoxon, Holm): " << (differ.empty() ? "none" : differ)
        << "; not shown to differ: " << (same.empty() ? "none" : same) << "\n";
  }
}

}  // namespace

void write_report_text(std::ostream& out, const Report& rep) {
  out << "runs: " << rep.runs << " (" << rep.failed << " failed)\n\n";
  out << "distance per model and optimiser (cm)\n";
  char line[256];
  std::snprintf(line, sizeof line, "  %-10s %-6s %-15s %5s %10s %10s %10s\n", "model", "ik", "searcher", "runs", "mean",
                "min", "max");
  out << line;
  for (const DistanceStats& s : rep.cells) {
    std::snprintf(line, sizeof line, "  %-10s %-6s %-15s %5d %10s %10s %10s%s\n", s.model.c_str(), s.ik.c_str(),
                  s.searcher.c_str(), s.runs, cm(s.mean).c_str(), cm(s.min).c_str(), cm(s.max).c_str(),
                  s.failed ? (" (" + std::to_string(s.failed) + " failed)").c_str() : "");
    out << line;
  }
  const auto table = [&](const char* title, const std::vector<Reduction>& rs, const std::vector<std::string>& none) {
    if (rs.empty() && none.empty()) return;
    out << "\n" << title << " (paired training sets; change = mean(B)/mean(A) - 1)\n";
    for (const Reduction& r : rs) {
      std::snprintf(line, sizeof line, "  %-40s n=%-4d %9s -> %9s cm  %s", r.label.c_str(), r.paired,
                    cm(r.mean_from).c_str(), cm(r.mean_to).c_str(), pct(r.percent).c_str());
      out << line << "  " << significance_text(r, rep.alpha) << "\n";
    }
    // Said, not left out: a missing line would read as "not fitted" rather than "not comparable".
    for (const std::string& label : none) {
      std::snprintf(line, sizeof line, "  %-40s no paired training sets\n", label.c_str());
      out << line;
    }
  };
  table("raw IK (SA) against the synergy model", rep.raw_vs_model, rep.raw_vs_model_unpaired);
  table("each model against the previous one", rep.model_sequence, rep.model_sequence_unpaired);
  if (!rep.transfers.empty()) {
    out << "\ngeneralisation: parameters applied to held-out motions (cm; " << rep.fold_fits
        << " fold fits)\n  ceiling = each motion's own fit of the model, floor = its own fit of SA;"
           " kept = (floor - transfer) / (floor - ceiling)\n";
    std::snprintf(line, sizeof line, "  %-22s %-8s %-5s %-8s %5s %9s %9s %9s %9s %7s\n", "scheme", "model", "ik",
                  "searcher", "n", "transfer", "ceiling", "floor", "vs floor", "kept");
    out << line;
    for (const TransferStats& t : rep.transfers) {
      if (t.paired == 0) {  // no per-motion fit of the model or of SA on its held-out motions
        std::snprintf(line, sizeof line, "  %-22s %-8s %-5s %-8s %5d  no held-out motion with its own fit of %s and of SA%s\n",
                      t.scheme.c_str(), t.model.c_str(), t.ik.c_str(), t.searcher.c_str(), t.paired, t.model.c_str(),
                      t.failed ? (" (" + std::to_string(t.failed) + " failed)").c_str() : "");
        out << line;
        continue;
      }
      char kept[32];
      if (std::isfinite(t.gain_kept_percent)) std::snprintf(kept, sizeof kept, "%.0f%%", t.gain_kept_percent);
      else std::snprintf(kept, sizeof kept, "-");
      std::snprintf(line, sizeof line, "  %-22s %-8s %-5s %-8s %5d %9s %9s %9s %9s %7s%s\n", t.scheme.c_str(),
                    t.model.c_str(), t.ik.c_str(), t.searcher.c_str(), t.paired, cm(t.transfer).c_str(),
                    cm(t.ceiling).c_str(), cm(t.floor).c_str(), pct(t.vs_floor_percent).c_str(), kept,
                    t.failed ? (" (" + std::to_string(t.failed) + " failed)").c_str() : "");
      out << line;
    }
    out << "  paired changes of the transfer (held-out motions; Holm over each optimiser and searcher's lines):\n";
    for (const TransferStats& t : rep.transfers) {
      if (t.paired == 0) continue;
      const std::string what = "  " + t.scheme + " " + t.model + " " + t.ik + " (" + t.searcher + ")";
      out << what << " vs floor " << pct(t.vs_floor_percent) << ": "
          << significance_text(t.vs_floor_change, t.vs_floor_test, t.p_holm_floor, rep.alpha) << "\n";
      if (t.model == "SA") continue;  // SA's ceiling is the floor
      const double vs_ceiling = t.ceiling > 0 ? 100.0 * (1.0 - t.transfer / t.ceiling) : std::nan("");
      out << what << " vs ceiling " << pct(vs_ceiling) << ": "
          << significance_text(t.vs_ceiling_change, t.vs_ceiling_test, t.p_holm_ceiling, rep.alpha) << "\n";
    }
  }
  if (!rep.transfer_sequence.empty()) {
    out << "\nheld-out motions: each model's transfers against the previous model's (paired held-out motions;"
           " Holm over each scheme, optimiser and searcher)\n";
    for (const Reduction& r : rep.transfer_sequence) {
      std::snprintf(line, sizeof line, "  %-52s n=%-4d %9s -> %9s cm  %s", r.label.c_str(), r.paired,
                    cm(r.mean_from).c_str(), cm(r.mean_to).c_str(), pct(r.percent).c_str());
      out << line << "  " << significance_text(r, rep.alpha) << "\n";
    }
  }
  write_rankings_text(out, rep);
  if (!rep.nesting.empty()) {
    out << "\nnesting: each model against a model it contains (never worse at its optimum; worse = by more than"
           " 1e-6 of the smaller's distance)\n";
    std::snprintf(line, sizeof line, "  %-10s %-10s %-5s %-15s %6s %5s %5s %10s %10s %14s %7s\n", "larger", "smaller",
                  "ik", "searcher", "pairs", "cold", "warm", "cold worse", "warm worse", "worst", "barely");
    out << line;
    for (const NestingCheck& c : rep.nesting) {
      char worst[48];
      if (c.worst_violation > 0) std::snprintf(worst, sizeof worst, "%.3f cm %+.1f%%", c.worst_violation * 100, c.worst_violation_percent);
      else std::snprintf(worst, sizeof worst, "-");
      std::snprintf(line, sizeof line, "  %-10s %-10s %-5s %-15s %6d %5d %5d %10d %10d %14s %7d\n", c.larger.c_str(),
                    c.smaller.c_str(), c.ik.c_str(), c.searcher.c_str(), c.paired, c.cold, c.warm, c.cold_violations,
                    c.warm_violations, worst, c.barely_improved);
      out << line;
    }
    out << "  barely = warm-started fits less than 1% below the smaller fit they started from\n";
  }
  if (!rep.spread.empty()) {
    out << "\nspread over seeds (per training set: max - min of the seeds' distances)\n";
    std::snprintf(line, sizeof line, "  %-10s %-6s %-15s %5s %5s %12s %12s %8s\n", "model", "ik", "searcher", "seeds",
                  "sets", "mean (cm)", "max (cm)", "mean %");
    out << line;
    for (const SeedSpread& sp : rep.spread) {
      std::snprintf(line, sizeof line, "  %-10s %-6s %-15s %5d %5d %12s %12s %7.1f%%\n", sp.model.c_str(), sp.ik.c_str(),
                    sp.searcher.c_str(), sp.seeds, sp.sets, cm(sp.mean_range).c_str(), cm(sp.max_range).c_str(),
                    sp.mean_range_percent);
      out << line;
    }
  }
  if (!rep.warnings.empty()) out << "\n";
  for (const std::string& w : rep.warnings) out << w << "\n";
}

std::string mixed_nodes_warning(const std::vector<archive::RunSummary>& runs) {
  std::map<std::string, std::set<std::string>> hosts_by_cpu;
  for (const archive::RunSummary& r : runs)
    if (!r.cpu.empty()) hosts_by_cpu[r.cpu].insert(r.host);
  if (hosts_by_cpu.size() < 2) return {};
  std::string what;
  for (const auto& [cpu, hosts] : hosts_by_cpu) {
    std::string h;
    for (const std::string& x : hosts) h += (h.empty() ? "" : ", ") + x;
    what += (what.empty() ? "" : "; ") + cpu + " (" + h + ")";
  }
  return "report: the runs were computed on " + std::to_string(hosts_by_cpu.size()) + " CPU models: " + what +
         "; a rerun is bit-identical only on the same CPU model, binary and C library";
}

namespace {

void write_rankings_csv(std::ostream& out, const Report& rep) {
  if (rep.rankings.empty()) return;
  out << "\ntable,ik,searcher,model,blocks,mean_rank,critical_difference,alpha,friedman_chi2,friedman_p,"
         "iman_davenport_f,iman_davenport_p\n";
  for (const Ranking& r : rep.rankings)
    for (std::size_t i = 0; i < r.models.size(); ++i) {
      const bool tested = r.blocks >= 2;
      out << "rank," << csv_text(r.ik) << ',' << csv_text(r.searcher) << ',' << csv_text(r.models[i]) << ',' << r.blocks
          << ',' << csv_number(tested ? r.test.mean_ranks[i] : std::nan("")) << ','
          << csv_number(r.too_few ? std::nan("") : r.critical_difference) << ',' << csv_number(rep.alpha) << ','
          << csv_number(r.too_few ? std::nan("") : r.test.chi2) << ','
          << csv_number(r.too_few ? std::nan("") : r.test.chi2_p) << ','
          << csv_number(r.too_few ? std::nan("") : r.test.f) << ',' << csv_number(r.too_few ? std::nan("") : r.test.f_p)
          << '\n';
    }
  out << "\ntable,ik,searcher,a,b,blocks,rank_gap,test,wilcoxon_p,p_holm,rank_biserial,significant,beyond_cd\n";
  for (const Ranking& r : rep.rankings)
    for (const Ranking::Pair& p : r.pairs)
      out << "rank_pair," << csv_text(r.ik) << ',' << csv_text(r.searcher) << ',' << csv_text(p.a) << ','
          << csv_text(p.b) << ',' << r.blocks << ',' << csv_number(p.rank_gap) << ',' << test_name(p.test) << ','
          << csv_number(p.test.p) << ',' << csv_number(p.p_holm) << ',' << csv_number(p.test.rank_biserial) << ','
          << (significant(p.test, p.p_holm, rep.alpha) ? "yes" : "no") << ','
          << (!r.too_few && std::abs(p.rank_gap) > r.critical_difference ? "yes" : "no") << '\n';
}

}  // namespace

void write_report_csv(std::ostream& out, const Report& rep) {
  // Percentages are changes, as in the text report: 100·(mean(B)/mean(A) − 1), negative for a reduction.
  // Each paired comparison: the change's 95% BCa interval, the test made, its p-value before and
  // after Holm's correction, the rank-biserial effect size and whether it is significant at alpha.
  const auto paired = [&](const stats::Interval& change, const stats::Wilcoxon& test, double p_holm) {
    out << ',' << csv_number(100 * change.lo) << ',' << csv_number(100 * change.hi) << ',' << test_name(test) << ','
        << csv_number(test.p) << ',' << csv_number(p_holm) << ',' << csv_number(test.rank_biserial) << ','
        << (significant(test, p_holm, rep.alpha) ? "yes" : "no");
  };
  out << "table,model,ik,searcher,runs,failed,mean_m,min_m,max_m,from,to,paired,mean_from_m,mean_to_m,change_percent,"
         "change_ci95_lo_percent,change_ci95_hi_percent,test,wilcoxon_p,p_holm,rank_biserial,significant\n";
  for (const DistanceStats& s : rep.cells)
    out << "distance," << csv_text(s.model) << ',' << csv_text(s.ik) << ',' << csv_text(s.searcher) << ',' << s.runs
        << ',' << s.failed << ',' << csv_number(s.mean) << ',' << csv_number(s.min) << ',' << csv_number(s.max)
        << ",,,,,,,,,,,,,\n";
  const auto rows = [&](const char* name, const std::vector<Reduction>& rs) {
    for (const Reduction& r : rs) {
      out << name << ",," << csv_text(r.ik) << ',' << csv_text(r.searcher) << ",,,,,," << csv_text(r.from) << ','
          << csv_text(r.to) << ',' << r.paired << ',' << csv_number(r.mean_from) << ',' << csv_number(r.mean_to) << ','
          << csv_number(-r.percent);
      paired(r.change, r.test, r.p_holm);
      out << '\n';
    }
  };
  rows("raw_vs_model", rep.raw_vs_model);
  rows("model_sequence", rep.model_sequence);
  if (!rep.transfers.empty()) {
    out << "\ntable,scheme,model,ik,searcher,paired,failed,transfer_m,ceiling_m,floor_m,change_vs_floor_percent,"
           "gain_kept_percent,vs_floor_ci95_lo_percent,vs_floor_ci95_hi_percent,vs_floor_test,vs_floor_wilcoxon_p,"
           "vs_floor_p_holm,vs_floor_rank_biserial,vs_floor_significant,change_vs_ceiling_percent,"
           "vs_ceiling_ci95_lo_percent,vs_ceiling_ci95_hi_percent,vs_ceiling_test,vs_ceiling_wilcoxon_p,"
           "vs_ceiling_p_holm,vs_ceiling_rank_biserial,vs_ceiling_significant\n";
    for (const TransferStats& t : rep.transfers) {
      out << "transfer," << csv_text(t.scheme) << ',' << csv_text(t.model) << ',' << csv_text(t.ik) << ','
          << csv_text(t.searcher) << ',' << t.paired << ',' << t.failed << ',' << csv_number(t.transfer) << ','
          << csv_number(t.ceiling) << ',' << csv_number(t.floor) << ',' << csv_number(-t.vs_floor_percent) << ','
          << csv_number(t.gain_kept_percent);
      paired(t.vs_floor_change, t.vs_floor_test, t.p_holm_floor);
      out << ',' << csv_number(t.ceiling > 0 ? 100.0 * (t.transfer / t.ceiling - 1.0) : std::nan(""));
      paired(t.vs_ceiling_change, t.vs_ceiling_test, t.p_holm_ceiling);
      out << '\n';
    }
  }
  if (!rep.transfer_sequence.empty()) {
    out << "\ntable,scheme,ik,searcher,from,to,paired,mean_from_m,mean_to_m,change_percent,change_ci95_lo_percent,"
           "change_ci95_hi_percent,test,wilcoxon_p,p_holm,rank_biserial,significant\n";
    for (const Reduction& r : rep.transfer_sequence) {
      out << "transfer_sequence," << csv_text(r.scheme) << ',' << csv_text(r.ik) << ',' << csv_text(r.searcher) << ','
          << csv_text(r.from) << ',' << csv_text(r.to) << ',' << r.paired << ',' << csv_number(r.mean_from) << ','
          << csv_number(r.mean_to) << ',' << csv_number(-r.percent);
      paired(r.change, r.test, r.p_holm);
      out << '\n';
    }
  }
  write_rankings_csv(out, rep);
  if (!rep.nesting.empty()) {
    out << "\ntable,larger,smaller,ik,searcher,paired,cold,warm,cold_violations,warm_violations,worst_violation_m,"
           "worst_violation_percent,mean_violation_m,barely_improved\n";
    for (const NestingCheck& c : rep.nesting)
      out << "nesting," << csv_text(c.larger) << ',' << csv_text(c.smaller) << ',' << csv_text(c.ik) << ','
          << csv_text(c.searcher) << ',' << c.paired << ',' << c.cold << ',' << c.warm << ',' << c.cold_violations
          << ',' << c.warm_violations << ',' << csv_number(c.worst_violation) << ','
          << csv_number(c.worst_violation_percent) << ',' << csv_number(c.mean_violation) << ',' << c.barely_improved
          << '\n';
  }
  if (!rep.spread.empty()) {
    out << "\ntable,model,ik,searcher,seeds,sets,mean_range_m,max_range_m,mean_range_percent\n";
    for (const SeedSpread& sp : rep.spread)
      out << "spread," << csv_text(sp.model) << ',' << csv_text(sp.ik) << ',' << csv_text(sp.searcher) << ','
          << sp.seeds << ',' << sp.sets << ',' << csv_number(sp.mean_range) << ',' << csv_number(sp.max_range) << ','
          << csv_number(sp.mean_range_percent) << '\n';
  }
}

void write_report_json(std::ostream& out, const Report& rep) {
  // Non-finite numbers (a mean over no runs) come out as null.
  Json cells = Json::array();
  for (const DistanceStats& s : rep.cells)
    cells.push_back({{"model", s.model},
                     {"ik", s.ik},
                     {"searcher", s.searcher},
                     {"runs", s.runs},
                     {"failed", s.failed},
                     {"mean_m", s.mean},
                     {"min_m", s.min},
                     {"max_m", s.max}});
  // A paired comparison's statistics, the same fields wherever they appear.
  const auto paired_json = [&](const stats::Interval& change, const stats::Wilcoxon& test, double p_holm) {
    return Json{{"change_ci95_percent", {100 * change.lo, 100 * change.hi}},
                {"bootstrap_resamples", change.resamples},
                {"test", test_name(test)},
                {"wilcoxon_p", test.p},
                {"p_holm", p_holm},
                {"rank_biserial", test.rank_biserial},
                {"significant", significant(test, p_holm, rep.alpha)}};
  };
  const auto list = [&](const std::vector<Reduction>& rs) {
    Json dst = Json::array();
    for (const Reduction& r : rs) {
      Json e = {{"label", r.label},   {"ik", r.ik},       {"searcher", r.searcher},        {"from", r.from},
                {"to", r.to},         {"paired", r.paired}, {"mean_from_m", r.mean_from}, {"mean_to_m", r.mean_to},
                {"change_percent", -r.percent}};
      e.update(paired_json(r.change, r.test, r.p_holm));
      if (!r.scheme.empty()) e["scheme"] = r.scheme;  // transfer_sequence
      dst.push_back(std::move(e));
    }
    return dst;
  };
  Json transfers = Json::array();
  for (const TransferStats& t : rep.transfers)
    transfers.push_back({{"scheme", t.scheme},
                         {"model", t.model},
                         {"ik", t.ik},
                         {"searcher", t.searcher},
                         {"paired", t.paired},
                         {"failed", t.failed},
                         {"transfer_m", t.transfer},
                         {"ceiling_m", t.ceiling},
                         {"floor_m", t.floor},
                         {"change_vs_floor_percent", -t.vs_floor_percent},
                         {"gain_kept_percent", t.gain_kept_percent},
                         {"change_vs_ceiling_percent", t.ceiling > 0 ? 100.0 * (t.transfer / t.ceiling - 1.0) : std::nan("")},
                         {"vs_floor", paired_json(t.vs_floor_change, t.vs_floor_test, t.p_holm_floor)},
                         {"vs_ceiling", paired_json(t.vs_ceiling_change, t.vs_ceiling_test, t.p_holm_ceiling)}});
  Json rankings = Json::array();
  for (const Ranking& r : rep.rankings) {
    Json models = Json::array(), pairs = Json::array();
    for (std::size_t i = 0; i < r.models.size(); ++i)
      models.push_back({{"model", r.models[i]}, {"mean_rank", r.blocks >= 2 ? r.test.mean_ranks[i] : std::nan("")}});
    for (const Ranking::Pair& p : r.pairs)
      pairs.push_back({{"a", p.a},
                       {"b", p.b},
                       {"rank_gap", p.rank_gap},
                       {"test", test_name(p.test)},
                       {"wilcoxon_p", p.test.p},
                       {"p_holm", p.p_holm},
                       {"rank_biserial", p.test.rank_biserial},
                       {"significant", significant(p.test, p.p_holm, rep.alpha)},
                       {"beyond_cd", !r.too_few && std::abs(p.rank_gap) > r.critical_difference}});
    const double nan = std::nan("");
    rankings.push_back({{"ik", r.ik},
                        {"searcher", r.searcher},
                        {"blocks", r.blocks},
                        {"test", r.too_few ? "too few blocks" : "friedman"},
                        {"models", std::move(models)},
                        {"friedman_chi2", r.too_few ? nan : r.test.chi2},
                        {"friedman_p", r.too_few ? nan : r.test.chi2_p},
                        {"iman_davenport_f", r.too_few ? nan : r.test.f},
                        {"iman_davenport_p", r.too_few ? nan : r.test.f_p},
                        {"df", {r.test.df1, r.test.df2}},
                        {"critical_difference", r.too_few ? nan : r.critical_difference},
                        {"pairs", std::move(pairs)}});
  }
  Json nesting = Json::array();
  for (const NestingCheck& c : rep.nesting)
    nesting.push_back({{"larger", c.larger},
                       {"smaller", c.smaller},
                       {"ik", c.ik},
                       {"searcher", c.searcher},
                       {"paired", c.paired},
                       {"cold", c.cold},
                       {"warm", c.warm},
                       {"cold_violations", c.cold_violations},
                       {"warm_violations", c.warm_violations},
                       {"worst_violation_m", c.worst_violation},
                       {"worst_violation_percent", c.worst_violation_percent},
                       {"mean_violation_m", c.mean_violation},
                       {"barely_improved", c.barely_improved}});
  Json spread = Json::array();
  for (const SeedSpread& sp : rep.spread)
    spread.push_back({{"model", sp.model},
                      {"ik", sp.ik},
                      {"searcher", sp.searcher},
                      {"seeds", sp.seeds},
                      {"sets", sp.sets},
                      {"mean_range_m", sp.mean_range},
                      {"max_range_m", sp.max_range},
                      {"mean_range_percent", sp.mean_range_percent}});
  Json j;
  j["runs"] = rep.runs;
  j["failed"] = rep.failed;
  j["distances"] = std::move(cells);
  j["raw_vs_model"] = list(rep.raw_vs_model);
  j["model_sequence"] = list(rep.model_sequence);
  j["fold_fits"] = rep.fold_fits;
  j["transfers"] = std::move(transfers);
  j["transfer_sequence"] = list(rep.transfer_sequence);
  j["rankings"] = std::move(rankings);
  j["alpha"] = rep.alpha;
  j["nesting"] = std::move(nesting);
  j["spread"] = std::move(spread);
  j["warnings"] = rep.warnings;
  // Invalid UTF-8 in a name becomes U+FFFD rather than an exception.
  out << j.dump(-1, ' ', false, Json::error_handler_t::replace) << "\n";
}


std::vector<SpeedFidelity> speed_fidelity(const archive::ArchiveReader& archive) {
  using FKey = std::tuple<std::string, std::string, std::string, std::string>;  // reaches, model, ik, searcher
  std::map<FKey, SpeedFidelity> rows;
  std::map<FKey, int> correlations;
  // Per training set: sums of |peak time error|, |peak speed error|/captured peak, and the count.
  std::map<FKey, std::map<std::string, std::tuple<double, double, int>>> per_set;
  for (const std::string& id : archive.run_ids()) {
    const archive::RunSummary s = archive.summary(id);
    if (s.status != archive::RunStatus::Ok) continue;
    if (s.cell.role != archive::RunRole::Fit && s.cell.role != archive::RunRole::Transfer) continue;
    const archive::RunRecord run = archive.run(id);
    const std::string reaches = s.cell.role == archive::RunRole::Fit
                                    ? std::string("fitted")
                                    : (s.cell.transfer.scheme.empty() ? std::string("?") : s.cell.transfer.scheme);
    const FKey key{reaches, model_label(s), s.cell.ik, s.cell.searcher};
    for (const archive::SynthesisRecord& syn : run.syntheses) {
      if (!archive.has_motion(syn.motion_id) || !std::isfinite(syn.distance)) continue;
      const Motion captured = archive.motion(syn.motion_id).motion;
      const Eigen::VectorXd v = hand_speed_profile(syn.motion), c = hand_speed_profile(captured);
      const int reach_end = syn.task.targets.size() > 1 && syn.task.targets[1].begin_frame > 0
                                ? syn.task.targets[1].begin_frame - 1
                                : -1;
      const SpeedPeak p = speed_peak(v, syn.rate_hz, 0, reach_end), q = speed_peak(c, captured.rate_hz, 0, reach_end);
      SpeedFidelity& f = rows[key];
      ++f.motions;
      f.peak_time_error += p.time_s - q.time_s;
      f.peak_time_abs_error += std::abs(p.time_s - q.time_s);
      f.peak_speed_abs_error += std::abs(p.speed - q.speed);
      auto& [dt, dv, count] = per_set[key][s.cell.training_set];
      dt += std::abs(p.time_s - q.time_s);
      dv += q.speed > 0 ? std::abs(p.speed - q.speed) / q.speed : std::nan("");
      ++count;
      if (const double r = speed_correlation(v, c); std::isfinite(r)) {
        f.correlation += r;
        ++correlations[key];
      }
      f.speed_error += speed_error(v, c);
      f.distance += syn.distance;
    }
  }
  std::vector<SpeedFidelity> out;
  for (auto& [key, f] : rows) {
    std::tie(f.reaches, f.model, f.ik, f.searcher) = key;
    const double n = f.motions;
    f.peak_time_error /= n;
    f.peak_time_abs_error /= n;
    f.peak_speed_abs_error /= n;
    f.correlation = correlations[key] > 0 ? f.correlation / correlations[key] : std::nan("");
    f.speed_error /= n;
    f.distance /= n;
    std::vector<double> dt, dv;
    for (const auto& [set, sums] : per_set[key]) {
      const auto& [t, v, count] = sums;
      dt.push_back(t / count);
      if (std::isfinite(v)) dv.push_back(v / count);
    }
    f.sets = static_cast<int>(dt.size());
    f.median_peak_time_abs_error = stats::bootstrap_median(dt, 0.95, kBootstrapResamples, kBootstrapSeed);
    f.median_peak_speed_rel_error = stats::bootstrap_median(dv, 0.95, kBootstrapResamples, kBootstrapSeed);
    out.push_back(f);
  }
  std::sort(out.begin(), out.end(), [](const SpeedFidelity& a, const SpeedFidelity& b) {
    if ((a.reaches == "fitted") != (b.reaches == "fitted")) return a.reaches == "fitted";
    if (a.reaches != b.reaches) return a.reaches < b.reaches;
    if (a.searcher != b.searcher) return a.searcher < b.searcher;
    if (a.ik != b.ik) return a.ik < b.ik;
    return model_less(a.model, b.model);
  });
  for (SpeedFidelity& f : out) {
    const double d = f.distance, t = f.median_peak_time_abs_error.estimate;
    f.pareto = std::isfinite(t);
    for (const SpeedFidelity& g : out) {
      if (&g == &f || g.reaches != f.reaches || g.ik != f.ik || g.searcher != f.searcher) continue;
      const double gd = g.distance, gt = g.median_peak_time_abs_error.estimate;
      if (gd <= d && gt <= t && (gd < d || gt < t)) f.pareto = false;
    }
  }
  return out;
}

void write_speed_fidelity_text(std::ostream& out, const std::vector<SpeedFidelity>& rows) {
  out << "\nspeed profiles per model (the reach's peak against the captured one; e = mean |v_syn - v_cap|)\n";
  char line[256];
  out << "  medians over training sets with 95% bootstrap intervals; * = on the Pareto front of d and median |peak dt|"
         " among the rows of the same reaches, optimiser and searcher\n";
  std::string reaches;
  for (const SpeedFidelity& f : rows) {
    if (f.reaches != reaches) {
      reaches = f.reaches;
      out << "  " << (reaches == "fitted" ? std::string("fitted reaches") : "held-out reaches (" + reaches + " transfers)")
          << ":\n";
      std::snprintf(line, sizeof line, "  %-14s %-5s %-15s %5s %10s %10s %11s %6s %9s %9s  %-26s %s\n", "model", "ik",
                    "searcher", "n", "peak dt", "|peak dt|", "|peak dv|", "corr", "e (m/s)", "d (cm)",
                    "median |peak dt|", "median |peak dv|/peak");
      out << line;
    }
    const stats::Interval &t = f.median_peak_time_abs_error, &v = f.median_peak_speed_rel_error;
    char median[64];
    std::snprintf(median, sizeof median, "%.3f s [%.3f, %.3f]", t.estimate, t.lo, t.hi);
    std::snprintf(line, sizeof line,
                  "  %-14s %-5s %-15s %5d %+9.3fs %9.3fs %7.3f m/s %6.3f %9.4f %9s  %-26s %.0f%% [%.0f%%, %.0f%%]%s\n",
                  f.model.c_str(), f.ik.c_str(), f.searcher.c_str(), f.motions, f.peak_time_error,
                  f.peak_time_abs_error, f.peak_speed_abs_error, f.correlation, f.speed_error, cm(f.distance).c_str(),
                  median, 100 * v.estimate, 100 * v.lo, 100 * v.hi, f.pareto ? " *" : "");
    out << line;
  }
}

void write_speed_fidelity_csv(std::ostream& out, const std::vector<SpeedFidelity>& rows) {
  out << "reaches,model,ik,searcher,motions,peak_time_error_s,peak_time_abs_error_s,peak_speed_abs_error_m_s,correlation,"
         "speed_error_m_s,distance_m,sets,median_peak_time_abs_error_s,median_peak_time_abs_error_ci95_lo_s,"
         "median_peak_time_abs_error_ci95_hi_s,median_peak_speed_rel_error,median_peak_speed_rel_error_ci95_lo,"
         "median_peak_speed_rel_error_ci95_hi,pareto\n";
  for (const SpeedFidelity& f : rows) {
    const stats::Interval &t = f.median_peak_time_abs_error, &v = f.median_peak_speed_rel_error;
    out << csv_text(f.reaches) << ',' << csv_text(f.model) << ',' << csv_text(f.ik) << ',' << csv_text(f.searcher) << ','
        << f.motions << ',' << csv_number(f.peak_time_error) << ',' << csv_number(f.peak_time_abs_error) << ','
        << csv_number(f.peak_speed_abs_error) << ',' << csv_number(f.correlation) << ',' << csv_number(f.speed_error)
        << ',' << csv_number(f.distance) << ',' << f.sets << ',' << csv_number(t.estimate) << ',' << csv_number(t.lo)
        << ',' << csv_number(t.hi) << ',' << csv_number(v.estimate) << ',' << csv_number(v.lo) << ','
        << csv_number(v.hi) << ',' << (f.pareto ? "yes" : "no") << '\n';
  }
}

SpeedProfiles speed_profiles(const archive::ArchiveReader& archive, const std::string& ik, const std::string& versus) {
  SpeedProfiles out;
  out.versus = versus;
  out.ik = ik;
  std::map<std::string, std::map<std::string, SpeedProfiles::Row>> sets;  // training set → model → row
  for (const std::string& id : archive.run_ids()) {
    const archive::RunSummary s = archive.summary(id);
    if (s.status != archive::RunStatus::Ok || s.cell.role != archive::RunRole::Fit || s.cell.ik != ik) continue;
    if (s.cell.model != "SA" && s.cell.model != versus) continue;
    auto& models = sets[s.cell.training_set];
    if (models.count(s.cell.model)) continue;  // the first seed or searcher
    const archive::RunRecord run = archive.run(id);
    if (run.syntheses.size() != 1 || !archive.has_motion(run.syntheses[0].motion_id)) continue;
    const archive::SynthesisRecord& syn = run.syntheses[0];
    const Motion captured = archive.motion(syn.motion_id).motion;
    SpeedProfiles::Row r;
    r.training_set = s.cell.training_set;
    r.model = s.cell.model;
    r.motion_id = syn.motion_id;
    const auto target = s.cell.extra.find("target");
    if (target != s.cell.extra.end()) r.target = target->second;
    r.speed = hand_speed_profile(syn.motion);
    r.captured = hand_speed_profile(captured);
    r.rate_hz = syn.rate_hz;
    // The reach ends where the second sub-movement begins (reach + return tasks).
    const int reach_end = syn.task.targets.size() > 1 && syn.task.targets[1].begin_frame > 0
                              ? syn.task.targets[1].begin_frame - 1
                              : -1;
    r.correlation = speed_correlation(r.speed, r.captured);
    r.peak = speed_peak(r.speed, syn.rate_hz, 0, reach_end);
    r.captured_peak = speed_peak(r.captured, captured.rate_hz, 0, reach_end);
    models[r.model] = std::move(r);
  }
  for (auto& [set, models] : sets) {
    if (!models.count("SA") || !models.count(versus) || versus == "SA") continue;
    ++out.motions;
    const double a = models.at("SA").correlation, b = models.at(versus).correlation;
    out.closer += std::isfinite(b) && (!std::isfinite(a) || b > a);
    out.rows.push_back(std::move(models.at("SA")));
    out.rows.push_back(std::move(models.at(versus)));
  }
  return out;
}

void write_speed_table_csv(std::ostream& out, const SpeedProfiles& p) {
  out << "training_set,model,motion_id,target,correlation_with_captured,reach_peak_time_s,reach_peak_speed_m_s,"
         "captured_reach_peak_time_s,captured_reach_peak_speed_m_s\n";
  for (const auto& r : p.rows)
    out << csv_text(r.training_set) << ',' << csv_text(r.model) << ',' << csv_text(r.motion_id) << ','
        << csv_text(r.target) << ',' << csv_number(r.correlation) << ',' << csv_number(r.peak.time_s) << ','
        << csv_number(r.peak.speed) << ',' << csv_number(r.captured_peak.time_s) << ','
        << csv_number(r.captured_peak.speed) << '\n';
}

void write_speed_series_csv(std::ostream& out, const SpeedProfiles& p) {
  out << "training_set,target,curve,frame,time_s,speed_m_s\n";
  for (size_t i = 0; i < p.rows.size(); ++i) {
    const auto& r = p.rows[i];
    const auto curve = [&](const std::string& name, const Eigen::VectorXd& v) {
      for (Eigen::Index f = 0; f < v.size(); ++f)
        out << csv_text(r.training_set) << ',' << csv_text(r.target) << ',' << csv_text(name) << ',' << f << ','
            << csv_number(static_cast<double>(f) / r.rate_hz) << ',' << csv_number(v[f]) << '\n';
    };
    if (i % 2 == 0) curve("captured", r.captured);
    curve(r.model, r.speed);
  }
}

void write_speed_summary(std::ostream& out, const SpeedProfiles& p) {
  if (p.motions == 0) return;
  out << "speed profiles: " << p.versus << " closer to the captured profile than SA in " << p.closer << " of "
      << p.motions << " motions (" << p.ik << ")\n";
  for (const std::string& model : {std::string("captured"), std::string("SA"), p.versus}) {
    double t = 0, v = 0, c = 0;
    int n = 0;
    for (const auto& r : p.rows) {
      if (model == "captured" ? r.model != "SA" : r.model != model) continue;
      const SpeedPeak& peak = model == "captured" ? r.captured_peak : r.peak;
      t += peak.time_s;
      v += peak.speed;
      c += model == "captured" ? 1.0 : r.correlation;
      ++n;
    }
    char line[200];
    std::snprintf(line, sizeof line, "speed profiles: %8s: reach peak at %.3f s, %.3f m/s%s (means)\n", model.c_str(),
                  t / n, v / n,
                  model == "captured" ? "" : (", correlation with captured " + std::to_string(c / n).substr(0, 5)).c_str());
    out << line;
  }
}

}  // namespace synergy::study
