// SHA-256 (FIPS 180-4), for the study fingerprints of docs/archive.md: a capture file's digest and
// the digest of a run's resolved settings. Plain C++, about 200 MB/s on one core; a study reads
// its captures once, so hashing them costs well under a second even for the whole HuG-MP set.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace synergy::io {

/// Incremental SHA-256: update() any number of times, then hex() or digest() once.
class Sha256 {
 public:
  Sha256();
  void update(const void* data, std::size_t size);
  void update(std::string_view text) { update(text.data(), text.size()); }
  /// The 32-byte digest; the object is finished afterwards (further updates throw std::logic_error).
  std::array<std::uint8_t, 32> digest();
  /// The digest as 64 lowercase hex digits (what `sha256sum` prints).
  std::string hex();

 private:
  void block(const std::uint8_t* p);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buffer_{};
  std::size_t buffered_ = 0;
  std::uint64_t bytes_ = 0;
  bool finished_ = false;
};

/// SHA-256 of `data` as 64 lowercase hex digits: sha256_hex("abc") ==
/// "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad".
std::string sha256_hex(std::string_view data);

}  // namespace synergy::io
