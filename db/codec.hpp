// Byte-level helpers of the results file: the CRC-32 of checkpoint blobs and the little-endian
// encoding of series (float64) and maps (float32). Independent of the machine's byte order.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace pipeflow::db {

/// CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor 0xFFFFFFFF): the same
/// number as Python's zlib.crc32 and binascii.crc32. crc32("123456789") == 0xCBF43926.
std::uint32_t crc32(const void* data, std::size_t bytes);

std::vector<std::uint8_t> encode_f64le(const std::vector<double>& values);
std::vector<std::uint8_t> encode_f32le(const std::vector<float>& values);
/// Throw StoreError (naming `what`) if the blob size is not a multiple of the element size.
std::vector<double> decode_f64le(const std::vector<std::uint8_t>& blob, std::string_view what);
std::vector<float> decode_f32le(const std::vector<std::uint8_t>& blob, std::string_view what);

}  // namespace pipeflow::db
