#include <synergy/archive/integrity.hpp>

#include <array>
#include <bit>
#include <cstdio>
#include <cerrno>
#include <cstring>
#include <string_view>

#include <synergy/io/text_file.hpp>

#include <fcntl.h>
#include <unistd.h>

namespace synergy::archive {
namespace {

// Slicing-by-8 tables: table[0] is the byte-wise table, table[k][b] advances b by k more zero bytes.
using Tables = std::array<std::array<std::uint32_t, 256>, 8>;

constexpr Tables make_tables() {
  Tables t{};
  for (std::uint32_t b = 0; b < 256; ++b) {
    std::uint32_t c = b;
    for (int k = 0; k < 8; ++k) c = (c & 1U) ? (c >> 1) ^ 0x82F63B78U : c >> 1;
    t[0][b] = c;
  }
  for (std::uint32_t b = 0; b < 256; ++b)
    for (int k = 1; k < 8; ++k) t[k][b] = (t[k - 1][b] >> 8) ^ t[0][t[k - 1][b] & 0xFFU];
  return t;
}
constexpr Tables kTables = make_tables();

constexpr std::string_view kMagic = "synergy-integrity 1\n";

}  // namespace

std::uint32_t crc32c(const void* data, std::size_t size, std::uint32_t crc) {
  const auto* p = static_cast<const unsigned char*>(data);
  std::uint32_t c = ~crc;
  while (size >= 8) {
    std::uint32_t lo = 0, hi = 0;
    std::memcpy(&lo, p, 4);  // little-endian hosts only (static_assert below)
    std::memcpy(&hi, p + 4, 4);
    lo ^= c;
    c = kTables[7][lo & 0xFF] ^ kTables[6][(lo >> 8) & 0xFF] ^ kTables[5][(lo >> 16) & 0xFF] ^ kTables[4][lo >> 24] ^
        kTables[3][hi & 0xFF] ^ kTables[2][(hi >> 8) & 0xFF] ^ kTables[1][(hi >> 16) & 0xFF] ^ kTables[0][hi >> 24];
    p += 8;
    size -= 8;
  }
  while (size-- > 0) c = (c >> 8) ^ kTables[0][(c ^ *p++) & 0xFF];
  return ~c;
}
static_assert(std::endian::native == std::endian::little, "crc32c's slicing reads little-endian words");

bool valid_fingerprint(std::string_view f) {
  if (f.size() != 129 || f[64] != ' ') return false;
  for (std::size_t i = 0; i < f.size(); ++i)
    if (i != 64 && !((f[i] >= '0' && f[i] <= '9') || (f[i] >= 'a' && f[i] <= 'f'))) return false;
  return true;
}

void seal_image(std::vector<char>& image, std::string_view fingerprint) {
  if (image.size() < kIntegrityBlockBytes)
    throw io::IoError("integrity: a file image of " + std::to_string(image.size()) + " bytes has no user block");
  if (!fingerprint.empty() && !valid_fingerprint(fingerprint))
    throw io::IoError("integrity: malformed fingerprint '" + std::string(fingerprint.substr(0, 140)) + "'");
  const std::uint32_t crc = crc32c(image.data() + kIntegrityBlockBytes, image.size() - kIntegrityBlockBytes);
  char record[kIntegrityBlockBytes] = {};
  const std::string extra = fingerprint.empty() ? std::string() : "fingerprint " + std::string(fingerprint) + "\n";
  const int n = std::snprintf(record, sizeof record, "%.*sbytes %zu\ncrc32c %08x\n%s", static_cast<int>(kMagic.size()),
                              kMagic.data(), image.size(), static_cast<unsigned>(crc), extra.c_str());
  if (n <= 0 || static_cast<std::size_t>(n) >= sizeof record) throw io::IoError("integrity: cannot format the record");
  std::memcpy(image.data(), record, sizeof record);
}

std::string recorded_fingerprint(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) throw io::IoError(path + ": cannot open: " + std::strerror(errno));
  std::vector<char> head(kIntegrityBlockBytes, '\0');
  const ssize_t n = ::pread(fd, head.data(), head.size(), 0);
  const int err = errno;
  ::close(fd);
  if (n < 0) throw io::IoError(path + ": cannot read: " + std::strerror(err));
  if (static_cast<std::size_t>(n) < head.size() || std::string_view(head.data(), kMagic.size()) != kMagic) return {};
  const std::string fields(head.data() + kMagic.size(), strnlen(head.data() + kMagic.size(), 256));
  constexpr std::string_view kLine = "\nfingerprint ";
  const std::size_t at = fields.find(kLine);
  if (at == std::string::npos || fields.size() < at + kLine.size() + 130) return {};
  const std::string f = fields.substr(at + kLine.size(), 129);
  return valid_fingerprint(f) ? f : std::string();
}

IntegrityCheck check_image(const std::vector<char>& image) {
  IntegrityCheck out;
  if (image.size() < kMagic.size() || std::string_view(image.data(), kMagic.size()) != kMagic) return out;
  out.state = Integrity::kStale;
  if (image.size() < kIntegrityBlockBytes) {
    out.problem = "truncated to " + std::to_string(image.size()) + " bytes, inside its integrity record";
    return out;
  }
  // The record: "bytes N\ncrc32c XXXXXXXX\n" after the magic line, optionally "fingerprint S D\n",
  // then zeros to the block's end.
  const std::string_view block(image.data(), kIntegrityBlockBytes);
  unsigned long long bytes = 0;
  unsigned crc = 0;
  int consumed = 0;
  const std::string fields(block.data() + kMagic.size(), strnlen(block.data() + kMagic.size(), 256));
  if (std::sscanf(fields.c_str(), "bytes %llu\ncrc32c %8x\n%n", &bytes, &crc, &consumed) != 2 || consumed == 0) {
    out.problem = "its integrity record is malformed";
    return out;
  }
  if (static_cast<std::size_t>(consumed) != fields.size()) {
    constexpr std::string_view kLine = "fingerprint ";
    const std::string_view rest = std::string_view(fields).substr(static_cast<std::size_t>(consumed));
    if (rest.size() != kLine.size() + 130 || rest.substr(0, kLine.size()) != kLine || rest.back() != '\n' ||
        !valid_fingerprint(rest.substr(kLine.size(), 129))) {
      out.problem = "its integrity record is malformed";
      return out;
    }
    out.fingerprint = std::string(rest.substr(kLine.size(), 129));
  }
  for (std::size_t i = kMagic.size() + fields.size(); i < kIntegrityBlockBytes; ++i)
    if (block[i] != '\0') {
      out.problem = "its integrity record is malformed (byte " + std::to_string(i) + " is not zero)";
      return out;
    }
  if (bytes != image.size()) {
    out.problem = "it has " + std::to_string(image.size()) + " bytes where its integrity record says " +
                  std::to_string(bytes) + " (truncated or extended)";
    return out;
  }
  const std::uint32_t actual = crc32c(image.data() + kIntegrityBlockBytes, image.size() - kIntegrityBlockBytes);
  if (actual != crc) {
    char text[64];
    std::snprintf(text, sizeof text, "CRC-32C %08x where its integrity record says %08x", static_cast<unsigned>(actual),
                  crc);
    out.problem = std::string("its bytes changed since it was written: ") + text;
    return out;
  }
  out.state = Integrity::kVerified;
  return out;
}

}  // namespace synergy::archive
