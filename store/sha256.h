// SHA-256 (FIPS 180-4), for the canonical keys of the result cache. Small and dependency-free;
// not constant-time (the input is public: bicycle parameters, never secrets).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace bikestab::store {

using Digest = std::array<std::uint8_t, 32>;

// With the x86 SHA extensions where the CPU has them, unless `allow_cpu_extensions` is false
// (the portable code, for tests that compare the two).
Digest sha256(std::string_view data, bool allow_cpu_extensions = true);

// 64 lowercase hexadecimal digits.
std::string sha256_hex(std::string_view data, bool allow_cpu_extensions = true);

}  // namespace bikestab::store
