// Strict command-line parsing (param_loader/strict_cli.h): whole values only, finite, in range;
// outputs checked writable without leaving files behind.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "param_loader/strict_cli.h"

namespace cli = param_loader::cli;
using param_loader::Range;

TEST(StrictCli, ParseDoubleWholeAndFinite) {
  double v = 0;
  for (const char* ok : {"5", "-2.5", "1e3", ".5", "5.", "+7", "0"}) {
    EXPECT_TRUE(cli::parseDouble(ok, &v)) << ok;
  }
  EXPECT_TRUE(cli::parseDouble("1e3", &v));
  EXPECT_EQ(v, 1000.0);
  for (const char* bad :
       {"", "5x", "2abc", " 5", "5 ", "nan", "NaN", "inf", "-inf", "1e999", "x", "0x", "--1"}) {
    EXPECT_FALSE(cli::parseDouble(bad, &v)) << "'" << bad << "'";
  }
}

TEST(StrictCli, ParseIntWhole) {
  long long v = 0;
  EXPECT_TRUE(cli::parseInt("42", &v));
  EXPECT_EQ(v, 42);
  EXPECT_TRUE(cli::parseInt("-3", &v));
  EXPECT_EQ(v, -3);
  for (const char* bad : {"", "5x", "2.0", "1e3", " 5", "99999999999999999999", "nan"}) {
    EXPECT_FALSE(cli::parseInt(bad, &v)) << "'" << bad << "'";
  }
}

TEST(StrictCli, ErrorsNameFlagAndValue) {
  try {
    cli::toNumber("--duration-s", "-1", Range::above(0.0));
    FAIL() << "accepted -1";
  } catch (const cli::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--duration-s '-1'"), std::string::npos) << e.what();
  }
  try {
    cli::toInteger("--seed", "5x", 0, 10);
    FAIL() << "accepted 5x";
  } catch (const cli::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("--seed '5x': not an integer"), std::string::npos);
  }
  EXPECT_THROW(cli::toInteger("--n", "11", 0, 10), cli::UsageError);
  EXPECT_EQ(cli::toInteger("--n", "10", 0, 10), 10);
}

TEST(StrictCli, ArgsWalksFlags) {
  std::vector<std::string> words = {"tool", "--duration-s", "2.5", "--mode",
                                    "fast", "--seed",       "7",   "--verbose"};
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(&w[0]);
  cli::Args a(static_cast<int>(argv.size()), argv.data());
  double d = 0;
  long long seed = 0;
  std::string mode;
  bool verbose = false;
  while (a.next()) {
    if (a.is("--duration-s"))
      d = a.number(Range::above(0.0));
    else if (a.is("--mode"))
      mode = a.choice({"slow", "fast"});
    else if (a.is("--seed"))
      seed = a.integer(0, 100);
    else if (a.is("--verbose"))
      verbose = true;
    else
      a.unknown();
  }
  EXPECT_EQ(d, 2.5);
  EXPECT_EQ(mode, "fast");
  EXPECT_EQ(seed, 7);
  EXPECT_TRUE(verbose);

  std::vector<std::string> bad = {"tool", "--mode", "medium"};
  std::vector<char*> argv2;
  for (auto& w : bad) argv2.push_back(&w[0]);
  cli::Args b(static_cast<int>(argv2.size()), argv2.data());
  ASSERT_TRUE(b.next());
  EXPECT_THROW(b.choice({"slow", "fast"}), cli::UsageError);

  std::vector<std::string> missing = {"tool", "--seed"};
  std::vector<char*> argv3;
  for (auto& w : missing) argv3.push_back(&w[0]);
  cli::Args c(static_cast<int>(argv3.size()), argv3.data());
  ASSERT_TRUE(c.next());
  EXPECT_THROW(c.integer(), cli::UsageError);
}

TEST(StrictCli, CannotWriteLeavesNoFileAndKeepsContent) {
  char tmpl[] = "/tmp/param_loader_cli_XXXXXX";
  const std::string dir = ::mkdtemp(tmpl);
  const std::string fresh = dir + "/fresh.txt", kept = dir + "/kept.txt";
  EXPECT_EQ(cli::cannotWrite(fresh), "");
  struct stat st {};
  EXPECT_NE(::stat(fresh.c_str(), &st), 0) << "the probe left a file behind";
  std::ofstream(kept) << "data";
  EXPECT_EQ(cli::cannotWrite(kept), "");
  std::ifstream in(kept);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "data") << "the probe truncated an existing file";
  EXPECT_NE(cli::cannotWrite(dir + "/no_such_dir/x.txt"), "");
  EXPECT_EQ(cli::cannotWrite(dir), "is a directory");
  EXPECT_NE(cli::cannotWrite(""), "");
  ::unlink(kept.c_str());
  ::rmdir(dir.c_str());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
