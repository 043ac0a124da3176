// The canonical key of a result: everything the result depends on, exactly. The engine version
// (the project version and a hash of the sources of core/, so a result never outlives the code
// that made it), the kind of result, the model, the parametrisation, every number of the
// bicycle (not its name) and the extra numbers of the request (the speeds of a sweep). Two
// designs get the same key exactly when the engine computes the same result for them.
//
// The key is text in which each number is kNumberMark and its 8 bytes, little-endian (nothing
// to format); key_text() renders it with decimal numbers for people and the database.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "core/design.h"
#include "core/result_store.h"

namespace bikestab {

// "0.1.0+<12 hex digits>".
std::string_view engine_version();

inline constexpr char kNumberMark = '\x01';

StoreKey design_key(std::string_view kind, const Design& d, std::span<const double> extra = {});

// The 64-bit hash that finds a key's row, its entry in memory and its bits in a filter. Not
// cryptographic: equal hashes are followed by a comparison of the keys, so a collision costs a
// miss, never a wrong answer.
std::uint64_t key_hash(std::string_view bytes);

// The key with every number written as its shortest round-trip decimal (0 and -0 differ), so
// the text and the key determine each other.
std::string key_text(std::string_view bytes);

}  // namespace bikestab
