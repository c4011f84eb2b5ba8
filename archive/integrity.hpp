// Integrity of archive files (docs/archive.md, "Integrity"): every file synergy writes to an
// archive begins with a 512-byte HDF5 user block that records the file's size and the CRC-32C of
// every byte after the block. A reader checks it on the bytes it read and hands libhdf5 that
// verified image, so no bytes reach libhdf5 unchecked and no check-then-open race remains.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace synergy::archive {

/// Size of the user block that holds the integrity record (HDF5 needs a power of two >= 512).
inline constexpr std::size_t kIntegrityBlockBytes = 512;

/// CRC-32C (Castagnoli, reflected polynomial 0x82F63B78), as in iSCSI, ext4 and SSE4.2's crc32;
/// `crc` continues an earlier value (0 to start). crc32c("123456789") == 0xE3069283.
std::uint32_t crc32c(const void* data, std::size_t size, std::uint32_t crc = 0);

/// Writes the integrity record into the first kIntegrityBlockBytes of `image`: the user block of
/// an HDF5 file created with one of that size, which libhdf5 never reads or writes. A run file's
/// record also carries its study fingerprint (`fingerprint`, "SETTINGS DATA": two SHA-256 digests
/// in hex, docs/archive.md "Fingerprints"), so a resume reads 512 bytes of each run file, not the
/// whole file. Throws io::IoError if `image` is shorter than the block or `fingerprint` malformed.
void seal_image(std::vector<char>& image, std::string_view fingerprint = {});

/// True for "SETTINGS DATA": two SHA-256 digests, 64 lowercase hex digits each, one space between.
bool valid_fingerprint(std::string_view fingerprint);

/// The fingerprint in the integrity record at the start of the file `path` (its first
/// kIntegrityBlockBytes, nothing else is read); empty when the record has none (files written
/// before fingerprints) or the file has no record. Throws io::IoError when the file cannot be read.
/// Not a check of the file: the record's fingerprint is not covered by its CRC; the reader checks
/// it against the run's attributes (read_run).
std::string recorded_fingerprint(const std::string& path);

enum class Integrity {
  kVerified,  ///< the record is there and matches every byte
  kAbsent,    ///< no record: a file of format 1 or 2, or written by another program
  kStale,     ///< a record that does not match: corrupt, truncated, or edited by another program
};

struct IntegrityCheck {
  Integrity state = Integrity::kAbsent;
  std::string problem;  ///< for kStale: what does not match ("size 1024, recorded 2048")
  std::string fingerprint;  ///< the record's fingerprint line, empty when it has none
};

/// Checks the integrity record of a file image read from disk.
IntegrityCheck check_image(const std::vector<char>& image);

}  // namespace synergy::archive
