#pragma once
// RAII owners for HDF5 identifiers (files, groups, datasets, dataspaces, attributes) and the
// few typed reads and writes the toolkit needs. HDF5's headers stay in the .cpp files.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace gi::io::hdf5 {

// An owned hid_t (int64_t in HDF5 >= 1.10) closed with the matching H5?close.
class Handle {
 public:
  enum class Kind { file, group, dataset, dataspace, attribute, plist };
  Handle() = default;
  Handle(std::int64_t id, Kind kind) : id_(id), kind_(kind) {}
  ~Handle();
  Handle(Handle&& o) noexcept : id_(o.id_), kind_(o.kind_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  std::int64_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }

 private:
  std::int64_t id_ = -1;
  Kind kind_ = Kind::file;
};

// Files. open_read returns an empty handle (no HDF5 error stack printed) when the file is
// missing or not HDF5.
Handle open_read(const std::string& path);

// Writes the file that `fill` builds. HDF5 builds it in memory (the core driver, no backing
// store) and the finished image goes to `target` through AtomicFile: the file appears under
// its name only when complete, and a failed write (a full disk) is an InputError naming it.
// HDF5 itself never writes to the disk, so it has nothing left to flush at exit.
void write_file(const std::string& target, const std::function<void(const Handle& file)>& fill);
Handle create_group(const Handle& parent, const std::string& name);

bool exists(const Handle& parent, const std::string& path);  // a link of that name exists
// 1-D double dataset; throws std::runtime_error naming it when it is not one.
std::vector<double> read_vector(const Handle& parent, const std::string& path);
void write_vector(const Handle& parent, const std::string& name, const std::vector<double>& data,
                  bool compress = true);
// 2-D row-major double dataset (rows × cols).
void write_matrix(const Handle& parent, const std::string& name, const std::vector<double>& data,
                  std::size_t rows, std::size_t cols);
std::vector<double> read_matrix(const Handle& parent, const std::string& path, std::size_t& rows,
                                std::size_t& cols);
void write_int_vector(const Handle& parent, const std::string& name,
                      const std::vector<std::int64_t>& data);
std::vector<std::int64_t> read_int_vector(const Handle& parent, const std::string& path);

// Scalar attributes on an object (file root, group or dataset).
bool has_attribute(const Handle& object, const std::string& name);
double read_double_attribute(const Handle& object, const std::string& name);
void write_attribute(const Handle& object, const std::string& name, double value);
void write_attribute(const Handle& object, const std::string& name, const std::string& value);
std::string read_string_attribute(const Handle& object, const std::string& name);

}  // namespace gi::io::hdf5
