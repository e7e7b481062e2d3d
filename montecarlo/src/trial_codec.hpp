// Flat byte encoding of encoded trials and of the campaign's MPI messages
// (both ends run the same build, so scalars travel as native bytes).
//
// A message type lists its fields once, in one function used by both ends:
//
//   struct Plan {
//     std::string error; std::vector<std::int64_t> missing;
//     template <typename Self> static auto fields(Self& m) { return std::tie(m.error, m.missing); }
//   };
//
// encode_message() and decode_message() walk that list, so the sender and the
// receiver cannot disagree on what is sent or in which order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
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
  template <typename T>
    requires std::is_trivially_copyable_v<T>
  void put(const std::vector<T>& values) {
    put<std::uint64_t>(values.size());
    put_raw(values.data(), values.size() * sizeof(T));
  }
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
  void get_into(std::string& text) { text = get_string(); }
  template <typename T>
  void get_into(T& value) {
    value = get<T>();
  }
  template <typename T>
    requires std::is_trivially_copyable_v<T>
  void get_into(std::vector<T>& values) {
    const auto count = get<std::uint64_t>();
    if (count > (in_.size() - offset_) / sizeof(T)) throw std::runtime_error("truncated message from an MPI rank");
    values.resize(count);
    get_raw(values.data(), values.size() * sizeof(T));
  }
  // The next trial into `encoded`, reusing its buffers.
  std::int64_t get(EncodedTrial& encoded);
  void get_raw(void* data, std::size_t size);
  bool done() const { return offset_ == in_.size(); }

 private:
  std::span<const std::byte> in_;
  std::size_t offset_ = 0;
};

// `Layout` names the fields when `Message` is a public type that should not
// carry them itself.
template <typename Message, typename Layout = Message>
std::vector<std::byte> encode_message(const Message& message) {
  std::vector<std::byte> bytes;
  ByteWriter writer(bytes);
  std::apply([&](const auto&... field) { (writer.put(field), ...); }, Layout::fields(message));
  return bytes;
}

template <typename Message, typename Layout = Message>
Message decode_message(std::span<const std::byte> bytes) {
  Message message;
  ByteReader reader(bytes);
  std::apply([&](auto&... field) { (reader.get_into(field), ...); }, Layout::fields(message));
  if (!reader.done()) throw std::runtime_error("malformed message from an MPI rank");
  return message;
}

}  // namespace uavgeo
