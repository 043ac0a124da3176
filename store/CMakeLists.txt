# bikestab::store: the SQLite adapter (nothing else includes sqlite3.h), the versioned schema,
# the result cache (core's ResultStore) and the study jobs.
add_library(bikestab_store
  database.cpp
  schema.cpp
  memory_tier.cpp
  key_filter.cpp
  durable_writer.cpp
  result_cache.cpp
  studies_store.cpp
  shard_store.cpp
)
add_library(bikestab::store ALIAS bikestab_store)
target_link_libraries(bikestab_store PUBLIC bikestab::core PRIVATE SQLite::SQLite3 Threads::Threads)
bikestab_warnings(bikestab_store)
