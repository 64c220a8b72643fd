// Unit tests of MapPairing (map_pairing.h): the matcher's clusters paired with the ground and the
// recent points of the same map by header stamp; the recent window; the maps skipped. The clouds
// are the core's pcl types behind std::shared_ptr (the nodelet uses boost::shared_ptr); each
// cloud carries its stamp and one point whose x tells the clouds of one stamp apart.
#include <gtest/gtest.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstdint>
#include <memory>

#include "turbine_matching/map_pairing.h"

namespace {

using Clusters = std::shared_ptr<const pcl::PointCloud<pcl::PointXYZL>>;
using Cloud = std::shared_ptr<const pcl::PointCloud<pcl::PointXYZ>>;
using Pairing = turbine_matching::MapPairing<Clusters, Cloud>;

/// pcl header stamps are microseconds.
Cloud cloudAt(std::uint64_t stamp_us, float tag = 0) {
  auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  c->header.stamp = stamp_us;
  c->push_back(pcl::PointXYZ(tag, 0, 0));
  return c;
}
Clusters clustersAt(std::uint64_t stamp_us) {
  auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZL>>();
  c->header.stamp = stamp_us;
  return c;
}

TEST(MapPairing, PairsTheGroundAndTheRecentPointsOfTheSameStamp) {
  Pairing p;
  const Cloud recent = cloudAt(1000000), ground = cloudAt(1000000);
  const Clusters clusters = clustersAt(1000000);
  p.addRecent(recent);
  p.setGround(ground);
  EXPECT_FALSE(p.hasPending());
  p.addClusters(clusters);
  ASSERT_TRUE(p.hasPending());
  const Pairing::Map m = p.take();
  EXPECT_EQ(m.clusters, clusters);
  EXPECT_EQ(m.ground, ground);
  EXPECT_EQ(m.recent, recent);
  EXPECT_FALSE(p.hasPending()) << "take() must leave nothing held";
  EXPECT_EQ(p.take().clusters, nullptr);
  EXPECT_EQ(p.mapsSkipped(), 0u);
}

TEST(MapPairing, NeverPairsAnotherMapsGroundOrRecentPoints) {
  Pairing p;
  p.addRecent(cloudAt(1000000));
  p.setGround(cloudAt(1000000));
  p.addClusters(clustersAt(1100000));  // the next map: its ground and recent points not received
  const Pairing::Map m = p.take();
  ASSERT_NE(m.clusters, nullptr);
  EXPECT_EQ(m.ground, nullptr) << "a ground of stamp 1.0 s paired with clusters of 1.1 s";
  EXPECT_EQ(m.recent, nullptr) << "recent points of stamp 1.0 s paired with clusters of 1.1 s";
}

TEST(MapPairing, PicksTheRecentPointsOfItsStampAmongSeveral) {
  // The map builder may publish the next maps' recent points before this map's clusters arrive.
  Pairing p;
  for (int i = 0; i < 3; ++i) p.addRecent(cloudAt(1000000 + 100000 * std::uint64_t(i), float(i)));
  p.addClusters(clustersAt(1100000));
  const Pairing::Map m = p.take();
  ASSERT_NE(m.recent, nullptr);
  EXPECT_EQ(m.recent->header.stamp, 1100000u);
  EXPECT_EQ(m.recent->points[0].x, 1.0f);
}

TEST(MapPairing, TheRecentWindowKeepsTheNewestN) {
  const std::size_t n = 3;
  Pairing p(n);
  for (std::uint64_t i = 1; i <= n + 2; ++i) p.addRecent(cloudAt(i * 100000));
  EXPECT_EQ(p.recentKept(), n);
  // Stamps 0.1 and 0.2 s fell out of the window; 0.3 s (the oldest kept) is still there.
  for (std::uint64_t i = 1; i <= 2; ++i) {
    p.addClusters(clustersAt(i * 100000));
    EXPECT_EQ(p.take().recent, nullptr) << "recent points of map " << i << " outlived the window";
  }
  p.addClusters(clustersAt(300000));
  const Pairing::Map m = p.take();
  ASSERT_NE(m.recent, nullptr) << "the oldest kept recent cloud (0.3 s) was not paired";
  EXPECT_EQ(m.recent->header.stamp, 300000u);
  EXPECT_EQ(Pairing().recentKept(), 0u);
  Pairing d;
  for (std::uint64_t i = 0; i < 2 * Pairing::kDefaultRecentWindow; ++i) d.addRecent(cloudAt(i));
  EXPECT_EQ(d.recentKept(), Pairing::kDefaultRecentWindow);
}

TEST(MapPairing, AReplacedPendingMapCountsAsSkipped) {
  Pairing p;
  p.setGround(cloudAt(1000000));
  p.addClusters(clustersAt(1000000));
  p.setGround(cloudAt(1100000));
  const Clusters second = clustersAt(1100000);
  p.addClusters(second);  // the first was not taken: replaced
  EXPECT_EQ(p.mapsSkipped(), 1u);
  const Pairing::Map m = p.take();
  EXPECT_EQ(m.clusters, second) << "the held map must be the newest";
  ASSERT_NE(m.ground, nullptr);
  EXPECT_EQ(m.ground->header.stamp, 1100000u);
  p.addClusters(clustersAt(1200000));  // nothing held: not a skip
  EXPECT_EQ(p.mapsSkipped(), 1u);
  p.addClusters(clustersAt(1300000));
  p.addClusters(clustersAt(1400000));
  EXPECT_EQ(p.mapsSkipped(), 3u);
}

TEST(MapPairing, ResetDropsTheRecentPointsAndTheHeldMapWithoutCountingASkip) {
  Pairing p;
  p.addRecent(cloudAt(5000000));
  const Cloud ground = cloudAt(5000000);
  p.setGround(ground);
  p.addClusters(clustersAt(5000000));
  p.reset();  // a time jump
  EXPECT_FALSE(p.hasPending());
  EXPECT_EQ(p.recentKept(), 0u);
  EXPECT_EQ(p.mapsSkipped(), 0u);
  p.addClusters(clustersAt(5000000));  // a map of that stamp again (the bag looped)
  const Pairing::Map m = p.take();
  EXPECT_EQ(m.recent, nullptr) << "recent points of the old timeline survived the reset";
  EXPECT_EQ(m.ground, ground) << "the ground pairs by its stamp only and is kept";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
