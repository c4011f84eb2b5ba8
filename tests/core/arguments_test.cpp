// core/arguments.*: a value checked against its description (types, ranges, finiteness, text before
// conversion), the DoF bound that every model checks before it allocates, and the rule of
// registered names (core/registry.hpp) for models and IK optimisers.
#include <synergy/core/arguments.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include <synergy/core/errors.hpp>
#include <synergy/core/options.hpp>
#include <synergy/core/ik_optimiser.hpp>
#include <synergy/core/registry.hpp>
#include <synergy/core/synergy_model.hpp>

namespace synergy {
namespace {

TEST(Arguments, EveryArgumentHasADescriptionWithARange) {
  for (const char* name : {"threads", "limit", "progress_interval", "dofs", "seed"}) {
    const OptionSpec& s = argument_spec(name);
    EXPECT_EQ(s.name, name);
    EXPECT_TRUE(std::isfinite(s.range.lo) && std::isfinite(s.range.hi)) << name;
  }
  EXPECT_THROW((void)argument_spec("nope"), InternalError);
  EXPECT_EQ(argument_spec("dofs").range.hi, kMaxDofs);
}

TEST(Arguments, ATextIsCheckedBeforeConversion) {
  const OptionSpec& seed = argument_spec("seed");
  EXPECT_EQ(check_argument_text(seed, "7", "--seed"), "");
  EXPECT_EQ(check_argument_text(seed, "-1", "--seed"), "--seed: -1: must be in [0, 9e+18]");
  EXPECT_EQ(check_argument_text(seed, "18446744073709551615", "--seed"), "--seed: 18446744073709551615: must be in [0, 9e+18]");
  EXPECT_EQ(check_argument_text(seed, "1.5", "--seed"), "--seed: 1.5: not an integer");
  EXPECT_EQ(check_argument_text(seed, "1e3", "--seed"), "--seed: 1e3: not an integer");
  EXPECT_EQ(check_argument_text(seed, "", "--seed"), "--seed: empty (expected integer)");
  const OptionSpec& interval = argument_spec("progress_interval");
  EXPECT_EQ(check_argument_text(interval, "0.25", "i"), "");
  EXPECT_EQ(check_argument_text(interval, "nan", "i"), "i: nan: not a finite number");
  EXPECT_EQ(check_argument_text(interval, "0", "i"), "i: 0: must be in (0, 86400]");
  EXPECT_EQ(check_argument_text(interval, "1x", "i"), "i: 1x: not a number");
}

TEST(Arguments, ANumberIsCheckedForItsTypeRangeAndFiniteness) {
  const OptionSpec& threads = argument_spec("threads");
  EXPECT_EQ(check_argument_value(threads, 4, "threads"), "");
  EXPECT_EQ(check_argument_value(threads, -5, "threads"), "threads: -5: must be in [0, 1024]");
  EXPECT_EQ(check_argument_value(threads, 2.5, "threads"), "threads: 2.5: not an integer");
  EXPECT_EQ(check_argument_value(threads, std::nan(""), "threads"), "threads: nan: not a finite number");
  EXPECT_EQ(check_argument_value(argument_spec("progress_interval"), std::numeric_limits<double>::infinity(), "p"),
            "p: inf: not a finite number");
}

TEST(Arguments, ADofCountOutsideTheChainLimitIsRefusedBeforeAnyAllocation) {
  EXPECT_NO_THROW(check_dof_count(1));
  EXPECT_NO_THROW(check_dof_count(kMaxDofs));
  for (const int n : {0, -1, -2, kMaxDofs + 1, 100000, std::numeric_limits<int>::min()})
    EXPECT_THROW(check_dof_count(n), InputError) << n;
  for (const char* name : {"SA", "SC", "SD", "MF-phiA", "MF-phiC"}) {
    const auto m = make_synergy_model(name);
    for (const int n : {0, -1, -2, 100000}) {
      Eigen::VectorXd lo, hi;
      EXPECT_THROW(m->bounds(n, lo, hi), InputError) << name << " " << n;
      EXPECT_THROW((void)m->parameter_count(n), InputError) << name << " " << n;
      EXPECT_THROW((void)m->parameter_names(n), InputError) << name << " " << n;
      EXPECT_THROW((void)m->neutral(n), InputError) << name << " " << n;
    }
    EXPECT_EQ(m->neutral(7).size(), m->parameter_count(7));
  }
  try {
    (void)make_synergy_model("MF-phiA")->neutral(100000);
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "dofs: 100000: must be in [1, 24]");
  }
}

TEST(RegisteredNames, HoldRunIdCharactersOnlyInOneMessageFormat) {
  EXPECT_NO_THROW(check_registered_name("register_x", "My_model-2+b", false));
  for (const char* bad : {"a,b", "a/b", "a.b", "a b", "x\ny", "é"}) {
    try {
      check_registered_name("register_x", bad, false);
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("register_x: '", 0), 0u) << what;
      EXPECT_NE(what.find("a name holds letters, digits, _ - + only (it is part of run ids)"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    }
  }
  EXPECT_THROW(check_registered_name("register_x", "", false), InputError);
  EXPECT_THROW(check_registered_name("register_x", std::string(65, 'a'), false), InputError);
  try {
    check_registered_name("register_x", "SA", true);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "register_x: 'SA': a built-in name");
  }
}

TEST(RegisteredNames, AUserModelTakesNoBuiltInNameGainTimeNamesIncluded) {
  const ModelFactory factory = [] { return make_synergy_model("SC"); };
  for (const char* name : {"SA", "SB", "SC", "SD", "MJ", "MA-phiA", "MB-phiC", "MF-phiMJ"})
    EXPECT_THROW(register_synergy_model(name, factory), InputError) << name;
  for (const char* name : {"a,b", "a/b", "a.b", "a\nb"}) EXPECT_THROW(register_synergy_model(name, factory), InputError);
  EXPECT_NO_THROW(register_synergy_model("MB-phiZ", factory));  // not a GAIN-TIME pair: a free name
  EXPECT_TRUE(unregister_synergy_model("MB-phiZ"));
  EXPECT_EQ(make_synergy_model("SC")->name(), "SC");
}

TEST(RegisteredNames, AUserIkOptimiserTakesNoBuiltInName) {
  const IkFactory factory = [](const IkOptions& o) { return make_ik_optimiser("JT", o); };
  for (const char* name : {"JT", "NJT", "SVD", "DLS", "my,ik", "my.ik"})
    EXPECT_THROW(register_ik_optimiser(name, factory), InputError) << name;
  EXPECT_NO_THROW(register_ik_optimiser("my_ik", factory));
}

// A command line's KEY=VALUE (--format-option, the recovery benchmark's searcher options) is typed
// as a study file would spell it, and reads back as option_value_text writes it.
TEST(OptionValueFromText, TypesValuesAsAStudyFileSpellsThem) {
  EXPECT_EQ(option_value_from_text("true"), OptionValue{true});
  EXPECT_EQ(option_value_from_text("false"), OptionValue{false});
  EXPECT_EQ(option_value_from_text("12"), OptionValue{std::int64_t{12}});
  EXPECT_EQ(option_value_from_text("-3"), OptionValue{std::int64_t{-3}});
  EXPECT_EQ(option_value_from_text("0.5"), OptionValue{0.5});
  EXPECT_EQ(option_value_from_text("1e3"), OptionValue{1000.0});
  EXPECT_EQ(option_value_from_text("budget"), OptionValue{std::string("budget")});
  EXPECT_EQ(option_value_from_text("12abc"), OptionValue{std::string("12abc")});
  EXPECT_EQ(option_value_from_text(""), OptionValue{std::string()});
  EXPECT_EQ(option_value_text(option_value_from_text("0.1")), "0.1");
}

}  // namespace
}  // namespace synergy
