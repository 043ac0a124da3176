// The versioned schema of the bikestab database, as an ordered list of migrations. Each
// migration runs once, inside the transaction that records its version in `schema_version`.
#pragma once

#include <span>
#include <string_view>

namespace bikestab::store {

struct Migration {
  int version;           // 1, 2, 3, ...: consecutive
  std::string_view sql;  // statements that take version - 1 to version
};

std::span<const Migration> migrations();

}  // namespace bikestab::store
