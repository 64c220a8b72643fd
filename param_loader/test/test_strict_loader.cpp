// The C++ loader's rules on in-memory parameter trees (no master).
#include <gtest/gtest.h>

#include <cmath>

#include "param_loader/strict_loader.h"

using param_loader::Range;
using param_loader::StrictLoader;
using XmlRpc::XmlRpcValue;

namespace {
XmlRpcValue tree() {
  XmlRpcValue t;
  t["rate_hz"] = 10.0;
  t["count"] = 3;
  t["flag"] = true;
  t["name"] = std::string("world");
  t["group"]["inner_m"] = 2;  // an int is accepted for a double
  XmlRpcValue l;
  l[0] = 1.0;
  l[1] = 2;
  l[2] = 3.5;
  t["offset_m"] = l;
  return t;
}
StrictLoader loader(const XmlRpcValue& t) {
  return StrictLoader(t, "/test/", "test");
}
}  // namespace

TEST(StrictLoader, ReadsEveryType) {
  auto p = loader(tree());
  double rate = 0, inner = 0;
  int count = 0;
  bool flag = false;
  std::string name;
  std::vector<double> offset;
  EXPECT_TRUE(p.get("rate_hz", &rate, Range::above(0)));
  EXPECT_TRUE(p.get("count", &count));
  EXPECT_TRUE(p.get("flag", &flag));
  EXPECT_TRUE(p.get("name", &name, false));
  EXPECT_TRUE(p.get("group/inner_m", &inner));
  EXPECT_TRUE(p.get("offset_m", &offset, 3));
  EXPECT_TRUE(p.finish()) << p.errors();
  EXPECT_EQ(rate, 10.0);
  EXPECT_EQ(count, 3);
  EXPECT_TRUE(flag);
  EXPECT_EQ(name, "world");
  EXPECT_EQ(inner, 2.0);
  EXPECT_EQ(offset, (std::vector<double>{1.0, 2.0, 3.5}));
}

TEST(StrictLoader, MissingKeyIsNamedAndLeavesTheValueAlone) {
  auto p = loader(tree());
  double v = 42;
  EXPECT_FALSE(p.get("absent_s", &v));
  EXPECT_EQ(v, 42);
  EXPECT_NE(p.errors().find("absent_s: required parameter missing"), std::string::npos);
}

TEST(StrictLoader, WrongTypesAreRefused) {
  XmlRpcValue t;
  t["s"] = std::string("10");
  t["d"] = 2.5;
  t["i"] = 1;
  auto p = loader(t);
  double d;
  int i;
  bool b;
  EXPECT_FALSE(p.get("s", &d));  // a string is never a number
  EXPECT_FALSE(p.get("d", &i));  // a double is not an int
  EXPECT_FALSE(p.get("i", &b));  // an int is not a bool
  const std::string e = p.errors();
  EXPECT_NE(e.find("s = 10: wrong type: string, expected a number"), std::string::npos) << e;
  EXPECT_NE(e.find("d = 2.5: wrong type: double, expected an integer"), std::string::npos) << e;
  EXPECT_NE(e.find("i = 1: wrong type: int, expected a bool"), std::string::npos) << e;
}

TEST(StrictLoader, RangesAndNonFiniteValues) {
  XmlRpcValue t;
  t["neg"] = -1.0;
  t["zero"] = 0.0;
  t["nan"] = std::nan("");
  t["count"] = -2;
  t["mode"] = std::string("fast");
  t["empty"] = std::string("");
  auto p = loader(t);
  double d;
  std::size_t n;
  std::string s;
  EXPECT_FALSE(p.get("neg", &d, Range::atLeast(0)));
  EXPECT_FALSE(p.get("zero", &d, Range::above(0)));
  EXPECT_FALSE(p.get("nan", &d));
  EXPECT_FALSE(p.get("count", &n));
  EXPECT_FALSE(p.getOneOf("mode", &s, {"auto", "velodyne"}));
  EXPECT_FALSE(p.get("empty", &s, false));
  const std::string e = p.errors();
  EXPECT_NE(e.find("neg = -1: must be in [0, inf]"), std::string::npos) << e;
  EXPECT_NE(e.find("zero = 0: must be in (0, inf]"), std::string::npos) << e;
  EXPECT_NE(e.find("must be a finite number"), std::string::npos) << e;
  EXPECT_NE(e.find("count = -2"), std::string::npos) << e;
  EXPECT_NE(e.find("must be one of {auto, velodyne}"), std::string::npos) << e;
  EXPECT_NE(e.find("empty = '': must not be empty"), std::string::npos) << e;
  EXPECT_FALSE(p.finish());
}

TEST(StrictLoader, UnknownKeysAreRefused) {
  XmlRpcValue t = tree();
  t["rate_hzz"] = 5.0;
  t["group"]["typo"] = 1;
  auto p = loader(t);
  double d;
  int i;
  bool b;
  std::string s;
  std::vector<double> l;
  p.get("rate_hz", &d);
  p.get("count", &i);
  p.get("flag", &b);
  p.get("name", &s);
  p.get("group/inner_m", &d);
  p.get("offset_m", &l);
  EXPECT_EQ(p.unknownKeys(), (std::vector<std::string>{"group/typo", "rate_hzz"}));
  EXPECT_FALSE(p.finish());
  EXPECT_NE(p.errors().find("rate_hzz: unknown parameter"), std::string::npos) << p.errors();
}

TEST(StrictLoader, IgnoreCoversAGroupAndCheckAddsErrors) {
  XmlRpcValue t;
  t["mine"] = 1.0;
  t["theirs"]["a"] = 1;
  t["theirs"]["b"]["c"] = 2;
  auto p = loader(t);
  double d;
  p.get("mine", &d);
  p.ignore("theirs");
  EXPECT_TRUE(p.unknownKeys().empty());
  p.check("");
  EXPECT_TRUE(p.ok());
  p.check(false, "lo must be < hi");
  EXPECT_FALSE(p.finish());
  EXPECT_NE(p.errors().find("lo must be < hi"), std::string::npos);
}

TEST(StrictLoader, ListChecks) {
  XmlRpcValue t;
  XmlRpcValue bad;
  bad[0] = 1.0;
  bad[1] = std::string("x");
  t["bad"] = bad;
  XmlRpcValue two;
  two[0] = 1.0;
  two[1] = 2.0;
  t["two"] = two;
  auto p = loader(t);
  std::vector<double> l;
  EXPECT_FALSE(p.get("bad", &l));
  EXPECT_FALSE(p.get("two", &l, 3));
  EXPECT_NE(p.errors().find("must be a list of numbers"), std::string::npos) << p.errors();
  EXPECT_NE(p.errors().find("must be a list of 3 numbers"), std::string::npos) << p.errors();
}

TEST(StrictLoader, NoParametersAtAll) {
  auto p = StrictLoader(XmlRpcValue(), "/empty/", "test");
  double d;
  EXPECT_FALSE(p.get("x", &d));
  EXPECT_TRUE(p.unknownKeys().empty());
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
