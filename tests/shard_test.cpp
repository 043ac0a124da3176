// Sharded sweeps (studies/shard.h, docs/STUDIES.md "Sharding"): grids of any number of axes, the
// split into shards, and the real CLI run as N = 4 shard processes at once, merged, against one
// unsharded run of the same spec: the merged result is the single run's, byte for byte; a shard
// killed (kill -9) in mid-run and resumed from its file gives the same; missing, duplicated,
// foreign and incomplete shards are refused with the file's name; a real `bikestab serve` lists
// and serves the merged study.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/input.h"
#include "serve_process.h"
#include "store/database.h"
#include "store/shard_store.h"
#include "store/studies_store.h"
#include "studies/shard.h"
#include "temp_dir.h"
#include "test_support.h"

// After Eigen and core (resolv.h defines _res).
#include <gtest/gtest.h>
#include <httplib.h>

namespace bikestab {
namespace {

using nlohmann::json;
using test::TempDir;

json axis(const char* parameter, double from, double to, int steps) {
  return {{"parameter", parameter}, {"from", from}, {"to", to}, {"steps", steps}};
}

json sweep_doc(const json& axes, const char* model = "closed-form", const char* name = "sharded") {
  return {{"kind", "sweep"},
          {"name", name},
          {"base", {{"preset", "benchmark"}}},
          {"model", model},
          {"sweep", {{"axes", axes}}}};
}

// Three axes: trail, steer axis tilt (its last value beyond pi/2: unrealisable points), and the
// rear frame's mass centre; 1,600 points.
json three_axis_sweep() {
  return sweep_doc({axis("c", -0.05, 0.25, 20), axis("lam", 0.1, 1.6, 20), axis("xB", 0.2, 0.5, 4)});
}

std::string write(const TempDir& dir, const std::string& name, const json& doc) {
  const std::string path = dir.file(name);
  std::ofstream(path) << doc.dump(2);
  return path;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A child `bikestab` with `args`, stdout and stderr to `log`.
pid_t spawn(const std::vector<std::string>& args, const std::string& log) {
  std::vector<char*> argv;
  std::string binary = BIKESTAB_BINARY;
  argv.push_back(binary.data());
  std::vector<std::string> copy = args;
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0 || ::dup2(fd, 1) < 0 || ::dup2(fd, 2) < 0) _exit(127);
    ::execv(BIKESTAB_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

int exit_status(pid_t pid) {
  int st = 0;
  ::waitpid(pid, &st, 0);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// The result text of the only study in `db`.
std::string study_result(const std::string& db) {
  store::StudiesStore s(db);
  const auto rows = s.list(10);
  if (rows.size() != 1) return "expected one study, found " + std::to_string(rows.size());
  return s.result(rows[0].id).value_or("no result");
}

// The spec run once, unsharded, by the CLI; its result text.
std::string single_run(const TempDir& dir, const std::string& spec) {
  const std::string db = dir.file("single.db");
  const auto r = test::run_cli("study run " + spec + " --db " + db + " --json");
  EXPECT_EQ(r.status, 0) << r.out;
  return study_result(db);
}

// N shard processes at once; every one must succeed. Their files.
std::vector<std::string> run_shards(const TempDir& dir, const std::string& spec, int n, const std::string& prefix) {
  std::vector<pid_t> pids;
  std::vector<std::string> files;
  for (int k = 0; k < n; ++k) {
    files.push_back(dir.file(prefix + std::to_string(k) + ".db"));
    pids.push_back(
        spawn({"study", "run", spec, "--shard", std::to_string(k) + "/" + std::to_string(n), "--db", files.back()},
              dir.file(prefix + std::to_string(k) + ".log")));
  }
  for (int k = 0; k < n; ++k)
    EXPECT_EQ(exit_status(pids[static_cast<std::size_t>(k)]), 0)
        << read_text(dir.file(prefix + std::to_string(k) + ".log"));
  return files;
}

test::CliRun merge(const std::string& out, const std::vector<std::string>& shards) {
  std::string args = "study merge " + out;
  for (const auto& s : shards) args += " " + s;
  return test::run_cli(args, true);
}

// ---- Grids of any number of axes ----

TEST(ShardedSweep, GridPointsAreTheNestedLoopsInOrder) {
  const studies::StudySpec spec = studies::parse_study_spec(three_axis_sweep());
  const auto& ax = spec.sweep.axes;
  ASSERT_EQ(ax.size(), 3u);
  ASSERT_EQ(spec.sweep.points(), 1600u);
  // The reference: three nested loops, the first axis slowest.
  std::size_t item = 0;
  for (double a : ax[0].values)
    for (double b : ax[1].values)
      for (double c : ax[2].values) EXPECT_EQ(spec.sweep.point(item++), (std::vector<double>{a, b, c}));
  EXPECT_EQ(item, spec.sweep.points());
}

TEST(ShardedSweep, AxesAndLimits) {
  json doc = three_axis_sweep();
  doc["sweep"]["axes"][2]["parameter"] = "c";
  try {
    studies::parse_study_spec(doc);
    FAIL() << "a parameter on two axes was accepted";
  } catch (const ValidationError& e) {
    ASSERT_EQ(e.errors().size(), 1u);
    EXPECT_EQ(e.errors()[0].field, "sweep.axes[2].parameter");
    EXPECT_EQ(e.errors()[0].message, "must differ from sweep.axes[0].parameter");
  }
  // 50 x 50 x 20 = 50,000 points: over the limit of one process, inside that of a sharded sweep.
  doc = sweep_doc({axis("c", 0, 0.2, 50), axis("lam", 0.1, 0.5, 50), axis("xB", 0.2, 0.5, 20)});
  try {
    studies::parse_study_spec(doc);
    FAIL() << "50,000 grid points accepted for one process";
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.errors()[0].field, "sweep.axes");
    EXPECT_EQ(e.errors()[0].value, "50000 grid points");
    EXPECT_EQ(e.errors()[0].message, "at most 40000 grid points per sweep");
  }
  const studies::StudySpec big = studies::parse_study_spec(doc, studies::kMaxShardedGridPoints);
  EXPECT_EQ(big.sweep.points(), 50'000u);
  EXPECT_NO_THROW(studies::check_shardable(big, {0, 1}));
  // A shard's limit: 1,000,000 points in 5 shards are 200,000 a shard, over 100,000.
  doc = sweep_doc({axis("c", 0, 0.2, 1000), axis("lam", 0.1, 0.5, 1000)});
  const studies::StudySpec huge = studies::parse_study_spec(doc, studies::kMaxShardedGridPoints);
  try {
    studies::check_shardable(huge, {4, 5});
    FAIL() << "a shard of 200,000 points accepted";
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.errors()[0].field, "shards");
    EXPECT_EQ(e.errors()[0].message,
              "shard 4/5 would have 200000 grid points; at most 100000 per shard: use at least 10 shards");
  }
  EXPECT_NO_THROW(studies::check_shardable(huge, {9, 10}));
  // 1001 x 1000 is over the sharded limit.
  doc["sweep"]["axes"][0]["steps"] = 1001;
  try {
    studies::parse_study_spec(doc, studies::kMaxShardedGridPoints);
    FAIL() << "1,001,000 grid points accepted";
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.errors()[0].message, "at most 1000000 grid points per sharded sweep");
  }
}

// The block-cyclic split (studies/shard.h) against a second construction: the N R blocks
// taken round by round (round r: shard 0's block r, shard 1's, ...) tile [0, P) in order, with no
// gap and no overlap; shard K has R blocks, C_K = floor((K+1) P / N) - floor(K P / N) items in
// all (the contiguous split's counts), its block r floor((r+1) C_K / R) - floor(r C_K / R).
TEST(ShardedSweep, ShardsPartitionTheItemsBlockCyclically) {
  for (const std::int64_t items : {1, 7, 254, 1600, 10'000, 99'991, 200'000, 1'000'000})
    for (const std::int64_t n : {1, 2, 3, 4, 7, 64}) {
      if (n > items) continue;
      SCOPED_TRACE(std::to_string(items) + " items, " + std::to_string(n) + " shards");
      const std::int64_t rounds = studies::shard_rounds(items, n);
      EXPECT_EQ(rounds, std::max<std::int64_t>(1, items / (n * 127)));
      std::vector<std::vector<studies::ItemRange>> blocks;
      std::int64_t counted = 0;
      for (std::int64_t k = 0; k < n; ++k) {
        blocks.push_back(studies::shard_blocks(items, {k, n}));
        ASSERT_EQ(static_cast<std::int64_t>(blocks.back().size()), rounds);
        const std::int64_t c = k == n - 1 ? items - counted : (k + 1) * items / n - counted;
        counted += c;
        EXPECT_EQ(studies::shard_items(items, {k, n}), c);
        std::int64_t sum = 0;
        for (std::int64_t r = 0; r < rounds; ++r) {
          const auto& b = blocks.back()[static_cast<std::size_t>(r)];
          EXPECT_EQ(b.end - b.first, (r + 1) * c / rounds - r * c / rounds) << "block " << r;
          EXPECT_GT(b.end, b.first);
          sum += b.end - b.first;
        }
        EXPECT_EQ(sum, c);
        EXPECT_TRUE(c == items / n || c == items / n + 1) << c;
      }
      std::int64_t next = 0;
      for (std::int64_t r = 0; r < rounds; ++r)
        for (std::int64_t k = 0; k < n; ++k) {
          const auto& b = blocks[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)];
          ASSERT_EQ(b.first, next) << "shard " << k << ", block " << r;
          next = b.end;
        }
      EXPECT_EQ(next, items);
    }
  // R = 1 (fewer than 127 items a shard) is the contiguous split.
  const auto one = studies::shard_blocks(1600, {2, 16});
  ASSERT_EQ(one.size(), 1u);
  EXPECT_EQ(one[0].first, 200);
  EXPECT_EQ(one[0].end, 300);
}

// ---- The real CLI, four shard processes ----

TEST(ShardedSweep, FourShardProcessesMergeToTheSingleRun) {
  TempDir dir;
  for (const char* model : {"closed-form", "multibody"}) {
    SCOPED_TRACE(model);
    json doc = three_axis_sweep();
    doc["model"] = model;
    if (std::string(model) == "multibody")  // 8 x 8 x 2 = 128 points
      doc["sweep"]["axes"] = {axis("c", -0.05, 0.25, 8), axis("lam", 0.1, 1.6, 8), axis("xB", 0.2, 0.5, 2)};
    const std::string spec = write(dir, std::string(model) + ".json", doc);
    const std::string single = single_run(dir, spec);
    std::filesystem::remove(dir.file("single.db"));
    const auto shards = run_shards(dir, spec, 4, std::string(model) + "-");
    const std::string out = dir.file(std::string(model) + "-merged.db");
    const auto m = merge(out, shards);
    ASSERT_EQ(m.status, 0) << m.out;
    const std::string merged = study_result(out);
    EXPECT_EQ(merged.size(), single.size());
    EXPECT_TRUE(merged == single) << "the merged result differs from the single run's";
    const json r = json::parse(merged);
    EXPECT_EQ(r["points"].size(), doc["sweep"]["axes"][0]["steps"].get<std::size_t>() *
                                      doc["sweep"]["axes"][1]["steps"].get<std::size_t>() *
                                      doc["sweep"]["axes"][2]["steps"].get<std::size_t>());
    EXPECT_GT(r["statistics"]["not_computed"].get<int>(), 0);  // the tilts beyond pi/2
    // Progress over the files: each shard complete, and the whole.
    std::string files;
    for (const auto& s : shards) files += " " + s;
    const auto st = test::run_cli("study status --json" + files);
    ASSERT_EQ(st.status, 0) << st.out;
    const json status = json::parse(st.out);
    EXPECT_EQ(status["progress"]["done"], r["points"].size());
    EXPECT_EQ(status["progress"]["total"], r["points"].size());
    for (const auto& s : status["shards"]) EXPECT_TRUE(s["complete"].get<bool>()) << s.dump();
  }
}

// The number of items committed to a shard file (read while its process writes).
std::int64_t committed(const std::string& path) {
  if (!std::filesystem::exists(path)) return 0;
  store::ShardFile f(path);
  return f.header() ? f.stored() : 0;
}

TEST(ShardedSweep, KilledShardResumesToTheSameResult) {
  TempDir dir;
  // 10,000 multibody points in 2 shards: each (~1 s here) is long enough to be killed in mid-run,
  // right after its first commit (250 ms). (40,000 before: 18 s of CI for the same check.)
  const json doc = sweep_doc({axis("c", 0.0, 0.2, 100), axis("lam", 0.1, 0.5, 100)}, "multibody");
  const std::string spec = write(dir, "spec.json", doc);
  const std::string single = single_run(dir, spec);

  const std::string victim = dir.file("k1.db");
  const pid_t pid = spawn({"study", "run", spec, "--shard", "1/2", "--db", victim}, dir.file("k1.log"));
  const bool started = test::eventually([&] { return committed(victim) > 0; }, std::chrono::seconds(60));
  ::kill(pid, SIGKILL);
  int st = 0;
  ::waitpid(pid, &st, 0);
  ASSERT_TRUE(started) << read_text(dir.file("k1.log"));
  ASSERT_TRUE(WIFSIGNALED(st)) << "the shard ended before the kill: make it bigger";
  const std::int64_t at_kill = committed(victim);
  const std::int64_t items = studies::shard_items(10'000, {1, 2});  // 5,000
  ASSERT_EQ(studies::shard_blocks(10'000, {1, 2}).size(), 39u);      // its blocks, spread over the grid
  ASSERT_LT(at_kill, items);

  // Incomplete: refused by the merge, with its file and its progress.
  const pid_t other = spawn({"study", "run", spec, "--shard", "0/2", "--db", dir.file("k0.db")}, dir.file("k0.log"));
  ASSERT_EQ(exit_status(other), 0) << read_text(dir.file("k0.log"));
  auto m = merge(dir.file("early.db"), {dir.file("k0.db"), victim});
  EXPECT_EQ(m.status, 4) << m.out;
  EXPECT_NE(m.out.find(victim + ": shard 1/2 of spec "), std::string::npos) << m.out;
  EXPECT_NE(m.out.find(" is incomplete: " + std::to_string(at_kill) + " of 5000 grid points"), std::string::npos)
      << m.out;

  // Resumed from its own file, with the same command.
  const auto again = test::run_cli("study run " + spec + " --shard 1/2 --db " + victim + " --json");
  ASSERT_EQ(again.status, 0) << again.out;
  const json report = json::parse(again.out);
  EXPECT_EQ(report["resumed_at"], at_kill);
  EXPECT_EQ(report["progress"]["done"], 5'000);

  m = merge(dir.file("merged.db"), {dir.file("k0.db"), victim});
  ASSERT_EQ(m.status, 0) << m.out;
  json merged = json::parse(study_result(dir.file("merged.db")));
  json expected = json::parse(single);
  // Statistics aside (a multibody point computed before the kill but not yet committed is
  // computed again, its linearisation then a cache hit): every point and all else the same bits.
  const json stats = merged["statistics"];
  EXPECT_EQ(stats["cache_hits"].get<int>() + stats["cache_misses"].get<int>() + stats["not_computed"].get<int>(),
            10'000)
      << stats.dump();
  merged.erase("statistics");
  expected.erase("statistics");
  EXPECT_TRUE(merged.dump() == expected.dump()) << "the resumed shard changed the result";
}

// ---- Refusals, by name ----

TEST(ShardedSweep, RefusesMissingDuplicatedAndForeignShardsByName) {
  TempDir dir;
  const std::string spec = write(dir, "spec.json", three_axis_sweep());
  const auto s = run_shards(dir, spec, 4, "s");
  const std::string hash = json::parse(test::run_cli("study status --json " + s[0]).out)["shards"][0]["spec_hash"];

  // Missing: shard 3/4.
  auto m = merge(dir.file("out.db"), {s[0], s[1], s[2]});
  EXPECT_EQ(m.status, 4);
  EXPECT_NE(m.out.find("shard 3/4 of spec " + hash + " is missing: none of the files given holds it"),
            std::string::npos)
      << m.out;

  // Duplicated: a copy of shard 1/4 under another name.
  const std::string copy = dir.file("copy-of-s1.db");
  std::filesystem::copy_file(s[1], copy);
  m = merge(dir.file("out.db"), {s[0], s[1], copy, s[2], s[3]});
  EXPECT_EQ(m.status, 4);
  EXPECT_NE(m.out.find(copy + ": shard 1/4 of spec " + hash + " again (" + s[1] + " holds it too)"), std::string::npos)
      << m.out;

  // Foreign: shard 2/4 of another spec (another name: another study).
  json other = three_axis_sweep();
  other["name"] = "another study";
  const std::string other_spec = write(dir, "other.json", other);
  const auto f = run_shards(dir, other_spec, 4, "f");
  m = merge(dir.file("out.db"), {s[0], s[1], f[2], s[3]});
  EXPECT_EQ(m.status, 4);
  EXPECT_NE(m.out.find(f[2] + ": shard 2/4 of spec "), std::string::npos) << m.out;
  EXPECT_NE(m.out.find(" is a shard of another spec than " + s[0] + " (spec " + hash + ")"), std::string::npos)
      << m.out;
  EXPECT_NE(m.out.find("shard 2/4 of spec " + hash + " is missing"), std::string::npos) << m.out;

  // Not a shard file at all, and no such file.
  m = merge(dir.file("out.db"), {s[0], s[1], s[2], s[3], dir.file("nothing.db")});
  EXPECT_EQ(m.status, 4);
  EXPECT_NE(m.out.find(dir.file("nothing.db") + ": no such file"), std::string::npos) << m.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.db"))) << "a refused merge wrote its OUT.db";

  // A shard file reused for another shard or another spec: refused by `study run`, by name.
  auto r = test::run_cli("study run " + spec + " --shard 2/4 --db " + s[1], true);
  EXPECT_EQ(r.status, 4);
  EXPECT_NE(r.out.find(s[1] + ": holds shard 1/4 of spec " + hash + ", not shard 2/4 of spec " + hash),
            std::string::npos)
      << r.out;
  r = test::run_cli("study run " + other_spec + " --shard 1/4 --db " + s[1], true);
  EXPECT_EQ(r.status, 4);
  EXPECT_NE(r.out.find(s[1] + ": holds shard 1/4 of spec " + hash + ", not shard 1/4 of spec "), std::string::npos)
      << r.out;

  // All four, in any order: the merge.
  m = merge(dir.file("out.db"), {s[3], s[1], s[0], s[2]});
  EXPECT_EQ(m.status, 0) << m.out;
}

// A shard file of format 1 (contiguous ranges, the files before block-cyclic shards) means other
// items: refused by name by the merge and by `study run`, never merged or resumed.
TEST(ShardedSweep, RefusesAShardFileOfAnOlderFormatByName) {
  TempDir dir;
  const std::string spec = write(dir, "spec.json", three_axis_sweep());
  const auto s = run_shards(dir, spec, 2, "s");
  {
    store::Database db(s[1]);
    db.exec("UPDATE shard SET format = 1");
  }
  const std::string hash = json::parse(test::run_cli("study status --json " + s[0]).out)["shards"][0]["spec_hash"];
  const std::string why = ": shard 1/2 of spec " + hash +
                          " is in shard file format 1 (an older bikestab's: contiguous ranges); this bikestab reads "
                          "format 2 (block-cyclic): run the shard again into a new file";
  auto m = merge(dir.file("out.db"), s);
  EXPECT_EQ(m.status, 4);
  EXPECT_NE(m.out.find(s[1] + why), std::string::npos) << m.out;
  EXPECT_FALSE(std::filesystem::exists(dir.file("out.db"))) << "a refused merge wrote its OUT.db";
  const auto r = test::run_cli("study run " + spec + " --shard 1/2 --db " + s[1], true);
  EXPECT_EQ(r.status, 4);
  EXPECT_NE(r.out.find(s[1] + why + "; give this shard a new file"), std::string::npos) << r.out;
}

// ---- --shards N: K from the scheduler ----

TEST(ShardedSweep, ShardIndexFromTheSchedulersEnvironment) {
  TempDir dir;
  const std::string spec = write(dir, "spec.json", three_axis_sweep());
  const std::string a = dir.file("a.db"), b = dir.file("b.db");
  auto r = test::run_cli("study run " + spec + " --shard 2/3 --db " + a + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* var : {"SLURM_ARRAY_TASK_ID", "JOB_COMPLETION_INDEX"}) {
    std::filesystem::remove(b);
    const std::string cmd = std::string("env -u SLURM_ARRAY_TASK_ID -u JOB_COMPLETION_INDEX ") + var + "=2 " +
                            BIKESTAB_BINARY + " study run " + spec + " --shards 3 --db " + b + " --json";
    FILE* p = popen(cmd.c_str(), "r");
    ASSERT_NE(p, nullptr);
    char buf[4096];
    std::string out;
    while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
    ASSERT_EQ(pclose(p), 0) << out;
    EXPECT_EQ(json::parse(out)["shard"], 2) << var;
    EXPECT_EQ(json::parse(out)["items"], json::parse(r.out)["items"]);
  }
  const std::string none = "env -u SLURM_ARRAY_TASK_ID -u JOB_COMPLETION_INDEX " + std::string(BIKESTAB_BINARY) +
                           " study run " + spec + " --shards 3 --db " + b + " 2>&1";
  FILE* p = popen(none.c_str(), "r");
  char buf[4096];
  std::string out;
  while (std::size_t n = std::fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  EXPECT_EQ(WEXITSTATUS(pclose(p)), 2);
  EXPECT_NE(out.find("--shards N takes the shard's index K from SLURM_ARRAY_TASK_ID"), std::string::npos) << out;
}

// ---- The server opens a merged study like any other ----

TEST(ShardedSweep, ServerListsAndServesAMergedStudy) {
  TempDir dir;
  const std::string spec = write(dir, "spec.json", three_axis_sweep());
  const auto s = run_shards(dir, spec, 4, "s");
  const std::string db = dir.file("server.db");
  ASSERT_EQ(merge(db, s).status, 0);
  const std::string stored = study_result(db);
  {
    // A new OUT.db is built beside it and linked into place: a WAL database like any other,
    // sound, and nothing left beside it.
    store::Database d(db);
    EXPECT_EQ(d.journal_mode(), "wal");
    EXPECT_EQ(d.integrity_check(), "ok");
    for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(db).parent_path()))
      EXPECT_EQ(e.path().filename().string().find(".merging-"), std::string::npos) << e.path();
  }
  // Merged again into the existing database (its WAL, the server's way): a second study, the same result.
  const std::string again = dir.file("again.db");
  ASSERT_EQ(merge(again, s).status, 0);
  ASSERT_EQ(merge(again, s).status, 0);
  {
    store::StudiesStore twice(again);
    const auto rows = twice.list(10);
    ASSERT_EQ(rows.size(), 2u);
    for (const auto& row : rows) EXPECT_TRUE(twice.result(row.id).value_or("") == stored) << row.id;
  }
  test::ServeProcess srv(db, dir.file("serve.log"));
  ASSERT_GT(srv.port(), 0) << read_text(dir.file("serve.log"));
  httplib::Client client("127.0.0.1", srv.port());
  auto list = client.Get("/api/v1/studies");
  ASSERT_TRUE(list && list->status == 200);
  const json studies = json::parse(list->body);
  ASSERT_EQ(studies.size(), 1u);
  EXPECT_EQ(studies[0]["status"], "succeeded");
  EXPECT_EQ(studies[0]["kind"], "sweep");
  EXPECT_EQ(studies[0]["progress"]["done"], 1600);
  const std::string id = std::to_string(studies[0]["id"].get<int>());
  auto result = client.Get(("/api/v1/studies/" + id + "/result").c_str());
  ASSERT_TRUE(result && result->status == 200);
  EXPECT_TRUE(result->body == stored) << "the served result differs from the merged one";
  auto status = client.Get(("/api/v1/studies/" + id).c_str());
  ASSERT_TRUE(status && status->status == 200);
  EXPECT_EQ(json::parse(status->body)["links"]["result"], "/api/v1/studies/" + id + "/result");
}

}  // namespace
}  // namespace bikestab
