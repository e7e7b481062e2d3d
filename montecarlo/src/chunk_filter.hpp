// The filter pipeline of the per-trial datasets (HDF5's shuffle, then
// deflate), applied by hand so that chunks can be encoded on any thread and
// written with H5Dwrite_chunk. HDF5 reverses it on read like any pipeline it
// applied itself: the stored bytes are the same kind of zlib stream.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include <zlib.h>

namespace uavgeo {

class ShuffleDeflate {
 public:
  explicit ShuffleDeflate(int level);
  ~ShuffleDeflate();
  ShuffleDeflate(const ShuffleDeflate&) = delete;
  ShuffleDeflate& operator=(const ShuffleDeflate&) = delete;

  // `out` = deflate(shuffle(raw)) for elements of `element_size` bytes.
  void encode(std::span<const std::byte> raw, std::size_t element_size, std::vector<std::byte>& out);

 private:
  // One stream reset per chunk: zlib's ~300 kB of state is allocated once,
  // not per chunk (glibc would hand it back to the OS each time).
  z_stream stream_{};
  std::vector<std::byte> shuffled_;
};

}  // namespace uavgeo
