#include "src/io/hdf5_handle.hpp"

#include <hdf5.h>

#include <atomic>
#include <stdexcept>

#include "src/io/atomic_file.hpp"
#include "src/io/input_error.hpp"

namespace gi::io::hdf5 {

namespace {
// HDF5 prints its error stack by default; the toolkit reports its own one-line errors.
struct QuietErrors {
  QuietErrors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const QuietErrors quiet;

std::int64_t check(std::int64_t id, const std::string& what) {
  if (id < 0) throw std::runtime_error("HDF5: " + what + " failed");
  return id;
}
void check_status(herr_t status, const std::string& what) {
  if (status < 0) throw std::runtime_error("HDF5: " + what + " failed");
}
}  // namespace

Handle::~Handle() {
  if (id_ < 0) return;
  switch (kind_) {
    case Kind::file:
      H5Fclose(id_);
      break;
    case Kind::group:
      H5Gclose(id_);
      break;
    case Kind::dataset:
      H5Dclose(id_);
      break;
    case Kind::dataspace:
      H5Sclose(id_);
      break;
    case Kind::attribute:
      H5Aclose(id_);
      break;
    case Kind::plist:
      H5Pclose(id_);
      break;
  }
}

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    Handle dying(id_, kind_);
    id_ = o.id_;
    kind_ = o.kind_;
    o.id_ = -1;
  }
  return *this;
}

Handle open_read(const std::string& path) {
  if (H5Fis_hdf5(path.c_str()) <= 0) return {};
  return Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), Handle::Kind::file);
}

void write_file(const std::string& target, const std::function<void(const Handle& file)>& fill) {
  std::vector<char> image;
  try {
    Handle access(check(H5Pcreate(H5P_FILE_ACCESS), "file access list"), Handle::Kind::plist);
    check_status(H5Pset_fapl_core(access.get(), 1 << 20, 0), "the in-memory driver");
    // The name only tells in-memory files apart; nothing is written under it.
    static std::atomic<int> serial{0};
    const std::string name = target + ".in-memory-" + std::to_string(++serial);
    Handle file(check(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()),
                      "creating " + target),
                Handle::Kind::file);
    fill(file);
    check_status(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flushing " + target);
    const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
    if (size <= 0) throw std::runtime_error("HDF5: the image of " + target + " failed");
    image.resize(static_cast<std::size_t>(size));
    if (H5Fget_file_image(file.get(), image.data(), image.size()) != size)
      throw std::runtime_error("HDF5: the image of " + target + " failed");
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(target, "", "", std::string("cannot write: ") + e.what());
  }
  AtomicFile out(target);
  out.stream().write(image.data(), static_cast<std::streamsize>(image.size()));
  out.commit();
}

Handle create_group(const Handle& parent, const std::string& name) {
  return Handle(check(H5Gcreate2(parent.get(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      "creating group " + name),
                Handle::Kind::group);
}

bool exists(const Handle& parent, const std::string& path) {
  // Check each component so that a missing group is not an error.
  std::size_t pos = 0;
  while (true) {
    const std::size_t slash = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, slash);
    if (!prefix.empty() && prefix != "/" &&
        H5Lexists(parent.get(), prefix.c_str(), H5P_DEFAULT) <= 0)
      return false;
    if (slash == std::string::npos) return true;
    pos = slash;
  }
}

namespace {
Handle open_dataset(const Handle& parent, const std::string& path, int rank, hsize_t* dims) {
  if (!exists(parent, path)) throw std::runtime_error("missing dataset " + path);
  Handle d(H5Dopen2(parent.get(), path.c_str(), H5P_DEFAULT), Handle::Kind::dataset);
  if (!d) throw std::runtime_error("cannot open dataset " + path);
  Handle space(H5Dget_space(d.get()), Handle::Kind::dataspace);
  if (H5Sget_simple_extent_ndims(space.get()) != rank)
    throw std::runtime_error("dataset " + path + " is not " + std::to_string(rank) + "-D");
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  const hid_t type = H5Dget_type(d.get());
  const H5T_class_t kind = H5Tget_class(type);
  H5Tclose(type);
  if (kind != H5T_FLOAT && kind != H5T_INTEGER)
    throw std::runtime_error("dataset " + path + " does not hold numbers");
  return d;
}

void write_dataset(const Handle& parent, const std::string& name, hid_t type, const void* data,
                   int rank, const hsize_t* dims, bool compress) {
  Handle space(check(H5Screate_simple(rank, dims, nullptr), "dataspace " + name),
               Handle::Kind::dataspace);
  Handle plist(check(H5Pcreate(H5P_DATASET_CREATE), "plist"), Handle::Kind::plist);
  hsize_t total = 1;
  for (int i = 0; i < rank; ++i) total *= dims[i];
  if (compress && total >= 1024 && H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0) {
    hsize_t chunk[2] = {dims[0], rank > 1 ? dims[1] : 1};
    if (chunk[0] > 65536) chunk[0] = 65536;
    check_status(H5Pset_chunk(plist.get(), rank, chunk), "chunk " + name);
    check_status(H5Pset_shuffle(plist.get()), "shuffle " + name);
    check_status(H5Pset_deflate(plist.get(), 4), "deflate " + name);
  }
  Handle d(check(H5Dcreate2(parent.get(), name.c_str(), type, space.get(), H5P_DEFAULT, plist.get(),
                            H5P_DEFAULT),
                 "creating dataset " + name),
           Handle::Kind::dataset);
  check_status(H5Dwrite(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "writing " + name);
}
}  // namespace

std::vector<double> read_vector(const Handle& parent, const std::string& path) {
  hsize_t dims[1] = {0};
  Handle d = open_dataset(parent, path, 1, dims);
  std::vector<double> out(dims[0]);
  if (dims[0] > 0)
    check_status(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                 "reading " + path);
  return out;
}

std::vector<double> read_matrix(const Handle& parent, const std::string& path, std::size_t& rows,
                                std::size_t& cols) {
  hsize_t dims[2] = {0, 0};
  Handle d = open_dataset(parent, path, 2, dims);
  rows = dims[0];
  cols = dims[1];
  std::vector<double> out(rows * cols);
  if (!out.empty())
    check_status(H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                 "reading " + path);
  return out;
}

std::vector<std::int64_t> read_int_vector(const Handle& parent, const std::string& path) {
  hsize_t dims[1] = {0};
  Handle d = open_dataset(parent, path, 1, dims);
  std::vector<std::int64_t> out(dims[0]);
  if (dims[0] > 0)
    check_status(H5Dread(d.get(), H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                 "reading " + path);
  return out;
}

void write_vector(const Handle& parent, const std::string& name, const std::vector<double>& data,
                  bool compress) {
  const hsize_t dims[1] = {data.size()};
  write_dataset(parent, name, H5T_NATIVE_DOUBLE, data.data(), 1, dims, compress);
}

void write_matrix(const Handle& parent, const std::string& name, const std::vector<double>& data,
                  std::size_t rows, std::size_t cols) {
  const hsize_t dims[2] = {rows, cols};
  write_dataset(parent, name, H5T_NATIVE_DOUBLE, data.data(), 2, dims, true);
}

void write_int_vector(const Handle& parent, const std::string& name,
                      const std::vector<std::int64_t>& data) {
  const hsize_t dims[1] = {data.size()};
  write_dataset(parent, name, H5T_NATIVE_INT64, data.data(), 1, dims, true);
}

bool has_attribute(const Handle& object, const std::string& name) {
  return H5Aexists(object.get(), name.c_str()) > 0;
}

double read_double_attribute(const Handle& object, const std::string& name) {
  Handle a(H5Aopen(object.get(), name.c_str(), H5P_DEFAULT), Handle::Kind::attribute);
  if (!a) throw std::runtime_error("missing attribute " + name);
  Handle space(H5Aget_space(a.get()), Handle::Kind::dataspace);
  const hssize_t count = space ? H5Sget_simple_extent_npoints(space.get()) : -1;
  if (count != 1)
    throw std::runtime_error("attribute " + name + " holds " + std::to_string(count) +
                             " values; expected one number");
  const hid_t type = H5Aget_type(a.get());
  const H5T_class_t kind = H5Tget_class(type);
  H5Tclose(type);
  if (kind != H5T_FLOAT && kind != H5T_INTEGER)
    throw std::runtime_error("attribute " + name + " is not a number");
  double value = 0.0;
  check_status(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &value), "reading attribute " + name);
  return value;
}

void write_attribute(const Handle& object, const std::string& name, double value) {
  Handle space(check(H5Screate(H5S_SCALAR), "scalar dataspace"), Handle::Kind::dataspace);
  Handle a(check(H5Acreate2(object.get(), name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT,
                            H5P_DEFAULT),
                 "creating attribute " + name),
           Handle::Kind::attribute);
  check_status(H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value), "writing attribute " + name);
}

void write_attribute(const Handle& object, const std::string& name, const std::string& value) {
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, value.size() + 1);
  H5Tset_strpad(type, H5T_STR_NULLTERM);
  Handle space(check(H5Screate(H5S_SCALAR), "scalar dataspace"), Handle::Kind::dataspace);
  const hid_t a =
      H5Acreate2(object.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT);
  herr_t status = a >= 0 ? H5Awrite(a, type, value.c_str()) : -1;
  if (a >= 0) H5Aclose(a);
  H5Tclose(type);
  check_status(status, "writing attribute " + name);
}

std::string read_string_attribute(const Handle& object, const std::string& name) {
  Handle a(H5Aopen(object.get(), name.c_str(), H5P_DEFAULT), Handle::Kind::attribute);
  if (!a) throw std::runtime_error("missing attribute " + name);
  const hid_t stored = H5Aget_type(a.get());
  const std::size_t size = H5Tget_size(stored);
  H5Tclose(stored);
  std::string value(size + 1, '\0');
  hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, size + 1);
  const herr_t status = H5Aread(a.get(), type, value.data());
  H5Tclose(type);
  check_status(status, "reading attribute " + name);
  value.resize(value.find('\0') == std::string::npos ? value.size() : value.find('\0'));
  return value;
}

}  // namespace gi::io::hdf5
