// libFuzzer harness for the archive reader on verified images (docs/archive.md, "Integrity"):
// the input is an HDF5 file image, which the harness seals with a fresh integrity record so that
// the bytes get past the checksum and reach libhdf5 and the validation layer, as a file whose
// record was recomputed after an edit would. Every run, motion and the provenance in it are read
// in full. Any exception other than IoError (Hdf5Error included), any crash or sanitizer report
// is a bug. Seeds: fuzz/corpus/archive (a run, a motion and a provenance file). Run:
//   scripts/fuzz.sh archive
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <synergy/archive/archive_layout.hpp>
#include <synergy/archive/archive_provenance.hpp>
#include <synergy/archive/hdf5.hpp>
#include <synergy/archive/integrity.hpp>
#include <synergy/io/text_file.hpp>

namespace io = synergy::io;
namespace archive = synergy::archive;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The input after the user block: seeds are whole committed files, so skip a record if present.
  std::vector<char> image(archive::kIntegrityBlockBytes, '\0');
  const std::size_t skip = size >= archive::kIntegrityBlockBytes && data[0] == 's' ? archive::kIntegrityBlockBytes : 0;
  image.insert(image.end(), data + skip, data + size);
  archive::seal_image(image);
  // libhdf5 1.10.8 itself overreads on crafted object headers (a heap-buffer-overflow in
  // H5O__msg_iterate_real, found by this harness): as under SYNERGY_UNTRUSTED=1, the image is
  // parsed in a child first, so the fuzzer looks for bugs in synergy's reading, not libhdf5's.
  if (!archive::h5::probe_in_child("fuzz.h5", image, 10).empty()) return 0;
  try {
    const archive::h5::File f = archive::h5::File::open_image("fuzz.h5", image);
    if (f.has_attr("format_version")) (void)archive::read_provenance(f);
    if (f.has_group("runs")) {
      const archive::h5::Group runs = f.open_group("runs");
      for (const std::string& id : runs.children()) {
        (void)archive::read_run_summary(runs, id);
        (void)archive::read_run(runs, id);
      }
    }
    if (f.has_group("motions")) {
      const archive::h5::Group motions = f.open_group("motions");
      for (const std::string& id : motions.children()) (void)archive::read_motion(motions, id);
    }
  } catch (const io::IoError&) {
  }
  return 0;
}
