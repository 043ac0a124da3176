// The store: the SQLite adapter (WAL, migrations), the canonical cache keys and their hash, and
// the result cache, on real database files in a temporary directory.
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <set>
#include <thread>

#include "core/presets.h"
#include "store/database.h"
#include "store/result_cache.h"
#include "store/schema.h"
#include "tests/temp_dir.h"

namespace bikestab::store {
namespace {

using test::TempDir;

Bike benchmark() {
  const Preset* p = find_preset("benchmark");
  Bike b;
  b.name = p->name;
  b.params = p->params;
  return b;
}

std::int64_t count_rows(Database& db, const std::string& table) {
  auto st = db.prepare("SELECT count(*) FROM " + table);
  EXPECT_TRUE(st.step());
  return st.integer(0);
}

// ---- Database ----

TEST(Database, OpensInWalModeAtTheLatestSchema) {
  TempDir dir;
  Database db(dir.file("a.db"));
  EXPECT_EQ(db.journal_mode(), "wal");
  EXPECT_EQ(db.schema_version(), latest_schema_version());
  EXPECT_EQ(latest_schema_version(), static_cast<int>(migrations().size()));
  EXPECT_EQ(db.integrity_check(), "ok");
  EXPECT_EQ(count_rows(db, "results"), 0);
}

TEST(Database, MigrationsAreConsecutiveAndRunOnce) {
  int expected = 1;
  for (const Migration& m : migrations()) EXPECT_EQ(m.version, expected++);
  TempDir dir;
  { Database db(dir.file("a.db")); }
  Database again(dir.file("a.db"));  // reopening applies nothing twice
  EXPECT_EQ(count_rows(again, "schema_version"), latest_schema_version());
  EXPECT_EQ(again.schema_version(), latest_schema_version());
}

TEST(Database, MigratesAnOlderFileOnOpen) {
  TempDir dir;
  {
    // A file at version 0: only the version table exists, empty.
    Database db(dir.file("a.db"));
    std::vector<std::string> tables;
    auto st = db.prepare("SELECT name FROM sqlite_master WHERE type = 'table' AND name <> 'schema_version'");
    while (st.step()) tables.push_back(st.text(0));
    db.exec("PRAGMA foreign_keys = OFF");
    for (const auto& t : tables) db.exec("DROP TABLE " + t);
    db.exec("DELETE FROM schema_version");
  }
  Database db(dir.file("a.db"));
  EXPECT_EQ(db.schema_version(), latest_schema_version());
  EXPECT_EQ(count_rows(db, "results"), 0);
}

TEST(Database, RefusesASchemaNewerThanThisBuild) {
  TempDir dir;
  {
    Database db(dir.file("a.db"));
    db.prepare("INSERT INTO schema_version(version) VALUES (?)")
        .bind(1, std::int64_t{latest_schema_version() + 1})
        .step();
  }
  try {
    Database db(dir.file("a.db"));
    FAIL() << "opened a database of a newer schema";
  } catch (const StoreError& e) {
    EXPECT_NE(std::string(e.what()).find("newer than this build"), std::string::npos) << e.what();
  }
}

TEST(Database, RefusesAFileThatIsNotADatabase) {
  TempDir dir;
  {
    std::FILE* f = std::fopen(dir.file("junk.db").c_str(), "wb");
    const std::string junk(4096, 'x');
    std::fwrite(junk.data(), 1, junk.size(), f);
    std::fclose(f);
  }
  EXPECT_THROW(Database(dir.file("junk.db")), StoreError);
}

TEST(Database, ReportsAnUnopenablePath) {
  TempDir dir;
  EXPECT_THROW(Database(dir.file("no-such-dir/a.db")), StoreError);
}

// ---- Cache keys ----

TEST(ResultKey, NamesEverythingTheResultDependsOn) {
  const Bike b = benchmark();
  const CacheKey k = result_key("band", b, Model::closed_form);
  EXPECT_EQ(k.hash, key_hash(k.canonical));
  const std::string text = canonical_text(k.canonical);
  EXPECT_NE(text.find("engine " + std::string(engine_version())), std::string::npos);
  EXPECT_NE(text.find("\nkind band\n"), std::string::npos);
  EXPECT_NE(text.find("\nmodel closed-form\n"), std::string::npos);
  EXPECT_NE(text.find("\nlam 0.3141592653589793\n"), std::string::npos) << text;  // shortest exact digits
  EXPECT_EQ(result_key("band", b, Model::closed_form).canonical, k.canonical);    // deterministic
  // Every parameter, by name, with digits that read back to its exact bits; in the key, as its
  // 8 bytes behind the mark.
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    std::string label = "\n";  // appended piecewise: GCC 12 gives a false -Wrestrict on "\n" + string
    label.append(kParamNames[i]).append(" ");
    const std::size_t at = text.find(label);
    ASSERT_NE(at, std::string::npos) << kParamNames[i];
    const double x = std::strtod(text.c_str() + at + label.size(), nullptr);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(x), std::bit_cast<std::uint64_t>(b.params[i])) << kParamNames[i];
    std::string number;
    append_key_number(number, b.params[i]);
    EXPECT_NE(k.canonical.find(label + number + "\n"), std::string::npos) << kParamNames[i];
  }

  EXPECT_NE(result_key("matrices", b, Model::closed_form).hash, k.hash);
  EXPECT_NE(result_key("band", b, Model::multibody).hash, k.hash);
  const std::vector<double> speeds = {0, 1, 2};
  EXPECT_NE(result_key("band", b, Model::closed_form, speeds).hash, k.hash);
  EXPECT_NE(result_key("band", b, Model::closed_form, std::vector<double>{0, 1, 2.0000000000000004}).hash,
            result_key("band", b, Model::closed_form, speeds).hash);
}

// The 64-bit hash finds rows and entries; a collision costs a miss, so it must be rare: 2^18
// keys one ulp apart in one parameter, or in the last byte of a key of any length up to 600,
// share no hash (two random 64-bit hashes among 2^18 collide with probability 2e-9).
TEST(KeyHash, NearbyKeysGetDistinctHashes) {
  std::set<std::uint64_t> seen;
  Bike b = benchmark();
  for (int i = 0; i < (1 << 17); ++i) {
    b.params.c = std::nextafter(b.params.c, 1.0);
    ASSERT_TRUE(seen.insert(result_key("band", b, Model::closed_form).hash).second) << i;
  }
  std::string key;
  for (int n = 0; n < 600; ++n) {
    key += 'a';
    for (int last = 0; last < 256 && seen.size() < (1u << 18); ++last) {
      key.back() = static_cast<char>(last);
      ASSERT_TRUE(seen.insert(key_hash(key)).second) << n << " " << last;
    }
  }
}

TEST(ResultKey, OneUlpInAnyParameterIsAnotherKey) {
  const Bike b = benchmark();
  const std::uint64_t base = result_key("band", b, Model::closed_form).hash;
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    Bike c = b;
    c.params[i] = std::nextafter(c.params[i], INFINITY);
    EXPECT_NE(result_key("band", c, Model::closed_form).hash, base) << kParamNames[i];
  }
}

TEST(ResultKey, SameNumbersSameKeyWhateverTheForm) {
  const Bike from_preset = bike_from_json({{"preset", "benchmark"}, {"overrides", {{"c", 0.1}}}});
  nlohmann::json params = params_to_json(find_preset("benchmark")->params);
  params["c"] = 0.1;
  const Bike explicit_params = bike_from_json({{"parameters", params}});
  EXPECT_EQ(result_key("band", from_preset, Model::closed_form).canonical,
            result_key("band", explicit_params, Model::closed_form).canonical);
}

TEST(ResultKey, NamesOfOtherParametrisationsCannotForgeLines) {
  Bike s;
  s.parametrisation = "sevilla";
  s.values = {{"a\nkind band", 1.0}};
  const CacheKey k = result_key("sweep", s, Model::multibody);
  const std::string text = canonical_text(k.canonical);
  EXPECT_EQ(text.find("\nkind band\n1"), std::string::npos);
  EXPECT_NE(text.find("a%0Akind%20band 1\n"), std::string::npos) << text;
}

// ---- Result cache ----

TEST(ResultCache, StoresFindsAndPersists) {
  TempDir dir;
  const CacheKey k = result_key("band", benchmark(), Model::closed_form);
  {
    ResultCache cache(dir.file("c.db"));
    EXPECT_FALSE(cache.find(k));
    cache.put(k, R"({"x":1})");
    EXPECT_EQ(cache.find(k).value_or(""), R"({"x":1})");  // visible before it is committed
    cache.flush();
    EXPECT_EQ(cache.committed_rows(), 1);
    EXPECT_EQ(cache.find(k).value_or(""), R"({"x":1})");
    const auto s = cache.stats();
    EXPECT_EQ(s.hits, 2);
    EXPECT_EQ(s.misses, 1);
    EXPECT_EQ(s.committed, 1);
    EXPECT_EQ(s.write_errors, 0);
  }
  ResultCache reopened(dir.file("c.db"));
  EXPECT_EQ(reopened.find(k).value_or(""), R"({"x":1})");
}

// `value` stored under `k` and committed, by a cache that is closed again.
void store_committed(const std::string& db, const CacheKey& k, const std::string& value) {
  ResultCache cache(db);
  cache.put(k, value);
  cache.flush();
}

// The database keeps the newest max_rows results: older ones are gone from the file (and so miss
// once they have left memory, in a cache opened afresh), newer ones stay, repeated puts keep one row.
TEST(ResultCache, KeepsTheNewestRowsUpToItsLimit) {
  TempDir dir;
  std::vector<CacheKey> keys;
  for (int i = 0; i < 50; ++i) {
    Bike b = benchmark();
    b.params.c = 0.05 + 0.001 * i;
    keys.push_back(result_key("band", b, Model::closed_form));
  }
  {
    ResultCache cache(dir.file("t.db"), 20);
    for (int i = 0; i < 50; ++i) {
      cache.put(keys[static_cast<std::size_t>(i)], "{\"i\":" + std::to_string(i) + "}");
      if (i % 7 == 0) cache.flush();  // several batches
    }
    cache.put(keys[49], R"({"i":49})");  // again: an update, not a new row
    cache.flush();
    EXPECT_EQ(cache.committed_rows(), 20);
  }
  ResultCache reopened(dir.file("t.db"), 20);
  for (int i = 0; i < 50; ++i) {
    const auto hit = reopened.find(keys[static_cast<std::size_t>(i)]);
    if (i < 30) {
      EXPECT_FALSE(hit) << i;
    } else {
      ASSERT_TRUE(hit) << i;
      EXPECT_EQ(*hit, "{\"i\":" + std::to_string(i) + "}");
    }
  }
  EXPECT_THROW(ResultCache(dir.file("u.db"), 0), StoreError);
}

TEST(ResultCache, AHashCollisionIsAMissNotAWrongAnswer) {
  TempDir dir;
  const CacheKey k = result_key("band", benchmark(), Model::closed_form);
  store_committed(dir.file("c.db"), k, "{}");
  {
    // Another text stored under the same hash, as a collision would.
    Database db(dir.file("c.db"));
    db.prepare("UPDATE results SET canonical = ? WHERE key = ?")
        .bind(1, canonical_text(k.canonical) + "x")
        .bind(2, static_cast<std::int64_t>(k.hash))
        .step();
  }
  ResultCache cache(dir.file("c.db"));
  EXPECT_FALSE(cache.find(k));
}

TEST(ResultCache, DropsResultsOfOtherEngineVersionsOnOpen) {
  TempDir dir;
  store_committed(dir.file("c.db"), result_key("band", benchmark(), Model::closed_form), "{}");
  {
    Database db(dir.file("c.db"));
    db.exec("UPDATE results SET engine = 'an older engine'");
  }
  ResultCache cache(dir.file("c.db"));
  EXPECT_EQ(cache.committed_rows(), 0);
}

TEST(ResultCache, RecentResultsAreServedFromMemoryAndMemoryIsBounded) {
  TempDir dir;
  const CacheKey first = result_key("band", benchmark(), Model::closed_form);
  store_committed(dir.file("c.db"), first, "first");
  ResultCache cache(dir.file("c.db"));
  EXPECT_EQ(cache.find(first).value_or(""), "first");  // from the database ...
  EXPECT_EQ(cache.find(first).value_or(""), "first");  // ... then from memory
  EXPECT_EQ(cache.stats().hits, 2);
  EXPECT_EQ(cache.stats().memory_hits, 1);

  // Push `first` out of memory with newer results: it is still found, in the database.
  const std::string big(1 << 20, 'x');
  const std::size_t n = ResultCache::kMemoryBytes / big.size() + 2;
  for (std::size_t i = 0; i < n; ++i) {
    Bike b = benchmark();
    b.params.c = 0.1 + 1e-3 * static_cast<double>(i);
    cache.put(result_key("band", b, Model::closed_form), big);
  }
  cache.flush();
  const auto before = cache.stats().memory_hits;
  EXPECT_EQ(cache.find(first).value_or(""), "first");
  EXPECT_EQ(cache.stats().memory_hits, before);
}

TEST(ResultCache, KeysNeverStoredMissWithoutReadingTheDatabase) {
  TempDir dir;
  const CacheKey stored = result_key("band", benchmark(), Model::closed_form);
  store_committed(dir.file("c.db"), stored, "stored");
  ResultCache cache(dir.file("c.db"));
  Bike other = benchmark();
  other.params.c = 0.5;
  EXPECT_FALSE(cache.find(result_key("band", other, Model::closed_form)));
  EXPECT_EQ(cache.stats().filtered, 1);                  // answered by the filter
  EXPECT_EQ(cache.find(stored).value_or(""), "stored");  // a row present on open passes it
  EXPECT_EQ(cache.stats().filtered, 1);
}

TEST(ResultCache, AnotherTextUnderTheSameHashIsAMissInMemoryToo) {
  TempDir dir;
  ResultCache cache(dir.file("c.db"));
  const CacheKey k = result_key("band", benchmark(), Model::closed_form);
  cache.put(k, "{}");
  CacheKey forged = k;
  forged.canonical += "x";
  EXPECT_FALSE(cache.find(forged));
  cache.flush();
  EXPECT_FALSE(cache.find(forged));
  EXPECT_EQ(cache.find(k).value_or(""), "{}");
}

TEST(ResultCache, ManyThreadsWriteAndReadConsistently) {
  TempDir dir;
  ResultCache cache(dir.file("c.db"));
  constexpr int kThreads = 4, kEach = 200;
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < kEach; ++i) {
        Bike b = benchmark();
        b.params.c = 0.01 * t + 1e-5 * i;
        const CacheKey k = result_key("band", b, Model::closed_form);
        const std::string value = std::to_string(t) + ":" + std::to_string(i);
        cache.put(k, value);
        if (cache.find(k).value_or("") != value) ++wrong;
      }
    });
  for (auto& th : threads) th.join();
  cache.flush();
  EXPECT_EQ(wrong, 0);
  EXPECT_EQ(cache.committed_rows(), kThreads * kEach);
  EXPECT_EQ(cache.stats().write_errors, 0);
  Database db(dir.file("c.db"));
  EXPECT_EQ(db.integrity_check(), "ok");
}

}  // namespace
}  // namespace bikestab::store
