// A small RAII layer over the HDF5 C API, private to montecarlo/: every hid_t
// lives in a move-only Handle that closes it, and every failed call throws
// H5Error naming what was being done. Nothing outside this folder sees hid_t.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <hdf5.h>

namespace uavgeo::h5 {

class H5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Handle {
 public:
  using Closer = herr_t (*)(hid_t);

  Handle() = default;
  // Takes ownership of `id`; throws H5Error(what) when the call that made it failed.
  Handle(hid_t id, Closer close, std::string_view what);
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }

  hid_t get() const { return id_; }
  explicit operator bool() const { return id_ >= 0; }
  // Closes now, reporting a failure (closing a file flushes it) instead of
  // swallowing it as the destructor must.
  void close(std::string_view what);
  // Lets go of the id without closing it (see CampaignFile::abandon).
  void abandon() noexcept {
    id_ = H5I_INVALID_HID;
    close_ = nullptr;
  }

 private:
  void reset() noexcept;
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

void check(herr_t status, std::string_view what);

// Silences HDF5's own error printing (failures surface as H5Error instead)
// and turns off its exit-time cleanup (why: h5.cpp).
void silence_library_errors();

template <typename T>
hid_t native_type();
template <> inline hid_t native_type<double>() { return H5T_NATIVE_DOUBLE; }
template <> inline hid_t native_type<std::int8_t>() { return H5T_NATIVE_INT8; }
template <> inline hid_t native_type<std::uint8_t>() { return H5T_NATIVE_UINT8; }
template <> inline hid_t native_type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <> inline hid_t native_type<std::int64_t>() { return H5T_NATIVE_INT64; }
template <> inline hid_t native_type<std::uint64_t>() { return H5T_NATIVE_UINT64; }

Handle create_file(const std::filesystem::path& path, bool overwrite);
Handle open_file(const std::filesystem::path& path, bool writable);
Handle create_group(const Handle& location, const char* name);
Handle open_group(const Handle& location, const char* name);
Handle open_dataset(const Handle& location, const char* name);
bool exists(const Handle& location, const char* name);
void flush(const Handle& file);

// Attributes: scalars and UTF-8 strings.
void write_attribute(const Handle& object, const char* name, std::string_view value);
template <typename T>
void write_scalar_attribute(const Handle& object, const char* name, T value);
// A 1-D numeric attribute, e.g. CF's flag_masks.
template <typename T>
void write_array_attribute(const Handle& object, const char* name, std::span<const T> values);
bool has_attribute(const Handle& object, const char* name);
// A 1-D attribute of fixed-length strings (h5py reads it as an array).
void write_string_list_attribute(const Handle& object, const char* name, std::span<const std::string> values);
// Throws H5Error unless it is such a list of at most max_items.
std::vector<std::string> read_string_list_attribute(const Handle& object, const char* name, std::size_t max_items);
std::string read_string_attribute(const Handle& object, const char* name);
template <typename T>
T read_scalar_attribute(const Handle& object, const char* name);

// netCDF-4's "dimension without a coordinate variable": an HDF5 dimension
// scale of `size` that holds no data (a reader sees a named dimension, not a
// variable); `id` is its netCDF dimension id.
Handle create_dimension(const Handle& location, const char* name, hsize_t size, int id);
// Names axis `axis` of `dataset` by `dimension` (H5DSattach_scale).
void attach_dimension(const Handle& dataset, const Handle& dimension, unsigned axis);

// A scalar UTF-8 string dataset.
Handle write_string_dataset(const Handle& location, const char* name, std::string_view value);
std::string read_string_dataset(const Handle& location, const char* name);

// How a dataset is stored: contiguous, or chunked with one chunk per leading
// index (one trial), shuffle + deflate and a Fletcher-32 checksum.
struct Layout {
  bool chunk_by_row = false;
  int deflate_level = 0;  // 0: no compression; else 1–9 with the shuffle filter
  bool checksum = false;  // Fletcher-32, the last filter: a damaged chunk fails to read
};

// A fixed-size dataset of `dims`, its unwritten elements reading `fill`.
template <typename T>
Handle create_dataset(const Handle& location, const char* name, std::span<const hsize_t> dims, const Layout& layout,
                      T fill);

std::vector<hsize_t> dataset_dims(const Handle& dataset);
// Refuses (H5Error) a dataset that is not contiguous (or compact) with
// exactly `bytes` stored: what a dataset written whole holds. Checked before
// reading, because a corrupt dataspace can claim any number of elements, and
// a reader would otherwise allocate for all of them.
void require_written_whole(const Handle& dataset, hsize_t bytes);

// The number of chunks a chunked dataset has written, found by walking its
// whole chunk index: fails where the index points outside the file.
hsize_t written_chunks(const Handle& dataset);

// Whole-dataset and leading-index-range (rows [first, first + count)) I/O;
// `data` holds exactly the selected elements in row-major order.
template <typename T>
void write_all(const Handle& dataset, std::span<const T> data);
template <typename T>
void read_all(const Handle& dataset, std::span<T> data);
template <typename T>
void write_rows(const Handle& dataset, hsize_t first, hsize_t count, std::span<const T> data);
template <typename T>
void read_rows(const Handle& dataset, hsize_t first, hsize_t count, std::span<T> data);

// Writes row `row` of a dataset chunked by row as an already filtered chunk
// (every filter of its pipeline applied), bypassing HDF5's own filtering.
void write_chunk(const Handle& dataset, hsize_t row, std::span<const std::byte> filtered);
// Row `row`'s chunk as stored (filtered), into `filtered`; false when the row
// has no chunk, or one stored with a filter skipped.
bool read_chunk(const Handle& dataset, hsize_t row, std::vector<std::byte>& filtered);

// Creates `name` of `dims` and writes `data` to it in one go.
template <typename T>
Handle write_dataset(const Handle& location, const char* name, std::span<const hsize_t> dims, std::span<const T> data,
                     const Layout& layout = {}) {
  Handle dataset = create_dataset<T>(location, name, dims, layout, T{});
  write_all<T>(dataset, data);
  return dataset;
}

// Reads a whole dataset whose rank and element type the caller knows.
template <typename T>
std::vector<T> read_dataset(const Handle& location, const char* name, std::vector<hsize_t>* dims_out = nullptr);

}  // namespace uavgeo::h5
