#pragma once
// CRC-32C (Castagnoli) of a byte range: the checksum of each stored frame record, so that a
// record torn or garbled by a crash is recognised instead of being streamed.
#include <cstddef>
#include <cstdint>

namespace metachron::wire {

std::uint32_t crc32c(const void* data, std::size_t size);

}  // namespace metachron::wire
