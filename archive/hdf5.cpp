#include <synergy/archive/hdf5.hpp>

#include <hdf5.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <type_traits>

#include <synergy/archive/integrity.hpp>

namespace synergy::archive::h5 {
namespace {

static_assert(std::is_same_v<hid_t, std::int64_t>, "HDF5 1.10 identifiers are 64-bit");

/// Turns off HDF5's printing of error stacks (per thread in thread-safe builds): errors become
/// exceptions with the innermost reason instead.
void quiet() {
  thread_local bool done = false;
  if (!done) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    done = true;
  }
}

herr_t innermost(unsigned n, const H5E_error2_t* e, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (n == 0 && e && e->desc) *out = e->desc;
  return 0;
}

std::string hdf5_reason() {
  std::string reason;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, innermost, &reason);
  H5Eclear2(H5E_DEFAULT);
  return reason.empty() ? std::string() : " (HDF5: " + reason + ")";
}

[[noreturn]] void fail(const std::string& where_message) { throw Hdf5Error(where_message + hdf5_reason()); }

hid_t check_id(hid_t id, const std::string& file, const std::string& path, const std::string& what) {
  if (id < 0) fail(file + ":" + path + ": " + what);
  return id;
}

void check_status(herr_t status, const std::string& file, const std::string& path, const std::string& what) {
  if (status < 0) fail(file + ":" + path + ": " + what);
}

/// Variable-length UTF-8 strings: read from files of format 1 and 2 only (never written).
Handle utf8_string_type() {
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), H5T_VARIABLE);
  H5Tset_cset(type.id(), H5T_CSET_UTF8);
  return type;
}

/// Fixed-length UTF-8 strings of `size` bytes, NUL-padded (what format 3 writes).
Handle fixed_string_type(std::size_t size) {
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), std::max<std::size_t>(size, 1));
  H5Tset_strpad(type.id(), H5T_STR_NULLPAD);
  H5Tset_cset(type.id(), H5T_CSET_UTF8);
  return type;
}

/// The largest string attribute written (an attribute lives in its object's header, whose
/// messages are at most 64 KiB in the earliest file format).
constexpr std::size_t kMaxStringAttributeBytes = 60000;

Handle link_create_list() {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  H5Pset_char_encoding(lcpl.id(), H5T_CSET_UTF8);
  return lcpl;
}

Handle file_access_list() {
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  // The earliest format, at most 1.8 features: files in the latest format refuse to open after a
  // kill. (A 1.8 low bound would store >8 attributes densely, and HDF5 1.10.8's H5Ocopy crashes
  // copying dense variable-length string attributes; the earliest format keeps them compact.)
  H5Pset_libver_bounds(fapl.id(), H5F_LIBVER_EARLIEST, H5F_LIBVER_V18);
  H5Pset_fclose_degree(fapl.id(), H5F_CLOSE_STRONG);
  return fapl;
}

std::string shape_text(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? "," : "") + std::to_string(shape[i]);
  return s + ")";
}

}  // namespace

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = other.id_;
    other.id_ = -1;
  }
  return *this;
}

bool Handle::reset() {
  if (id_ < 0) return true;
  const hid_t id = id_;
  id_ = -1;
  if (H5Iis_valid(id) <= 0) return true;  // already closed with its file (strong close degree)
  herr_t status = 0;
  switch (H5Iget_type(id)) {
    case H5I_FILE:
      status = H5Fclose(id);
      break;
    case H5I_GROUP:
      status = H5Gclose(id);
      break;
    case H5I_DATASET:
      status = H5Dclose(id);
      break;
    case H5I_ATTR:
      status = H5Aclose(id);
      break;
    case H5I_DATASPACE:
      status = H5Sclose(id);
      break;
    case H5I_DATATYPE:
      status = H5Tclose(id);
      break;
    case H5I_GENPROP_LST:
      status = H5Pclose(id);
      break;
    default:
      status = H5Idec_ref(id) < 0 ? -1 : 0;
      break;
  }
  if (status < 0) H5Eclear2(H5E_DEFAULT);
  return status >= 0;
}

std::string DatasetOptions::validate() const {
  if (deflate_level < 0 || deflate_level > 9)
    return "deflate_level: " + std::to_string(deflate_level) + ": must be in [0, 9]";
  if (compress_from < 1) return "compress_from: 0: must be >= 1";
  if (chunk_bytes < 1024) return "chunk_bytes: " + std::to_string(chunk_bytes) + ": must be >= 1024";
  return {};
}

// ---- attributes ------------------------------------------------------------------------------

std::string Object::where(const std::string& message) const { return file_ + ":" + path_ + ": " + message; }

std::string Object::child_path(const std::string& name) const { return path_ == "/" ? "/" + name : path_ + "/" + name; }

namespace {

Handle fresh_attribute(const Object& o, const std::string& name, hid_t type, hid_t space) {
  quiet();
  if (H5Aexists(o.id(), name.c_str()) > 0)
    check_status(H5Adelete(o.id(), name.c_str()), o.file_name(), o.path(), "cannot replace attribute '" + name + "'");
  Handle acpl(H5Pcreate(H5P_ATTRIBUTE_CREATE));
  H5Pset_char_encoding(acpl.id(), H5T_CSET_UTF8);
  return Handle(check_id(H5Acreate2(o.id(), name.c_str(), type, space, acpl.id(), H5P_DEFAULT), o.file_name(), o.path(),
                         "cannot create attribute '" + name + "'"));
}

void write_scalar_attr(const Object& o, const std::string& name, hid_t file_type, hid_t mem_type, const void* value) {
  Handle space(H5Screate(H5S_SCALAR));
  Handle attr = fresh_attribute(o, name, file_type, space.id());
  check_status(H5Awrite(attr.id(), mem_type, value), o.file_name(), o.path(), "cannot write attribute '" + name + "'");
}

Handle open_attribute(const Object& o, const std::string& name) {
  quiet();
  if (H5Aexists(o.id(), name.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Hdf5Error(o.where("missing attribute '" + name + "'"));
  }
  return Handle(check_id(H5Aopen(o.id(), name.c_str(), H5P_DEFAULT), o.file_name(), o.path(),
                         "cannot open attribute '" + name + "'"));
}

hssize_t attribute_points(const Object& o, const Handle& attr, const std::string& name) {
  Handle space(H5Aget_space(attr.id()));
  const hssize_t n = H5Sget_simple_extent_npoints(space.id());
  if (n < 0) fail(o.where("cannot size attribute '" + name + "'"));
  return n;
}

template <typename T>
T read_scalar_attr(const Object& o, const std::string& name, hid_t mem_type, const char* kind) {
  Handle attr = open_attribute(o, name);
  Handle type(H5Aget_type(attr.id()));
  const H5T_class_t c = H5Tget_class(type.id());
  if (c != H5T_INTEGER && c != H5T_FLOAT) throw Hdf5Error(o.where("attribute '" + name + "' is not a number"));
  if (H5Tget_size(type.id()) < 1 || H5Tget_size(type.id()) > 16)
    throw Hdf5Error(o.where("attribute '" + name + "' is a number of " + std::to_string(H5Tget_size(type.id())) +
                            " bytes (corrupt file?)"));
  if (attribute_points(o, attr, name) != 1)
    throw Hdf5Error(o.where("attribute '" + name + "' is not a single " + std::string(kind)));
  T value{};
  check_status(H5Aread(attr.id(), mem_type, &value), o.file_name(), o.path(), "cannot read attribute '" + name + "'");
  return value;
}

}  // namespace

void Object::set_attr(const std::string& name, const std::string& value) const {
  if (value.find('\0') != std::string::npos)
    throw Hdf5Error(where("attribute '" + name + "': strings with a NUL byte cannot be stored"));
  if (value.size() > kMaxStringAttributeBytes)
    throw Hdf5Error(where("attribute '" + name + "': " + std::to_string(value.size()) +
                          " bytes is longer than an archive stores in one attribute (" +
                          std::to_string(kMaxStringAttributeBytes) + ")"));
  Handle type = fixed_string_type(value.size());
  const char empty = '\0';
  write_scalar_attr(*this, name, type.id(), type.id(), value.empty() ? &empty : value.data());
}

void Object::set_attr(const std::string& name, double value) const {
  write_scalar_attr(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void Object::set_attr(const std::string& name, std::int64_t value) const {
  write_scalar_attr(*this, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

void Object::set_attr(const std::string& name, std::uint64_t value) const {
  write_scalar_attr(*this, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}

void Object::set_attr(const std::string& name, bool value) const {
  const std::int8_t v = value ? 1 : 0;
  write_scalar_attr(*this, name, H5T_STD_I8LE, H5T_NATIVE_INT8, &v);
}

void Object::set_attr(const std::string& name, const std::vector<double>& value) const {
  const hsize_t dims[1] = {value.size()};
  Handle space(value.empty() ? H5Screate(H5S_NULL) : H5Screate_simple(1, dims, nullptr));
  Handle attr = fresh_attribute(*this, name, H5T_IEEE_F64LE, space.id());
  if (!value.empty())
    check_status(H5Awrite(attr.id(), H5T_NATIVE_DOUBLE, value.data()), file_, path_,
                 "cannot write attribute '" + name + "'");
}

bool Object::has_attr(const std::string& name) const {
  quiet();
  const htri_t e = H5Aexists(id(), name.c_str());
  if (e < 0) fail(where("cannot look up attribute '" + name + "'"));
  return e > 0;
}

namespace {
herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}
herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> Object::attr_names() const {
  quiet();
  std::vector<std::string> names;
  hsize_t index = 0;
  check_status(H5Aiterate2(id(), H5_INDEX_NAME, H5_ITER_INC, &index, collect_attr, &names), file_, path_,
               "cannot list attributes");
  std::sort(names.begin(), names.end());
  return names;
}

std::string Object::attr_string(const std::string& name) const {
  Handle attr = open_attribute(*this, name);
  Handle type(H5Aget_type(attr.id()));
  if (H5Tget_class(type.id()) != H5T_STRING) throw Hdf5Error(where("attribute '" + name + "' is not a string"));
  if (attribute_points(*this, attr, name) != 1)
    throw Hdf5Error(where("attribute '" + name + "' is not a single string"));
  if (H5Tis_variable_str(type.id()) > 0) {
    if (verified_)
      throw Hdf5Error(where("attribute '" + name + "' is a variable-length string, which format 3 never stores"));
    Handle mem = utf8_string_type();
    char* p = nullptr;
    check_status(H5Aread(attr.id(), mem.id(), &p), file_, path_, "cannot read attribute '" + name + "'");
    std::string value = p ? p : "";
    H5free_memory(p);
    return value;
  }
  const size_t size = H5Tget_size(type.id());
  if (size == 0 || size > kMaxStringAttributeBytes + 1)
    throw Hdf5Error(where("attribute '" + name + "': a string of " + std::to_string(size) + " bytes"));
  std::string value(size, '\0');
  // Read with the stored type itself (padding kept), then cut at the first NUL.
  Handle mem(H5Tcopy(type.id()));
  check_status(H5Aread(attr.id(), mem.id(), value.data()), file_, path_, "cannot read attribute '" + name + "'");
  value.resize(std::min(value.find('\0'), value.size()));
  return value;
}

double Object::attr_double(const std::string& name) const {
  return read_scalar_attr<double>(*this, name, H5T_NATIVE_DOUBLE, "number");
}

std::int64_t Object::attr_int(const std::string& name) const {
  return read_scalar_attr<std::int64_t>(*this, name, H5T_NATIVE_INT64, "integer");
}

std::uint64_t Object::attr_uint(const std::string& name) const {
  return read_scalar_attr<std::uint64_t>(*this, name, H5T_NATIVE_UINT64, "integer");
}

bool Object::attr_bool(const std::string& name) const { return attr_int(name) != 0; }

std::vector<double> Object::attr_doubles(const std::string& name) const {
  Handle attr = open_attribute(*this, name);
  Handle space(H5Aget_space(attr.id()));
  if (H5Sget_simple_extent_type(space.id()) == H5S_NULL) return {};
  const hssize_t n = attribute_points(*this, attr, name);
  Handle type(H5Aget_type(attr.id()));
  if (H5Tget_class(type.id()) != H5T_FLOAT || H5Tget_size(type.id()) > 16 || n > (1 << 20))
    throw Hdf5Error(where("attribute '" + name + "' is not a short array of numbers"));
  std::vector<double> value(static_cast<size_t>(n));
  if (n > 0)
    check_status(H5Aread(attr.id(), H5T_NATIVE_DOUBLE, value.data()), file_, path_,
                 "cannot read attribute '" + name + "'");
  return value;
}

// ---- groups and datasets ---------------------------------------------------------------------

std::vector<std::size_t> Dataset::shape() const {
  quiet();
  Handle space(H5Dget_space(id()));
  const int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 0) fail(where("cannot read the dataset's shape"));
  std::vector<hsize_t> dims(static_cast<size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
  return {dims.begin(), dims.end()};
}

Group Group::create_group(const std::string& name) const {
  quiet();
  Handle lcpl = link_create_list();
  Handle g(check_id(H5Gcreate2(id(), name.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), file_, child_path(name),
                    "cannot create group"));
  return Group(std::move(g), file_, child_path(name), verified_);
}

Group Group::open_group(const std::string& name) const {
  quiet();
  if (!has(name)) throw Hdf5Error(where("missing group '" + name + "'"));
  Handle g(check_id(H5Gopen2(id(), name.c_str(), H5P_DEFAULT), file_, child_path(name), "cannot open group"));
  return Group(std::move(g), file_, child_path(name), verified_);
}

bool Group::has(const std::string& name) const {
  quiet();
  if (name.empty() || name.find('/') != std::string::npos) return false;
  const htri_t e = H5Lexists(id(), name.c_str(), H5P_DEFAULT);
  if (e < 0) fail(where("cannot look up '" + name + "'"));
  return e > 0;
}

bool Group::has_group(const std::string& name) const {
  if (!has(name)) return false;
  Handle o(H5Oopen(id(), name.c_str(), H5P_DEFAULT));
  if (!o.valid()) fail(where("cannot open '" + name + "'"));
  return H5Iget_type(o.id()) == H5I_GROUP;
}

std::vector<std::string> Group::children() const {
  quiet();
  std::vector<std::string> names;
  hsize_t index = 0;
  check_status(H5Literate(id(), H5_INDEX_NAME, H5_ITER_INC, &index, collect_link, &names), file_, path_,
               "cannot list the group");
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

std::size_t element_count(const std::vector<std::size_t>& shape) {
  std::size_t n = 1;
  for (const std::size_t d : shape) n *= d;
  return n;
}

Handle create_dataset(const Group& g, const std::string& path, const std::string& name, hid_t file_type,
                      const std::vector<std::size_t>& shape, std::size_t element_bytes, const DatasetOptions& options) {
  if (shape.empty() || shape.size() > 3)
    throw Hdf5Error(g.file_name() + ":" + path + ": arrays have 1 to 3 dimensions, got " + shape_text(shape));
  if (const std::string e = options.validate(); !e.empty())
    throw Hdf5Error(g.file_name() + ":" + path + ": dataset options: " + e);
  std::vector<hsize_t> dims(shape.begin(), shape.end());
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr));
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  const std::size_t n = element_count(shape);
  if (n >= options.compress_from && options.deflate_level > 0) {
    std::vector<hsize_t> chunk = dims;
    const std::size_t row = n / shape[0];
    const std::size_t rows = std::max<std::size_t>(1, options.chunk_bytes / (element_bytes * row));
    chunk[0] = std::min<hsize_t>(dims[0], rows);
    check_status(H5Pset_chunk(dcpl.id(), static_cast<int>(chunk.size()), chunk.data()), g.file_name(), path,
                 "cannot set chunking");
    H5Pset_shuffle(dcpl.id());
    check_status(H5Pset_deflate(dcpl.id(), static_cast<unsigned>(options.deflate_level)), g.file_name(), path,
                 "deflate compression is not available in this HDF5");
  }
  Handle lcpl = link_create_list();
  return Handle(check_id(H5Dcreate2(g.id(), name.c_str(), file_type, space.id(), lcpl.id(), dcpl.id(), H5P_DEFAULT),
                         g.file_name(), path, "cannot create dataset"));
}

}  // namespace

Dataset Group::write_doubles(const std::string& name, const double* data, const std::vector<std::size_t>& shape,
                             const DatasetOptions& options) const {
  quiet();
  const std::string path = child_path(name);
  Handle d = create_dataset(*this, path, name, H5T_IEEE_F64LE, shape, sizeof(double), options);
  if (element_count(shape) > 0)
    check_status(H5Dwrite(d.id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file_, path,
                 "cannot write dataset");
  return Dataset(std::move(d), file_, path, verified_);
}

Dataset Group::write_ints(const std::string& name, const std::int64_t* data, const std::vector<std::size_t>& shape,
                          const DatasetOptions& options) const {
  quiet();
  const std::string path = child_path(name);
  Handle d = create_dataset(*this, path, name, H5T_STD_I64LE, shape, sizeof(std::int64_t), options);
  if (element_count(shape) > 0)
    check_status(H5Dwrite(d.id(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file_, path,
                 "cannot write dataset");
  return Dataset(std::move(d), file_, path, verified_);
}

Dataset Group::write_strings(const std::string& name, const std::vector<std::string>& values) const {
  quiet();
  const std::string path = child_path(name);
  std::size_t width = 1;
  for (const std::string& v : values) {
    if (v.find('\0') != std::string::npos) throw Hdf5Error(where(name + ": strings with a NUL byte cannot be stored"));
    width = std::max(width, v.size());
  }
  Handle type = fixed_string_type(width);
  const hsize_t dims[1] = {values.size()};
  Handle space(H5Screate_simple(1, dims, nullptr));
  Handle lcpl = link_create_list();
  Handle d(check_id(H5Dcreate2(id(), name.c_str(), type.id(), space.id(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), file_,
                    path, "cannot create dataset"));
  std::vector<char> buffer(values.size() * width, '\0');
  for (std::size_t i = 0; i < values.size(); ++i) std::copy(values[i].begin(), values[i].end(), buffer.begin() + i * width);
  if (!values.empty())
    check_status(H5Dwrite(d.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), file_, path,
                 "cannot write dataset");
  return Dataset(std::move(d), file_, path, verified_);
}

Dataset Group::open_dataset(const std::string& name) const {
  quiet();
  if (!has(name)) throw Hdf5Error(where("missing dataset '" + name + "'"));
  const std::string path = child_path(name);
  Handle d(check_id(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), file_, path, "cannot open dataset"));
  return Dataset(std::move(d), file_, path, verified_);
}

namespace {

/// The most elements one dataset read allocates (2^27: 1 GiB of doubles, far beyond any archive's
/// dataset), so that a corrupted or hostile shape is refused before memory is taken, and the count
/// cannot overflow.
constexpr std::size_t kMaxReadElements = std::size_t{1} << 27;

std::size_t checked_element_count(const Dataset& d, const std::vector<std::size_t>& shape) {
  if (std::find(shape.begin(), shape.end(), std::size_t{0}) != shape.end()) return 0;
  std::size_t n = 1;
  for (const std::size_t dim : shape) {
    if (n > kMaxReadElements / dim) {
      std::string text;
      for (const std::size_t x : shape) text += (text.empty() ? "" : " x ") + std::to_string(x);
      throw Hdf5Error(d.where("dataset of shape " + text + " is larger than the reader's limit of " +
                              std::to_string(kMaxReadElements) + " elements"));
    }
    n *= dim;
  }
  return n;
}

/// A dataset's storage, as its layout declares it, cannot be much larger than its data: a
/// corrupt size (libhdf5 then allocates and reads gigabytes for a few numbers) is refused first.
void check_storage_size(const Dataset& d, std::size_t data_bytes) {
  const hsize_t limit = 2 * static_cast<hsize_t>(data_bytes) + (hsize_t{1} << 16);
  const hsize_t storage = H5Dget_storage_size(d.id());
  if (storage > limit)
    throw Hdf5Error(d.where("dataset declares " + std::to_string(storage) + " bytes of storage for " +
                            std::to_string(data_bytes) + " bytes of data (corrupt file?)"));
  // Each chunk too: a chunk record's size is what libhdf5 allocates before it reads the chunk.
  Handle dcpl(H5Dget_create_plist(d.id()));
  if (!dcpl.valid() || H5Pget_layout(dcpl.id()) != H5D_CHUNKED) return;
  Handle space(H5Dget_space(d.id()));
  hsize_t chunks = 0;
  if (H5Dget_num_chunks(d.id(), space.id(), &chunks) < 0) fail(d.where("cannot count the dataset's chunks"));
  for (hsize_t i = 0; i < chunks; ++i) {
    hsize_t size = 0;
    haddr_t address = 0;
    unsigned mask = 0;
    if (H5Dget_chunk_info(d.id(), space.id(), i, nullptr, &mask, &address, &size) < 0)
      fail(d.where("cannot read the dataset's chunk index"));
    if (size > limit)
      throw Hdf5Error(d.where("a chunk declares " + std::to_string(size) + " bytes for " + std::to_string(data_bytes) +
                              " bytes of data (corrupt file?)"));
  }
}

template <typename T>
Array<T> read_numeric(const Group& g, const std::string& name, hid_t mem_type) {
  Dataset d = g.open_dataset(name);
  Handle type(H5Dget_type(d.id()));
  const H5T_class_t c = H5Tget_class(type.id());
  if (c != H5T_INTEGER && c != H5T_FLOAT) throw Hdf5Error(d.where("dataset is not numeric"));
  // Numbers of 1 to 16 bytes; a corrupt type size would make libhdf5 convert gigabytes.
  const std::size_t element_bytes = H5Tget_size(type.id());
  if (element_bytes < 1 || element_bytes > 16)
    throw Hdf5Error(d.where("a number of " + std::to_string(element_bytes) + " bytes (corrupt file?)"));
  Array<T> out;
  out.shape = d.shape();
  out.data.resize(checked_element_count(d, out.shape));
  check_storage_size(d, out.data.size() * element_bytes);
  if (!out.data.empty())
    check_status(H5Dread(d.id(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data.data()), d.file_name(), d.path(),
                 "cannot read dataset");
  return out;
}

}  // namespace

Array<double> Group::read_doubles(const std::string& name) const {
  return read_numeric<double>(*this, name, H5T_NATIVE_DOUBLE);
}

Array<std::int64_t> Group::read_ints(const std::string& name) const {
  return read_numeric<std::int64_t>(*this, name, H5T_NATIVE_INT64);
}

std::vector<std::string> Group::read_strings(const std::string& name) const {
  Dataset d = open_dataset(name);
  Handle type(H5Dget_type(d.id()));
  if (H5Tget_class(type.id()) != H5T_STRING) throw Hdf5Error(d.where("dataset is not an array of strings"));
  const bool variable = H5Tis_variable_str(type.id()) > 0;
  if (variable && verified_)
    throw Hdf5Error(d.where("dataset of variable-length strings, which format 3 never stores"));
  const std::vector<std::size_t> shape = d.shape();
  if (shape.size() != 1) throw Hdf5Error(d.where("an array of strings has 1 dimension, not " + shape_text(shape)));
  const std::size_t n = checked_element_count(d, shape);
  std::vector<std::string> out;
  if (n == 0) return out;
  out.reserve(n);
  if (variable) {
    Handle mem = utf8_string_type();
    std::vector<char*> pointers(n, nullptr);
    check_status(H5Dread(d.id(), mem.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()), file_, d.path(),
                 "cannot read dataset");
    for (char* p : pointers) out.emplace_back(p ? p : "");
    Handle space(H5Dget_space(d.id()));
    H5Dvlen_reclaim(mem.id(), space.id(), H5P_DEFAULT, pointers.data());
    return out;
  }
  const std::size_t width = H5Tget_size(type.id());
  if (width == 0 || width > (kMaxReadElements * 8) / n)
    throw Hdf5Error(d.where("strings of " + std::to_string(width) + " bytes each are larger than the reader's limit"));
  check_storage_size(d, n * width);
  std::vector<char> buffer(n * width, '\0');
  Handle mem(H5Tcopy(type.id()));
  check_status(H5Dread(d.id(), mem.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), file_, d.path(),
               "cannot read dataset");
  for (std::size_t i = 0; i < n; ++i) {
    const char* p = buffer.data() + i * width;
    out.emplace_back(p, strnlen(p, width));
  }
  return out;
}

void Group::copy_to(const std::string& name, const Group& destination, const std::string& dest_name) const {
  quiet();
  Handle lcpl = link_create_list();
  check_status(H5Ocopy(id(), name.c_str(), destination.id(), dest_name.c_str(), H5P_DEFAULT, lcpl.id()), file_,
               child_path(name),
               "cannot copy to " + destination.file_name() + ":" + destination.path() + "/" + dest_name);
}

// ---- files -----------------------------------------------------------------------------------

namespace {

/// Core-driver files need distinct names while open; the name in messages stays the caller's.
std::string image_name(const std::string& name) {
  static std::atomic<unsigned long> counter{0};
  return name + "#image" + std::to_string(counter.fetch_add(1));
}

Handle image_access_list() {
  Handle fapl = file_access_list();
  // 1 MiB growth steps, no backing store: the caller writes the bytes itself.
  H5Pset_fapl_core(fapl.id(), std::size_t{1} << 20, 0);
  return fapl;
}

std::vector<char> read_bytes(const std::string& path) {
  // Never blocks on a FIFO or device swapped in after open_read's check: regular files only.
  const int fd = io::open_input_file(path);
  std::vector<char> bytes;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && st.st_size > 0) bytes.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int e = errno;
      ::close(fd);
      throw Hdf5Error(path + ": cannot read: " + std::strerror(e));
    }
    if (n == 0) break;
    bytes.insert(bytes.end(), buffer, buffer + n);
  }
  ::close(fd);
  return bytes;
}

Handle open_image_handle(const std::string& name, const std::vector<char>& image) {
  quiet();
  if (image.empty()) throw Hdf5Error(name + ": empty file, not an HDF5 file");
  Handle fapl = image_access_list();
  check_status(H5Pset_file_image(fapl.id(), const_cast<char*>(image.data()), image.size()), name, "/",
               "cannot hand the file's bytes to HDF5");
  return Handle(
      check_id(H5Fopen(image_name(name).c_str(), H5F_ACC_RDONLY, fapl.id()), name, "/", "cannot open the file for reading"));
}

// ---- the probe: read everything, in a child process ----

/// Reads every attribute of `object`; throws Hdf5Error on failure.
void read_all_attributes(hid_t object, const std::string& where);

/// The memory type the reader itself reads a value of file type `type` into (Group's read_*
/// functions): strings as UTF-8 (variable-length or a copy of the fixed type), integers as int64,
/// floats as double, anything else as its native type. The child then goes through libhdf5's same
/// conversions, where a corrupt file's faults are (a variable-length string converted to UTF-8
/// overran a buffer in the parent while its native read in the child did not).
Handle reader_memory_type(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_STRING: return H5Tis_variable_str(type) > 0 ? utf8_string_type() : Handle(H5Tcopy(type));
    case H5T_INTEGER: return Handle(H5Tcopy(H5T_NATIVE_INT64));
    case H5T_FLOAT: return Handle(H5Tcopy(H5T_NATIVE_DOUBLE));
    default: return Handle(H5Tget_native_type(type, H5T_DIR_ASCEND));
  }
}

std::vector<char> read_buffer(std::size_t element_size, hssize_t points, const std::string& where) {
  if (points < 0) throw Hdf5Error(where + ": cannot size the data" + hdf5_reason());
  const auto n = static_cast<std::size_t>(points);
  if (element_size == 0 || (n > 0 && element_size > (kMaxReadElements * 8) / n))
    throw Hdf5Error(where + ": " + std::to_string(n) + " elements of " + std::to_string(element_size) +
                    " bytes are larger than the reader's limit");
  return std::vector<char>(std::max<std::size_t>(n * element_size, 1));
}

herr_t probe_attribute(hid_t object, const char* name, const H5A_info_t*, void* data) {
  const std::string& where = *static_cast<const std::string*>(data);
  Handle attr(H5Aopen(object, name, H5P_DEFAULT));
  if (!attr.valid()) return -1;
  Handle type(H5Aget_type(attr.id()));
  Handle space(H5Aget_space(attr.id()));
  if (!type.valid() || !space.valid()) return -1;
  Handle mem = reader_memory_type(type.id());
  if (!mem.valid()) return -1;
  std::vector<char> buffer = read_buffer(H5Tget_size(mem.id()), H5Sget_simple_extent_npoints(space.id()),
                                         where + ": attribute '" + name + "'");
  if (H5Aread(attr.id(), mem.id(), buffer.data()) < 0) return -1;
  if (H5Tdetect_class(mem.id(), H5T_VLEN) > 0 || H5Tis_variable_str(mem.id()) > 0)
    H5Dvlen_reclaim(mem.id(), space.id(), H5P_DEFAULT, buffer.data());
  return 0;
}

void read_all_attributes(hid_t object, const std::string& where) {
  hsize_t index = 0;
  std::string w = where;
  if (H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, probe_attribute, &w) < 0)
    throw Hdf5Error(where + ": cannot read its attributes" + hdf5_reason());
}

void read_whole_dataset(hid_t dataset, const std::string& where) {
  Handle type(H5Dget_type(dataset));
  Handle space(H5Dget_space(dataset));
  if (!type.valid() || !space.valid()) throw Hdf5Error(where + ": cannot read its type and shape" + hdf5_reason());
  Handle mem = reader_memory_type(type.id());
  if (!mem.valid()) throw Hdf5Error(where + ": a type this reader cannot hold" + hdf5_reason());
  const hssize_t points = H5Sget_simple_extent_npoints(space.id());
  std::vector<char> buffer = read_buffer(H5Tget_size(mem.id()), points, where);
  if (points > 0) {
    if (H5Dread(dataset, mem.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()) < 0)
      throw Hdf5Error(where + ": cannot read the dataset" + hdf5_reason());
    if (H5Tdetect_class(mem.id(), H5T_VLEN) > 0 || H5Tis_variable_str(mem.id()) > 0)
      H5Dvlen_reclaim(mem.id(), space.id(), H5P_DEFAULT, buffer.data());
  }
}

struct ProbeState {
  std::string file;
  std::string error;
};

herr_t probe_object(hid_t root, const char* name, const H5O_info_t* info, void* data) {
  auto* state = static_cast<ProbeState*>(data);
  const std::string where = state->file + ":/" + (std::strcmp(name, ".") == 0 ? "" : name);
  try {
    Handle object(H5Oopen(root, name, H5P_DEFAULT));
    if (!object.valid()) throw Hdf5Error(where + ": cannot open" + hdf5_reason());
    read_all_attributes(object.id(), where);
    if (info->type == H5O_TYPE_DATASET) read_whole_dataset(object.id(), where);
  } catch (const std::exception& e) {
    state->error = e.what();
    return -1;
  }
  return 0;
}

/// The child's work: open the image and read every object; "" or the first error.
std::string probe_here(const std::string& name, const std::vector<char>& image) {
  try {
    Handle file = open_image_handle(name, image);
    ProbeState state{name, {}};
    const herr_t status = H5Ovisit2(file.id(), H5_INDEX_NAME, H5_ITER_INC, probe_object, &state, H5O_INFO_BASIC);
    if (!state.error.empty()) return state.error;
    if (status < 0) return name + ": cannot list the file's objects" + hdf5_reason();
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace

std::string probe_in_child(const std::string& name, const std::vector<char>& image, double timeout_s) {
  quiet();
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw Hdf5Error(name + ": cannot make a pipe to check the file: " + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(fds[0]);
    ::close(fds[1]);
    throw Hdf5Error(name + ": cannot fork to check the file: " + std::strerror(e));
  }
  if (pid == 0) {
    // The child: no output of its own (a sanitizer's report of a libhdf5 fault included, unless
    // SYNERGY_PROBE_STDERR is set), one message back, and _exit so nothing of the parent's runs.
    // Signals the parent leaves to a waiting thread (apps/cli_common.hpp) reach the child again.
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    ::close(fds[0]);
    if (std::getenv("SYNERGY_PROBE_STDERR") == nullptr) {
      const int null = ::open("/dev/null", O_WRONLY);
      if (null >= 0) ::dup2(null, 2);
    }
    const std::string error = probe_here(name, image);
    std::size_t done = 0;
    while (done < error.size()) {
      const ssize_t n = ::write(fds[1], error.data() + done, error.size() - done);
      if (n <= 0) break;
      done += static_cast<std::size_t>(n);
    }
    ::_exit(error.empty() ? 0 : 3);
  }
  ::close(fds[1]);
  std::string message;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) break;
    if (r == 0) continue;
    char buffer[4096];
    const ssize_t n = ::read(fds[0], buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // end of file: the child is done
    if (message.size() < 4096) message.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    char text[96];
    std::snprintf(text, sizeof text, "libhdf5 did not finish reading it within %g s (corrupt file?)", timeout_s);
    return text;
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return {};
  if (WIFEXITED(status) && WEXITSTATUS(status) == 3 && !message.empty()) return message;
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "libhdf5 crashed reading it (signal " + std::to_string(sig) + ", " + strsignal(sig) + "): the file is corrupt";
  }
  return "libhdf5 failed reading it (exit status " + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
         "): the file is corrupt";
}

File File::create(const std::string& path, bool overwrite) {
  quiet();
  Handle fapl = file_access_list();
  Handle f(check_id(H5Fcreate(path.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, H5P_DEFAULT, fapl.id()), path,
                    "/", "cannot create the file"));
  return File(std::move(f), path, false, "written without an integrity record");
}

File File::create_image(const std::string& name) {
  quiet();
  Handle fapl = image_access_list();
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE));
  check_status(H5Pset_userblock(fcpl.id(), kIntegrityBlockBytes), name, "/", "cannot reserve the integrity block");
  Handle f(check_id(H5Fcreate(image_name(name).c_str(), H5F_ACC_EXCL, fcpl.id(), fapl.id()), name, "/",
                    "cannot create the file in memory"));
  return File(std::move(f), name, true);
}

std::vector<char> File::close_to_image(std::string_view fingerprint) {
  quiet();
  if (!handle_.valid()) throw Hdf5Error(file_ + ": the file is closed");
  check_status(H5Fflush(id(), H5F_SCOPE_GLOBAL), file_, "/", "cannot flush the file");
  const ssize_t size = H5Fget_file_image(id(), nullptr, 0);
  if (size < 0) fail(file_ + ": cannot size the file's image");
  // libhdf5's image starts at the superblock (whose base address says the user block is there);
  // the file on disk is the user block followed by that image.
  std::vector<char> image(kIntegrityBlockBytes + static_cast<std::size_t>(size), '\0');
  if (H5Fget_file_image(id(), image.data() + kIntegrityBlockBytes, static_cast<std::size_t>(size)) != size)
    fail(file_ + ": cannot copy the file's image");
  close();
  seal_image(image, fingerprint);
  return image;
}

File File::open_image(const std::string& name, const std::vector<char>& image, StaleFiles stale) {
  const IntegrityCheck check = check_image(image);
  // SYNERGY_UNTRUSTED=1: files from elsewhere, whose record may have been recomputed after an edit
  // (a forger's, or a fuzzer's): libhdf5 has memory-safety bugs on crafted metadata, so every file
  // is parsed in a child first, verified or not.
  static const bool untrusted = [] {
    const char* v = std::getenv("SYNERGY_UNTRUSTED");
    return v != nullptr && *v != '\0' && std::strcmp(v, "0") != 0;
  }();
  const double timeout_s = 10.0 + static_cast<double>(image.size()) / (4 << 20);
  if (check.state == Integrity::kVerified) {
    if (untrusted)
      if (const std::string problem = probe_in_child(name, image, timeout_s); !problem.empty())
        throw Hdf5Error(problem.rfind(name, 0) == 0 ? problem : name + ": " + problem);
    return File(open_image_handle(name, image), name, true);
  }
  if (check.state == Integrity::kStale && stale == StaleFiles::kRefuse)
    throw Hdf5Error(name + ": corrupt: " + check.problem);
  const std::string why = check.state == Integrity::kStale ? check.problem : "no integrity record";
  // 10 s, and 1 s more per 4 MiB: a large archive of format 1 or 2 takes seconds to read in full.
  if (const std::string problem = probe_in_child(name, image, timeout_s); !problem.empty())
    throw Hdf5Error(problem.rfind(name, 0) == 0 ? problem : name + ": " + problem);
  return File(open_image_handle(name, image), name, false, why);
}

File File::open_read(const std::string& path, StaleFiles stale) {
  quiet();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Hdf5Error(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec)) throw Hdf5Error(path + ": not a file");
  return open_image(path, read_bytes(path), stale);
}

File::~File() = default;

void File::close() {
  quiet();
  if (!handle_.valid()) return;
  const hid_t id = handle_.release();
  if (H5Fclose(id) < 0) fail(file_ + ": cannot close the file (data may not be written)");
}

bool is_hdf5_file(const std::string& path) {
  quiet();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  const htri_t r = H5Fis_hdf5(path.c_str());
  if (r < 0) H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

std::string library_version() {
  unsigned major = 0, minor = 0, release = 0;
  H5get_libversion(&major, &minor, &release);
  return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(release);
}

}  // namespace synergy::archive::h5
