// SHA-256 against FIPS 180-4's examples and coreutils' sha256sum; the read log of read_text_file.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include <synergy/io/sha256.hpp>
#include <synergy/io/text_file.hpp>

namespace synergy::io {
namespace {

TEST(Sha256, FipsExamples) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1'000'000, 'a')), "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, PiecewiseUpdatesEqualOneUpdate) {
  std::mt19937 rng(7);
  std::string data(10'000, '\0');
  for (char& c : data) c = static_cast<char>(rng());
  const std::string whole = sha256_hex(data);
  for (const std::size_t step : {1u, 3u, 55u, 56u, 63u, 64u, 65u, 1000u}) {
    Sha256 s;
    for (std::size_t i = 0; i < data.size(); i += step) s.update(data.data() + i, std::min(step, data.size() - i));
    EXPECT_EQ(s.hex(), whole) << "step " << step;
  }
  Sha256 s;
  s.hex();
  EXPECT_THROW(s.update("x"), std::logic_error);
}

// Every length around the padding boundaries, against an independent implementation.
TEST(Sha256, AgreesWithSha256sum) {
  if (std::system("command -v sha256sum >/dev/null 2>&1") != 0) GTEST_SKIP() << "sha256sum not installed";
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("sha256_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::mt19937 rng(11);
  for (const std::size_t n : {0u, 1u, 55u, 56u, 57u, 63u, 64u, 65u, 119u, 120u, 128u, 4097u}) {
    std::string data(n, '\0');
    for (char& c : data) c = static_cast<char>(rng());
    const std::filesystem::path file = dir / ("f" + std::to_string(n));
    std::ofstream(file, std::ios::binary) << data;
    const std::string command = "sha256sum '" + file.string() + "'";
    FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    char line[128] = {};
    ASSERT_NE(std::fgets(line, sizeof line, pipe), nullptr);
    ::pclose(pipe);
    EXPECT_EQ(std::string(line, 64), sha256_hex(data)) << n << " bytes";
  }
  std::filesystem::remove_all(dir);
}

TEST(FileDigestLog, RecordsEveryFileReadWhileAliveOnce) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("digest_log_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "a.txt") << "abc";
  std::ofstream(dir / "b.txt") << "";
  read_text_file((dir / "a.txt").string());  // no log: nothing recorded anywhere
  {
    FileDigestLog outer;
    {
      FileDigestLog inner;
      read_text_file((dir / "a.txt").string());
      read_text_file((dir / "a.txt").string());
      ASSERT_EQ(inner.files().size(), 1u);
      EXPECT_EQ(inner.files()[0].sha256, sha256_hex("abc"));
      EXPECT_EQ(inner.files()[0].bytes, 3u);
    }
    read_text_file((dir / "b.txt").string());
    ASSERT_EQ(outer.files().size(), 2u);
    EXPECT_EQ(outer.files()[0].path, (dir / "a.txt").string());
    EXPECT_EQ(outer.files()[1].sha256, sha256_hex(""));
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace synergy::io
