// The store: the SQLite adapter (WAL, migrations), the canonical cache keys of core
// (core/design_key.h) and their hash, and the result cache, which knows nothing of bicycles, on
// real database files in a temporary directory.
#include <gtest/gtest.h>

#include <atomic>
#include <bit>
#include <cmath>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/design_key.h"
#include "core/input.h"
#include "core/presets.h"
#include "store/database.h"
#include "store/result_cache.h"
#include "store/schema.h"
#include "tests/temp_dir.h"

namespace bikestab::store {
namespace {

using test::TempDir;

Bicycle benchmark() {
  return find_preset("benchmark")->bicycle;
}

// The benchmark numbers of `b`, to change some.
Params& params(Bicycle& b) {
  return std::get<Params>(b.params);
}

// The benchmark with trail `c`.
Bicycle benchmark_with_trail(double c) {
  Bicycle b = benchmark();
  params(b).c = c;
  return b;
}

// The key of a result of `kind` for `b` under `model`.
StoreKey key_of(std::string_view kind, const Bicycle& b, Model model = Model::closed_form,
                std::span<const double> extra = {}) {
  return design_key(kind, Design{b, model}, extra);
}

// A number as the key holds it (core/design_key.h): the mark, then its 8 bytes, little-endian.
std::string key_number(double x) {
  const auto bits = std::bit_cast<std::uint64_t>(x);
  std::string out(1, kNumberMark);
  for (int b = 0; b < 8; ++b) out += static_cast<char>(bits >> (8 * b) & 0xff);
  return out;
}

Bicycle read(const nlohmann::json& j) {
  FieldErrors errors;
  auto b = read_bicycle(j, "", errors);
  EXPECT_TRUE(errors.empty()) << j.dump();
  if (!b) throw std::logic_error("not a bicycle: " + j.dump());
  return *b;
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

// ---- Cache keys (core/design_key.h) ----

TEST(DesignKey, NamesEverythingTheResultDependsOn) {
  const Bicycle b = benchmark();
  const StoreKey k = key_of("band", b);
  EXPECT_EQ(k.hash, key_hash(k.bytes));
  const std::string text = key_text(k.bytes);
  EXPECT_NE(text.find("engine " + std::string(engine_version())), std::string::npos);
  EXPECT_NE(text.find("\nkind band\n"), std::string::npos);
  EXPECT_NE(text.find("\nmodel closed-form\n"), std::string::npos);
  EXPECT_NE(text.find("\nparametrisation benchmark\n"), std::string::npos);
  EXPECT_NE(text.find("\nlam 0.3141592653589793\n"), std::string::npos) << text;  // shortest exact digits
  EXPECT_EQ(key_of("band", b).bytes, k.bytes);                                    // deterministic
  // Every parameter, by name, with digits that read back to its exact bits; in the key, as its
  // 8 bytes behind the mark.
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    std::string label = "\n";  // appended piecewise: GCC 12 gives a false -Wrestrict on "\n" + string
    label.append(kParamNames[i]).append(" ");
    const std::size_t at = text.find(label);
    ASSERT_NE(at, std::string::npos) << kParamNames[i];
    const double x = std::strtod(text.c_str() + at + label.size(), nullptr);
    EXPECT_EQ(std::bit_cast<std::uint64_t>(x), std::bit_cast<std::uint64_t>((*b.benchmark())[i])) << kParamNames[i];
    EXPECT_NE(k.bytes.find(label + key_number((*b.benchmark())[i]) + "\n"), std::string::npos) << kParamNames[i];
  }
  // The name is not part of the key: the same numbers are the same result.
  Bicycle renamed = b;
  renamed.name = "my bicycle";
  EXPECT_EQ(key_of("band", renamed).bytes, k.bytes);

  EXPECT_NE(key_of("matrices", b).hash, k.hash);
  EXPECT_NE(key_of("band", b, Model::multibody).hash, k.hash);
  const std::vector<double> speeds = {0, 1, 2};
  EXPECT_NE(key_of("band", b, Model::closed_form, speeds).hash, k.hash);
  EXPECT_NE(key_of("band", b, Model::closed_form, std::vector<double>{0, 1, 2.0000000000000004}).hash,
            key_of("band", b, Model::closed_form, speeds).hash);
}

// The 64-bit hash finds rows and entries; a collision costs a miss, so it must be rare: 2^18
// keys one ulp apart in one parameter, or in the last byte of a key of any length up to 600,
// share no hash (two random 64-bit hashes among 2^18 collide with probability 2e-9).
TEST(KeyHash, NearbyKeysGetDistinctHashes) {
  std::set<std::uint64_t> seen;
  Bicycle b = benchmark();
  for (int i = 0; i < (1 << 17); ++i) {
    params(b).c = std::nextafter(params(b).c, 1.0);
    ASSERT_TRUE(seen.insert(key_of("band", b).hash).second) << i;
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

TEST(DesignKey, OneUlpInAnyParameterIsAnotherKey) {
  const Bicycle b = benchmark();
  const StoreKey base = key_of("band", b);
  for (std::size_t i = 0; i < Params::kCount; ++i) {
    Bicycle c = b;
    params(c)[i] = std::nextafter(params(c)[i], INFINITY);
    const StoreKey k = key_of("band", c);
    EXPECT_NE(k.hash, base.hash) << kParamNames[i];
    EXPECT_NE(k.bytes, base.bytes) << kParamNames[i];
  }
}

TEST(DesignKey, SameNumbersSameKeyWhateverTheForm) {
  const Bicycle from_preset = read({{"preset", "benchmark"}, {"overrides", {{"c", 0.1}}}});
  nlohmann::json numbers = params_to_json(*find_preset("benchmark")->bicycle.benchmark());
  numbers["c"] = 0.1;
  const Bicycle explicit_params = read({{"parameters", numbers}});
  const Bicycle flat = read(numbers);
  EXPECT_EQ(key_of("band", from_preset).bytes, key_of("band", explicit_params).bytes);
  EXPECT_EQ(key_of("band", from_preset).bytes, key_of("band", flat).bytes);
  EXPECT_EQ(key_of("band", from_preset).hash, key_of("band", flat).hash);
}

// A sevilla design's key: its parametrisation, then its 25 numbers under their own names, in
// their order, and nothing else; never the key of a benchmark design.
TEST(DesignKey, ASevillaDesignIsKeyedByItsOwnNumbers) {
  const Bicycle s = find_preset("sevilla-thesis")->bicycle;
  ASSERT_EQ(s.parametrisation(), Parametrisation::sevilla);
  const auto& sp = std::get<multibody::SevillaParams>(s.params);
  const StoreKey k = key_of("sweep", s, Model::multibody);
  const std::string text = key_text(k.bytes);
  const std::string header = "bikestab result v3\nengine " + std::string(engine_version()) +
                             "\nkind sweep\nmodel multibody\nparametrisation sevilla\n";
  ASSERT_EQ(text.substr(0, header.size()), header) << text;
  std::string bytes = k.bytes.substr(0, header.size());
  for (std::size_t i = 0; i < multibody::SevillaParams::kCount; ++i)
    bytes.append(multibody::kSevillaNames[i]).append(" ").append(key_number(sp[i])).append("\n");
  EXPECT_EQ(k.bytes, bytes) << text;  // exactly the header and the 25 numbers
  EXPECT_NE(key_of("sweep", s, Model::closed_form).bytes, k.bytes);
  EXPECT_NE(key_of("sweep", benchmark(), Model::multibody).hash, k.hash);
}

// ---- Result cache ----

// The store knows nothing of bicycles: any bytes under any hash, a value of any bytes; a key of
// another text under the same hash is a miss, in memory and in the file; the values survive
// reopening the file.
TEST(ResultCache, StoresArbitraryKeysAndValues) {
  TempDir dir;
  const std::vector<std::pair<StoreKey, std::string>> entries = {
      {{"alpha", 1}, "one"},
      {{"beta", 2}, std::string("two") + '\0' + "with a zero byte"},
      {{std::string(1, '\0') + "\xff\xfe not UTF-8 \x01", 0xffff'ffff'ffff'fffeULL}, "\xc3\xa9t\xc3\xa9"},
      {{"", 0}, ""},
      {{std::string(10000, 'k'), key_hash(std::string(10000, 'k'))}, std::string(100000, 'v')},
  };
  const StoreKey collides{"gamma", 1};  // another key with alpha's hash
  auto expect_all = [&](ResultCache& cache, const char* where) {
    for (const auto& [k, v] : entries) {
      const auto hit = cache.find(k);
      ASSERT_TRUE(hit) << where << ": " << k.hash;
      EXPECT_EQ(*hit, v) << where << ": " << k.hash;
    }
    EXPECT_FALSE(cache.find(collides)) << where;
    EXPECT_FALSE(cache.find(StoreKey{"alpha", 3})) << where;  // alpha's bytes, another hash
  };
  {
    ResultCache cache(dir.file("any.db"));
    for (const auto& [k, v] : entries) {
      EXPECT_FALSE(cache.find(k));
      cache.put(k, v);
    }
    expect_all(cache, "in memory");
    cache.flush();
    EXPECT_EQ(cache.committed_rows(), static_cast<std::int64_t>(entries.size()));
    EXPECT_EQ(cache.stats().write_errors, 0);
  }
  {
    ResultCache reopened(dir.file("any.db"));
    expect_all(reopened, "from the file");
    expect_all(reopened, "from the file, then memory");
    EXPECT_EQ(reopened.stats().read_errors, 0);

    // The colliding key stored too: whichever of the two the store keeps, a lookup of the other
    // never answers with its value.
    reopened.put(collides, "three");
    EXPECT_EQ(reopened.find(collides).value_or(""), "three");
    EXPECT_NE(reopened.find(entries[0].first).value_or(""), "three");
    reopened.flush();
  }
  ResultCache again(dir.file("any.db"));
  EXPECT_EQ(again.find(collides).value_or(""), "three");
  EXPECT_NE(again.find(entries[0].first).value_or(""), "three");
  for (std::size_t i = 1; i < entries.size(); ++i)
    EXPECT_EQ(again.find(entries[i].first).value_or("(missing)"), entries[i].second) << i;
}

TEST(ResultCache, StoresFindsAndPersists) {
  TempDir dir;
  const StoreKey k = key_of("band", benchmark());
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
void store_committed(const std::string& db, const StoreKey& k, const std::string& value) {
  ResultCache cache(db);
  cache.put(k, value);
  cache.flush();
}

// The database keeps the newest max_rows results: older ones are gone from the file (and so miss
// once they have left memory, in a cache opened afresh), newer ones stay, repeated puts keep one row.
TEST(ResultCache, KeepsTheNewestRowsUpToItsLimit) {
  TempDir dir;
  std::vector<StoreKey> keys;
  for (int i = 0; i < 50; ++i) keys.push_back(key_of("band", benchmark_with_trail(0.05 + 0.001 * i)));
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
  const StoreKey k = key_of("band", benchmark());
  store_committed(dir.file("c.db"), k, "{}");
  {
    // Another key stored under the same hash, as a collision would (the bytes are what is compared).
    Database db(dir.file("c.db"));
    db.prepare("UPDATE results SET bytes = ? WHERE key = ?")
        .bind_blob(1, k.bytes + "x")
        .bind(2, static_cast<std::int64_t>(k.hash))
        .step();
  }
  ResultCache cache(dir.file("c.db"));
  EXPECT_FALSE(cache.find(k));
}

TEST(ResultCache, DropsResultsOfOtherEngineVersionsOnOpen) {
  TempDir dir;
  store_committed(dir.file("c.db"), key_of("band", benchmark()), "{}");
  {
    Database db(dir.file("c.db"));
    db.exec("UPDATE results SET engine = 'an older engine'");
  }
  ResultCache cache(dir.file("c.db"));
  EXPECT_EQ(cache.committed_rows(), 0);
}

TEST(ResultCache, RecentResultsAreServedFromMemoryAndMemoryIsBounded) {
  TempDir dir;
  const StoreKey first = key_of("band", benchmark());
  store_committed(dir.file("c.db"), first, "first");
  ResultCache cache(dir.file("c.db"));
  EXPECT_EQ(cache.find(first).value_or(""), "first");  // from the database ...
  EXPECT_EQ(cache.find(first).value_or(""), "first");  // ... then from memory
  EXPECT_EQ(cache.stats().hits, 2);
  EXPECT_EQ(cache.stats().memory_hits, 1);

  // Push `first` out of memory with newer results: it is still found, in the database.
  const std::string big(1 << 20, 'x');
  const std::size_t n = ResultCache::kMemoryBytes / big.size() + 2;
  for (std::size_t i = 0; i < n; ++i)
    cache.put(key_of("band", benchmark_with_trail(0.1 + 1e-3 * static_cast<double>(i))), big);
  cache.flush();
  const auto before = cache.stats().memory_hits;
  EXPECT_EQ(cache.find(first).value_or(""), "first");
  EXPECT_EQ(cache.stats().memory_hits, before);
}

TEST(ResultCache, KeysNeverStoredMissWithoutReadingTheDatabase) {
  TempDir dir;
  const StoreKey stored = key_of("band", benchmark());
  store_committed(dir.file("c.db"), stored, "stored");
  ResultCache cache(dir.file("c.db"));
  EXPECT_FALSE(cache.find(key_of("band", benchmark_with_trail(0.5))));
  EXPECT_EQ(cache.stats().filtered, 1);                  // answered by the filter
  EXPECT_EQ(cache.find(stored).value_or(""), "stored");  // a row present on open passes it
  EXPECT_EQ(cache.stats().filtered, 1);
}

TEST(ResultCache, AnotherTextUnderTheSameHashIsAMissInMemoryToo) {
  TempDir dir;
  ResultCache cache(dir.file("c.db"));
  const StoreKey k = key_of("band", benchmark());
  cache.put(k, "{}");
  StoreKey forged = k;
  forged.bytes += "x";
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
        const StoreKey k = key_of("band", benchmark_with_trail(0.01 * t + 1e-5 * i));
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

// Big values (at least 8 MB: SQLite's blocks in huge-page maps, store/database.cpp) and a file
// filled in bulk-load mode: every byte read back as written, grown by SQLite's realloc (a
// concatenation), the file sound and, after enable_wal(), a WAL database another connection opens.
TEST(Database, BigValuesAndABulkLoadedFile) {
  TempDir dir;
  const std::string path = dir.file("bulk.db");
  std::string big(20u << 20, '\0');
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>('a' + (i * 7919 + i / 4096) % 26);
  {
    Database db(path, Database::Mode::bulk_load);
    EXPECT_EQ(db.journal_mode(), "delete");
    db.exec("CREATE TABLE t (x TEXT)");
    db.prepare("INSERT INTO t VALUES (?)").bind_unowned(1, big).step();
    {
      auto st = db.prepare("SELECT x, x || 'tail', length(x) FROM t");
      ASSERT_TRUE(st.step());
      EXPECT_TRUE(st.text_view(0) == big);
      EXPECT_TRUE(st.text(1) == big + "tail");
      EXPECT_EQ(st.integer(2), static_cast<std::int64_t>(big.size()));
    }
    db.enable_wal();
    EXPECT_EQ(db.journal_mode(), "wal");
  }
  Database again(path);
  EXPECT_EQ(again.journal_mode(), "wal");
  EXPECT_EQ(again.integrity_check(), "ok");
  auto st = again.prepare("SELECT x FROM t");
  ASSERT_TRUE(st.step());
  EXPECT_TRUE(st.text(0) == big);
}

}  // namespace
}  // namespace bikestab::store
