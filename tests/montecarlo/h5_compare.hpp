// Test helper: compares two HDF5 files dataset by dataset, byte for byte
// (NaN payloads included), with the attributes of every object. Root
// attributes listed in `ignored_root_attributes` (the provenance that differs
// between two runs of one campaign) are skipped. Dimension scales (H5DS) are
// compared by what they name, not by the addresses their references hold.
#pragma once

#include <algorithm>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include <hdf5.h>
#include <hdf5_hl.h>

namespace uavgeo::testing {

namespace h5_compare_detail {

struct Hid {
  hid_t id;
  herr_t (*close)(hid_t);
  ~Hid() {
    if (id >= 0) close(id);
  }
};

inline herr_t collect(hid_t, const char* name, const H5L_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

inline std::vector<std::string> object_names(hid_t file) {
  std::vector<std::string> names{"."};
  H5Lvisit(file, H5_INDEX_NAME, H5_ITER_INC, collect, &names);
  std::sort(names.begin(), names.end());
  return names;
}

// The raw bytes of an attribute or dataset, read in its own (native) type;
// variable-length strings are not used by campaign files.
inline std::vector<unsigned char> attribute_bytes(hid_t object, const char* name) {
  Hid attribute{H5Aopen(object, name, H5P_DEFAULT), H5Aclose};
  Hid type{H5Aget_type(attribute.id), H5Tclose};
  Hid space{H5Aget_space(attribute.id), H5Sclose};
  const hssize_t count = H5Sget_simple_extent_npoints(space.id);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(count) * H5Tget_size(type.id));
  H5Aread(attribute.id, type.id, bytes.data());
  return bytes;
}

inline herr_t collect_attribute(hid_t, const char* name, const H5A_info_t*, void* data) {
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

inline std::vector<std::string> attribute_names(hid_t object) {
  std::vector<std::string> names;
  hsize_t index = 0;
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index, collect_attribute, &names);
  return names;
}

inline std::vector<unsigned char> dataset_bytes(hid_t dataset, std::vector<hsize_t>& dims) {
  Hid type{H5Dget_type(dataset), H5Tclose};
  Hid space{H5Dget_space(dataset), H5Sclose};
  dims.assign(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.id)), 0);
  H5Sget_simple_extent_dims(space.id, dims.data(), nullptr);
  const hssize_t count = H5Sget_simple_extent_npoints(space.id);
  std::vector<unsigned char> bytes(static_cast<std::size_t>(count) * H5Tget_size(type.id));
  if (!bytes.empty()) H5Dread(dataset, type.id, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
  return bytes;
}

inline herr_t collect_scale(hid_t, unsigned, hid_t scale, void* data) {
  char name[256] = "";
  H5Iget_name(scale, name, sizeof name);
  static_cast<std::vector<std::string>*>(data)->push_back(name);
  return 0;
}

// The dimension scales attached to each axis of a dataset, by name.
inline std::vector<std::vector<std::string>> attached_scales(hid_t dataset) {
  Hid space{H5Dget_space(dataset), H5Sclose};
  std::vector<std::vector<std::string>> scales(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.id)));
  for (std::size_t axis = 0; axis < scales.size(); ++axis) {
    if (H5DSget_num_scales(dataset, static_cast<unsigned>(axis)) > 0) {
      H5DSiterate_scales(dataset, static_cast<unsigned>(axis), nullptr, collect_scale, &scales[axis]);
    }
  }
  return scales;
}

// H5DS's bookkeeping: object references, which differ wherever the layout does.
inline bool is_scale_bookkeeping(const std::string& attribute) {
  return attribute == "DIMENSION_LIST" || attribute == "REFERENCE_LIST";
}

}  // namespace h5_compare_detail

// Empty when the files hold the same objects with identical contents, else a
// description of the first differences.
inline std::string compare_h5_files(const std::string& a_path, const std::string& b_path,
                                    const std::set<std::string>& ignored_root_attributes = {"created",
                                                                                            "command_line"}) {
  using namespace h5_compare_detail;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  Hid a{H5Fopen(a_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  Hid b{H5Fopen(b_path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose};
  if (a.id < 0 || b.id < 0) return "cannot open " + (a.id < 0 ? a_path : b_path);
  const std::vector<std::string> names = object_names(a.id);
  if (names != object_names(b.id)) return "the files hold different objects";
  std::string differences;
  for (const std::string& name : names) {
    Hid object_a{H5Oopen(a.id, name.c_str(), H5P_DEFAULT), H5Oclose};
    Hid object_b{H5Oopen(b.id, name.c_str(), H5P_DEFAULT), H5Oclose};
    const std::vector<std::string> attributes = attribute_names(object_a.id);
    if (attributes != attribute_names(object_b.id)) differences += name + ": different attributes\n";
    for (const std::string& attribute : attributes) {
      if (name == "." && ignored_root_attributes.count(attribute) != 0) continue;
      if (is_scale_bookkeeping(attribute)) continue;
      if (attribute_bytes(object_a.id, attribute.c_str()) != attribute_bytes(object_b.id, attribute.c_str())) {
        differences += name + ": attribute " + attribute + " differs\n";
      }
    }
    if (H5Iget_type(object_a.id) != H5I_DATASET) continue;
    if (attached_scales(object_a.id) != attached_scales(object_b.id)) differences += name + ": other dimensions\n";
    std::vector<hsize_t> dims_a, dims_b;
    const std::vector<unsigned char> bytes_a = dataset_bytes(object_a.id, dims_a);
    const std::vector<unsigned char> bytes_b = dataset_bytes(object_b.id, dims_b);
    if (dims_a != dims_b) {
      differences += name + ": different shapes\n";
    } else if (bytes_a != bytes_b) {
      differences += name + ": different contents\n";
    }
  }
  return differences;
}

}  // namespace uavgeo::testing
