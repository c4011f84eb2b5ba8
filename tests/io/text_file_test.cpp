// io/text_file.hpp: atomic writes that refuse or replace an existing output, never follow a
// planted link and leave no temporary; inputs that are not regular files refused without blocking.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <sys/stat.h>
#include <unistd.h>

#include <synergy/io/text_file.hpp>

#include "io_test_support.hpp"

namespace synergy::io {
namespace {

namespace fs = std::filesystem;

class TextFile : public testing::ScratchFolderTest {};

TEST_F(TextFile, AnExistingOutputIsReplacedOnlyWhenAllowed) {
  const std::string out = file("out.csv");
  write_text_file_atomic(out, "first\n", ExistingOutput::kRefuse);
  EXPECT_EQ(bytes(out), "first\n");
  EXPECT_THROW(write_text_file_atomic(out, "second\n", ExistingOutput::kRefuse), IoError);
  EXPECT_EQ(bytes(out), "first\n");
  EXPECT_EQ(entries(), 1u) << "the temporary file was left behind";
  write_text_file_atomic(out, "third\n", ExistingOutput::kReplace);
  EXPECT_EQ(bytes(out), "third\n");
  EXPECT_EQ(entries(), 1u);
}

TEST_F(TextFile, AReplacedSymlinkIsNeverWrittenThrough) {
  const std::string victim = file("victim.txt");
  std::ofstream(victim) << "precious";
  fs::create_symlink(victim, file("out.csv"));
  EXPECT_THROW(write_text_file_atomic(file("out.csv"), "x", ExistingOutput::kRefuse), IoError);
  write_text_file_atomic(file("out.csv"), "new", ExistingOutput::kReplace);
  EXPECT_EQ(bytes(victim), "precious");
  EXPECT_FALSE(fs::is_symlink(file("out.csv")));
  EXPECT_EQ(bytes(file("out.csv")), "new");
  EXPECT_EQ(entries(), 2u);
}

TEST_F(TextFile, AFolderInTheOutputsPlaceIsRefusedAndNothingIsLeft) {
  fs::create_directories(file("out.csv"));
  EXPECT_THROW(write_text_file_atomic(file("out.csv"), "x", ExistingOutput::kReplace), IoError);
  EXPECT_EQ(entries(), 1u);
  EXPECT_THROW(write_text_file_atomic(file("missing/out.csv"), "x"), IoError);
}

TEST_F(TextFile, AFifoIsRefusedAtOnceNotReadForever) {
  const std::string fifo = file("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto start = std::chrono::steady_clock::now();
  try {
    (void)read_text_file(fifo);
    FAIL() << "a FIFO was read";
  } catch (const IoError& e) {
    EXPECT_EQ(std::string(e.what()), fifo + ": is a FIFO, expected a regular file");
  }
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_THROW((void)read_text_file(dir_.string()), IoError);
  EXPECT_THROW((void)read_text_file(file("absent")), IoError);
  std::ofstream(file("ok.txt")) << "text";
  EXPECT_EQ(read_text_file(file("ok.txt")), "text");
  EXPECT_THROW((void)read_text_file(file("ok.txt"), 3), IoError);
}

}  // namespace
}  // namespace synergy::io
