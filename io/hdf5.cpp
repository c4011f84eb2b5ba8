#include <synergy/io/hdf5.hpp>

#include <hdf5.h>

#include <algorithm>
#include <filesystem>
#include <type_traits>

namespace synergy::io::h5 {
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

Handle utf8_string_type() {
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), H5T_VARIABLE);
  H5Tset_cset(type.id(), H5T_CSET_UTF8);
  return type;
}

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
  if (attribute_points(o, attr, name) != 1)
    throw Hdf5Error(o.where("attribute '" + name + "' is not a single " + std::string(kind)));
  T value{};
  check_status(H5Aread(attr.id(), mem_type, &value), o.file_name(), o.path(), "cannot read attribute '" + name + "'");
  return value;
}

}  // namespace

void Object::set_attr(const std::string& name, const std::string& value) const {
  Handle type = utf8_string_type();
  const char* p = value.c_str();
  write_scalar_attr(*this, name, type.id(), type.id(), &p);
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
  if (H5Tis_variable_str(type.id()) > 0) {
    Handle mem = utf8_string_type();
    char* p = nullptr;
    check_status(H5Aread(attr.id(), mem.id(), &p), file_, path_, "cannot read attribute '" + name + "'");
    std::string value = p ? p : "";
    H5free_memory(p);
    return value;
  }
  const size_t size = H5Tget_size(type.id());
  std::string value(size, '\0');
  Handle mem(H5Tcopy(H5T_C_S1));
  H5Tset_size(mem.id(), size);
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
  return Group(std::move(g), file_, child_path(name));
}

Group Group::open_group(const std::string& name) const {
  quiet();
  if (!has(name)) throw Hdf5Error(where("missing group '" + name + "'"));
  Handle g(check_id(H5Gopen2(id(), name.c_str(), H5P_DEFAULT), file_, child_path(name), "cannot open group"));
  return Group(std::move(g), file_, child_path(name));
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
  return Dataset(std::move(d), file_, path);
}

Dataset Group::write_ints(const std::string& name, const std::int64_t* data, const std::vector<std::size_t>& shape,
                          const DatasetOptions& options) const {
  quiet();
  const std::string path = child_path(name);
  Handle d = create_dataset(*this, path, name, H5T_STD_I64LE, shape, sizeof(std::int64_t), options);
  if (element_count(shape) > 0)
    check_status(H5Dwrite(d.id(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), file_, path,
                 "cannot write dataset");
  return Dataset(std::move(d), file_, path);
}

Dataset Group::write_strings(const std::string& name, const std::vector<std::string>& values) const {
  quiet();
  const std::string path = child_path(name);
  Handle type = utf8_string_type();
  const hsize_t dims[1] = {values.size()};
  Handle space(H5Screate_simple(1, dims, nullptr));
  Handle lcpl = link_create_list();
  Handle d(check_id(H5Dcreate2(id(), name.c_str(), type.id(), space.id(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT), file_,
                    path, "cannot create dataset"));
  std::vector<const char*> pointers;
  pointers.reserve(values.size());
  for (const std::string& v : values) pointers.push_back(v.c_str());
  if (!values.empty())
    check_status(H5Dwrite(d.id(), type.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()), file_, path,
                 "cannot write dataset");
  return Dataset(std::move(d), file_, path);
}

Dataset Group::open_dataset(const std::string& name) const {
  quiet();
  if (!has(name)) throw Hdf5Error(where("missing dataset '" + name + "'"));
  const std::string path = child_path(name);
  Handle d(check_id(H5Dopen2(id(), name.c_str(), H5P_DEFAULT), file_, path, "cannot open dataset"));
  return Dataset(std::move(d), file_, path);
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

template <typename T>
Array<T> read_numeric(const Group& g, const std::string& name, hid_t mem_type) {
  Dataset d = g.open_dataset(name);
  Handle type(H5Dget_type(d.id()));
  const H5T_class_t c = H5Tget_class(type.id());
  if (c != H5T_INTEGER && c != H5T_FLOAT) throw Hdf5Error(d.where("dataset is not numeric"));
  Array<T> out;
  out.shape = d.shape();
  out.data.resize(checked_element_count(d, out.shape));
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
  if (H5Tget_class(type.id()) != H5T_STRING || H5Tis_variable_str(type.id()) <= 0)
    throw Hdf5Error(d.where("dataset is not an array of variable-length strings"));
  const std::vector<std::size_t> shape = d.shape();
  const std::size_t n = checked_element_count(d, shape);
  std::vector<std::string> out;
  if (n == 0) return out;
  Handle mem = utf8_string_type();
  std::vector<char*> pointers(n, nullptr);
  check_status(H5Dread(d.id(), mem.id(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()), file_, d.path(),
               "cannot read dataset");
  out.reserve(n);
  for (char* p : pointers) out.emplace_back(p ? p : "");
  Handle space(H5Dget_space(d.id()));
  H5Dvlen_reclaim(mem.id(), space.id(), H5P_DEFAULT, pointers.data());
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

File File::create(const std::string& path, bool overwrite) {
  quiet();
  Handle fapl = file_access_list();
  Handle f(check_id(H5Fcreate(path.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, H5P_DEFAULT, fapl.id()), path,
                    "/", "cannot create the file"));
  return File(std::move(f), path, "/");
}

File File::open_read(const std::string& path) {
  quiet();
  if (!std::filesystem::exists(path)) throw Hdf5Error(path + ": no such file");
  Handle fapl = file_access_list();
  Handle f(check_id(H5Fopen(path.c_str(), H5F_ACC_RDONLY, fapl.id()), path, "/", "cannot open the file for reading"));
  return File(std::move(f), path, "/");
}

File File::open_write(const std::string& path) {
  quiet();
  if (!std::filesystem::exists(path)) throw Hdf5Error(path + ": no such file");
  Handle fapl = file_access_list();
  Handle f(check_id(H5Fopen(path.c_str(), H5F_ACC_RDWR, fapl.id()), path, "/", "cannot open the file for writing"));
  return File(std::move(f), path, "/");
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

}  // namespace synergy::io::h5
