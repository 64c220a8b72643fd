// Cloud layout validation and point-time conversion (cloud_layout.h) on synthetic clouds in the
// drivers' exact layouts, plus de-skew with times of either sign (voxel_map.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <limits>

#include "turbine_matching/cloud_layout.h"
#include "turbine_matching/voxel_map.h"

using namespace turbine_matching;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

struct Built {
  CloudLayout layout;
  std::vector<std::uint8_t> data;
};

template <typename T>
void put(std::vector<std::uint8_t>* d, std::size_t at, T v) {
  std::memcpy(d->data() + at, &v, sizeof(T));
}

/// velodyne_pointcloud's PointcloudXYZIRT: packed, 22 bytes, `time` float32 s from the stamp.
Built velodyne(const std::vector<float>& times) {
  Built b;
  b.layout.fields = {{"x", 0, kFloat32, 1},    {"y", 4, kFloat32, 1},
                     {"z", 8, kFloat32, 1},    {"intensity", 12, kFloat32, 1},
                     {"ring", 16, kUint16, 1}, {"time", 18, kFloat32, 1}};
  b.layout.point_step = 22;
  b.layout.height = 1;
  b.layout.width = std::uint32_t(times.size());
  b.layout.row_step = 22 * b.layout.width;
  b.data.assign(b.layout.row_step, 0);
  for (std::size_t i = 0; i < times.size(); ++i) {
    put(&b.data, i * 22 + 0, 10.0f + float(i));
    put(&b.data, i * 22 + 4, 1.0f);
    put(&b.data, i * 22 + 8, 2.0f);
    put(&b.data, i * 22 + 16, std::uint16_t(i % 16));
    put(&b.data, i * 22 + 18, times[i]);
  }
  return b;
}

/// ouster_example 2020 / ouster-ros: 48 bytes, organized, `t` uint32 ns from the stamp; row_step
/// padded by 16 bytes to check it is used.
Built ouster(int W, int H, bool ring16) {
  Built b;
  b.layout.fields = {{"x", 0, kFloat32, 1},
                     {"y", 4, kFloat32, 1},
                     {"z", 8, kFloat32, 1},
                     {"intensity", 16, kFloat32, 1},
                     {"t", 20, kUint32, 1},
                     {"reflectivity", 24, kUint16, 1},
                     {"ring", 26, std::uint8_t(ring16 ? kUint16 : kUint8), 1},
                     {"ambient", 28, kUint16, 1},
                     {"range", 32, kUint32, 1}};
  b.layout.point_step = 48;
  b.layout.width = std::uint32_t(W);
  b.layout.height = std::uint32_t(H);
  b.layout.row_step = 48 * std::uint32_t(W) + 16;
  b.data.assign(std::size_t(b.layout.row_step) * H, 0xAB);
  for (int r = 0; r < H; ++r)
    for (int c = 0; c < W; ++c) {
      const std::size_t at = std::size_t(r) * b.layout.row_step + std::size_t(c) * 48;
      put(&b.data, at + 0, float(c));
      put(&b.data, at + 4, float(r));
      put(&b.data, at + 8, 1.0f);
      put(&b.data, at + 20, std::uint32_t(c * 100000000u / std::uint32_t(W)));
    }
  return b;
}

/// livox_ros_driver2 (xfer_format 0): packed, 26 bytes, `timestamp` float64 absolute ns.
Built livox(double stamp_s, const std::vector<double>& offsets_s) {
  Built b;
  b.layout.fields = {{"x", 0, kFloat32, 1},         {"y", 4, kFloat32, 1},
                     {"z", 8, kFloat32, 1},         {"intensity", 12, kFloat32, 1},
                     {"tag", 16, kUint8, 1},        {"line", 17, kUint8, 1},
                     {"timestamp", 18, kFloat64, 1}};
  b.layout.point_step = 26;
  b.layout.height = 1;
  b.layout.width = std::uint32_t(offsets_s.size());
  b.layout.row_step = 26 * b.layout.width;
  b.data.assign(b.layout.row_step, 0);
  for (std::size_t i = 0; i < offsets_s.size(); ++i) {
    put(&b.data, i * 26 + 0, 5.0f);
    put(&b.data, i * 26 + 18, (stamp_s + offsets_s[i]) * 1e9);
  }
  return b;
}

ConvertResult run(const Built& b, double stamp, LidarDriver d, Cloud* pts, std::vector<float>* t) {
  ConvertOptions o;
  o.driver = d;
  return convertCloud(b.layout, b.data.data(), b.data.size(), stamp, o, pts, t);
}

}  // namespace

TEST(CloudLayout, VelodyneNegativeTimesKeptAsTheyAre) {
  const std::vector<float> times{-0.0987f, -0.05f, 0.0f, 0.0013f};
  const Built b = velodyne(times);
  for (LidarDriver d : {LidarDriver::kAuto, LidarDriver::kVelodyne}) {
    Cloud p;
    std::vector<float> t;
    const ConvertResult r = run(b, 1700000000.0, d, &p, &t);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(r.profile_note.empty()) << r.profile_note;
    EXPECT_EQ(r.unit, TimeUnit::kRelativeSeconds);
    ASSERT_EQ(t.size(), 4u);
    for (std::size_t i = 0; i < 4; ++i) EXPECT_FLOAT_EQ(t[i], times[i]);
    EXPECT_FLOAT_EQ(p[3].x, 13.0f);  // unaligned floats read right
    EXPECT_NEAR(r.time_min_s, -0.0987, 1e-6);
    EXPECT_NEAR(r.time_max_s, 0.0013, 1e-6);
    EXPECT_EQ(r.time_out_of_scan, 0u);
  }
}

TEST(CloudLayout, OusterOrganizedNanosecondsUseRowStep) {
  for (bool ring16 : {false, true}) {
    const Built b = ouster(64, 8, ring16);
    Cloud p;
    std::vector<float> t;
    const ConvertResult r =
        run(b, 100.0, ring16 ? LidarDriver::kOusterRos : LidarDriver::kOusterExample2, &p, &t);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_EQ(r.unit, TimeUnit::kRelativeNanoseconds);
    ASSERT_EQ(p.size(), 64u * 8u);
    EXPECT_EQ(p.height, 8u);
    EXPECT_FLOAT_EQ(p[5 * 64 + 10].x, 10.0f);
    EXPECT_FLOAT_EQ(p[5 * 64 + 10].y, 5.0f);
    EXPECT_NEAR(t[5 * 64 + 32], 0.05, 1e-7);
  }
}

TEST(CloudLayout, OusterExample2018FractionOfTheScan) {
  // ouster_example 2018: float32 `t` = (column time - scan start) / scan duration.
  Built b;
  b.layout.fields = {{"x", 0, kFloat32, 1},
                     {"y", 4, kFloat32, 1},
                     {"z", 8, kFloat32, 1},
                     {"t", 16, kFloat32, 1},
                     {"reflectivity", 20, kUint16, 1},
                     {"intensity", 22, kUint16, 1},
                     {"ring", 24, kUint8, 1}};
  b.layout.point_step = 32;
  b.layout.width = 3;
  b.layout.height = 1;
  b.layout.row_step = 96;
  b.data.assign(96, 0);
  const float frac[3] = {0.0f, 0.5f, 0.999f};
  for (int i = 0; i < 3; ++i) {
    put(&b.data, std::size_t(i) * 32, 3.0f);
    put(&b.data, std::size_t(i) * 32 + 16, frac[i]);
  }
  Cloud p;
  std::vector<float> t;
  const ConvertResult r = run(b, 5.0, LidarDriver::kOusterExample1, &p, &t);
  ASSERT_TRUE(r.error.empty());
  EXPECT_EQ(r.unit, TimeUnit::kScanFraction);
  EXPECT_NEAR(t[1], 0.05, 1e-7);
  EXPECT_NEAR(t[2], 0.0999, 1e-6);
  // Jan 2019: the same field holds ns as a float
  put(&b.data, 16, 0.0f);
  put(&b.data, 48, 5e7f);
  put(&b.data, 80, 9.99e7f);
  const ConvertResult r2 = run(b, 5.0, LidarDriver::kAuto, &p, &t);
  EXPECT_EQ(r2.unit, TimeUnit::kRelativeNanoseconds);
  EXPECT_NEAR(t[1], 0.05, 1e-7);
}

TEST(CloudLayout, LivoxAbsoluteNanoseconds) {
  const double stamp = 1700000123.25;
  const Built b = livox(stamp, {0.0, 0.03, 0.0999});
  for (LidarDriver d : {LidarDriver::kAuto, LidarDriver::kLivox2}) {
    Cloud p;
    std::vector<float> t;
    const ConvertResult r = run(b, stamp, d, &p, &t);
    ASSERT_TRUE(r.error.empty()) << r.error;
    EXPECT_TRUE(r.profile_note.empty()) << r.profile_note;
    EXPECT_EQ(r.unit, TimeUnit::kAbsoluteNanoseconds);
    EXPECT_NEAR(t[0], 0.0, 1e-6);
    EXPECT_NEAR(t[1], 0.03, 1e-6);
    EXPECT_NEAR(t[2], 0.0999, 1e-6);
  }
}

TEST(CloudLayout, OutOfScanTimesAreCountedNotClamped) {
  const Built b = velodyne({-0.05f, 0.5f, -3.0f, 0.01f});
  Cloud p;
  std::vector<float> t;
  const ConvertResult r = run(b, 10.0, LidarDriver::kVelodyne, &p, &t);
  ASSERT_TRUE(r.error.empty());
  EXPECT_EQ(r.time_out_of_scan, 2u);
  EXPECT_TRUE(std::isnan(t[1]));
  EXPECT_TRUE(std::isnan(t[2]));
  EXPECT_FLOAT_EQ(t[0], -0.05f);
  EXPECT_NEAR(r.time_max_s, 0.01, 1e-7);
  // most times out of the window: the profile is questioned in the note
  const Built bad = velodyne({5.0f, 6.0f, 7.0f});
  const ConvertResult r2 = run(bad, 10.0, LidarDriver::kVelodyne, &p, &t);
  EXPECT_EQ(r2.time_out_of_scan, 3u);
  EXPECT_NE(r2.profile_note.find("outside the scan window"), std::string::npos) << r2.profile_note;
}

TEST(CloudLayout, WrongProfileIsSaidAndTheCloudDecides) {
  const Built b = ouster(16, 2, true);
  Cloud p;
  std::vector<float> t;
  const ConvertResult r = run(b, 1.0, LidarDriver::kVelodyne, &p, &t);
  ASSERT_TRUE(r.error.empty());
  EXPECT_NE(r.profile_note.find("expects float32 `time`"), std::string::npos) << r.profile_note;
  EXPECT_EQ(r.unit, TimeUnit::kRelativeNanoseconds);
  // Livox profile on Velodyne data
  const Built v = velodyne({-0.01f});
  const ConvertResult r2 = run(v, 1.0, LidarDriver::kLivox2, &p, &t);
  EXPECT_FALSE(r2.profile_note.empty());
  // no time field at all: no times, no de-skew, said
  Built n = velodyne({0.0f});
  n.layout.fields.pop_back();
  const ConvertResult r3 = run(n, 1.0, LidarDriver::kVelodyne, &p, &t);
  EXPECT_FALSE(r3.hasTime());
  EXPECT_TRUE(t.empty());
  EXPECT_FALSE(r3.profile_note.empty());
  EXPECT_EQ(p.size(), 1u);
}

TEST(CloudLayout, MalformedLayoutsAreRejectedWithAReason) {
  struct Case {
    const char* what;
    std::function<void(Built*)> spoil;
    const char* reason;
  };
  const std::vector<Case> cases = {
      {"field past point_step", [](Built* b) { b->layout.fields[5].offset = 20; }, "does not fit"},
      {"count past point_step", [](Built* b) { b->layout.fields[4].count = 4; }, "does not fit"},
      {"huge offset", [](Built* b) { b->layout.fields[0].offset = 0xFFFFFFF0u; }, "does not fit"},
      {"unknown datatype", [](Built* b) { b->layout.fields[3].datatype = 9; }, "unknown datatype"},
      {"zero count", [](Built* b) { b->layout.fields[3].count = 0; }, "count 0"},
      {"short row_step", [](Built* b) { b->layout.row_step -= 1; }, "row_step"},
      {"short data", [](Built* b) { b->data.resize(b->data.size() - 1); }, "bytes"},
      {"width overflow",
       [](Built* b) {
         b->layout.width = 0x80000000u;
         b->layout.row_step = 0xFFFFFFFFu;
       },
       "overflows"},
      {"wide row, short row_step", [](Built* b) { b->layout.width = 4; }, "row_step"},
      {"height x row_step beyond data", [](Built* b) { b->layout.height = 0xFFFFFFFFu; }, "bytes"},
      {"overflowing row",
       [](Built* b) {
         b->layout.width = 0x40000000u;
         b->layout.point_step = 0x10000u;
         b->layout.row_step = 0xFFFFFFFFu;
       },
       "overflows"},
      {"big endian", [](Built* b) { b->layout.is_bigendian = true; }, "big-endian"},
      {"no x", [](Built* b) { b->layout.fields[0].name = "q"; }, "no field 'x'"},
      {"two y", [](Built* b) { b->layout.fields[3].name = "y"; }, "field 'y'"},
      {"x float64", [](Built* b) { b->layout.fields[0].datatype = kFloat64; },
       "expected 1 x float32"},
      {"zero point_step", [](Built* b) { b->layout.point_step = 0; }, "point_step is 0"},
  };
  for (const Case& c : cases) {
    Built b = velodyne({-0.01f, -0.02f, -0.03f});
    c.spoil(&b);
    Cloud p;
    std::vector<float> t;
    const ConvertResult r = run(b, 1.0, LidarDriver::kAuto, &p, &t);
    EXPECT_NE(r.error.find(c.reason), std::string::npos) << c.what << ": got '" << r.error << "'";
    EXPECT_TRUE(p.empty()) << c.what;
  }
  // the unspoilt cloud passes
  Built ok = velodyne({-0.01f});
  EXPECT_EQ(validateLayout(ok.layout, ok.data.size()), "");
}

TEST(Deskew, NegativeTimesUseThePoseBeforeTheStamp) {
  // Velodyne's default: the stamp is the last packet, the scan ran over [-0.1, 0] s. The sensor
  // moved 1 m along x in that time; points with the same sensor coordinates fired at -0.1 and 0
  // land 1 m apart, the first at the earlier pose.
  Cloud c;
  c.push_back(pcl::PointXYZ(10, 0, 0));
  c.push_back(pcl::PointXYZ(10, 0, 0));
  c.push_back(pcl::PointXYZ(10, 0, 5));
  std::vector<float> t{-0.1f, 0.0f, std::numeric_limits<float>::quiet_NaN()};
  VoxelMapConfig cfg;
  cfg.leaf_size_m = 0.1;
  VoxelMap map(cfg);
  ScanInput in;
  in.points = &c;
  in.point_time_s = &t;
  in.T_world_sensor_start.translation() = Eigen::Vector3f(0, 0, 0);  // at stamp - 0.1
  in.T_world_sensor_end.translation() = Eigen::Vector3f(1, 0, 0);    // at the stamp
  in.time_start_s = -0.1f;
  in.time_end_s = 0.0f;
  const ScanStats st = map.insertScan(in, ScanFilterConfig());
  EXPECT_EQ(st.time_rejected, 1u);  // the NaN time (outside the scan) is dropped, counted
  Cloud out;
  map.extract(&out);
  ASSERT_EQ(out.size(), 2u);
  const float xa = std::min(out[0].x, out[1].x), xb = std::max(out[0].x, out[1].x);
  EXPECT_NEAR(xa, 10.0, 0.05);
  EXPECT_NEAR(xb, 11.0, 0.05);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
