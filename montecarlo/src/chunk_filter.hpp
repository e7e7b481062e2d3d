// The filter pipeline of the per-trial datasets (HDF5's shuffle, deflate,
// then Fletcher-32), applied by hand so that chunks can be encoded on any
// thread and written with H5Dwrite_chunk. HDF5 reverses it on read like any
// pipeline it applied itself, verifying the checksum: the stored bytes are
// what its own filters would have stored.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

struct libdeflate_compressor;

namespace uavgeo {

// HDF5's Fletcher-32 (H5_checksum_fletcher32, which the library does not
// export): 16-bit big-endian words, sums reduced modulo 65535 in blocks of
// 360 words, an odd last byte as the high byte of a word, both sums started
// at 0.
std::uint32_t fletcher32(std::span<const std::byte> data);

class TrialChunkFilter {
 public:
  explicit TrialChunkFilter(int deflate_level);
  ~TrialChunkFilter();
  TrialChunkFilter(const TrialChunkFilter&) = delete;
  TrialChunkFilter& operator=(const TrialChunkFilter&) = delete;

  // `out` = fletcher32(deflate(shuffle(raw))) for elements of `element_size`
  // bytes: the deflated bytes (a zlib stream, as HDF5's deflate filter
  // writes), then their checksum, little-endian.
  void encode(std::span<const std::byte> raw, std::size_t element_size, std::vector<std::byte>& out);

 private:
  // libdeflate, not zlib: at level 1 it deflates a campaign's chunks in well
  // under half of zlib's time (deflate was 15 % of a full-store campaign's
  // CPU), and smaller. Its state is allocated once, not per chunk.
  libdeflate_compressor* compressor_;
  std::vector<std::byte> shuffled_;
};

}  // namespace uavgeo
