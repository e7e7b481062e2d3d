#include "h5.hpp"

#include <hdf5_hl.h>

#include <algorithm>
#include <array>
#include <numeric>
#include <utility>

namespace uavgeo::h5 {
namespace {

// The operating system's word on a failed read or write ("File too large",
// "No space left on device"), which HDF5 puts only in the description of the
// innermost entry of its error stack.
herr_t find_system_error(unsigned /*depth*/, const H5E_error2_t* entry, void* found) {
  constexpr std::string_view kMarker = "error message = '";
  const std::string_view description = entry->desc != nullptr ? entry->desc : "";
  if (const std::size_t start = description.find(kMarker); start != std::string_view::npos) {
    const std::string_view rest = description.substr(start + kMarker.size());
    *static_cast<std::string*>(found) = std::string(rest.substr(0, rest.find('\'')));
  }
  return 0;
}

std::string describe(std::string_view what) {
  std::string system_error;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, find_system_error, &system_error);
  return "HDF5: cannot " + std::string(what) + (system_error.empty() ? "" : " (" + system_error + ")");
}

Handle property_list(hid_t list_class, std::string_view what) {
  return Handle(H5Pcreate(list_class), H5Pclose, what);
}

// Fixed-length UTF-8 strings of exactly the value's bytes (at least one: a
// zero-size string type is invalid), padded with NUL for readers that want C strings.
Handle string_type(std::size_t size) {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "copy the string type");
  check(H5Tset_size(type.get(), std::max<std::size_t>(size, 1)), "size a string type");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLPAD), "pad a string type");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "set a string type's character set");
  return type;
}

// A corrupt file can give a dataset or attribute any datatype (one element of
// 4 GB, say), for which HDF5 would allocate its conversion buffer before
// reading a byte: accept only the kind and size of number we write, in
// either byte order.
void require_number_type(hid_t stored, hid_t native, std::string_view what) {
  const H5T_class_t kind = H5Tget_class(native);
  const bool same = H5Tget_class(stored) == kind && H5Tget_size(stored) == H5Tget_size(native) &&
                    (kind != H5T_INTEGER || H5Tget_sign(stored) == H5Tget_sign(native));
  if (!same) throw H5Error("HDF5: " + std::string(what) + " does not hold the numbers it should (corrupt datatype)");
}

std::string object_name(hid_t object) {
  char name[256] = "";
  return H5Iget_name(object, name, sizeof name) > 0 ? std::string(name) : std::string("a dataset");
}

void require_dataset_type(const Handle& dataset, hid_t native) {
  Handle stored(H5Dget_type(dataset.get()), H5Tclose, "get a dataset's datatype");
  require_number_type(stored.get(), native, "dataset " + object_name(dataset.get()));
}

Handle scalar_space() { return Handle(H5Screate(H5S_SCALAR), H5Sclose, "create a scalar dataspace"); }

Handle simple_space(std::span<const hsize_t> dims) {
  return Handle(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
                "create a dataspace");
}

// Reads a fixed- or variable-length string held by an attribute or dataset
// whose type is `stored_type`, through `read(memory_type, buffer)`. A fixed
// length must be the `stored_bytes` the object holds: a corrupt type could
// claim gigabytes.
template <typename Read>
std::string read_string(hid_t stored_type, hsize_t stored_bytes, Read read) {
  if (H5Tis_variable_str(stored_type) > 0) {
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose, "copy the string type");
    check(H5Tset_size(type.get(), H5T_VARIABLE), "size a string type");
    char* text = nullptr;
    read(type.get(), &text);
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    return value;
  }
  const std::size_t size = H5Tget_size(stored_type);
  if (size != stored_bytes) throw H5Error("HDF5: a string's length does not match what is stored (corrupt datatype)");
  std::string value(size, '\0');
  Handle type = string_type(size);
  read(type.get(), value.data());
  value.resize(std::find(value.begin(), value.end(), '\0') - value.begin());
  return value;
}

Handle row_selection(const Handle& dataset, hsize_t first, hsize_t count, hsize_t& elements) {
  Handle space(H5Dget_space(dataset.get()), H5Sclose, "get a dataset's dataspace");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  if (rank == 0 || first + count > dims[0]) throw H5Error("HDF5: row selection outside the dataset");
  std::vector<hsize_t> start(dims.size(), 0);
  start[0] = first;
  dims[0] = count;
  check(H5Sselect_hyperslab(space.get(), H5S_SELECT_SET, start.data(), nullptr, dims.data(), nullptr),
        "select dataset rows");
  elements = std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
  return space;
}

void require_size(std::size_t have, hsize_t want) {
  if (have != want) throw H5Error("HDF5: buffer size does not match the selection");
}

}  // namespace

Handle::Handle(hid_t id, Closer close, std::string_view what) : id_(id), close_(close) {
  if (id_ < 0) throw H5Error(describe(what));
}

Handle::Handle(Handle&& other) noexcept
    : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(std::exchange(other.close_, nullptr)) {}

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = std::exchange(other.id_, H5I_INVALID_HID);
    close_ = std::exchange(other.close_, nullptr);
  }
  return *this;
}

void Handle::reset() noexcept {
  if (id_ >= 0 && close_ != nullptr) close_(id_);
  id_ = H5I_INVALID_HID;
}

void Handle::close(std::string_view what) {
  const hid_t id = std::exchange(id_, H5I_INVALID_HID);
  if (id >= 0 && close_ != nullptr) check(close_(id), what);
}

void check(herr_t status, std::string_view what) {
  if (status < 0) throw H5Error(describe(what));
}

void silence_library_errors() {
  // HDF5 1.10 leaves a file whose H5Fclose failed (a full disk) freed but in
  // its ID table, and its exit-time cleanup then closes it again and crashes
  // (HDFFV-11052, fixed in 1.14). Every file is closed by its Handle before
  // exit anyway. Only effective before the library's first use, hence here.
  static const herr_t no_exit_cleanup = H5dont_atexit();
  (void)no_exit_cleanup;
  // Debian's HDF5 is the thread-safe build, whose error stacks (and their
  // printing) are per thread: each thread that writes is silenced once.
  thread_local const herr_t silenced = H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  (void)silenced;
}

namespace {

// File access for a writer whose file must stay readable if the process is
// killed. HDF5 1.10 keeps no journal: whenever its metadata cache evicts a
// dirty entry (to make room, or one unused for a few epochs) it writes it at
// once, so a chunk index node can reach the disk pointing at nodes that are
// still only in memory. With evictions off, dirty metadata leaves memory only
// in H5Fflush, and between two flushes the disk holds the state of the last
// one plus raw chunks that nothing on disk refers to yet. The cost is memory:
// the cache keeps every metadata entry it has loaded (the chunk indexes, some
// tens of bytes per chunk).
Handle writer_access() {
  Handle access = property_list(H5P_FILE_ACCESS, "create file access properties");
  H5AC_cache_config_t config{};
  config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  check(H5Pget_mdc_config(access.get(), &config), "read the metadata cache configuration");
  config.evictions_enabled = false;
  config.incr_mode = H5C_incr__off;
  config.flash_incr_mode = H5C_flash_incr__off;
  config.decr_mode = H5C_decr__off;
  check(H5Pset_mdc_config(access.get(), &config), "configure the metadata cache");
  // The 1.10 format's object headers, superblock and chunk indexes carry
  // checksums: a flipped bit in the metadata is an error, not a wrong value.
  check(H5Pset_libver_bounds(access.get(), H5F_LIBVER_V110, H5F_LIBVER_V110), "set the file format's version bounds");
  return access;
}

}  // namespace

Handle create_file(const std::filesystem::path& path, bool overwrite) {
  silence_library_errors();
  const Handle access = writer_access();
  return Handle(H5Fcreate(path.c_str(), overwrite ? H5F_ACC_TRUNC : H5F_ACC_EXCL, H5P_DEFAULT, access.get()),
                H5Fclose, "create " + path.string());
}

Handle open_file(const std::filesystem::path& path, bool writable) {
  silence_library_errors();
  Handle access = writable ? writer_access() : property_list(H5P_FILE_ACCESS, "create file access properties");
  // The 1.10 format's superblock flags a file open for writing until it is
  // closed, and HDF5 then refuses to open it again: a campaign killed
  // outright would leave a partial file no resume could open. Whether a
  // writer is still at it is CampaignLock's to say (campaign_lock.hpp),
  // before any file is opened; the flag of a dead one means nothing. The
  // property is the one h5clear sets (registered in every file access list,
  // though not declared in HDF5's public headers).
  hbool_t clear_status_flags = true;
  check(H5Pset(access.get(), "clear_status_flags", &clear_status_flags), "ignore a dead writer's status flags");
  return Handle(H5Fopen(path.c_str(), writable ? H5F_ACC_RDWR : H5F_ACC_RDONLY, access.get()), H5Fclose,
                "open " + path.string() + " as an HDF5 file");
}

Handle create_group(const Handle& location, const char* name) {
  return Handle(H5Gcreate2(location.get(), name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose,
                std::string("create group ") + name);
}

Handle open_group(const Handle& location, const char* name) {
  return Handle(H5Gopen2(location.get(), name, H5P_DEFAULT), H5Gclose, std::string("open group ") + name);
}

Handle open_dataset(const Handle& location, const char* name) {
  return Handle(H5Dopen2(location.get(), name, H5P_DEFAULT), H5Dclose, std::string("open dataset ") + name);
}

bool exists(const Handle& location, const char* name) {
  return H5Lexists(location.get(), name, H5P_DEFAULT) > 0;
}

void flush(const Handle& file) {
  silence_library_errors();  // the campaign flushes from whichever thread wrote the last trial
  check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush the file");
}

void write_attribute(const Handle& object, const char* name, std::string_view value) {
  Handle type = string_type(value.size());
  Handle space = scalar_space();
  Handle attribute(H5Acreate2(object.get(), name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                   std::string("create attribute ") + name);
  std::string padded(value);
  padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
  check(H5Awrite(attribute.get(), type.get(), padded.data()), std::string("write attribute ") + name);
}

template <typename T>
void write_scalar_attribute(const Handle& object, const char* name, T value) {
  Handle space = scalar_space();
  Handle attribute(H5Acreate2(object.get(), name, native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose, std::string("create attribute ") + name);
  check(H5Awrite(attribute.get(), native_type<T>(), &value), std::string("write attribute ") + name);
}

template <typename T>
void write_array_attribute(const Handle& object, const char* name, std::span<const T> values) {
  const std::array<hsize_t, 1> dims{values.size()};
  Handle space(H5Screate_simple(1, dims.data(), nullptr), H5Sclose, "create a dataspace");
  Handle attribute(H5Acreate2(object.get(), name, native_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose, std::string("create attribute ") + name);
  check(H5Awrite(attribute.get(), native_type<T>(), values.data()), std::string("write attribute ") + name);
}

void write_string_list_attribute(const Handle& object, const char* name, std::span<const std::string> values) {
  std::size_t width = 1;
  for (const std::string& value : values) width = std::max(width, value.size());
  Handle type = string_type(width);
  const std::array<hsize_t, 1> dims{values.size()};
  Handle space(H5Screate_simple(1, dims.data(), nullptr), H5Sclose, "create a dataspace");
  Handle attribute(H5Acreate2(object.get(), name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose,
                   std::string("create attribute ") + name);
  std::string packed(values.size() * width, '\0');
  for (std::size_t i = 0; i < values.size(); ++i) values[i].copy(packed.data() + i * width, width);
  check(H5Awrite(attribute.get(), type.get(), packed.data()), std::string("write attribute ") + name);
}

std::vector<std::string> read_string_list_attribute(const Handle& object, const char* name, std::size_t max_items) {
  Handle attribute(H5Aopen(object.get(), name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
  Handle type(H5Aget_type(attribute.get()), H5Tclose, std::string("get the type of attribute ") + name);
  Handle space(H5Aget_space(attribute.get()), H5Sclose, std::string("get the dataspace of attribute ") + name);
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) > 0 ||
      H5Sget_simple_extent_ndims(space.get()) != 1 || count < 0 || static_cast<std::size_t>(count) > max_items)
    throw H5Error(std::string("HDF5: attribute ") + name + " is not a list of at most " + std::to_string(max_items) +
                  " fixed-length strings");
  const std::size_t width = H5Tget_size(type.get());
  const auto items = static_cast<std::size_t>(count);
  if (width == 0 || width > 256 || H5Aget_storage_size(attribute.get()) != items * width)
    throw H5Error(std::string("HDF5: attribute ") + name + " has a string length that does not match what is stored");
  std::string packed(items * width, '\0');
  Handle memory_type = string_type(width);
  check(H5Aread(attribute.get(), memory_type.get(), packed.data()), std::string("read attribute ") + name);
  std::vector<std::string> values;
  for (std::size_t i = 0; i < items; ++i) {
    const std::string_view item(packed.data() + i * width, width);
    values.emplace_back(item.substr(0, std::min(item.find('\0'), item.size())));
  }
  return values;
}

bool has_attribute(const Handle& object, const char* name) { return H5Aexists(object.get(), name) > 0; }

std::string read_string_attribute(const Handle& object, const char* name) {
  Handle attribute(H5Aopen(object.get(), name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
  Handle type(H5Aget_type(attribute.get()), H5Tclose, std::string("get the type of attribute ") + name);
  if (H5Tget_class(type.get()) != H5T_STRING) throw H5Error(std::string("HDF5: attribute ") + name + " is not a string");
  return read_string(type.get(), H5Aget_storage_size(attribute.get()), [&](hid_t memory_type, void* buffer) {
    check(H5Aread(attribute.get(), memory_type, buffer), std::string("read attribute ") + name);
  });
}

template <typename T>
T read_scalar_attribute(const Handle& object, const char* name) {
  Handle attribute(H5Aopen(object.get(), name, H5P_DEFAULT), H5Aclose, std::string("open attribute ") + name);
  Handle stored(H5Aget_type(attribute.get()), H5Tclose, std::string("get the type of attribute ") + name);
  require_number_type(stored.get(), native_type<T>(), std::string("attribute ") + name);
  T value{};
  check(H5Aread(attribute.get(), native_type<T>(), &value), std::string("read attribute ") + name);
  return value;
}

Handle create_dimension(const Handle& location, const char* name, hsize_t size, int id) {
  const std::array<hsize_t, 1> dims{size};
  Handle space = simple_space(dims);
  Handle dimension(H5Dcreate2(location.get(), name, H5T_IEEE_F32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose, std::string("create dimension ") + name);
  // The words netCDF-C and h5netcdf look for in the scale's NAME.
  check(H5DSset_scale(dimension.get(), "This is a netCDF dimension but not a netCDF variable."),
        std::string("make ") + name + " a dimension scale");
  write_scalar_attribute<std::int32_t>(dimension, "_Netcdf4Dimid", id);
  return dimension;
}

void attach_dimension(const Handle& dataset, const Handle& dimension, unsigned axis) {
  check(H5DSattach_scale(dataset.get(), dimension.get(), axis), "attach a dimension scale");
}

Handle write_string_dataset(const Handle& location, const char* name, std::string_view value) {
  Handle type = string_type(value.size());
  Handle space = scalar_space();
  Handle dataset(H5Dcreate2(location.get(), name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                 H5Dclose, std::string("create dataset ") + name);
  std::string padded(value);
  padded.resize(std::max<std::size_t>(value.size(), 1), '\0');
  check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()),
        std::string("write dataset ") + name);
  return dataset;
}

std::string read_string_dataset(const Handle& location, const char* name) {
  Handle dataset = open_dataset(location, name);
  Handle type(H5Dget_type(dataset.get()), H5Tclose, std::string("get the type of dataset ") + name);
  if (H5Tget_class(type.get()) != H5T_STRING) throw H5Error(std::string("HDF5: dataset ") + name + " is not a string");
  return read_string(type.get(), H5Dget_storage_size(dataset.get()), [&](hid_t memory_type, void* buffer) {
    check(H5Dread(dataset.get(), memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer),
          std::string("read dataset ") + name);
  });
}

template <typename T>
Handle create_dataset(const Handle& location, const char* name, std::span<const hsize_t> dims, const Layout& layout,
                      T fill) {
  Handle space = simple_space(dims);
  Handle properties = property_list(H5P_DATASET_CREATE, "create dataset properties");
  check(H5Pset_fill_value(properties.get(), native_type<T>(), &fill), "set a fill value");
  const bool empty = std::find(dims.begin(), dims.end(), hsize_t{0}) != dims.end();
  if (layout.chunk_by_row && !empty) {
    std::vector<hsize_t> chunk(dims.begin(), dims.end());
    chunk[0] = 1;
    check(H5Pset_chunk(properties.get(), static_cast<int>(chunk.size()), chunk.data()), "set the chunk shape");
    if (layout.deflate_level > 0) {
      check(H5Pset_shuffle(properties.get()), "enable the shuffle filter");
      check(H5Pset_deflate(properties.get(), static_cast<unsigned>(layout.deflate_level)), "enable deflate");
    }
    if (layout.checksum) check(H5Pset_fletcher32(properties.get()), "enable the Fletcher-32 filter");
  }
  return Handle(H5Dcreate2(location.get(), name, native_type<T>(), space.get(), H5P_DEFAULT, properties.get(),
                           H5P_DEFAULT),
                H5Dclose, std::string("create dataset ") + name);
}

std::vector<hsize_t> dataset_dims(const Handle& dataset) {
  Handle space(H5Dget_space(dataset.get()), H5Sclose, "get a dataset's dataspace");
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) throw H5Error("HDF5: cannot get a dataset's rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

void require_written_whole(const Handle& dataset, hsize_t bytes) {
  const Handle properties(H5Dget_create_plist(dataset.get()), H5Pclose, "get a dataset's creation properties");
  const H5D_layout_t layout = H5Pget_layout(properties.get());
  if ((layout != H5D_CONTIGUOUS && layout != H5D_COMPACT) || H5Dget_storage_size(dataset.get()) != bytes) {
    throw H5Error("HDF5: dataset " + object_name(dataset.get()) +
                  " does not hold the data its dataspace claims (corrupt dataspace or layout)");
  }
}

hsize_t written_chunks(const Handle& dataset) {
  // HDF5 1.10.8 takes no H5S_ALL here, despite its documentation.
  const Handle space(H5Dget_space(dataset.get()), H5Sclose, "get a dataset's dataspace");
  hsize_t count = 0;
  check(H5Dget_num_chunks(dataset.get(), space.get(), &count), "read a dataset's chunk index");
  return count;
}

template <typename T>
void write_all(const Handle& dataset, std::span<const T> data) {
  const std::vector<hsize_t> dims = dataset_dims(dataset);
  require_size(data.size(), std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>()));
  if (data.empty()) return;
  check(H5Dwrite(dataset.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), "write a dataset");
}

template <typename T>
void read_all(const Handle& dataset, std::span<T> data) {
  const std::vector<hsize_t> dims = dataset_dims(dataset);
  require_size(data.size(), std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>()));
  if (data.empty()) return;
  require_dataset_type(dataset, native_type<T>());
  if (H5Dread(dataset.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()) < 0) {
    throw H5Error(describe("read dataset " + object_name(dataset.get())));
  }
}

template <typename T>
void write_rows(const Handle& dataset, hsize_t first, hsize_t count, std::span<const T> data) {
  silence_library_errors();  // the completion flags are written from the campaign's worker threads
  hsize_t elements = 0;
  Handle file_space = row_selection(dataset, first, count, elements);
  require_size(data.size(), elements);
  Handle memory_space = simple_space(std::span<const hsize_t>(&elements, 1));
  check(H5Dwrite(dataset.get(), native_type<T>(), memory_space.get(), file_space.get(), H5P_DEFAULT, data.data()),
        "write dataset rows");
}

// The rows must be stored as the layout claims before HDF5 1.10 reads them:
// it reads past a compact layout's data when its size disagrees with the
// dataspace, and past an unfiltered chunk stored shorter than the chunk
// (fuzz_campaign found both). The writer's own chunks are deflated and
// checked as they inflate.
namespace {
void require_rows_stored(const Handle& dataset, hsize_t first, hsize_t count, hsize_t element_bytes) {
  const Handle properties(H5Dget_create_plist(dataset.get()), H5Pclose, "get a dataset's creation properties");
  const std::vector<hsize_t> dims = dataset_dims(dataset);
  const auto product = [](std::span<const hsize_t> extent) {
    return std::accumulate(extent.begin(), extent.end(), hsize_t{1}, std::multiplies<>());
  };
  if (H5Pget_layout(properties.get()) != H5D_CHUNKED) {
    require_written_whole(dataset, product(dims) * element_bytes);
    return;
  }
  if (H5Pget_nfilters(properties.get()) != 0) return;
  std::vector<hsize_t> chunk(dims.size(), 0);
  if (dims.empty() || H5Pget_chunk(properties.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 ||
      chunk[0] == 0) {
    throw H5Error("HDF5: dataset " + object_name(dataset.get()) + " has no readable chunk shape (corrupt layout)");
  }
  const hsize_t chunk_bytes = product(chunk) * element_bytes;
  std::vector<hsize_t> offset(dims.size(), 0);
  for (offset[0] = first - first % chunk[0]; offset[0] < first + count; offset[0] += chunk[0]) {
    // The index's own size: H5Dget_chunk_storage_size gives an unfiltered
    // chunk's nominal size in 1.10.8, whatever the index says.
    unsigned filter_mask = 0;
    haddr_t address = HADDR_UNDEF;
    hsize_t bytes = 0;
    check(H5Dget_chunk_info_by_coord(dataset.get(), offset.data(), &filter_mask, &address, &bytes),
          "read a chunk's size");
    if (address != HADDR_UNDEF && bytes != chunk_bytes) {
      throw H5Error("HDF5: dataset " + object_name(dataset.get()) + " stores row " + std::to_string(offset[0]) +
                    "'s chunk in " + std::to_string(bytes) + " bytes, not its " + std::to_string(chunk_bytes) +
                    " (corrupt chunk index)");
    }
  }
}
}  // namespace

template <typename T>
void read_rows(const Handle& dataset, hsize_t first, hsize_t count, std::span<T> data) {
  hsize_t elements = 0;
  Handle file_space = row_selection(dataset, first, count, elements);
  require_size(data.size(), elements);
  Handle memory_space = simple_space(std::span<const hsize_t>(&elements, 1));
  require_dataset_type(dataset, native_type<T>());
  require_rows_stored(dataset, first, count, sizeof(T));
  // A chunk that does not inflate (a flipped bit) fails here: say where.
  if (H5Dread(dataset.get(), native_type<T>(), memory_space.get(), file_space.get(), H5P_DEFAULT, data.data()) < 0) {
    throw H5Error(describe("read rows " + std::to_string(first) + " to " + std::to_string(first + count - 1) +
                           " of dataset " + object_name(dataset.get())));
  }
}

void write_chunk(const Handle& dataset, hsize_t row, std::span<const std::byte> filtered) {
  silence_library_errors();  // called from the campaign's worker threads
  std::vector<hsize_t> offset(dataset_dims(dataset).size(), 0);
  offset.at(0) = row;
  check(H5Dwrite_chunk(dataset.get(), H5P_DEFAULT, 0, offset.data(), filtered.size(), filtered.data()),
        "write a chunk");
}

bool read_chunk(const Handle& dataset, hsize_t row, std::vector<std::byte>& filtered) {
  std::vector<hsize_t> offset(dataset_dims(dataset).size(), 0);
  offset.at(0) = row;
  hsize_t bytes = 0;
  check(H5Dget_chunk_storage_size(dataset.get(), offset.data(), &bytes), "read a chunk's size");
  if (bytes == 0) return false;
  filtered.resize(static_cast<std::size_t>(bytes));
  std::uint32_t skipped_filters = 0;
  check(H5Dread_chunk(dataset.get(), H5P_DEFAULT, offset.data(), &skipped_filters, filtered.data()), "read a chunk");
  return skipped_filters == 0;
}

template <typename T>
std::vector<T> read_dataset(const Handle& location, const char* name, std::vector<hsize_t>* dims_out) {
  Handle dataset = open_dataset(location, name);
  const std::vector<hsize_t> dims = dataset_dims(dataset);
  const hsize_t elements = std::accumulate(dims.begin(), dims.end(), hsize_t{1}, std::multiplies<>());
  require_written_whole(dataset, elements * sizeof(T));
  std::vector<T> data(elements);
  read_all<T>(dataset, data);
  if (dims_out != nullptr) *dims_out = dims;
  return data;
}

#define UAVGEO_H5_INSTANTIATE(T)                                                                                \
  template void write_scalar_attribute<T>(const Handle&, const char*, T);                                              \
  template void write_array_attribute<T>(const Handle&, const char*, std::span<const T>);                             \
  template T read_scalar_attribute<T>(const Handle&, const char*);                                                     \
  template Handle create_dataset<T>(const Handle&, const char*, std::span<const hsize_t>, const Layout&, T);    \
  template void write_all<T>(const Handle&, std::span<const T>);                                                \
  template void read_all<T>(const Handle&, std::span<T>);                                                       \
  template void write_rows<T>(const Handle&, hsize_t, hsize_t, std::span<const T>);                             \
  template void read_rows<T>(const Handle&, hsize_t, hsize_t, std::span<T>);                                    \
  template std::vector<T> read_dataset<T>(const Handle&, const char*, std::vector<hsize_t>*);

UAVGEO_H5_INSTANTIATE(double)
UAVGEO_H5_INSTANTIATE(std::int8_t)
UAVGEO_H5_INSTANTIATE(std::uint8_t)
UAVGEO_H5_INSTANTIATE(std::int32_t)
UAVGEO_H5_INSTANTIATE(std::int64_t)
UAVGEO_H5_INSTANTIATE(std::uint64_t)
#undef UAVGEO_H5_INSTANTIATE

}  // namespace uavgeo::h5
