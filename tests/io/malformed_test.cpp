// Malformed input: every reader throws IoError with one "file:line: problem" line, never crashes,
// never allocates from a header value. Also replays the fuzzers' regression inputs (tests/io/data).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "fuzz_skeleton.hpp"
#include <synergy/io/asf_amc.hpp>
#include <synergy/io/bvh.hpp>
#include <synergy/io/text_file.hpp>
#include "io_test_support.hpp"

namespace synergy::io {
namespace {

using testing::expect_io_error;

const std::string kHeader =
    "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n"
    "  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\n";

struct Case {
  const char* what;
  std::string text;
  const char* needle;
};

TEST(Malformed, BvhCasesThrowNamingTheLine) {
  const std::vector<Case> cases = {
      {"empty", "", "1: unexpected end of file, expected HIERARCHY"},
      {"no hierarchy", "HIERARCH\n", "expected HIERARCHY"},
      {"truncated hierarchy", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0", "unexpected end of file"},
      {"bad offset", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 x 0\n", "4: expected a number for OFFSET, got 'x'"},
      {"nan offset", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 nan 0\n", "non-finite OFFSET"},
      {"unknown channel", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 2 Xposition Wrotation\n", "unknown channel 'Wrotation'"},
      {"huge channel count", "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 99999999\n", "channel count"},
      {"missing brace", "HIERARCHY\nROOT Hips\n  OFFSET 0 0 0\n", "expected '{'"},
      {"no name", "HIERARCHY\nROOT\n{\n", "2: joint without a name"},
      {"duplicate joint", "HIERARCHY\nROOT A\n{\nOFFSET 0 0 0\nCHANNELS 0\nJOINT A\n{\n", "duplicate joint name 'A'"},
      {"no motion", kHeader, "unexpected end of file, expected MOTION"},
      {"missing frames", kHeader + "MOTION\nFrame Time: 0.1\n", "expected 'Frames:'"},
      {"negative frames", kHeader + "MOTION\nFrames: -3\nFrame Time: 0.1\n", "frame count -3 is out of range"},
      {"huge frame count", kHeader + "MOTION\nFrames: 90000000\nFrame Time: 0.1\n0 0 0\n", "can hold at most 1"},
      {"zero frame time", kHeader + "MOTION\nFrames: 1\nFrame Time: 0\n0 0 0\n", "frame time must be"},
      {"inf frame time", kHeader + "MOTION\nFrames: 1\nFrame Time: inf\n0 0 0\n", "non-finite frame time"},
      {"short frame", kHeader + "MOTION\nFrames: 2\nFrame Time: 0.1\n10 10 10\n10 10\n", "15: frame 2 has 2 values, expected 3"},
      {"long frame", kHeader + "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0 0\n", "frame 1 has more than 3 values"},
      {"text in frame", kHeader + "MOTION\nFrames: 1\nFrame Time: 0.1\n0 abc 0\n", "value 2: not a number: 'abc'"},
      {"nan in frame", kHeader + "MOTION\nFrames: 1\nFrame Time: 0.1\n0 NaN 0\n", "non-finite 'NaN'"},
      {"1e308 in a frame", kHeader + "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 1e308\n", "value 3: '1e308' is out of range (|value| <= 1e6)"},
      {"huge negative value", kHeader + "MOTION\nFrames: 1\nFrame Time: 0.1\n-2e6 0 0\n", "value 1: '-2e6' is out of range"},
      {"truncated frames", kHeader + "MOTION\nFrames: 3\nFrame Time: 0.1\n10 10 10\n10 10 10\n", "file ends after 2 of 3 frames"},
      {"extra frames", kHeader + "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n1 1 1\n", "data after the 1 declared frames"},
      {"binary", std::string("HIERARCHY\nROOT \x01\xff\n{\nOFFSET 0 0 0\nCHANNELS 0\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n\x80\n"), "can hold at most 0"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    expect_io_error([&] { parse_bvh(c.text, "bad.bvh"); }, "bad.bvh", c.needle);
  }
}

TEST(Malformed, BvhNestingDepthIsCapped) {
  std::string text = "HIERARCHY\n";
  for (int i = 0; i < 100; ++i) text += std::string(i == 0 ? "ROOT" : "JOINT") + " J" + std::to_string(i) + "\n{\nOFFSET 0 0 0\nCHANNELS 0\n";
  expect_io_error([&] { parse_bvh(text, "deep.bvh"); }, "deep.bvh", "nested deeper than 64");
}

TEST(Malformed, AsfCasesThrowNamingTheLine) {
  const std::string units = ":units\n  length 0.45\n  angle deg\n";
  const std::string bone = ":bonedata\n  begin\n    name a\n    direction 0 1 0\n    length 1\n    axis 0 0 0 XYZ\n    dof rx\n  end\n";
  const std::vector<Case> cases = {
      {"empty", "", "no :bonedata section"},
      {"bad keyword", ":nonsense\n", "1: unknown ASF section ':nonsense'"},
      {"bad length unit", ":units\n  length -1\n", "2: :units length must be > 0"},
      {"bad angle unit", ":units\n  angle grad\n", "angle must be deg or rad"},
      {"bad root order", ":root\n  order TX QQ\n", ":root order: unknown 'QQ'"},
      {"bad axis order", units + ":bonedata\n  begin\n    name a\n    axis 0 0 0 XXY\n", "permutation of XYZ"},
      {"missing end", units + ":bonedata\n  begin\n    name a\n", "file ends inside a bone"},
      {"non-numeric direction", units + ":bonedata\n  begin\n    name a\n    direction 0 one 0\n", "7: expected a number for direction, got 'one'"},
      {"unsupported dof", units + ":bonedata\n  begin\n    name a\n    dof tx\n", "unsupported dof 'tx'"},
      {"no direction", units + ":bonedata\n  begin\n    name a\n  end\n", "lacks direction or length"},
      {"duplicate bone", units + bone + "  begin\n    name a\n    direction 0 1 0\n    length 1\n  end\n", "duplicate bone name 'a'"},
      {"no hierarchy", units + bone, "no :hierarchy section"},
      {"unknown in hierarchy", units + bone + ":hierarchy\n  begin\n    root b\n  end\n", "unknown bone 'b'"},
      {"unconnected", units + bone + ":hierarchy\n  begin\n  end\n", "bone 'a' is not connected to the root"},
      {"two parents", units + bone + "  begin\n    name b\n    direction 0 1 0\n    length 1\n  end\n:hierarchy\n  begin\n    root a b\n    a b\n  end\n", "has two parents"},
      {"cycle", units + bone + "  begin\n    name b\n    direction 0 1 0\n    length 1\n  end\n:hierarchy\n  begin\n    a b\n    b a\n  end\n", "not connected to the root"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    expect_io_error([&] { parse_asf(c.text, "bad.asf"); }, "bad.asf", c.needle);
  }
}

TEST(Malformed, AsfNestingDepthIsCapped) {
  std::string text = ":bonedata\n";
  for (int i = 0; i < 80; ++i) text += "  begin\n    name b" + std::to_string(i) + "\n    direction 0 1 0\n    length 1\n  end\n";
  text += ":hierarchy\n  begin\n    root b0\n";
  for (int i = 0; i + 1 < 80; ++i) text += "    b" + std::to_string(i) + " b" + std::to_string(i + 1) + "\n";
  text += "  end\n";
  expect_io_error([&] { parse_asf(text, "deep.asf"); }, "deep.asf", "nested deeper than 64");
}

TEST(Malformed, AmcCasesThrowNamingTheLine) {
  const AsfSkeleton asf = parse_asf(testing::kFuzzAsf, "fuzz.asf");
  const std::string good = "1\nroot 0 0 0 0 0 0\nupper 1 2 3\nlower 4\n";
  const std::vector<Case> cases = {
      {"empty", "", "no frames"},
      {"bone before frame", "root 0 0 0 0 0 0\n", "1: bone line 'root' before the first frame number"},
      {"first frame number", "7\n", "first frame is numbered 7"},
      {"frame gap", good + "3\n", "5: frame number 3, expected 2"},
      {"missing bone", "1\nroot 0 0 0 0 0 0\nupper 1 2 3\n2\n", "frame 1 lacks bone 'lower'"},
      {"missing bone at end", "1\nroot 0 0 0 0 0 0\nupper 1 2 3\n", "lacks bone 'lower'"},
      {"unknown bone", "1\nroot 0 0 0 0 0 0\nhead 1\n", "3: unknown bone 'head'"},
      {"wrong value count", "1\nroot 0 0 0 0 0 0\nupper 1 2\n", "bone 'upper' has 2 values, expected 3"},
      {"too many values", "1\nroot 0 0 0 0 0 0 1 2 3 4 5 6 7 8 9 10 11 12 13 14\n", "has 20 values, expected 6"},
      {"twice", good + "upper 1 2 3\n", "bone 'upper' given twice in one frame"},
      {"non-numeric", "1\nroot 0 0 0 0 0 0\nupper 1 x 3\nlower 4\n", "expected a number for value of upper, got 'x'"},
      {"infinite", "1\nroot 0 0 0 0 0 0\nupper 1 1e999 3\nlower 4\n", "value of upper"},
      {"keyword late", good + ":DEGREES\n", "after the first frame"},
      {"unknown keyword", ":SOMETHING\n", "unknown AMC keyword"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    expect_io_error([&] { parse_amc(c.text, "bad.amc", asf); }, "bad.amc", c.needle);
  }
  EXPECT_EQ(parse_amc(good, "good.amc", asf).motion.frames(), 1);
}

TEST(Malformed, TruncatedSharedFilesThrowOrLoadFewerFrames) {
  SYNERGY_REQUIRE_MOCAP("bvh/mocapbank_sample.bvh");
  SYNERGY_REQUIRE_MOCAP("hdm05_grabHighR");
  const std::string bvh = read_text_file(testing::bvh_path("mocapbank_sample.bvh"));
  const std::string asf_text = read_text_file(testing::hdm05_dir() + "/asf/HDM_bd.asf");
  const std::string amc = read_text_file(testing::hdm05_dir() + "/amc/HDM_bd_grabHighR_004_120.amc");
  const AsfSkeleton asf = parse_asf(asf_text, "HDM_bd.asf");
  for (int k = 1; k < 24; ++k) {
    // BVH declares its frame count, so any truncation is an error.
    expect_io_error([&] { parse_bvh(bvh.substr(0, bvh.size() * static_cast<std::size_t>(k) / 24), "cut.bvh"); }, "cut.bvh", "");
    // An ASF cut anywhere is incomplete (the hierarchy comes last).
    expect_io_error([&] { parse_asf(asf_text.substr(0, asf_text.size() * static_cast<std::size_t>(k) / 24), "cut.asf"); }, "cut.asf", "");
    // An AMC has no frame count: a cut at a frame boundary is a shorter valid motion.
    try {
      const Capture c = parse_amc(amc.substr(0, amc.size() * static_cast<std::size_t>(k) / 24), "cut.amc", asf);
      EXPECT_LT(c.motion.frames(), 238);
    } catch (const IoError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("cut.amc:", 0), 0u) << e.what();
    }
  }
}

// Inputs kept from fuzzing (scripts/fuzz.sh) and hand-made malformed files: each must be rejected.
TEST(Malformed, RegressionInputsAreRejected) {
  const std::filesystem::path dir = testing::source_dir() / "tests" / "io" / "data";
  const AsfSkeleton asf = parse_asf(testing::kFuzzAsf, "fuzz.asf");
  int n = 0;
  for (const char* kind : {"bvh", "asf", "amc"}) {
    if (!std::filesystem::is_directory(dir / kind)) continue;
    for (const auto& e : std::filesystem::directory_iterator(dir / kind)) {
      const std::string path = e.path().string();
      const std::string text = read_text_file(path);
      SCOPED_TRACE(path);
      expect_io_error(
          [&] {
            if (std::string(kind) == "bvh") parse_bvh(text, path);
            else if (std::string(kind) == "asf") parse_asf(text, path);
            else parse_amc(text, path, asf);
          },
          path, "");
      ++n;
    }
  }
  EXPECT_GE(n, 3) << "regression inputs missing under " << dir;
}

}  // namespace
}  // namespace synergy::io
