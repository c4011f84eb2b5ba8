// synergy_recovery: the recovery benchmark (study/recovery.hpp, docs/results.md "A default
// searcher that finds known parameters"). Draws ground truths for each model, synthesises them,
// fits them with each searcher at each budget and prints, per budget, model and searcher, the
// median recovery (fit distance / SA's best distance) with its 95% bootstrap interval, the 90th
// percentile and the worst. Every case, searcher and budget is one independent task; the threads
// only share them out, so the figures do not depend on the thread count.
//
//   build/benchmarks/synergy_recovery                       # the documented fresh draw, 6,000 evaluations
//   build/benchmarks/synergy_recovery --budgets 1000,2000,4000,6000,12000,25000,50000 --models SC,SD
//   build/benchmarks/synergy_recovery --seed 7 --cases 20   # a tuning draw (not the documented one)
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include <synergy/core/errors.hpp>
#include <synergy/io/data_root.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/recovery.hpp>

using namespace synergy;

int main(int argc, char** argv) {
  CLI::App app{"synergy_recovery: can each searcher find known parameters on cases it was not tuned on? "
               "(study/recovery.hpp, docs/results.md)"};
  study::RecoveryOptions options;
  std::vector<std::string> searchers{"anneal", "anneal_adaptive", "cmaes", "de"};
  std::vector<std::int64_t> budgets{6000};
  std::string data_root, csv_path;
  bool require_hugmp = false;
  int threads = 0;
  std::uint64_t fit_seed = 1;
  app.add_option("--seed", options.draw_seed, "draw seed (20261222: the documented fresh draw of docs/results.md)")
      ->capture_default_str();
  app.add_option("--cases", options.cases_per_model, "cases per model")->capture_default_str()->check(CLI::PositiveNumber);
  app.add_option("--motions", options.motions_per_case, "training motions per case (one truth, each its own target)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--models", options.models, "models whose ground truths are drawn")->delimiter(',')->capture_default_str();
  app.add_option("--ik", options.ik, "optimisers, taken in turn by case")->delimiter(',')->capture_default_str();
  app.add_option("--searchers", searchers, "searchers, each at its default options or NAME:KEY=VALUE;KEY=VALUE")->delimiter(',')->capture_default_str();
  app.add_option("--budgets", budgets, "evaluations per fit (one training motion per case)")
      ->delimiter(',')
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  app.add_option("--fit-seed", fit_seed, "the searchers' seed")->capture_default_str();
  app.add_option("--data-root", data_root,
                 "folder holding hug_mp/ (default: SYNERGY_DATA, SYNERGY_MOCAP_DIR, then ../shared/mocap beside the source)");
  app.add_flag("--active-sigmoids", options.active_sigmoids,
               "draw each sigmoid's midpoint o/s within the first 80% of the motion (every DoF active; harder)");
  app.add_flag("--require-hugmp", require_hugmp, "fail when the HuG-MP pool cannot be loaded (otherwise: synthetic only)");
  app.add_option("--threads", threads, "worker threads (0: all cores)")->capture_default_str()->check(CLI::NonNegativeNumber);
  app.add_option("--csv", csv_path, "also write one row per case, searcher and budget to this CSV file");
  CLI11_PARSE(app, argc, argv);

  try {
    for (const std::string& s : searchers) {  // unknown names and options fail now
      const auto [name, values] = study::parse_searcher_spec(s);
      search::make_searcher(name, values);
    }
    std::vector<study::RecoveryPool> pools;
    const std::string source = SYNERGY_SOURCE_DIR;
    const io::DataRoot root = io::data_root_override(data_root);
    const std::string mocap = !root.path.empty() ? root.path : source + "/../shared/mocap";
    try {
      pools.push_back(study::recovery_pool("hugmp", source + "/datasets/studies/hugmp_two_subjects.toml", mocap));
    } catch (const std::exception& e) {
      if (require_hugmp) throw;
      std::fprintf(stderr, "synergy_recovery: HuG-MP pool not loaded (%s); drawing from the synthetic pool only\n",
                   e.what());
    }
    pools.push_back(study::recovery_pool("synthetic", source + "/benchmarks/recovery/synthetic_pool.toml"));
    for (const auto& p : pools) std::fprintf(stderr, "pool %s: %zu motions\n", p.name.c_str(), p.entries.size());

    const std::vector<study::RecoveryCase> cases = study::draw_recovery_cases(pools, options);
    int redraws = 0;
    for (const auto& c : cases) redraws += c.redraws;
    std::fprintf(stderr, "%zu cases of %d motion(s) (draw seed %llu, %d refused draws)\n", cases.size(),
                 options.motions_per_case, static_cast<unsigned long long>(options.draw_seed), redraws);

    struct Task {
      size_t c, s, b;
    };
    std::vector<Task> tasks;
    for (size_t c = 0; c < cases.size(); ++c)
      for (size_t s = 0; s < searchers.size(); ++s)
        for (size_t b = 0; b < budgets.size(); ++b) tasks.push_back({c, s, b});
    std::vector<study::RecoveryResult> results(tasks.size());
    std::atomic<size_t> next{0}, done{0};
    std::mutex error_mutex;
    std::string error;
    const int workers = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    for (int w = 0; w < workers; ++w)
      pool.emplace_back([&] {
        for (size_t i; (i = next.fetch_add(1)) < tasks.size();) {
          try {
            results[i] = study::run_recovery(cases[tasks[i].c], searchers[tasks[i].s], budgets[tasks[i].b], fit_seed);
          } catch (const std::exception& e) {
            std::lock_guard lock(error_mutex);
            if (error.empty()) error = e.what();
            next = tasks.size();
          }
          const size_t d = ++done;
          if (d % 100 == 0 || d == tasks.size()) std::fprintf(stderr, "\r%zu / %zu fits", d, tasks.size());
        }
      });
    for (auto& t : pool) t.join();
    std::fprintf(stderr, "\n");
    if (!error.empty()) throw std::runtime_error(error);

    if (!csv_path.empty()) {
      std::ofstream csv(csv_path);
      if (!csv) throw io::IoError(csv_path + ": cannot be written");
      csv << "model,case,ik,pool,motion,redraws,normaliser_m,sa_gain,searcher,budget,evaluations,distance_m,recovery,seconds\n";
      csv.precision(9);
      for (size_t i = 0; i < tasks.size(); ++i) {
        const auto& c = cases[tasks[i].c];
        const auto& r = results[i];
        csv << c.model << ',' << c.index << ',' << c.ik << ',' << c.pool << ',' << c.motion << ',' << c.redraws << ','
            << c.normaliser << ',' << c.sa_gain << ',' << r.searcher << ',' << r.budget << ',' << r.evaluations << ','
            << r.distance << ',' << r.recovery << ',' << r.seconds << '\n';
      }
      if (!csv) throw io::IoError(csv_path + ": write failed");
    }

    // The recoveries of one (budget, model, searcher), in case order: the cases are paired.
    const auto recoveries = [&](size_t b, const std::string& model, size_t s) {
      std::vector<double> v;
      for (size_t i = 0; i < tasks.size(); ++i)
        if (tasks[i].b == b && tasks[i].s == s && cases[tasks[i].c].model == model) v.push_back(results[i].recovery);
      return v;
    };
    // recovery per (budget, model, searcher), in the order given
    std::printf("| budget | model | searcher | n | median %% [95%% CI] | p90 %% | worst %% |\n");
    std::printf("| --- | --- | --- | --- | --- | --- | --- |\n");
    for (size_t b = 0; b < budgets.size(); ++b)
      for (const std::string& model : options.models)
        for (size_t s = 0; s < searchers.size(); ++s) {
          const study::RecoverySummary sum = study::summarise_recovery(recoveries(b, model, s));
          std::printf("| %lld | %s | %s | %d | %.2f [%.2f, %.2f] | %.2f | %.1f |\n", static_cast<long long>(budgets[b]),
                      model.c_str(), searchers[s].c_str(), sum.n, 100 * sum.median.estimate, 100 * sum.median.lo,
                      100 * sum.median.hi, 100 * sum.p90, 100 * sum.worst);
        }

    // Each searcher against the default on the same cases: the Wilcoxon signed-rank test of the
    // paired recoveries (other − default), Holm-corrected per budget and model; r > 0: the other
    // searcher recovers worse than the default.
    const auto def = std::find(searchers.begin(), searchers.end(), std::string(search::kDefaultSearcher));
    if (def != searchers.end() && searchers.size() > 1) {
      const size_t d = static_cast<size_t>(def - searchers.begin());
      std::printf("\n| budget | model | searcher | vs %s: Wilcoxon p (Holm) | rank-biserial r | other worse on |\n",
                  search::kDefaultSearcher);
      std::printf("| --- | --- | --- | --- | --- | --- |\n");
      for (size_t b = 0; b < budgets.size(); ++b)
        for (const std::string& model : options.models) {
          const std::vector<double> base = recoveries(b, model, d);
          std::vector<size_t> others;
          std::vector<study::stats::Wilcoxon> tests;
          std::vector<double> p;
          std::vector<int> worse;
          for (size_t s = 0; s < searchers.size(); ++s) {
            if (s == d) continue;
            const std::vector<double> v = recoveries(b, model, s);
            others.push_back(s);
            tests.push_back(study::stats::wilcoxon_signed_rank(base, v));
            p.push_back(tests.back().p);
            int w = 0;
            for (size_t k = 0; k < v.size(); ++k) w += v[k] > base[k] ? 1 : 0;
            worse.push_back(w);
          }
          const std::vector<double> adjusted = study::stats::holm(p);
          for (size_t k = 0; k < others.size(); ++k)
            std::printf("| %lld | %s | %s | %.2g | %+.2f | %d of %zu |\n", static_cast<long long>(budgets[b]), model.c_str(),
                        searchers[others[k]].c_str(), adjusted[k], tests[k].rank_biserial, worse[k], base.size());
        }
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "synergy_recovery: %s\n", e.what());
    return 2;
  }
}
