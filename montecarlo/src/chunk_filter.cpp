#include "chunk_filter.hpp"

#include <algorithm>
#include <stdexcept>

#include <libdeflate.h>

namespace uavgeo {

std::uint32_t fletcher32(std::span<const std::byte> data) {
  const auto byte = [&](std::size_t i) { return static_cast<std::uint32_t>(data[i]); };
  std::uint32_t sum1 = 0, sum2 = 0;
  const auto reduce = [](std::uint32_t& sum) { sum = (sum & 0xffff) + (sum >> 16); };
  // 360 words is the most that the 32-bit sums take without overflowing.
  constexpr std::size_t kBlockWords = 360;
  const std::size_t words = data.size() / 2;
  for (std::size_t first = 0; first < words; first += kBlockWords) {
    const std::size_t end = std::min(words, first + kBlockWords);
    for (std::size_t w = first; w < end; ++w) {
      sum1 += (byte(2 * w) << 8) | byte(2 * w + 1);
      sum2 += sum1;
    }
    reduce(sum1);
    reduce(sum2);
  }
  if (data.size() % 2 != 0) {
    sum1 += byte(data.size() - 1) << 8;
    sum2 += sum1;
    reduce(sum1);
    reduce(sum2);
  }
  reduce(sum1);
  reduce(sum2);
  return (sum2 << 16) | sum1;
}

TrialChunkFilter::TrialChunkFilter(int deflate_level) : compressor_(libdeflate_alloc_compressor(deflate_level)) {
  if (!compressor_) throw std::runtime_error("libdeflate: cannot allocate a compressor");
}

TrialChunkFilter::~TrialChunkFilter() { libdeflate_free_compressor(compressor_); }

void TrialChunkFilter::encode(std::span<const std::byte> raw, std::size_t element_size, std::vector<std::byte>& out) {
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
  const std::size_t bound = libdeflate_zlib_compress_bound(compressor_, input.size());
  out.resize(bound + sizeof(std::uint32_t));
  const std::size_t deflated = libdeflate_zlib_compress(compressor_, input.data(), input.size(), out.data(), bound);
  if (deflated == 0) throw std::runtime_error("libdeflate: deflate failed");
  // HDF5's Fletcher-32 filter, the last of the pipeline, appends the sum of
  // what the filters before it produced, least significant byte first.
  const std::uint32_t sum = fletcher32(std::span<const std::byte>(out.data(), deflated));
  for (std::size_t i = 0; i < sizeof sum; ++i) out[deflated + i] = static_cast<std::byte>((sum >> (8 * i)) & 0xff);
  out.resize(deflated + sizeof sum);
}

}  // namespace uavgeo
