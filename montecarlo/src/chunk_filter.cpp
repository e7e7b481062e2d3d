#include "chunk_filter.hpp"

#include <stdexcept>

namespace uavgeo {

ShuffleDeflate::ShuffleDeflate(int level) {
  if (deflateInit(&stream_, level) != Z_OK) throw std::runtime_error("zlib: cannot initialize deflate");
}

ShuffleDeflate::~ShuffleDeflate() { deflateEnd(&stream_); }

void ShuffleDeflate::encode(std::span<const std::byte> raw, std::size_t element_size, std::vector<std::byte>& out) {
  // HDF5's shuffle: byte j of element i goes to j·n + i, grouping bytes of
  // equal significance (an element size of 1 leaves the data as it is).
  std::span<const std::byte> input = raw;
  if (element_size > 1) {
    const std::size_t n = raw.size() / element_size;
    shuffled_.resize(raw.size());
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < element_size; ++j) shuffled_[j * n + i] = raw[i * element_size + j];
    }
    input = shuffled_;
  }
  if (deflateReset(&stream_) != Z_OK) throw std::runtime_error("zlib: cannot reset deflate");
  out.resize(deflateBound(&stream_, static_cast<uLong>(input.size())));
  stream_.next_in = reinterpret_cast<Bytef*>(const_cast<std::byte*>(input.data()));
  stream_.avail_in = static_cast<uInt>(input.size());
  stream_.next_out = reinterpret_cast<Bytef*>(out.data());
  stream_.avail_out = static_cast<uInt>(out.size());
  if (deflate(&stream_, Z_FINISH) != Z_STREAM_END) throw std::runtime_error("zlib: deflate failed");
  out.resize(stream_.total_out);
}

}  // namespace uavgeo
