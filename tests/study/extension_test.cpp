// Extending synergy from the user's own code (docs/extending.md): a synergy model and a searcher
// with options, a capture format and a sweep axis, registered here and nowhere in the library,
// named by a study file, run through the sweep, stored in the archive and replayed or reported.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string_view>

#include <synergy/core/synergy_model.hpp>
#include <synergy/io/capture_format.hpp>
#include <synergy/io/text_file.hpp>
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/replay.hpp>
#include <synergy/study/report.hpp>
#include <synergy/study/sweep.hpp>
#include "tests/study/synthetic_folder.hpp"
#include "tests/test_support.hpp"

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

/// A one-parameter model the library does not have: every DoF's update scaled by g·(1 − e^(−t/τ))
/// with a fixed τ = 0.2 s (a first-order onset instead of the paper's sigmoid).
class OnsetModel final : public SynergyModel {
 public:
  std::string name() const override { return "UserOnset"; }
  int parameter_count(int) const override { return 1; }
  void bounds(int, Eigen::VectorXd& lower, Eigen::VectorXd& upper) const override {
    lower = Eigen::VectorXd::Constant(1, -5.0);
    upper = Eigen::VectorXd::Constant(1, 5.0);
  }
  std::vector<std::string> parameter_names(int) const override { return {"g"}; }
  Params neutral(int) const override { return Params::Constant(1, 1.0); }
  void apply(double t, const VectorQ&, const VectorQ& dtheta, const Params& p, VectorQ& out) const override {
    out = (p[0] * (1.0 - std::exp(-t / 0.2))) * dtheta;
  }
};

/// A searcher with one option: evaluate `grid` evenly spaced gains and keep the best.
struct GridOptions {
  int grid = 5;
  std::string validate() const { return check_option_ranges(*this); }
};
template <class V, class O>
  requires std::same_as<std::remove_const_t<O>, GridOptions>
void describe_options(V& v, O& o) {
  v.integer(o.grid, {"grid", "", "values tried for the first parameter", Range::closed(2, 1000)});
}

class GridSearcher final : public search::Searcher {
 public:
  explicit GridSearcher(GridOptions o) : options_(o) {}
  std::string name() const override { return "user_grid"; }
  search::FitSummary fit(search::Engine& engine, search::Evaluator& evaluator,
                         const search::SearchSettings&) override {
    const search::Objective& objective = evaluator.objective();
    search::FitSummary s;
    s.searcher = name();
    s.best_score = std::numeric_limits<double>::infinity();
    std::vector<double> per(static_cast<size_t>(objective.num_references()));
    for (int i = 0; i < options_.grid; ++i) {
      Params p = objective.lower();
      p[0] = objective.lower()[0] + (objective.upper()[0] - objective.lower()[0]) * i / (options_.grid - 1);
      const double score = engine.execute([&] { return evaluator.score(p, per.data()); });
      s.evaluations += objective.num_references();
      if (score < s.best_score) {
        s.best_score = score;
        s.best_params = p;
      }
    }
    s.best_distance = s.best_score / objective.num_references();
    s.history.push_back({s.best_score, s.best_score, s.best_score, 0.0, 0.0, s.evaluations});
    return s;
  }

 private:
  GridOptions options_;
};

using testing::synthetic_folder;

TEST(Extension, AUserModelAndSearcherRunThroughAStudyFromUserCodeOnly) {
  register_synergy_model("UserOnset", [] { return std::make_unique<OnsetModel>(); });
  search::register_searcher("user_grid",
                            search::searcher_entry<GridOptions>(
                                "tries evenly spaced gains", [](const GridOptions& o) {
                                  return std::make_unique<GridSearcher>(o);
                                }));
  const fs::path dir = synthetic_folder("extension");
  std::ofstream(dir / "user.toml") << "[study]\nname = \"user\"\noutput = \"user.h5\"\n[[sources]]\n"
                                      "format = \"synthetic\"\npath = \"reaching.csv\"\ntargets = [1]\n"
                                      "[fit]\nbudget = 100\n[sweep]\nmodels = [\"UserOnset\", \"SA\"]\n"
                                      "searchers = [\"user_grid\"]\n[searcher.user_grid]\ngrid = 7\n";
  const StudyConfig study = read_study((dir / "user.toml").string());
  EXPECT_EQ(study.searcher_options.at("user_grid").at("grid"), OptionValue(std::int64_t{7}));
  run_sweep(study, resolve_training_groups(study), {});
  const archive::ArchiveReader reader(study.output);
  ASSERT_EQ(reader.run_ids().size(), 2u);
  for (const std::string& id : reader.run_ids()) {
    const archive::RunRecord run = reader.run(id);
    EXPECT_EQ(run.status, archive::RunStatus::Ok) << run.message;
    EXPECT_EQ(run.cell.searcher, "user_grid");
    EXPECT_EQ(run.evaluations, 7) << id;  // the study's option reached the searcher
    EXPECT_TRUE(replay_run(run).bit_identical) << id;  // the archive names the user's model
  }
  EXPECT_TRUE(reader.has_run("P01_trial1_target1.UserOnset.JT.user_grid.s1"));
  // The option is checked against the user's description like any built-in's.
  std::ofstream(dir / "bad.toml") << "[study]\n[[sources]]\nformat = \"synthetic\"\npath = \"reaching.csv\"\n"
                                     "[searcher.user_grid]\ngrid = 1\n";
  try {
    read_study((dir / "bad.toml").string());
    ADD_FAILURE() << "grid = 1 accepted";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:6: searcher.user_grid.grid: 1: must be in [2, 1000]"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}


/// A sweep axis the library does not have: a factor on the study's JT gain λ ([ik] jt_gain).
SweepAxis jt_gain_scale_axis() {
  SweepAxis a;
  a.key = "jt_gain_scales";
  a.attribute = "jt_gain_scale";
  a.help = "factors on the [ik] JT gain";
  a.kind = AxisKind::Reals;
  a.lo = 0.1;
  a.hi = 10;
  a.defaults = {"1"};
  a.id_prefix = "g";
  a.apply = [](const AxisValue& v, SweepPoint& p) { p.ik_options.jt_gain *= v.real; };
  return a;
}

/// Removes the axis again, so the binary's other tests see the built-in axes only.
struct AxisGuard {
  explicit AxisGuard(SweepAxis a) : key(a.key) { register_sweep_axis(std::move(a)); }
  ~AxisGuard() { unregister_sweep_axis(key); }
  std::string key;
};

TEST(Extension, AUserSweepAxisNamesItsRunsSplitsWarmStartsAndReachesTheArchiveAndReport) {
  const size_t builtin = sweep_axes().size();
  {
    AxisGuard guard(jt_gain_scale_axis());
    ASSERT_EQ(sweep_axes().size(), builtin + 1);
    EXPECT_EQ(sweep_axes().back().key, "seeds");  // a registered axis goes before the seeds
    EXPECT_THROW(register_sweep_axis(jt_gain_scale_axis()), InputError);  // the key is taken
    SweepAxis reserved = jt_gain_scale_axis();
    reserved.key = "other";
    reserved.attribute = "target";  // a cell attribute the archive already uses
    EXPECT_THROW(register_sweep_axis(reserved), InputError);
    EXPECT_THROW(unregister_sweep_axis("models"), InputError);

    const fs::path dir = synthetic_folder("extension_axis");
    const std::string head = "[study]\nname = \"axis\"\noutput = \"axis.h5\"\n[[sources]]\n"
                             "format = \"synthetic\"\npath = \"reaching.csv\"\ntargets = [1]\n"
                             "[fit]\nbudget = 60\nwarm_start = \"nested\"\n";
    std::ofstream(dir / "axis.toml") << head << "[sweep]\nmodels = [\"SA\", \"SB\"]\njt_gain_scales = [1, 2.5]\n";
    std::ofstream(dir / "bad.toml") << head << "[sweep]\njt_gain_scales = [1, 0]\n";
    try {
      read_study((dir / "bad.toml").string());
      ADD_FAILURE() << "a scale outside the axis's range was accepted";
    } catch (const io::IoError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.toml:12: sweep.jt_gain_scales: 0 is outside [0.1, 10]"),
                std::string::npos)
          << e.what();
    }
    const StudyConfig study = read_study((dir / "axis.toml").string());
    ASSERT_EQ(study.axis_values.at("jt_gain_scales").size(), 2u);
    // The resolved configuration keeps the axis and reads back to the same points.
    EXPECT_NE(study.resolved_toml().find("jt_gain_scales = [1, 2.5]"), std::string::npos) << study.resolved_toml();
    std::vector<std::string> ids, again;
    for (const SweepPoint& p : sweep_points(study)) ids.push_back(p.id());
    for (const SweepPoint& p : sweep_points(parse_study(study.resolved_toml(), "again.toml"))) again.push_back(p.id());
    EXPECT_EQ(ids, again);
    // At its default the axis leaves run ids as they were; other values name themselves.
    EXPECT_EQ(ids, (std::vector<std::string>{"SA.JT.anneal_adaptive.s1", "SA.JT.anneal_adaptive.g2.5.s1",
                                             "SB.JT.anneal_adaptive.s1", "SB.JT.anneal_adaptive.g2.5.s1"}));

    const auto groups = resolve_training_groups(study);
    const StudyPlan plan = plan_study(study, groups);
    ASSERT_EQ(plan.cells.size(), 4u);
    for (size_t i = 0; i < plan.cells.size(); ++i) {
      const SweepCell& c = plan.cells[i];
      EXPECT_DOUBLE_EQ(c.point.ik_options.jt_gain, study.ik.jt_gain * (i % 2 ? 2.5 : 1.0)) << c.run_id;
      // SB starts from the SA fit of its own scale only: the axis splits warm-start groups.
      if (c.point.model == "SB") {
        ASSERT_EQ(plan.jobs[i].needs.size(), 1u) << c.run_id;
        EXPECT_EQ(plan.jobs[i].needs[0], plan.cells[i - 2].run_id);
      }
    }
    run_study(study, plan, {});
    const archive::ArchiveReader reader(study.output);
    ASSERT_EQ(reader.run_ids().size(), 4u);
    std::vector<archive::RunSummary> summaries;
    for (const SweepCell& c : plan.cells) {
      const archive::RunRecord run = reader.run(c.run_id);
      EXPECT_EQ(run.status, archive::RunStatus::Ok) << run.message;
      EXPECT_EQ(run.cell.extra.at("jt_gain_scale"), c.point.values[sweep_axes().size() - 2].text) << c.run_id;
      EXPECT_DOUBLE_EQ(run.ik_options.jt_gain, c.point.ik_options.jt_gain);  // what the fit used
      EXPECT_TRUE(replay_run(run).bit_identical) << c.run_id;
      summaries.push_back(reader.summary(c.run_id));
    }
    // The report keeps the scales apart: each (model, scale) is its own row.
    std::set<std::string> labels;
    for (const DistanceStats& d : build_report(summaries).cells) labels.insert(d.model);
    EXPECT_EQ(labels, (std::set<std::string>{"SA", "SA+g2.5", "SB", "SB+g2.5"}));
    fs::remove_all(dir);
  }
  EXPECT_EQ(sweep_axes().size(), builtin);
}

/// A capture format the library does not have: "userpts", a first line "userpts SUBJECT RATE_HZ
/// SWITCH" (the frame where the return begins: its own segmentation, kept as the switch_frames tag
/// that prep's extract_task reads), then per frame the shoulder, elbow and hand positions in metres
/// (trunk frame), 9 numbers.
std::vector<Motion> read_userpts(const std::string& path, const io::LoadOptions&) {
  std::istringstream in(io::read_text_file(path));
  std::string line, magic;
  Motion m;
  std::getline(in, line);
  std::istringstream head(line);
  int switch_frame = 0;
  if (!(head >> magic >> m.tags["subject"] >> m.rate_hz >> switch_frame) || magic != "userpts" || !(m.rate_hz > 0))
    throw io::IoError(io::where(path, 1, "expected 'userpts SUBJECT RATE_HZ SWITCH'"));
  m.tags["switch_frames"] = std::to_string(switch_frame);
  std::vector<Eigen::Vector3d> points;
  for (long n = 2; std::getline(in, line); ++n) {
    std::istringstream row(line);
    double v[9];
    for (double& x : v)
      if (!(row >> x)) throw io::IoError(io::where(path, n, "expected 9 numbers (shoulder, elbow, hand xyz)"));
    for (int k = 0; k < 3; ++k) points.emplace_back(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
  }
  m.resize(static_cast<int>(points.size() / 3), {Role::Shoulder, Role::Elbow, Role::EndEffector});
  for (size_t i = 0; i < points.size(); ++i) m.positions.col(static_cast<Eigen::Index>(i)) = points[i];
  m.name = fs::path(path).stem().string();
  return {std::move(m)};
}

void write_userpts(const fs::path& path, const SegmentedMotion& trial) {
  const Motion& m = trial.motion;
  std::ofstream out(path);
  out.precision(17);
  out << "userpts " << m.tags.at("subject") << " " << m.rate_hz << " " << trial.task.targets.at(1).begin_frame << "\n";
  for (int f = 0; f < m.frames(); ++f) {
    for (const Role r : {Role::Shoulder, Role::Elbow, Role::EndEffector}) {
      const Eigen::Vector3d x = m.point(f, m.role_index(r));
      out << x.x() << " " << x.y() << " " << x.z() << " ";
    }
    out << "\n";
  }
}

TEST(Extension, AUserCaptureFormatIsReadByLoadAnyMotionAndRunsThroughAStudy) {
  io::CaptureFormat userpts;
  userpts.summary = "shoulder, elbow and hand points per frame (a test's format)";
  userpts.extensions = {".upts", ".csv"};
  userpts.sniff = [](std::string_view head) { return head.rfind("userpts ", 0) == 0; };
  userpts.read = read_userpts;
  io::register_capture_format("userpts", userpts);
  const fs::path dir = fs::path(::testing::TempDir()) / ("extension_format_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "takes");
  prep::SyntheticReachingOptions o;
  o.subjects = 1;
  const std::vector<SegmentedMotion> trials = prep::generate_synthetic_reaching(o);
  ASSERT_GE(trials.size(), 2u);
  write_userpts(dir / "takes" / "a.upts", trials[0]);
  write_userpts(dir / "takes" / "b.upts", trials[1]);
  write_userpts(dir / "shared_extension.csv", trials[0]);

  // load_any_motion: by the extension, and by the sniff among the formats of .csv files.
  EXPECT_EQ(io::motion_file_format((dir / "takes" / "a.upts").string()), "userpts");
  EXPECT_EQ(io::motion_file_format((dir / "shared_extension.csv").string()), "userpts");
  const std::vector<Motion> got = io::load_any_motion((dir / "takes" / "a.upts").string());
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].frames(), trials[0].motion.frames());
  EXPECT_EQ(got[0].tags.at("subject"), "P01");
  const auto names = io::capture_format_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "userpts"), names.end());

  // A study source of the format, a folder of its files, through the sweep.
  std::ofstream(dir / "user.toml") << "[study]\nname = \"user\"\noutput = \"user.h5\"\n[[sources]]\n"
                                      "format = \"userpts\"\npath = \"takes\"\n"
                                      "[fit]\nbudget = 100\n[sweep]\nmodels = [\"SA\"]\n";
  const StudyConfig study = read_study((dir / "user.toml").string());
  const std::vector<TrainingGroup> groups = resolve_training_groups(study);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].motions.at(0).subject, "P01");
  EXPECT_EQ(groups[0].motions.at(0).task.targets.size(), 2u);  // reach and return, from the tags
  run_sweep(study, groups, {});
  const archive::ArchiveReader reader(study.output);
  ASSERT_EQ(reader.run_ids().size(), 2u);
  for (const std::string& id : reader.run_ids()) EXPECT_EQ(reader.run(id).status, archive::RunStatus::Ok) << id;
  EXPECT_TRUE(reader.has_run("a.SA.JT.anneal_adaptive.s1"));

  // Misuse: a selection key the format does not take, a malformed file, a bad registration.
  std::ofstream(dir / "bad.toml") << "[study]\n[[sources]]\nformat = \"userpts\"\npath = \"takes\"\ntasks = [4]\n";
  try {
    read_study((dir / "bad.toml").string());
    ADD_FAILURE() << "tasks accepted for a userpts source";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.toml:5: sources.tasks: only hugmp sources select by task"),
              std::string::npos)
        << e.what();
  }
  std::ofstream(dir / "takes" / "broken.upts") << "userpts P01 100 50\n0 0 0 1 2\n";
  try {
    io::load_any_motion((dir / "takes" / "broken.upts").string());
    ADD_FAILURE() << "broken.upts read";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.upts:2: expected 9 numbers"), std::string::npos) << e.what();
  }
  io::CaptureFormat bad = userpts;
  bad.extensions = {"upts"};
  EXPECT_THROW(io::register_capture_format("nodot", bad), InputError);
  bad.extensions = {".upts"};
  bad.selection_keys = {"taskz"};
  EXPECT_THROW(io::register_capture_format("badkey", bad), InputError);
  EXPECT_TRUE(io::unregister_capture_format("userpts"));
  try {
    read_study((dir / "user.toml").string());
    ADD_FAILURE() << "an unregistered format accepted";
  } catch (const io::IoError& e) {
    EXPECT_NE(std::string(e.what()).find("sources.format: unknown format 'userpts'"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace synergy::study
