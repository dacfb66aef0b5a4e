#include "db/codec.hpp"

#include <array>
#include <bit>
#include <cstring>
#include <string>

#include "db/error.hpp"

namespace pipeflow::db {
namespace {

constexpr std::array<std::uint32_t, 256> make_crc_table() {
  std::array<std::uint32_t, 256> table{};
  for (std::uint32_t n = 0; n < 256; ++n) {
    std::uint32_t c = n;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    table[n] = c;
  }
  return table;
}
constexpr auto kCrcTable = make_crc_table();

// Unsigned integer of the same size as the floating type, for the byte shuffling.
template <class F>
using Bits = std::conditional_t<sizeof(F) == 8, std::uint64_t, std::uint32_t>;

template <class F>
std::vector<std::uint8_t> encode(const std::vector<F>& values) {
  std::vector<std::uint8_t> out(values.size() * sizeof(F));
  if (values.empty()) return out;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(out.data(), values.data(), out.size());
  } else {
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto bits = std::bit_cast<Bits<F>>(values[i]);
      for (std::size_t b = 0; b < sizeof(F); ++b)
        out[i * sizeof(F) + b] = static_cast<std::uint8_t>(bits >> (8 * b));
    }
  }
  return out;
}

template <class F>
std::vector<F> decode(const std::vector<std::uint8_t>& blob, std::string_view what) {
  if (blob.size() % sizeof(F) != 0)
    throw StoreError(std::string(what) + ": blob of " + std::to_string(blob.size()) +
                     " bytes is not a whole number of " + std::to_string(sizeof(F)) + "-byte values");
  std::vector<F> values(blob.size() / sizeof(F));
  if (values.empty()) return values;
  if constexpr (std::endian::native == std::endian::little) {
    std::memcpy(values.data(), blob.data(), blob.size());
  } else {
    for (std::size_t i = 0; i < values.size(); ++i) {
      Bits<F> bits = 0;
      for (std::size_t b = 0; b < sizeof(F); ++b)
        bits |= static_cast<Bits<F>>(blob[i * sizeof(F) + b]) << (8 * b);
      values[i] = std::bit_cast<F>(bits);
    }
  }
  return values;
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t bytes) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < bytes; ++i) c = kCrcTable[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

std::vector<std::uint8_t> encode_f64le(const std::vector<double>& values) { return encode(values); }
std::vector<std::uint8_t> encode_f32le(const std::vector<float>& values) { return encode(values); }
std::vector<double> decode_f64le(const std::vector<std::uint8_t>& blob, std::string_view what) {
  return decode<double>(blob, what);
}
std::vector<float> decode_f32le(const std::vector<std::uint8_t>& blob, std::string_view what) {
  return decode<float>(blob, what);
}

}  // namespace pipeflow::db
