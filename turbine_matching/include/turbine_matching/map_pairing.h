// The matcher's evaluation inputs, paired by map (issue 13, "one matching glue in the core").
// ROS-free: a template over the pointer types the shell holds (the nodelet: boost::shared_ptr of
// pcl clouds; a test: std::shared_ptr), needing only `p->header.stamp` comparable with ==.
//
// Per map the matcher receives three clouds carrying the map's header stamp, in this order: the
// recent points (the map builder's: rotor and nacelle as they are now), the ground (from ground
// removal) and last the clusters (from clustering). The clusters of a map can
// arrive when the map builder has already published the next map's recent points, so a few
// recent clouds are kept. An evaluation takes one map: its clusters with the ground and the
// recent points of the same stamp (none when that stamp's cloud is not there: never another
// map's). Only the newest map waits; a map not yet taken when the next one arrives is replaced
// and counted (maps_skipped).
//
// Not thread-safe: the shell guards it with its input mutex.
#pragma once

#include <cstddef>
#include <deque>
#include <utility>

namespace turbine_matching {

template <typename ClustersPtr, typename CloudPtr>
class MapPairing {
 public:
  /// One map to evaluate: its clusters, and the ground and recent points of the same stamp (null
  /// when not received).
  struct Map {
    ClustersPtr clusters;
    CloudPtr ground, recent;
  };

  /// Recent clouds kept by default: a map's clusters arrive after ground removal and clustering,
  /// when the map builder may already have published the next maps' recent points.
  static constexpr std::size_t kDefaultRecentWindow = 5;

  /// `recent_window`: how many recent clouds are kept (the newest).
  explicit MapPairing(std::size_t recent_window = kDefaultRecentWindow)
      : recent_window_(recent_window) {}

  /// The newest ground (one is enough: it is published just before its map's clusters).
  void setGround(CloudPtr ground) { ground_ = std::move(ground); }

  /// A map's recent points; the oldest beyond the window is dropped.
  void addRecent(CloudPtr recent) {
    recent_.push_back(std::move(recent));
    while (recent_.size() > recent_window_) recent_.pop_front();
  }

  /// A map's clusters: paired now with the ground and the recent points of their stamp, and held
  /// until take(). A map still held is replaced (counted in mapsSkipped()).
  void addClusters(ClustersPtr clusters) {
    Map m;
    if (ground_ && ground_->header.stamp == clusters->header.stamp) m.ground = ground_;
    for (const auto& r : recent_)
      if (r->header.stamp == clusters->header.stamp) m.recent = r;
    m.clusters = std::move(clusters);
    if (pending_.clusters) ++maps_skipped_;  // not evaluated in time: replaced by this one
    pending_ = std::move(m);
  }

  bool hasPending() const { return bool(pending_.clusters); }

  /// The held map (its clusters null when there is none); nothing is held afterwards.
  Map take() {
    Map m = std::move(pending_);
    pending_ = Map();
    return m;
  }

  /// A time jump: the recent points and the held map belong to the old timeline and are dropped
  /// (not counted as skipped). The ground stays: it pairs only with clusters of its own stamp.
  void reset() {
    recent_.clear();
    pending_ = Map();
  }

  /// Maps replaced before they were taken, since construction.
  std::size_t mapsSkipped() const { return maps_skipped_; }
  std::size_t recentKept() const { return recent_.size(); }

 private:
  std::size_t recent_window_;
  CloudPtr ground_;
  std::deque<CloudPtr> recent_;
  Map pending_;
  std::size_t maps_skipped_ = 0;
};

}  // namespace turbine_matching
