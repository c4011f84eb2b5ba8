// io/output_path.hpp: an output is refused when it is an input under any name (a symlink, a hard
// link, another spelling, a path inside an input folder, an input that does not exist yet), when
// two outputs are one file, and when it exists without --force.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <unistd.h>

#include <synergy/io/output_path.hpp>

#include "io_test_support.hpp"

namespace synergy::io {
namespace {

namespace fs = std::filesystem;

class OutputGuardTest : public testing::ScratchFolderTest {};

TEST_F(OutputGuardTest, TheGuardRefusesAnOutputThatIsAnInputUnderAnyName) {
  std::ofstream(file("in.toml")) << "study";
  fs::create_directories(file("A.h5.runs"));
  fs::create_symlink(file("in.toml"), file("link.toml"));
  ASSERT_EQ(::link(file("in.toml").c_str(), file("hard.toml").c_str()), 0);
  OutputGuard guard("cmd", true);
  guard.input(file("in.toml"), "the study file this command reads");
  guard.input_tree(file("A.h5.runs"), "the archive's runs folder");
  guard.input(file("A.h5.lock"), "the archive's lock file");  // absent: by its path
  for (const std::string& bad : {file("in.toml"), (dir_ / "." / "in.toml").string(), file("link.toml"),
                                 file("hard.toml"), file("A.h5.runs"), file("A.h5.runs/run-x.h5"),
                                 file("A.h5.runs/new/deeper.csv"), file("A.h5.lock")}) {
    try {
      guard.output("--out", bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const IoError& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.rfind("cmd: --out " + bad + ": is ", 0), 0u) << m;
      EXPECT_NE(m.find("; choose another output"), std::string::npos) << m;
    }
  }
  EXPECT_EQ(bytes(file("in.toml")), "study");
  EXPECT_NO_THROW(guard.output("--out", file("fine.csv")));
  EXPECT_THROW(guard.output("--csv", file("fine.csv")), IoError) << "two outputs of one file";
  std::ofstream(file("old.csv")) << "old";
  OutputGuard strict("cmd", false);
  try {
    strict.output("--csv", file("old.csv"));
    ADD_FAILURE() << "an existing output was accepted without --force";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), "cmd: --csv " + file("old.csv") + ": exists already; pass --force to replace it");
  }
  EXPECT_THROW(strict.output_folder("--plots", file("old.csv")), IoError);
  EXPECT_NO_THROW(strict.output_folder("--plots", file("new_folder")));
}

}  // namespace
}  // namespace synergy::io
