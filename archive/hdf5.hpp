// A small RAII layer over the HDF5 C API for the run archive: files, groups, datasets and their
// attributes (UTF-8 strings, numbers, short arrays), 1-D/2-D/3-D double and integer arrays stored
// chunked and deflate-compressed when large. Every handle closes itself; every failure throws
// Hdf5Error naming the file, the object path and HDF5's own reason. Files are written in the
// earliest (1.8-compatible) format without SWMR, the only mode that survives kills (docs/archive.md).
// Archive files are built in memory (File::create_image), sealed with an integrity record
// (archive/integrity.hpp) and written by the caller with checked writes; they are read back by
// File::open_read, which gives libhdf5 only bytes it has verified, and parses any file it cannot
// verify in a forked child first, so that a libhdf5 crash on a corrupt file is an error, not a signal.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <synergy/io/text_file.hpp>

namespace synergy::archive::h5 {

/// Thrown for every HDF5 failure; what() reads "file:/path: problem (HDF5: reason)". An io::IoError
/// (bad input, exit code 2): a file libhdf5 cannot read; the archive's writes to disk are checked
/// separately and throw io::WriteError.
class Hdf5Error : public io::IoError {
 public:
  using io::IoError::IoError;
};

/// An HDF5 identifier that closes itself (file, group, dataset, attribute, space, type or list).
class Handle {
 public:
  Handle() = default;
  explicit Handle(std::int64_t id) : id_(id) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(other.id_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept;
  ~Handle() { reset(); }

  std::int64_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Closes now; returns false when HDF5 reported an error while closing.
  bool reset();
  /// Gives up ownership without closing.
  std::int64_t release() {
    const std::int64_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  std::int64_t id_ = -1;
};

/// Storage of a new dataset. Arrays with fewer elements than `compress_from` are stored
/// contiguously (smaller and faster for the many tiny arrays of a run); larger ones are chunked
/// (about chunk_bytes per chunk, whole rows) and deflated after byte shuffling.
struct DatasetOptions {
  int deflate_level = 4;                ///< 0 disables compression, 1–9 as zlib
  std::size_t compress_from = 512;      ///< element count from which to chunk and compress
  std::size_t chunk_bytes = 64 * 1024;  ///< target chunk size in bytes

  std::string validate() const;
};

/// A numeric array read back: row-major data and its shape (empty shape for a scalar).
template <typename T>
struct Array {
  std::vector<T> data;
  std::vector<std::size_t> shape;
  std::size_t size() const { return data.size(); }
};

class Dataset;

/// Anything that carries attributes (a group, a file's root group or a dataset).
class Object {
 public:
  const std::string& file_name() const { return file_; }
  const std::string& path() const { return path_; }
  std::int64_t id() const { return handle_.id(); }

  void set_attr(const std::string& name, const std::string& value) const;
  void set_attr(const std::string& name, const char* value) const { set_attr(name, std::string(value)); }
  void set_attr(const std::string& name, double value) const;
  void set_attr(const std::string& name, std::int64_t value) const;
  void set_attr(const std::string& name, int value) const { set_attr(name, std::int64_t{value}); }
  void set_attr(const std::string& name, std::uint64_t value) const;
  void set_attr(const std::string& name, bool value) const;  // stored as int8 0/1
  void set_attr(const std::string& name, const std::vector<double>& value) const;

  bool has_attr(const std::string& name) const;
  std::vector<std::string> attr_names() const;
  std::string attr_string(const std::string& name) const;
  double attr_double(const std::string& name) const;
  std::int64_t attr_int(const std::string& name) const;
  std::uint64_t attr_uint(const std::string& name) const;
  bool attr_bool(const std::string& name) const;
  std::vector<double> attr_doubles(const std::string& name) const;

  /// "file:/path: message" for error messages.
  std::string where(const std::string& message) const;
  /// Whether this object's file was verified by its integrity record: strings must then be
  /// fixed-length (variable-length ones, kept in libhdf5's global heap, are refused unread).
  bool verified() const { return verified_; }

 protected:
  Object(Handle handle, std::string file, std::string path, bool verified)
      : handle_(std::move(handle)), file_(std::move(file)), path_(std::move(path)), verified_(verified) {}
  std::string child_path(const std::string& name) const;

  Handle handle_;
  std::string file_;
  std::string path_;
  bool verified_ = false;
};

class Dataset : public Object {
 public:
  /// Shape of the stored array (empty for a scalar).
  std::vector<std::size_t> shape() const;

 private:
  friend class Group;
  using Object::Object;
};

class Group : public Object {
 public:
  Group create_group(const std::string& name) const;
  Group open_group(const std::string& name) const;
  /// Whether a link `name` (a group or dataset, one level) exists here.
  bool has(const std::string& name) const;
  bool has_group(const std::string& name) const;
  /// Names of the links in this group, sorted.
  std::vector<std::string> children() const;

  /// Row-major arrays of the given shape (1 to 3 dimensions; product must equal the count).
  Dataset write_doubles(const std::string& name, const double* data, const std::vector<std::size_t>& shape,
                        const DatasetOptions& options = {}) const;
  Dataset write_doubles(const std::string& name, const std::vector<double>& data,
                        const DatasetOptions& options = {}) const {
    return write_doubles(name, data.data(), {data.size()}, options);
  }
  Dataset write_ints(const std::string& name, const std::int64_t* data, const std::vector<std::size_t>& shape,
                     const DatasetOptions& options = {}) const;
  Dataset write_ints(const std::string& name, const std::vector<std::int64_t>& data,
                     const DatasetOptions& options = {}) const {
    return write_ints(name, data.data(), {data.size()}, options);
  }
  /// 1-D array of fixed-length UTF-8 strings (as long as the longest, NUL-padded).
  Dataset write_strings(const std::string& name, const std::vector<std::string>& values) const;

  Array<double> read_doubles(const std::string& name) const;
  Array<std::int64_t> read_ints(const std::string& name) const;
  std::vector<std::string> read_strings(const std::string& name) const;
  Dataset open_dataset(const std::string& name) const;

  /// Copies object `name` of this group (recursively, with attributes and storage settings) to
  /// `destination/dest_name`, which may be in another file.
  void copy_to(const std::string& name, const Group& destination, const std::string& dest_name) const;

 protected:
  using Object::Object;
};

/// What File::open_read does with a file whose integrity record does not match its bytes.
enum class StaleFiles {
  kRefuse,  ///< an error naming the mismatch (committed run, motion and provenance files)
  kProbe,   ///< read it as an unverified file (a consolidated archive edited by another program)
};

/// An HDF5 file; the File is its root group "/". Closing is explicit (close()) so that errors are
/// reported; the destructor closes silently.
class File : public Group {
 public:
  /// Creates `path` on disk, failing if it exists unless `overwrite` (no integrity record: for
  /// tests and tools; archive files are made with create_image).
  static File create(const std::string& path, bool overwrite = false);
  /// Creates a file in memory, named `name` in messages, with room for an integrity record;
  /// close_to_image() returns its sealed bytes.
  static File create_image(const std::string& name);
  /// Opens `path` for reading: reads its bytes, checks its integrity record, and opens the image
  /// in memory. A verified file is opened directly. A file without a record (format 1 or 2, or
  /// written elsewhere), or with a stale one under StaleFiles::kProbe, is first parsed in full by a
  /// forked child process (every attribute and dataset read, within 10 s plus 1 s per 4 MiB); a
  /// crash or hang there
  /// is an Hdf5Error here. A stale record under kRefuse is an Hdf5Error naming the mismatch. With
  /// the environment variable SYNERGY_UNTRUSTED=1, verified files are parsed in a child first too
  /// (files from elsewhere, whose record may have been recomputed after a crafted edit).
  static File open_read(const std::string& path, StaleFiles stale = StaleFiles::kRefuse);
  /// Opens a file image already in memory, with the same checks as open_read.
  static File open_image(const std::string& name, const std::vector<char>& image,
                         StaleFiles stale = StaleFiles::kRefuse);

  File(File&&) noexcept = default;
  File& operator=(File&&) noexcept = default;
  ~File();
  /// Flushes and closes every object of the file; throws Hdf5Error on failure.
  void close();
  /// For a file made by create_image: flushes, closes, and returns its bytes with the integrity
  /// record sealed (archive/integrity.hpp).
  /// record sealed (archive/integrity.hpp), with `fingerprint` in it when given (a run file's).
  std::vector<char> close_to_image(std::string_view fingerprint = {});
  /// For an opened file: "" when verified, else why not ("no integrity record", or the mismatch).
  const std::string& unverified_reason() const { return unverified_reason_; }

 private:
  File(Handle handle, std::string file, bool verified, std::string unverified_reason = {})
      : Group(std::move(handle), std::move(file), "/", verified), unverified_reason_(std::move(unverified_reason)) {}
  std::string unverified_reason_;
};

/// Parses `image` completely in a forked child process (every group, attribute and dataset
/// read), so that a libhdf5 crash or hang on corrupt bytes happens there: returns "" when the child
/// read it all, else one line saying what happened (the child's error, "libhdf5 crashed (signal
/// 11, Segmentation fault)", or "libhdf5 did not finish reading it within 10 s").
std::string probe_in_child(const std::string& name, const std::vector<char>& image, double timeout_s = 10);

/// Whether HDF5 recognises `path` as an HDF5 file (false for missing or foreign files).
bool is_hdf5_file(const std::string& path);

/// The HDF5 library version "1.10.8".
std::string library_version();

}  // namespace synergy::archive::h5
