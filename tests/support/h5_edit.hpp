// Test helper: a campaign file edited in place with the plain HDF5 C API, as
// a tool other than uavgeo (or a flipped bit) would; every failure throws.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <hdf5.h>

namespace uavgeo::testing {

template <typename T>
hid_t memory_type();
template <>
inline hid_t memory_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
inline hid_t memory_type<std::int8_t>() { return H5T_NATIVE_INT8; }
template <>
inline hid_t memory_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }
template <>
inline hid_t memory_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <>
inline hid_t memory_type<std::int64_t>() { return H5T_NATIVE_INT64; }

// The file opened for writing with the plain C API, as a tool other than
// uavgeo would; every failure fails the test at once.
class RawFile {
 public:
  explicit RawFile(const std::filesystem::path& path) : id_(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {
    if (id_ < 0) throw std::runtime_error("cannot open " + path.string());
  }
  RawFile(const RawFile&) = delete;
  RawFile& operator=(const RawFile&) = delete;
  ~RawFile() { H5Fclose(id_); }
  hid_t id() const { return id_; }

 private:
  hid_t id_;
};

inline void require(herr_t status, const std::string& what) {
  if (status < 0) {
    H5Eprint2(H5E_DEFAULT, stderr);
    throw std::runtime_error("HDF5 failed to " + what);
  }
}

// Overwrites the element at `coordinates` of `dataset`, in the stored type.
template <typename T>
void set_element(const std::filesystem::path& path, const char* dataset, std::vector<hsize_t> coordinates, T value) {
  const RawFile file(path);
  const hid_t set = H5Dopen2(file.id(), dataset, H5P_DEFAULT);
  const hid_t space = H5Dget_space(set);
  require(H5Sselect_elements(space, H5S_SELECT_SET, 1, coordinates.data()), "select an element");
  const hsize_t one = 1;
  const hid_t memory = H5Screate_simple(1, &one, nullptr);
  require(H5Dwrite(set, memory_type<T>(), memory, space, H5P_DEFAULT, &value), std::string("write ") + dataset);
  H5Sclose(memory);
  H5Sclose(space);
  H5Dclose(set);
}

}  // namespace uavgeo::testing
