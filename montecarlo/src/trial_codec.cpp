#include "trial_codec.hpp"

#include <cstring>
#include <stdexcept>

namespace uavgeo {

void ByteWriter::put_raw(const void* data, std::size_t size) {
  if (size == 0) return;  // data may be null then
  const auto* bytes = static_cast<const std::byte*>(data);
  out_.insert(out_.end(), bytes, bytes + size);
}

void ByteWriter::put(const std::string& text) {
  put<std::uint64_t>(text.size());
  put_raw(text.data(), text.size());
}

void ByteWriter::put(std::int64_t trial, const EncodedTrial& encoded) {
  put(trial);
  put<std::uint64_t>(encoded.chunks.size());
  for (const std::vector<std::byte>& chunk : encoded.chunks) {
    put<std::uint64_t>(chunk.size());
    put_raw(chunk.data(), chunk.size());
  }
}

void ByteReader::get_raw(void* data, std::size_t size) {
  if (size > in_.size() - offset_) throw std::runtime_error("truncated message from an MPI rank");
  if (size == 0) return;  // data may be null then
  std::memcpy(data, in_.data() + offset_, size);
  offset_ += size;
}

std::string ByteReader::get_string() {
  std::string text(get<std::uint64_t>(), '\0');
  get_raw(text.data(), text.size());
  return text;
}

std::int64_t ByteReader::get(EncodedTrial& encoded) {
  const auto trial = get<std::int64_t>();
  encoded.chunks.resize(get<std::uint64_t>());
  for (std::vector<std::byte>& chunk : encoded.chunks) {
    chunk.resize(get<std::uint64_t>());
    get_raw(chunk.data(), chunk.size());
  }
  return trial;
}

}  // namespace uavgeo
