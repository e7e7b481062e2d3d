// Flat byte encoding of encoded trials and small values, for sending a batch
// of trials from an MPI rank to the writer on rank 0 (both ends run the same
// build, so scalars travel as native bytes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "uavgeo/montecarlo/campaign_file.hpp"

namespace uavgeo {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::byte>& out) : out_(out) {}
  template <typename T>
  void put(const T& value) {
    put_raw(&value, sizeof(T));
  }
  void put(const std::string& text);
  void put(std::int64_t trial, const EncodedTrial& encoded);
  void put_raw(const void* data, std::size_t size);

 private:
  std::vector<std::byte>& out_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::byte> in) : in_(in) {}
  template <typename T>
  T get() {
    T value;
    get_raw(&value, sizeof(T));
    return value;
  }
  std::string get_string();
  // The next trial into `encoded`, reusing its buffers.
  std::int64_t get(EncodedTrial& encoded);
  void get_raw(void* data, std::size_t size);
  bool done() const { return offset_ == in_.size(); }

 private:
  std::span<const std::byte> in_;
  std::size_t offset_ = 0;
};

}  // namespace uavgeo
