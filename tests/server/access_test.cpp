// Access control without sockets: the token file's parser, the constant-time compare, the decisions.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <string>

#include "roadmap/server/access.h"
#include "test_support.h"

namespace roadmap::server {
namespace {

const std::string kTokA = "tok-a-0123456789abcdef", kTokB = "tok-b-0123456789abcdef", kTokR = "tok-r-0123456789abcdef";

std::string parseError(const std::string& text) {
  return testing::errorOf([&] { parseTokenFile(text, "tokens.txt"); });
}

TEST(TokenFile, LinesCommentsAndScopes) {
  const TokenTable t = parseTokenFile("# fleet tokens\n\n" + kTokA + " arm-a read,write\r\n  " + kTokR +
                                          "\tarm-a read   # the dashboard\n" + kTokB + " arm-b write\n",
                                      "tokens.txt");
  ASSERT_EQ(t.entries.size(), 3u);
  EXPECT_EQ(t.entries[0].client, "arm-a");
  EXPECT_EQ(t.entries[0].scopes, unsigned(kRead | kWrite));
  EXPECT_EQ(t.entries[1].token, kTokR);
  EXPECT_EQ(t.entries[1].scopes, unsigned(kRead));
  EXPECT_EQ(t.entries[2].scopes, unsigned(kWrite));
  EXPECT_EQ(t.clients, (std::vector<std::string>{"arm-a", "arm-b"}));
  EXPECT_EQ(t.writers, (std::vector<std::string>{"arm-a", "arm-b"}));
  EXPECT_TRUE(parseTokenFile("# nothing yet\n", "t").entries.empty());
}

TEST(TokenFile, AMalformedLineIsNamedWithoutItsToken) {
  const std::string secret = "s3cret-" + std::string(20, 'x');
  const struct {
    std::string line, message;
  } cases[] = {
      {secret + " arm-a", "line 2: expected TOKEN CLIENT SCOPES, found 2 fields"},
      {secret + " arm-a read extra", "found 4 fields"},
      {secret + " Arm-A read", "line 2: the client name is not 1 to 64 of a-z"},
      {secret + " arm-a admin", "line 2: the scopes are not a comma-separated list of read and write"},
      {secret + " arm-a read,", "the scopes are not"},
      {secret + " arm-a read,,write", "the scopes are not"},
      {"short-token arm-a read", "line 2: the token has 11 characters, at least 16 are required"},
      {secret + "\"<> arm-a read", "the token holds a character other than"},
      {std::string(600, 'k') + " arm-a read", "the token has more than 512 characters"},
      {"arm-a " + secret + " read", "the token has 5 characters"},  // columns swapped: still never echoed
  };
  for (const auto& c : cases) {
    const std::string message = parseError("# header\n" + c.line + "\n");
    EXPECT_NE(message.find(c.message), std::string::npos) << c.line << " -> " << message;
    EXPECT_EQ(message.find("tokens.txt"), 0u) << message;
    EXPECT_EQ(message.find("s3cret"), std::string::npos) << message;
  }
  const std::string twice = parseError(kTokA + " arm-a read\n" + kTokA + " arm-b read\n");
  EXPECT_NE(twice.find("line 2: the same token as an earlier line"), std::string::npos) << twice;
  EXPECT_EQ(twice.find(kTokA), std::string::npos);
}

TEST(TokenFile, AnUnreadableFileIsNamed) {
  const std::string dir = testing::scratchDir("access"), missing = dir + "/none.txt";
  EXPECT_NE(testing::errorOf([&] { loadTokenFile(missing); }).find("cannot read the token file " + missing),
            std::string::npos);
  EXPECT_NE(testing::errorOf([&] { loadTokenFile(dir); }).find("is not a regular file"), std::string::npos);
}

TEST(ConstantTimeEqual, EqualOnlyForTheSameBytes) {
  EXPECT_TRUE(constantTimeEqual(kTokA, kTokA));
  EXPECT_FALSE(constantTimeEqual(kTokA, kTokB));
  EXPECT_FALSE(constantTimeEqual(kTokA, kTokA.substr(0, 10)));        // a prefix
  EXPECT_FALSE(constantTimeEqual(kTokA, kTokA + kTokA));              // the token repeated
  EXPECT_FALSE(constantTimeEqual(kTokA, kTokA.substr(0, 21) + "g"));  // the last byte
  EXPECT_FALSE(constantTimeEqual(kTokA, ""));
  EXPECT_FALSE(constantTimeEqual("", "a"));
  EXPECT_TRUE(constantTimeEqual("", ""));
}

// The fastest of many runs, so that the machine's other work does not decide the comparison.
double fastestSeconds(const std::string& expected, const std::string& presented) {
  double best = 1e9;
  for (int run = 0; run < 60; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    volatile bool eq = constantTimeEqual(expected, presented);
    (void)eq;
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return best;
}

TEST(ConstantTimeEqual, ADifferenceInTheFirstByteTakesAsLongAsOneInTheLast) {
  const std::string expected(1 << 20, 'k');
  std::string first = expected, last = expected;
  first.front() = 'x';
  last.back() = 'x';
  const double t_first = fastestSeconds(expected, first), t_last = fastestSeconds(expected, last);
  // An early exit answers the first in nanoseconds and the last after a megabyte: a ratio in the thousands.
  EXPECT_GT(t_first, t_last / 3) << t_first << " s vs " << t_last << " s";
  EXPECT_LT(t_first, t_last * 3) << t_first << " s vs " << t_last << " s";
}

class AccessControlTest : public ::testing::Test {
 protected:
  void write(const std::string& text) { std::ofstream(path_) << text; }
  std::string path_ = testing::scratchDir("access-control") + "/tokens.txt";
};

TEST_F(AccessControlTest, DecisionsByTokenAndScope) {
  write(kTokA + " arm-a read,write\n" + kTokR + " viewer read\n");
  AccessControl ac(path_, 10);
  EXPECT_TRUE(ac.enabled());
  EXPECT_EQ(ac.check({}, kRead).status, 401);
  EXPECT_EQ(ac.check({"Basic " + kTokA}, kRead).status, 401);
  EXPECT_EQ(ac.check({"Bearer"}, kRead).status, 401);
  EXPECT_EQ(ac.check({"Bearer "}, kRead).status, 401);
  EXPECT_EQ(ac.check({"Bearer " + kTokA + " x"}, kRead).status, 401);
  EXPECT_EQ(ac.check({"Bearer " + kTokA, "Bearer " + kTokA}, kRead).status, 401);
  const AccessDecision ok = ac.check({"Bearer " + kTokA}, kWrite);
  EXPECT_EQ(ok.status, 200);
  EXPECT_EQ(ok.client, "arm-a");
  EXPECT_EQ(ac.check({"bearer  " + kTokA}, kRead).client, "arm-a");  // the scheme is case-insensitive
  EXPECT_EQ(ac.check({"Bearer " + kTokR}, kRead).client, "viewer");
  const AccessDecision read_only = ac.check({"Bearer " + kTokR}, kWrite);
  EXPECT_EQ(read_only.status, 403);
  EXPECT_NE(read_only.message.find("lacks the write scope"), std::string::npos) << read_only.message;
  const AccessDecision unknown = ac.check({"Bearer " + kTokB}, kRead);
  EXPECT_EQ(unknown.status, 403);
  EXPECT_EQ(unknown.message.find(kTokB), std::string::npos);
  EXPECT_EQ(ac.check({"Bearer " + kTokA.substr(0, 21)}, kRead).status, 403);
  EXPECT_EQ(AccessControl().check({}, kWrite).status, 200);  // off: everyone, as client ""
  EXPECT_EQ(AccessControl().check({}, kWrite).client, "");
}

TEST_F(AccessControlTest, AReloadSwapsTheTokensAndABadFileKeepsThem) {
  write(kTokA + " arm-a read,write\n");
  AccessControl ac(path_, 10);
  write(kTokB + " arm-b read\n");
  EXPECT_NE(ac.reload().find("1 token of 1 client"), std::string::npos);
  EXPECT_EQ(ac.check({"Bearer " + kTokA}, kRead).status, 403);
  EXPECT_EQ(ac.check({"Bearer " + kTokB}, kRead).status, 200);
  write(kTokA + " arm-a read\n" + kTokA + " arm-a write\n");
  const std::string outcome = ac.reload();
  EXPECT_NE(outcome.find("not reloaded"), std::string::npos) << outcome;
  EXPECT_NE(outcome.find("line 2"), std::string::npos) << outcome;
  EXPECT_EQ(outcome.find(kTokA), std::string::npos) << outcome;
  EXPECT_EQ(ac.check({"Bearer " + kTokB}, kRead).status, 200);
}

TEST_F(AccessControlTest, MoreWritingClientsThanScenesAreRefused) {
  write(kTokA + " arm-a write\n" + kTokB + " arm-b write\n" + kTokR + " viewer read\n");
  EXPECT_NE(testing::errorOf([&] { AccessControl(path_, 1); }).find("2 clients may write, more than --max-scenes 1"),
            std::string::npos);
  EXPECT_EQ(AccessControl(path_, 2).table()->writers.size(), 2u);
}

}  // namespace
}  // namespace roadmap::server
