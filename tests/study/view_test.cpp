// study/view.hpp: the viewer page's escaping, its base64, the selection rules, and the page size of
// a 200-run archive (each run with its own captured motion: the largest page that --max-runs 200
// admits for single-motion runs). The page in a browser: scripts/check_viewer.sh.
#include <synergy/study/view.hpp>

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include <synergy/core/errors.hpp>
#include <synergy/archive/archive.hpp>
#include <synergy/prep/synthetic_reaching.hpp>
#include <synergy/study/fit.hpp>

namespace synergy::study {
namespace {

namespace fs = std::filesystem;

const char* const kHostile = "</script><script>window.__pwned=1</script><!-- \xE2\x80\xA8 & \"'";
const std::string kBundle = "window.bundle = 1;";

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// One real fit on the synthetic set, archived.
const FitOutcome& one_fit() {
  static const FitOutcome fit = [] {
    const fs::path dir = fresh("view_fit");
    prep::SyntheticReachingOptions o;
    o.subjects = 1;
    std::ofstream(dir / "reaching.csv") << [&] {
      std::ostringstream s;
      prep::write_synthetic_reaching_csv(s, prep::generate_synthetic_reaching(o), o);
      return s.str();
    }();
    FitRequest req;
    req.motions = {(dir / "reaching.csv").string()};
    req.select.limit = 1;
    req.budget = 100;
    req.archive = (dir / "fit.h5").string();
    SweepOptions so;
    so.threads = 1;
    return run_fit(req, so);
  }();
  return fit;
}

/// An archive of `runs` copies of the fit's run, each on its own copy of the captured motion,
/// the motion's tags and the last run's message hostile.
std::string cloned_archive(const std::string& name, int runs) {
  const FitOutcome& fit = one_fit();
  const archive::ArchiveReader source(fit.archive);
  const archive::RunRecord base = source.run(fit.record.run_id);
  const archive::ReferenceMotion motion = source.motion(base.syntheses.front().motion_id);
  const fs::path dir = fresh(name);
  const std::string path = (dir / "a.h5").string();
  archive::ArchiveWriterOptions wo;
  wo.commit.sync = false;
  archive::ArchiveWriter writer(path, archive::current_provenance(), wo);
  for (int i = 0; i < runs; ++i) {
    archive::ReferenceMotion m = motion;
    m.id = "motion_" + std::to_string(i);
    m.motion.tags["note"] = kHostile;
    writer.add_motion(m);
    archive::RunRecord r = base;
    r.run_id = "run_" + std::to_string(i);
    r.cell.model = i % 2 ? "SA" : "SC";
    r.syntheses.front().motion_id = m.id;
    if (i == runs - 1) r.message = kHostile;
    writer.submit(r);
  }
  writer.finish();
  return path;
}

/// The JSON document a page embeds.
nlohmann::json page_data(const std::string& html) {
  const std::string open = "<script id=\"synergy-data\" type=\"application/json\">";
  const std::size_t a = html.find(open);
  EXPECT_NE(a, std::string::npos);
  const std::size_t b = html.find("</script>", a);
  return nlohmann::json::parse(html.substr(a + open.size(), b - a - open.size()));
}

TEST(View, Base64MatchesRfc4648) {
  EXPECT_EQ(base64("", 0), "");
  EXPECT_EQ(base64("M", 1), "TQ==");
  EXPECT_EQ(base64("Ma", 2), "TWE=");
  EXPECT_EQ(base64("Man", 3), "TWFu");
  EXPECT_EQ(base64("foobar", 6), "Zm9vYmFy");
  const unsigned char bytes[] = {0xFF, 0xFE, 0x00, 0x80};
  EXPECT_EQ(base64(bytes, 4), "//4AgA==");
}

TEST(View, EscapingKeepsMarkupOutOfThePage) {
  EXPECT_EQ(html_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(script_safe_json("{\"k\":\"</script>&\"}"), "{\"k\":\"\\u003c/script\\u003e\\u0026\"}");
  EXPECT_EQ(script_safe_json("\"\xE2\x80\xA8\xE2\x80\xA9\""), "\"\\u2028\\u2029\"");
  EXPECT_EQ(nlohmann::json::parse(script_safe_json(nlohmann::json(kHostile).dump())).get<std::string>(), kHostile);
}

TEST(View, AHostileArchiveStaysTextAndTheDataReadsBack) {
  const std::string path = cloned_archive("view_hostile", 3);
  const archive::ArchiveReader reader(path);
  const ViewPage page = build_view_page(reader, kHostile, ViewSelection{}, kBundle);
  // The page's own script elements only: the data and the bundle.
  std::size_t ends = 0;
  for (std::size_t at = page.html.find("</script"); at != std::string::npos; at = page.html.find("</script", at + 1)) ++ends;
  EXPECT_EQ(ends, 2u);
  EXPECT_EQ(page.html.find("<script>window.__pwned"), std::string::npos);
  EXPECT_EQ(page.html.find("<!--"), std::string::npos);
  EXPECT_NE(page.html.find("<title>synergy view: &lt;/script&gt;"), std::string::npos);
  const nlohmann::json data = page_data(page.html);
  EXPECT_EQ(data["title"], kHostile);
  EXPECT_EQ(data["runs"].size(), 3u);
  EXPECT_EQ(data["runs"][2]["message"], kHostile);
  EXPECT_EQ(data["motions"]["motion_0"]["tags"]["note"], kHostile);
  // Positions decode to the archive's, as float32.
  const archive::RunRecord r = reader.run("run_0");
  const std::string b64 = data["runs"][0]["syntheses"][0]["positions"];
  EXPECT_EQ(b64, [&] {
    std::vector<float> v;
    for (Eigen::Index c = 0; c < r.syntheses[0].motion.positions.cols(); ++c)
      for (int i = 0; i < 3; ++i) v.push_back(static_cast<float>(r.syntheses[0].motion.positions(i, c)));
    return base64(v.data(), v.size() * 4);
  }());
  EXPECT_EQ(data["runs"][0]["syntheses"][0]["frames"], r.syntheses[0].motion.frames());
}

// Run ids from an archive are plain (archive::validate_id), but the page does not rely on it: a record
// with a hostile id, straight to the page builder, stays text too.
TEST(View, AHostileRunIdStaysText) {
  const FitOutcome& fit = one_fit();
  const archive::ArchiveReader reader(fit.archive);
  archive::RunRecord r = reader.run(fit.record.run_id);
  r.run_id = kHostile;
  r.cell.model = kHostile;
  const std::map<std::string, Motion> captured{
      {r.syntheses.front().motion_id, reader.motion(r.syntheses.front().motion_id).motion}};
  const ViewPage page = build_view_page({r}, captured, "t", ViewSelection{}, kBundle);
  EXPECT_EQ(page.html.find("<script>window.__pwned"), std::string::npos);
  const nlohmann::json data = page_data(page.html);
  EXPECT_EQ(data["runs"][0]["id"], kHostile);
  EXPECT_EQ(data["runs"][0]["model"], kHostile);
  EXPECT_EQ(data["motions"].size(), 1u);
}

TEST(View, SelectionsAreCheckedAndFiltered) {
  const std::string path = cloned_archive("view_select", 4);
  const archive::ArchiveReader reader(path);
  ViewSelection sel;
  sel.models = {"SA"};
  EXPECT_EQ(build_view_page(reader, "a", sel, kBundle).runs, 2);
  sel.models = {"SD"};
  EXPECT_THROW(build_view_page(reader, "a", sel, kBundle), InputError);
  sel = {};
  sel.runs = {"run_1", "no_such_run"};
  try {
    build_view_page(reader, "a.h5", sel, kBundle);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "a.h5: no run 'no_such_run' (see: synergy archive list)");
  }
  sel = {};
  sel.max_runs = 3;
  try {
    build_view_page(reader, "a.h5", sel, kBundle);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("4 runs selected, more than --max-runs 3"), std::string::npos) << e.what();
  }
  sel = {};
  sel.motion = "motion_2";
  EXPECT_EQ(build_view_page(reader, "a", sel, kBundle).syntheses, 1);
  EXPECT_THROW(build_view_page(reader, "a", ViewSelection{}, "x = '</script>';"), InputError);
}

TEST(View, A200RunArchiveMakesAPageUnder20MB) {
  const std::string path = cloned_archive("view_200", 201);
  const archive::ArchiveReader reader(path);
  ViewSelection sel;
  EXPECT_THROW(build_view_page(reader, "a", sel, kBundle), InputError) << "201 runs pass --max-runs 200";
  for (int i = 0; i < 200; ++i) sel.runs.push_back("run_" + std::to_string(i));
  const ViewPage page = build_view_page(reader, "a", sel, std::string(520000, ' '));  // the bundle's size
  EXPECT_EQ(page.runs, 200);
  EXPECT_EQ(page.motions, 200);
  const double mb = static_cast<double>(page.html.size()) / 1e6;
  const int frames = reader.run("run_0").syntheses.front().motion.frames();
  std::printf("[ page ] 200 runs of %d frames, each with its own captured motion: %.2f MB\n", frames, mb);
  EXPECT_LT(mb, 20.0);
  sel.max_megabytes = mb / 2;
  EXPECT_THROW(build_view_page(reader, "a", sel, kBundle), InputError);
}

}  // namespace
}  // namespace synergy::study
