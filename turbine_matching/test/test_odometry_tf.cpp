// odometry_tf.h: nav_msgs/Odometry samples -> the TF the pipeline needs.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "turbine_matching/odometry_tf.h"

using namespace turbine_matching;

namespace {
OdometrySample sample(double t, double x = 1) {
  OdometrySample s;
  s.stamp_s = t;
  s.frame_id = "red/map";
  s.child_frame_id = "red/base_link";
  s.position = Eigen::Vector3d(x, 2, 3);
  s.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()));
  return s;
}
}  // namespace

TEST(OdometryTf, UsesTheMessageFramesAndStampOrTheOverrides) {
  OdometryToTf core(OdometryTfConfig{});
  const OdometryTf a = core.process(sample(100.0));
  ASSERT_TRUE(a.publish) << a.reason;
  EXPECT_EQ(a.parent, "red/map");
  EXPECT_EQ(a.child, "red/base_link");
  EXPECT_DOUBLE_EQ(a.stamp_s, 100.0);
  EXPECT_NEAR(a.T_parent_child.translation().x(), 1.0, 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(a.T_parent_child.linear()).angle(), 0.5, 1e-9);
  OdometryTfConfig cfg;
  cfg.world_frame = "world";
  cfg.base_frame = "base_link";
  OdometryToTf over(cfg);
  const OdometryTf b = over.process(sample(100.0));
  EXPECT_EQ(b.parent, "world");
  EXPECT_EQ(b.child, "base_link");
}

TEST(OdometryTf, RejectsBadSamplesWithAReason) {
  OdometryToTf core(OdometryTfConfig{});
  ASSERT_TRUE(core.process(sample(10.0)).publish);
  EXPECT_EQ(core.process(sample(10.0)).reason, "repeated stamp");
  EXPECT_EQ(core.process(sample(9.9)).reason, "stamp older than the last one");
  OdometrySample s = sample(11.0);
  s.position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(core.process(s).reason, "non-finite pose");
  s = sample(11.0);
  s.orientation = Eigen::Quaterniond(0, 0, 0, 0);
  EXPECT_NE(core.process(s).reason.find("not normalised"), std::string::npos);
  s = sample(11.0);
  s.child_frame_id = "red/map";
  EXPECT_NE(core.process(s).reason.find("both"), std::string::npos);
  s = sample(11.0);
  s.child_frame_id.clear();
  EXPECT_NE(core.process(s).reason.find("empty frame"), std::string::npos);
  EXPECT_EQ(core.process(sample(0.0)).reason, "zero or invalid stamp");
  // a slightly unnormalised quaternion (a float message) is normalised, not rejected
  s = sample(12.0);
  s.orientation.coeffs() *= 1.005;
  const OdometryTf ok = core.process(s);
  ASSERT_TRUE(ok.publish) << ok.reason;
  EXPECT_NEAR(Eigen::Quaterniond(ok.T_parent_child.linear()).norm(), 1.0, 1e-12);
}

TEST(OdometryTf, ATimeJumpBackRestartsTheStream) {
  OdometryToTf core(OdometryTfConfig{});
  ASSERT_TRUE(core.process(sample(50.0)).publish);
  const OdometryTf j = core.process(sample(10.0));  // bag loop
  EXPECT_TRUE(j.publish);
  EXPECT_TRUE(j.time_jumped_back);
  EXPECT_TRUE(core.process(sample(10.02)).publish);
  EXPECT_FALSE(core.process(sample(10.01)).publish);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
