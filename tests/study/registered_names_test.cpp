// The one rule of registered names (core/registry.hpp check_registered_name) on the registries
// above core: searchers, capture formats and sweep axes take run-id characters only and no
// built-in name, with the same message format as models and IK optimisers (tests/core/arguments_test.cpp).
#include <string>

#include <gtest/gtest.h>

#include <synergy/core/errors.hpp>
#include <synergy/io/capture_format.hpp>
#include <synergy/search/searcher.hpp>
#include <synergy/study/axes.hpp>

namespace synergy::study {
namespace {

void expect_refused(const std::function<void()>& f, const std::string& prefix, const std::string& problem) {
  try {
    f();
    ADD_FAILURE() << prefix << " accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << what;
    EXPECT_NE(what.find(problem), std::string::npos) << what;
  }
}

TEST(RegisteredNames, ASearcherTakesRunIdCharactersAndNoBuiltInName) {
  const search::SearcherFactory f = [] { return search::make_searcher("anneal", {}); };
  for (const char* name : {"anneal", "cmaes", "pso_gen"})
    expect_refused([&] { search::register_searcher(name, f); }, "register_searcher: '", "a built-in name");
  for (const char* name : {"my,searcher", "my/searcher", "my.searcher", "my\nsearcher"})
    expect_refused([&] { search::register_searcher(name, f); }, "register_searcher: '", "letters, digits, _ - + only");
}

TEST(RegisteredNames, ACaptureFormatTakesRunIdCharactersAndNoBuiltInName) {
  io::CaptureFormat format;
  format.extensions = {".upts"};
  format.read = [](const std::string&, const io::LoadOptions&) { return std::vector<Motion>{}; };
  for (const char* name : {"bvh", "csv", "synthetic"})
    expect_refused([&] { io::register_capture_format(name, format); }, "register_capture_format: '", "a built-in name");
  expect_refused([&] { io::register_capture_format("u,pts", format); }, "register_capture_format: 'u,pts': ",
                 "letters, digits, _ - + only");
}

TEST(RegisteredNames, ASweepAxisKeyAndIdPrefixTakeRunIdCharacters) {
  SweepAxis a;
  a.attribute = "scale";
  a.kind = AxisKind::Reals;
  a.lo = 0.1;
  a.hi = 10;
  a.defaults = {"1"};
  a.apply = [](const AxisValue&, SweepPoint&) {};
  a.key = "sca,les";
  a.id_prefix = "g";
  expect_refused([&] { register_sweep_axis(a); }, "register_sweep_axis", "letters, digits, _ - + only");
  a.key = "scales";
  a.id_prefix = "g.";
  expect_refused([&] { register_sweep_axis(a); }, "register_sweep_axis", "letters, digits, _ - + only");
  a.key = "seeds";
  a.id_prefix = "g";
  expect_refused([&] { register_sweep_axis(a); }, "register_sweep_axis", "");
  EXPECT_EQ(find_sweep_axis("scales"), nullptr);
}

}  // namespace
}  // namespace synergy::study
