// gtests of the core's matching glue (pipeline.h, docs/CONTRACTS.md 8.6): ScanRegistrar's order
// of checks, its TF lookups through the callback, the time-jump policy and the evaluation
// schedule. Synthetic clouds, no randomness.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "turbine_matching/pipeline.h"

using namespace turbine_matching;

namespace {

/// A PointCloud2-like cloud: x, y, z, time (float32), `n` points on a wall 10 m ahead, the times
/// spread over [t0, t1] s from the stamp.
struct TestCloud {
  std::vector<std::uint8_t> bytes;
  RawCloud raw;
  TestCloud(double stamp_s, int n = 200, float t0 = -0.1f, float t1 = 0.f, bool valid = true) {
    raw.layout.width = std::uint32_t(n);
    raw.layout.height = 1;
    raw.layout.point_step = 16;
    raw.layout.row_step = 16 * std::uint32_t(n);
    const char* names[4] = {"x", "y", "z", "time"};
    for (std::uint32_t i = 0; i < 4; ++i)
      raw.layout.fields.push_back(CloudField{names[i], 4 * i, kFloat32, 1});
    bytes.resize(std::size_t(16) * std::size_t(n));
    for (int i = 0; i < n; ++i) {
      const float p[4] = {valid ? 10.f : 0.f, valid ? 0.1f * float(i % 20) - 1.f : 0.f,
                          valid ? 0.1f * float(i / 20) : 0.f,
                          t0 + (t1 - t0) * float(i) / float(std::max(1, n - 1))};
      std::memcpy(bytes.data() + 16 * i, p, 16);
    }
    raw.data = bytes.data();
    raw.data_size = bytes.size();
    raw.stamp_s = stamp_s;
    raw.frame_id = "sensor";
  }
};

/// A TfLookup that records every call and answers with the identity (or refuses).
struct FakeTf {
  struct Call {
    std::string target, source;
    double offset_s;
    bool latest;
  };
  std::vector<Call> calls;
  bool world_ok = true, deskew_ok = true;
  TfLookup lookup() {
    return [this](const std::string& target, const std::string& source, double offset_s,
                  bool latest, double, Eigen::Isometry3f* T, std::string* error) {
      calls.push_back(Call{target, source, offset_s, latest});
      const bool ok = target == "world" ? world_ok && (offset_s == 0.0 || deskew_ok) : true;
      if (!ok) *error = "no transform";
      T->setIdentity();
      return ok;
    };
  }
};

RegistrationConfig config() {
  RegistrationConfig c;
  c.world_frame = "world";
  c.body_frame = "base_link";
  c.evaluation_period_s = 1.0;
  return c;
}

}  // namespace

TEST(TimeJump, OnlyAStepBackPastTheThresholdIsAJump) {
  TimeJump j(1.0);
  EXPECT_FALSE(j.wentBack(100.0));
  EXPECT_FALSE(j.wentBack(99.5));  // within the threshold
  EXPECT_FALSE(j.wentBack(99.0));  // 0.5 s before the previous call
  EXPECT_TRUE(j.wentBack(50.0));
  EXPECT_FALSE(j.wentBack(50.1));
  j.reset();
  EXPECT_FALSE(j.wentBack(1.0));
}

TEST(EvaluationSchedule, AtMostOncePerPeriodOfScanTime) {
  EvaluationSchedule s(1.0);
  int due = 0;
  for (int k = 0; k < 30; ++k) due += s.take(100.0 + 0.1 * k);  // 3 s of 10 Hz scans
  EXPECT_EQ(due, 3);
  EXPECT_FALSE(s.due(102.5));
  s.reset();
  EXPECT_TRUE(s.due(102.5));
}

TEST(ScanRegistrar, EveryCheckRunsBeforeTheMapChanges) {
  ScanRegistrar reg(config());
  FakeTf tf;
  // malformed layout: refused before anything is read or looked up
  TestCloud bad(100.0);
  bad.raw.layout.point_step = 8;
  ScanResult r = reg.addScan(bad.raw, 100.0, tf.lookup());
  EXPECT_EQ(r.verdict, ScanVerdict::kBadLayout) << r.detail;
  EXPECT_TRUE(tf.calls.empty());
  // no valid point
  r = reg.addScan(TestCloud(100.0, 200, -0.1f, 0.f, false).raw, 100.0, tf.lookup());
  EXPECT_EQ(r.verdict, ScanVerdict::kNoValidPoints) << r.detail;
  // no odometry TF
  tf.world_ok = false;
  r = reg.addScan(TestCloud(100.0).raw, 100.0, tf.lookup());
  EXPECT_EQ(r.verdict, ScanVerdict::kNoTf) << r.detail;
  EXPECT_NE(r.detail.find("world <- sensor: no transform"), std::string::npos) << r.detail;
  // a stamp in the future of the clock
  tf.world_ok = true;
  r = reg.addScan(TestCloud(105.0).raw, 100.0, tf.lookup());
  EXPECT_EQ(r.verdict, ScanVerdict::kFutureStamp) << r.detail;
  EXPECT_EQ(reg.map().size(), 0u);
  EXPECT_EQ(reg.scans(), 0u);
  EXPECT_EQ(reg.guard().refused(), 4u);
  EXPECT_EQ(reg.lastRefusal(), r.detail);
  // accepted
  r = reg.addScan(TestCloud(100.0).raw, 100.0, tf.lookup());
  ASSERT_TRUE(r.accepted()) << r.detail;
  EXPECT_GT(r.stats.inserted, 0u);
  EXPECT_GT(reg.map().size(), 0u);
  EXPECT_EQ(reg.recent().scans(), 1u);
  EXPECT_TRUE(r.evaluation_due);  // the first scan: nothing evaluated yet
}

TEST(ScanRegistrar, PosesAtTheStampTheFirstAndTheLastPointTime) {
  {
    ScanRegistrar reg(config());
    FakeTf tf;
    const ScanResult r = reg.addScan(TestCloud(100.0, 200, -0.1f, 0.02f).raw, 100.0, tf.lookup());
    ASSERT_TRUE(r.accepted()) << r.detail;
    EXPECT_TRUE(r.deskewed);
    ASSERT_EQ(tf.calls.size(), 4u);
    EXPECT_EQ(tf.calls[0].offset_s, 0.0);
    EXPECT_NEAR(tf.calls[1].offset_s, -0.1, 1e-6);
    EXPECT_NEAR(tf.calls[2].offset_s, 0.02, 1e-6);
    EXPECT_EQ(tf.calls[3].target, "base_link");
    EXPECT_TRUE(tf.calls[3].latest);
    EXPECT_EQ(reg.scansNotDeskewed(), 0u);
  }
  {  // no TF at the point times: the pose at the stamp for every point, counted
    ScanRegistrar reg(config());
    FakeTf tf;
    tf.deskew_ok = false;
    const ScanResult r = reg.addScan(TestCloud(100.0).raw, 100.0, tf.lookup());
    ASSERT_TRUE(r.accepted()) << r.detail;
    EXPECT_FALSE(r.deskewed);
    EXPECT_EQ(reg.scansNotDeskewed(), 1u);
  }
  {  // deskew: false: the stamp only
    RegistrationConfig c = config();
    c.deskew = false;
    c.body_frame = "";
    ScanRegistrar reg(c);
    FakeTf tf;
    ASSERT_TRUE(reg.addScan(TestCloud(100.0).raw, 100.0, tf.lookup()).accepted());
    ASSERT_EQ(tf.calls.size(), 1u);
    EXPECT_EQ(tf.calls[0].offset_s, 0.0);
  }
}

TEST(ScanRegistrar, ScheduleAndTimeJumpBelongToTheRegistration) {
  ScanRegistrar reg(config());
  FakeTf tf;
  int due = 0;
  for (int k = 0; k < 30; ++k) {
    const double t = 100.0 + 0.1 * k;
    const ScanResult r = reg.addScan(TestCloud(t).raw, t, tf.lookup());
    ASSERT_TRUE(r.accepted()) << r.detail;
    EXPECT_FALSE(r.time_jumped);
    due += r.evaluation_due;
  }
  EXPECT_EQ(due, 3);
  EXPECT_EQ(reg.map().scans(), 30u);
  // one stale cloud on a clock that goes on: refused, the map kept
  ScanResult r = reg.addScan(TestCloud(95.0).raw, 103.0, tf.lookup());
  EXPECT_EQ(r.verdict, ScanVerdict::kBackwards);
  EXPECT_EQ(reg.map().scans(), 30u);
  // the clock goes back (bag loop): map, recent points and schedule cleared, the scan taken
  r = reg.addScan(TestCloud(50.0).raw, 50.0, tf.lookup());
  EXPECT_TRUE(r.time_jumped);
  ASSERT_TRUE(r.accepted()) << r.detail;
  EXPECT_TRUE(r.evaluation_due);
  EXPECT_EQ(reg.map().scans(), 1u);
  EXPECT_EQ(reg.recent().scans(), 1u);
  EXPECT_EQ(reg.guard().jumps(), 1u);
}

TEST(ScanRegistrar, ConfigErrorsNameTheKey) {
  RegistrationConfig c = config();
  EXPECT_EQ(validate(c), "");
  c.lidar_driver = "velodyn";
  c.scan_duration_s = 0;
  c.evaluation_period_s = 0;
  c.world_frame = "";
  const std::string e = validate(c);
  for (const char* name :
       {"lidar_driver", "velodyn", "scan_duration_s", "evaluation_period_s", "world_frame"})
    EXPECT_NE(e.find(name), std::string::npos) << name << " not named in: " << e;
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
