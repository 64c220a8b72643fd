// Match evaluation (stage 5) and tracking/acceptance (stage 6). ROS-free.
//
// The model is aligned by ICP restricted to 4 DoF (x, y, z, yaw): towers are vertical, so roll and
// pitch are locked exactly (not softly weighted). With rotation about z only, the point-to-point
// least-squares problem separates: z-translation is the difference of the centroids' z, and the
// yaw has the closed form  yaw = atan2(sum(p'x q'y - p'y q'x), sum(p'x q'x + p'y q'y))  over the
// centred correspondences (the 2-D Kabsch/Umeyama solution, Umeyama 1991, restricted to SO(2)).
#pragma once

#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "turbine_matching/turbine_model.h"

namespace turbine_matching {

/// A 4-DoF rigid transform: rotation yaw about z, then translation.
struct Pose4D {
  double x = 0, y = 0, z = 0, yaw = 0;
  Eigen::Isometry3d isometry() const;
  static Pose4D fromIsometry(const Eigen::Isometry3d& T);  ///< drops roll/pitch (yaw of x-axis)
  Pose4D inverse() const;
  Pose4D compose(const Pose4D& other) const;  ///< this * other
};

/// Closed-form least-squares 4-DoF transform T minimising sum |T*src_i - dst_i|^2.
/// Needs >= 2 correspondences with horizontal spread; returns false otherwise.
bool estimateRigid4Dof(const std::vector<Eigen::Vector3d>& src,
                       const std::vector<Eigen::Vector3d>& dst, Pose4D* T_dst_src);

struct IcpConfig {
  int max_iterations = 40;
  double max_correspondence_start_m = 6.0;  ///< correspondence gate of the first iteration
  double max_correspondence_end_m = 1.5;    ///< ... shrinks geometrically to this
  double translation_epsilon_m = 1e-3;      ///< convergence: step below this ...
  double yaw_epsilon_rad = 1e-4;            ///< ... and this
};

/// Approximate nearest-neighbour lookup into a fixed cloud in O(1): a dense grid over the cloud's
/// bounding box (+ margin) whose cells hold the index of the cloud point nearest to the cell
/// centre, filled by two raster passes of nearest-site propagation (a 3-D Danielsson-style
/// distance transform). The correspondence error is bounded by the cell's diagonal; the
/// matcher uses it inside ICP and scores with the exact kd-tree.
class NearestGrid {
 public:
  NearestGrid(const pcl::PointCloud<pcl::PointXYZL>& cloud, double margin_m,
              std::size_t max_cells = 8000000);
  /// Index of the (approximately) nearest point, -1 outside the grid.
  int nearest(const Eigen::Vector3f& q) const {
    const Eigen::Vector3f f = (q - origin_) * inv_res_;
    if (!(f.x() >= 0 && f.y() >= 0 && f.z() >= 0)) return -1;
    const int ix = int(f.x()), iy = int(f.y()), iz = int(f.z());
    if (ix >= nx_ || iy >= ny_ || iz >= nz_) return -1;
    return site_[std::size_t((iz * ny_ + iy)) * std::size_t(nx_) + std::size_t(ix)];
  }
  double resolution() const { return 1.0 / inv_res_; }
  std::size_t cells() const { return site_.size(); }

 private:
  Eigen::Vector3f origin_;
  float inv_res_;
  int nx_, ny_, nz_;
  std::vector<int> site_;
};

/// The EXACT nearest point of a fixed cloud, faster than the kd-tree near the cloud: the points
/// are bucketed in cubes of `bucket_m`; a query takes the nearest-site grid's approximate
/// neighbour as an upper bound on the distance and scans only the buckets within that bound. The
/// squared distance is computed as FLANN's L2 (float, x then y then z), so the answer is the
/// kd-tree's (an equidistant point may be chosen instead on an exact tie). Queries outside the
/// grid or with a bound over `max_radius_m` are not answered (the caller asks the kd-tree).
class ExactNearest {
 public:
  ExactNearest(const pcl::PointCloud<pcl::PointXYZL>& cloud, const NearestGrid& grid,
               float bucket_m = 1.0f, float max_radius_m = 1.0f);
  /// False when not answered (see above); else the index and squared distance of the nearest.
  bool nearest(const Eigen::Vector3f& q, int* index, float* sq_dist) const;
  std::size_t memoryBytes() const {
    return start_.capacity() * sizeof(int) + pts_.capacity() * sizeof(Eigen::Vector4f);
  }

 private:
  const NearestGrid* grid_;
  const pcl::PointCloud<pcl::PointXYZL>* cloud_;
  Eigen::Vector3f origin_;
  float inv_bucket_, max_radius_;
  int nx_ = 0, ny_ = 0, nz_ = 0;
  std::vector<int> start_;  ///< bucket b holds pts_[start_[b] .. start_[b + 1])
  std::vector<Eigen::Vector4f, Eigen::aligned_allocator<Eigen::Vector4f>> pts_;  ///< x, y, z, index
};

/// Point-to-point ICP with the 4-DoF estimator against a fixed target (nearest-point grid and
/// kd-tree built once).
class Icp4Dof {
 public:
  Icp4Dof(pcl::PointCloud<pcl::PointXYZL>::ConstPtr target, const IcpConfig& cfg);
  /// Aligns `source` (transformed by the initial guess) to the target. Returns T_target_source.
  Pose4D align(const pcl::PointCloud<pcl::PointXYZ>& source, const Pose4D& initial_T_target_source,
               int* iterations = nullptr, int max_iterations = -1) const;
  /// PCL's fitness: mean squared nearest-neighbour distance of the transformed source points to
  /// the target [m^2] (no distance cut-off), and the fraction within `inlier_distance_m`.
  double fitness(const pcl::PointCloud<pcl::PointXYZ>& source, const Pose4D& T_target_source,
                 double inlier_distance_m, double* inlier_fraction = nullptr,
                 std::vector<int>* nearest = nullptr, std::vector<float>* sq_dist = nullptr) const;
  const pcl::PointCloud<pcl::PointXYZL>& target() const { return *target_; }
  const pcl::KdTreeFLANN<pcl::PointXYZL>& tree() const { return tree_; }
  const NearestGrid& grid() const { return *grid_; }
  const ExactNearest& exact() const { return *exact_; }
  /// Fast approximate fitness (grid correspondences), for ranking hypotheses.
  double fitnessApprox(const pcl::PointCloud<pcl::PointXYZ>& source,
                       const Pose4D& T_target_source) const;

 private:
  pcl::PointCloud<pcl::PointXYZL>::ConstPtr target_;
  pcl::KdTreeFLANN<pcl::PointXYZL> tree_;
  std::unique_ptr<NearestGrid> grid_;
  std::unique_ptr<ExactNearest> exact_;  ///< the kd-tree's answer near the target, faster
  IcpConfig cfg_;
};

struct MatcherConfig {
  TurbineDimensions turbine;
  double model_spacing_m = 0.5;  ///< sampling of the matching model
  double icp_voxel_m = 1.0;      ///< clusters are thinned to this before ICP
  int coarse_max_points = 600;   ///< points per cluster in the coarse (all hypotheses) stage
  int fine_max_points = 2000;    ///< points per cluster in the final refinement
  int yaw_hypotheses = 8;        ///< uniform initial yaws, besides the geometric guesses
  int coarse_iterations = 15;    ///< ICP iterations per hypothesis in the coarse stage
  IcpConfig icp;
  // --- acceptance
  double max_score_m2 = 1.0;       ///< fitness must be below this (paper: good < 1)
  double inlier_distance_m = 1.0;  ///< a point within this of the model is an inlier
  double min_inlier_fraction = 0.75;
  double min_front_back_margin_m2 =
      0.05;  ///< flipped (yaw+pi) hypothesis must score this much worse
  double min_disc_radius_fraction =
      0.6;                            ///< disc inliers must reach this fraction of the radius ...
  int min_disc_sectors = 2;           ///< ... in at least this many of 12 angular sectors
  int min_tower_points = 15;          ///< inliers on the tower below the lowest blade tip
  double extent_margin_m = 8.0;       ///< cluster may exceed the model's extent by at most this
  int stable_evaluations = 3;         ///< consecutive consistent evaluations before accepting
  double stable_translation_m = 0.5;  ///< "consistent": pose moved less than this ...
  double stable_yaw_deg = 2.0;        ///< ... and this
  double track_gate_m = 10.0;  ///< after acceptance, clusters this far from the track are ignored
  // --- states (docs/CONTRACTS.md 8.2)
  double track_gate_yaw_deg = 10.0;   ///< a re-verified pose turned more than this since the
                                      ///< last evaluation is a jump: LOST, then re-acquired
  double max_scan_gap_s = 2.0;        ///< no scan reached the map for this long: LOST
  double stale_after_s = 3.0;         ///< no supporting scan for this long: STALE (TF still valid)
  int lost_after_evaluations = 3;     ///< consecutive failed re-verifications (or evaluations in
                                      ///< which a clearly better match lies elsewhere): LOST
  int recheck_every_evaluations = 3;  ///< while tracking, the whole map is searched every N
                                      ///< evaluations for a better match elsewhere (0 = never)
  double better_elsewhere_margin_m2 = 0.05;  ///< "clearly better": score lower by this much
  /// Rotor and nacelle from the recent points (the last scans) instead of the accumulated map,
  /// when given: they turn with a yawing nacelle, and the map keeps every old orientation. The
  /// tower below the lowest blade tip (and the ground) still come from the map.
  bool rotor_from_recent = true;
  double recent_neighbourhood_m = 4.0;  ///< recent points this close (cells) to the candidate
  /// The accepted pose in the CURRENT odometry frame (refineOnCurrent): the map keeps the whole
  /// odometry-drift history, so a fit on it sits in the flight-averaged frame. When given the
  /// recent points, the pose the map gives is refined (x, y, yaw; z from the map's ground kept) on
  /// the recent points alone and that is the accepted pose, if they hold enough structure and the
  /// refinement moved it less than current_max_shift_m / current_max_shift_deg.
  bool track_current_frame = true;
  double current_min_height_m = 1.0;   ///< recent points lower above the tower foot are not used
  int current_min_tower_points = 15;   ///< tower inliers (any height) needed in the recent points
  double current_max_shift_m = 2.0;    ///< a larger horizontal correction is not used
  double current_max_shift_deg = 3.0;  ///< a larger yaw correction is not used
  /// The farm's position of the turbine (world frame, issue 18): candidates are searched nearest
  /// first, and a candidate whose footprint (or matched tower axis) lies farther than
  /// prior_radius_m from it is refused (Rejection::kFarFromPrior) before any ICP.
  bool prior_enabled = false;
  double prior_x_m = 0, prior_y_m = 0;  ///< tower foot in world [m]
  double prior_radius_m = 30.0;         ///< [m]
  double merge_gap_m = 4.0;        ///< clusters whose footprints are closer are also tried together
  double ground_ring_min_m = 1.0;  ///< tower-foot height: median of ground points between the tower
  double ground_ring_max_m = 15.0;  ///< ... surface + min and the axis + max (horizontal distance)
  int ground_min_points = 10;       ///< fewer ground points there: keep the ICP height
  double ground_max_correction_m = 3.0;  ///< larger disagreement with ICP: keep the ICP height
};

std::string validate(const MatcherConfig& cfg);

/// The matcher's state (docs/CONTRACTS.md 8.2; the numbers are TurbineMatch.state).
enum class MatchState : std::uint8_t {
  kSearching = 0,  ///< no candidate
  kCandidate = 1,  ///< a candidate passes the checks, not yet stable
  kTracking = 2,   ///< accepted, evidence fresh
  kStale = 3,      ///< accepted, no supporting scan for more than stale_after_s (TF still valid)
  kLost = 4,       ///< the accepted track was dropped: TF withdrawn, the whole map searched again
};
const char* toString(MatchState s);
inline bool isAccepted(MatchState s) {
  return s == MatchState::kTracking || s == MatchState::kStale;
}

/// Why a candidate was not plausible (the first failing check; `ClusterMatch::reason` has the
/// numbers).
enum class Rejection : std::uint8_t {
  kNone = 0,
  kTooFewPoints,
  kTallerThanTurbine,
  kTooLow,
  kWiderThanTurbine,
  kStructure,  ///< too little tower below the rotor, or the disc not seen far enough out
  kScore,
  kInliers,
  kFrontBackAmbiguous,
  kFarFromPrior,  ///< farther than prior_radius_m from the farm position (prior_enabled)
};
const char* toString(Rejection r);
/// The extent checks reject before any ICP runs.
inline bool rejectedBeforeIcp(Rejection r) {
  return r == Rejection::kTooFewPoints || r == Rejection::kTallerThanTurbine ||
         r == Rejection::kTooLow || r == Rejection::kWiderThanTurbine ||
         r == Rejection::kFarFromPrior;
}

/// Why an accepted track was dropped (state LOST).
enum class LostReason : std::uint8_t {
  kNone = 0,
  kScanGap,          ///< no scan reached the map for max_scan_gap_s
  kVerification,     ///< the track failed re-verification lost_after_evaluations times
  kJump,             ///< the re-verified pose moved past the tracking gate
  kBetterElsewhere,  ///< a clearly better match elsewhere in the map, lost_after_evaluations times
};
const char* toString(LostReason r);

/// Outcome of matching one cluster.
/// Median height of the ground points in a horizontal ring around (x, y); NaN if fewer than
/// min_points.
double groundHeightNear(const pcl::PointCloud<pcl::PointXYZ>& ground, double x, double y,
                        double r_min, double r_max, int min_points);

struct ClusterMatch {
  std::vector<int> cluster_indices;  ///< the cluster(s) this candidate is made of
  Pose4D T_world_turbine;
  double score_m2 = 1e9;
  double inlier_fraction = 0;
  double flipped_score_m2 = 1e9;
  std::size_t cluster_size = 0;
  bool plausible = false;  ///< passed every check (extent, structure, score, front/back)
  Rejection rejection = Rejection::kNone;  ///< the first failing check
  std::string reason;                      ///< why not plausible, with the numbers
  bool z_from_ground = false;              ///< the tower-foot height came from the ground points
};

/// One evaluation: the best match over all clusters, and the tracker's state after it.
struct Evaluation {
  bool have_match = false;
  ClusterMatch best;
  int candidates_evaluated = 0;
  int clusters_total = 0;
  bool accepted = false;   ///< the tracker's accepted pose is valid (TRACKING or STALE)
  Pose4D T_world_turbine;  ///< the accepted pose (valid when accepted)
  double accepted_score_m2 = 0;
  int stable_count = 0;
  MatchState state = MatchState::kSearching;
  LostReason lost_reason = LostReason::kNone;  ///< set in the evaluation that dropped the track
  bool new_evidence = false;    ///< this evaluation (at its map stamp) supports the accepted pose
  double evidence_stamp_s = 0;  ///< stamp of the newest scan that supports the accepted pose
  bool searched_globally = false;  ///< the whole map was searched (not only the track)
  /// refineOnCurrent in this evaluation: tried, used (the accepted pose is the refined one), the
  /// correction it made and, when not used, why.
  bool current_tried = false;
  bool current_used = false;
  double current_shift_m = 0, current_shift_deg = 0;
  std::string current_reason;
  std::string status;
};

/// Stages 5 + 6: scores clusters against the model and tracks the best match as the map grows.
class TurbineMatcher {
 public:
  /// Builds the matching model from cfg.turbine unless `model` (turbine frame, label = ModelPart)
  /// is given.
  explicit TurbineMatcher(const MatcherConfig& cfg,
                          pcl::PointCloud<pcl::PointXYZL>::ConstPtr model = nullptr);

  /// `cloud` holds the ground-free map points (world frame); `clusters` index into it.
  /// ground_z_hint: ground height at the turbine, NaN = take each cluster's lowest point.
  /// `ground` (optional): the removed ground points; the tower foot's height is taken from them.
  /// `map_stamp_s`: stamp of the newest scan in this map (the evidence stamp when it verifies).
  Evaluation evaluate(const pcl::PointCloud<pcl::PointXYZ>& cloud,
                      const std::vector<std::vector<int>>& clusters,
                      const pcl::PointCloud<pcl::PointXYZ>* ground = nullptr,
                      double map_stamp_s = 0.0,
                      const pcl::PointCloud<pcl::PointXYZ>* recent = nullptr);

  /// A candidate's points with everything at rotor height (above the lowest blade tip - 1 m)
  /// replaced by the recent points near it (see rotor_from_recent). Unchanged when the candidate
  /// has no points below that height.
  void withRecentRotor(const pcl::PointCloud<pcl::PointXYZ>& candidate,
                       const pcl::PointCloud<pcl::PointXYZ>& recent,
                       pcl::PointCloud<pcl::PointXYZ>* out) const;

  /// A scan with this stamp reached the map (the newest one counts).
  void noteScan(double stamp_s);
  /// Clock check between evaluations: no scan for max_scan_gap_s (against `now_s`) is LOST; an
  /// accepted track with no supporting scan for stale_after_s is STALE. Returns true when the
  /// state changed.
  bool checkClock(double now_s);
  MatchState state() const { return state_; }
  LostReason lostReason() const { return lost_reason_; }
  double evidenceStamp() const { return evidence_s_; }
  /// (stamp of the newest scan that reached the map) - evidence stamp [s]; 0 when not accepted.
  double evidenceAge() const;
  double newestScanStamp() const { return newest_scan_s_; }

  /// Matches one cluster (exposed for tests and the benchmark).
  ClusterMatch matchCluster(const pcl::PointCloud<pcl::PointXYZ>& cluster_points,
                            const Pose4D* track_hint,
                            const pcl::PointCloud<pcl::PointXYZ>* ground = nullptr) const;

  /// Initial T_world_turbine hypotheses for a cluster: the tower axis from the points below the
  /// rotor, the rotor axis from the principal horizontal direction of the points at rotor height
  /// (both front/back), plus yaw_hypotheses uniform yaws. ground_z NaN: from the cluster.
  std::vector<Pose4D> initialGuesses(
      const pcl::PointCloud<pcl::PointXYZ>& cluster, const pcl::PointCloud<pcl::PointXYZ>* ground,
      float ground_z = std::numeric_limits<float>::quiet_NaN()) const;

  /// Final refinement on the model's surfaces: each correspondence's target is the projection of
  /// the point onto the surface of the part its nearest model point belongs to (disc: its
  /// mid-plane; tower: the cone), so the swept slab is centred instead of floating inside the
  /// rotor_width-thick model disc. Still the closed-form 4-DoF step each iteration.
  Pose4D refineOnSurfaces(const pcl::PointCloud<pcl::PointXYZ>& source,
                          const Pose4D& T_model_source, int iterations = 10,
                          bool hold_z = false) const;

  /// Gauss-Newton on the point-to-surface distances (disc: to its mid-plane along the axis; tower:
  /// radially to the cone; nacelle and the rest: to the nearest model point), Huber-weighted
  /// (0.5 m), correspondences within icp.max_correspondence_end_m. Unlike refineOnSurfaces (whose
  /// point-to-projection steps move along a surface only by the share of the points constraining
  /// that direction), each step solves every direction at once: the few tower points fix the
  /// lateral position against the many disc points. `hold_z` keeps T_model_source.z.
  Pose4D alignToSurfaces(const pcl::PointCloud<pcl::PointXYZ>& source, const Pose4D& T_model_source,
                         int iterations = 10, bool hold_z = false) const;

  /// Result of refineOnCurrent.
  struct CurrentRefinement {
    bool used = false;  ///< `pose` is the refined one (else the input pose)
    Pose4D pose;
    double shift_m = 0, shift_deg = 0;  ///< refined - input, horizontal and yaw
    int points = 0, tower_points = 0, disc_sectors = 0;
    std::string reason;  ///< why not used
  };
  /// The pose as the LiDAR sees the turbine now: `T_world_turbine` (from the map) refined on the
  /// surfaces with the recent points alone (those more than current_min_height_m above the tower
  /// foot), z held (it comes from the ground). Used only when the recent points hold
  /// current_min_tower_points tower inliers and disc inliers beyond min_disc_radius_fraction R in
  /// min_disc_sectors sectors, and the correction is within current_max_shift_m /
  /// current_max_shift_deg.
  CurrentRefinement refineOnCurrent(const pcl::PointCloud<pcl::PointXYZ>& recent,
                                    const Pose4D& T_world_turbine) const;

  /// Replaces the 4-DoF ICP of the coarse, fine and flip stages (and the coarse ranking) by another
  /// aligner, for the benchmark's fair PCL baseline (pcl::IterativeClosestPoint with the same
  /// estimator). Everything else (gates, thinning, guesses, schedule, checks, tracking) is
  /// unchanged. `align` returns T_model_source; `rank` is the coarse stage's fitness [m^2].
  using AlignFn = std::function<Pose4D(const pcl::PointCloud<pcl::PointXYZ>& source,
                                       const Pose4D& initial_T_model_source, int max_iterations)>;
  using RankFn = std::function<double(const pcl::PointCloud<pcl::PointXYZ>& source,
                                      const Pose4D& T_model_source)>;
  void setAligner(AlignFn align, RankFn rank) {
    align_ = std::move(align);
    rank_ = std::move(rank);
  }
  const Icp4Dof& icp() const { return *icp_; }

  /// Back to SEARCHING with nothing known (a confirmed time jump).
  void reset();
  bool accepted() const { return accepted_; }
  const Pose4D& acceptedPose() const { return accepted_pose_; }
  pcl::PointCloud<pcl::PointXYZL>::ConstPtr model() const { return model_; }
  const MatcherConfig& config() const { return cfg_; }

 private:
  /// `nearest_at_pose` / `sq_at_pose` (optional): the exact nearest model points of `pts` at this
  /// pose and their squared distances, when the caller already has them (no second kd-tree pass).
  bool structureCheck(const pcl::PointCloud<pcl::PointXYZ>& pts, const Pose4D& T_world_turbine,
                      std::string* reason, const std::vector<int>* nearest_at_pose = nullptr,
                      const std::vector<float>* sq_at_pose = nullptr) const;
  /// Inliers on the tower between z_min and z_max (turbine frame) and the 12 disc sectors holding
  /// >= 3 inliers beyond min_disc_radius_fraction R (nearest / sq at the pose as for
  /// structureCheck).
  void countStructure(const pcl::PointCloud<pcl::PointXYZ>& pts, const Pose4D& T_world_turbine,
                      double tower_z_min, double tower_z_max, int* tower_points, int* sectors,
                      const std::vector<int>* nearest_at_pose = nullptr,
                      const std::vector<float>* sq_at_pose = nullptr) const;
  /// accepted_pose_ = refineOnCurrent(p) when possible (else p); fills ev's current_* fields.
  void setAcceptedPose(const Pose4D& p, const pcl::PointCloud<pcl::PointXYZ>* recent,
                       Evaluation* ev);
  /// Best candidate over the clusters; `hint` restricts to the track (gate) and seeds ICP.
  void search(const pcl::PointCloud<pcl::PointXYZ>& cloud,
              const std::vector<std::vector<int>>& clusters,
              const pcl::PointCloud<pcl::PointXYZ>* ground,
              const pcl::PointCloud<pcl::PointXYZ>* recent, const Pose4D* hint, Evaluation* ev,
              bool* have_plausible) const;
  void drop(LostReason why);
  // The jobs of evaluate(): re-verify an accepted track (and now and then search the whole map
  // for a clearly better match elsewhere), or acquire a candidate; then the status text.
  struct MapView;
  void verifyTrack(const MapView& map, const pcl::PointCloud<pcl::PointXYZ>* recent_points,
                   double map_stamp_s, Evaluation* ev, std::ostringstream* status);
  void recheckElsewhere(const MapView& map, Evaluation* ev, std::ostringstream* status);
  void acquire(const MapView& map, const pcl::PointCloud<pcl::PointXYZ>* recent_points,
               double map_stamp_s, Evaluation* ev);
  std::string statusOf(const Evaluation& ev) const;

  MatcherConfig cfg_;
  pcl::PointCloud<pcl::PointXYZL>::ConstPtr model_;
  std::unique_ptr<Icp4Dof> icp_;
  AlignFn align_;  ///< empty: icp_
  RankFn rank_;
  // tracker state
  bool have_candidate_ = false;
  Pose4D candidate_pose_;
  int stable_count_ = 0;
  bool accepted_ = false;
  Pose4D accepted_pose_;
  double accepted_score_ = 0;
  MatchState state_ = MatchState::kSearching;
  LostReason lost_reason_ = LostReason::kNone;
  double evidence_s_ = 0;          ///< stamp of the newest supporting scan
  double newest_scan_s_ = -1e300;  ///< stamp of the newest scan that reached the map
  int failed_verifications_ = 0;   ///< consecutive
  int better_elsewhere_ = 0;       ///< consecutive
  int evaluations_since_recheck_ = 0;
};

/// Downsamples to one point per voxel (first point wins) and then to at most max_points (even
/// stride).
void thinCloud(const pcl::PointCloud<pcl::PointXYZ>& in, double voxel_m, int max_points,
               pcl::PointCloud<pcl::PointXYZ>* out);

/// Smallest absolute difference of two angles [rad], in [0, pi].
double angleDiff(double a, double b);

}  // namespace turbine_matching
