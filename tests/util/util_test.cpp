// The util layer and the store's hash: ThreadPool, CommandLine, and the hash of
// schema/roadmap_format.md against values computed independently from that text.
#include <gtest/gtest.h>

#include <atomic>
#include <set>
#include <thread>
#include <vector>

#include "arm_setup.h"
#include "hash.h"  // the store's private hash
#include "roadmap/store/fingerprint.h"
#include "roadmap/util/command_line.h"
#include "roadmap/util/thread_pool.h"

namespace roadmap {
namespace {

// Expected values from a 25-line Python transcription of the "Hash" section of
// schema/roadmap_format.md (lanes, 32-byte zero-padded blocks, murmur3 finalizer), not from this code.
TEST(Hash, KnownAnswersOfTheDocumentedAlgorithm) {
  EXPECT_EQ(fingerprintHex(hashBytes("", 0)), "2604a0d65b898c0d");
  EXPECT_EQ(fingerprintHex(hashBytes("abc", 3)), "111ed4f451088c8e");
  unsigned char block[32], hundred[100];
  for (int i = 0; i < 32; ++i) block[i] = static_cast<unsigned char>(i);
  for (int i = 0; i < 100; ++i) hundred[i] = static_cast<unsigned char>((i * 7 + 3) & 255);
  EXPECT_EQ(fingerprintHex(hashBytes(block, 32)), "d0236d34194e8c78");
  EXPECT_EQ(fingerprintHex(hashBytes(hundred, 100)), "e55ab5915ba846fc");
  // Fed in pieces that straddle blocks, the hash is the same.
  Hasher h;
  h.update(hundred, 5);
  h.update(hundred + 5, 40);
  h.update(hundred + 45, 55);
  EXPECT_EQ(fingerprintHex(h.finish()), "e55ab5915ba846fc");
}

// The documented fingerprint text of the default robot, hashed by the same Python: the
// fingerprint every default roadmap carries (and the README shows).
TEST(Hash, DefaultRobotFingerprint) {
  EXPECT_EQ(fingerprintHex(fingerprint(RobotDescription{}, Discretization{})), "301e1c4ea75836e8");
  Discretization other;
  setSamples(other, 31);
  EXPECT_NE(fingerprintHex(fingerprint(RobotDescription{}, other)), "301e1c4ea75836e8");
}

TEST(ThreadPool, RunsEveryTaskExactlyOnceOnSeveralThreads) {
  ThreadPool pool(4);
  EXPECT_EQ(pool.size(), 4);
  for (size_t tasks : {0, 1, 3, 1000}) {
    std::vector<std::atomic<int>> hits(tasks);
    std::mutex mu;
    std::set<std::thread::id> threads;
    pool.run(tasks, [&](size_t i) {
      ++hits[i];
      std::lock_guard<std::mutex> lock(mu);
      threads.insert(std::this_thread::get_id());
      if (tasks > 1) std::this_thread::sleep_for(std::chrono::microseconds(50));
    });
    for (size_t i = 0; i < tasks; ++i) EXPECT_EQ(hits[i].load(), 1) << i;
    if (tasks == 1000) {
      EXPECT_GT(threads.size(), 1u) << "the workers took part";
    }
  }
}

TEST(ThreadPool, ConcurrentCallersAndTheCallerOnly) {
  ThreadPool pool(3);
  std::atomic<long> sum{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 4; ++c)
    callers.emplace_back([&] { pool.run(500, [&](size_t i) { sum += static_cast<long>(i); }); });
  for (auto& t : callers) t.join();
  EXPECT_EQ(sum.load(), 4L * (499 * 500 / 2));
  ThreadPool single(1);  // no workers: everything on the caller
  std::set<std::thread::id> threads;
  single.run(50, [&](size_t) { threads.insert(std::this_thread::get_id()); });
  EXPECT_EQ(threads, std::set<std::thread::id>{std::this_thread::get_id()});
  std::vector<int> order;
  runTasks(nullptr, 5, [&](size_t i) { order.push_back(static_cast<int>(i)); });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(resolveThreads(3), 3);
  EXPECT_GE(resolveThreads(0), 1);
  EXPECT_EQ(resolveThreads(0), resolveThreads(-1));
}

// argv from strings, for CommandLine.
struct Args {
  std::vector<std::string> words;
  std::vector<char*> argv;
  explicit Args(std::vector<std::string> w) : words(std::move(w)) {
    for (std::string& s : words) argv.push_back(s.data());
  }
  int argc() const { return static_cast<int>(argv.size()); }
};

std::string usageErrorOf(std::vector<std::string> words) {
  Args a(std::move(words));
  try {
    CommandLine cl(a.argc(), a.argv.data(), {"data", "threads", "cube"}, {"json"});
    cl.integer("threads", 0, 0, 64);
    cl.number("cube", 0.01, 1e-4, 1.0);
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(CommandLine, ValuesBooleansAndDefaults) {
  Args a({"tool", "--data", "/tmp/x", "--threads=3", "--json"});
  CommandLine cl(a.argc(), a.argv.data(), {"data", "threads", "cube"}, {"json"});
  EXPECT_TRUE(cl.has("data"));
  EXPECT_EQ(cl.str("data", ""), "/tmp/x");
  EXPECT_EQ(cl.integer("threads", 0, 0, 64), 3);
  EXPECT_TRUE(cl.has("json"));
  EXPECT_FALSE(cl.has("cube"));
  EXPECT_EQ(cl.number("cube", 0.01, 1e-4, 1.0), 0.01);
  Args h({"tool", "--data", "x", "-h"});
  EXPECT_TRUE(CommandLine::wantsHelp(h.argc(), h.argv.data()));
  EXPECT_FALSE(CommandLine::wantsHelp(a.argc(), a.argv.data()));
}

TEST(CommandLine, BadFlagsAreUsageErrorsNamingTheFlag) {
  // The words are CLI11's; each names what is wrong.
  EXPECT_NE(usageErrorOf({"tool", "--frobnicate"}).find("not expected: --frobnicate"), std::string::npos);
  EXPECT_NE(usageErrorOf({"tool", "data"}).find("not expected: data"), std::string::npos);
  EXPECT_NE(usageErrorOf({"tool", "--data"}).find("--data"), std::string::npos);
  EXPECT_NE(usageErrorOf({"tool", "--threads", "1", "--threads", "2"}).find("--threads"), std::string::npos);
  EXPECT_EQ(usageErrorOf({"tool", "--threads", "x"}), "--threads must be an integer in [0, 64], got 'x'");
  EXPECT_EQ(usageErrorOf({"tool", "--threads", "65"}), "--threads must be an integer in [0, 64], got '65'");
  EXPECT_EQ(usageErrorOf({"tool", "--threads", "3x"}), "--threads must be an integer in [0, 64], got '3x'");
  EXPECT_NE(usageErrorOf({"tool", "--cube", "nan"}).find("--cube must be a number"), std::string::npos);
  EXPECT_NE(usageErrorOf({"tool", "--cube", "2"}).find("--cube must be a number"), std::string::npos);
  EXPECT_EQ(usageErrorOf({"tool", "--data", "x", "--threads", "64", "--cube", "1e-4"}), "");
}

TEST(CommandLine, RunToolMapsUsageErrorsToTwoAndOthersToOne) {
  EXPECT_EQ(runTool("t", "usage", [] { return 0; }), 0);
  EXPECT_EQ(runTool("t", "usage", [] { return 1; }), 1);
  EXPECT_EQ(runTool("t", "usage", []() -> int { throw UsageError("bad flag"); }), 2);
  EXPECT_EQ(runTool("t", "usage", []() -> int { throw std::runtime_error("disk on fire"); }), 1);
  // std::invalid_argument is not a usage error (a damaged catalog row once printed the usage).
  EXPECT_EQ(runTool("t", "usage", []() -> int { throw std::invalid_argument("bad row"); }), 1);
}

TEST(CommandLine, RunToolWithHelpPrintsTheUsageAndRunsNothing) {
  Args h({"tool", "--data", "x", "--help"}), a({"tool", "--data", "x"});
  int ran = 0;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(runTool("t", "usage: t --data DIR\n", h.argc(), h.argv.data(), [&] { return ++ran, 3; }), 0);
  EXPECT_EQ(::testing::internal::GetCapturedStdout(), "usage: t --data DIR\n");
  EXPECT_EQ(ran, 0);
  EXPECT_EQ(runTool("t", "usage", a.argc(), a.argv.data(), [&] { return ++ran, 3; }), 3);
  EXPECT_EQ(ran, 1);
}

}  // namespace
}  // namespace roadmap
