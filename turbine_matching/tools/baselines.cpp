// The benchmark's comparators: see baselines.h. The one TU holding their PCL templates.
#include "baselines.h"

#include <pcl/common/transforms.h>
#include <pcl/filters/random_sample.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/transformation_estimation.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>
#include <ctime>

namespace turbine_matching {
namespace bench {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

double threadCpuMs() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

std::size_t oursMemoryBytes(const Pipeline& p, const PipelineResult& r) {
  const auto& icp = p.matcher().icp();
  std::size_t cluster_idx = 0;
  for (const auto& c : r.clusters) cluster_idx += c.size() * sizeof(int);
  return p.map().memoryBytes() + p.recent().memoryBytes() +
         (r.map.size() + r.ground_free.size() + r.ground_points.size() + r.recent_points) *
             sizeof(pcl::PointXYZ) +
         cluster_idx + icp.target().size() * sizeof(pcl::PointXYZL) +
         kdTreeBytes(icp.target().size()) + icp.grid().cells() * sizeof(int) +
         icp.exact().memoryBytes();
}

namespace {

/// The 4-DoF closed-form estimator (estimateRigid4Dof) as a PCL TransformationEstimation.
class TransformationEstimation4Dof
    : public pcl::registration::TransformationEstimation<pcl::PointXYZ, pcl::PointXYZ, float> {
 public:
  using Matrix4 = Eigen::Matrix4f;
  void estimateRigidTransformation(const Cloud& src, const Cloud& tgt, Matrix4& T) const override {
    std::vector<Eigen::Vector3d> s, d;
    for (std::size_t i = 0; i < src.size() && i < tgt.size(); ++i) push(src[i], tgt[i], &s, &d);
    solve(s, d, &T);
  }
  void estimateRigidTransformation(const Cloud& src, const pcl::Indices& is, const Cloud& tgt,
                                   Matrix4& T) const override {
    std::vector<Eigen::Vector3d> s, d;
    for (std::size_t i = 0; i < is.size() && i < tgt.size(); ++i)
      push(src[std::size_t(is[i])], tgt[i], &s, &d);
    solve(s, d, &T);
  }
  void estimateRigidTransformation(const Cloud& src, const pcl::Indices& is, const Cloud& tgt,
                                   const pcl::Indices& it, Matrix4& T) const override {
    std::vector<Eigen::Vector3d> s, d;
    for (std::size_t i = 0; i < is.size() && i < it.size(); ++i)
      push(src[std::size_t(is[i])], tgt[std::size_t(it[i])], &s, &d);
    solve(s, d, &T);
  }
  void estimateRigidTransformation(const Cloud& src, const Cloud& tgt,
                                   const pcl::Correspondences& c, Matrix4& T) const override {
    std::vector<Eigen::Vector3d> s, d;
    s.reserve(c.size());
    d.reserve(c.size());
    for (const auto& k : c)
      push(src[std::size_t(k.index_query)], tgt[std::size_t(k.index_match)], &s, &d);
    solve(s, d, &T);
  }

 private:
  static void push(const pcl::PointXYZ& a, const pcl::PointXYZ& b, std::vector<Eigen::Vector3d>* s,
                   std::vector<Eigen::Vector3d>* d) {
    s->emplace_back(a.x, a.y, a.z);
    d->emplace_back(b.x, b.y, b.z);
  }
  static void solve(const std::vector<Eigen::Vector3d>& s, const std::vector<Eigen::Vector3d>& d,
                    Matrix4* T) {
    Pose4D P;
    if (!estimateRigid4Dof(s, d, &P)) {
      T->setIdentity();
      return;
    }
    *T = P.isometry().matrix().cast<float>();
  }
};

}  // namespace

// ================================================================= PCL ICP with the 4-DoF
// estimator
struct PclIcp4Dof::Impl {
  IcpConfig cfg;
  Cloud::Ptr model{new Cloud}, source{new Cloud};
  pcl::search::KdTree<pcl::PointXYZ>::Ptr tree{new pcl::search::KdTree<pcl::PointXYZ>};
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ, float> icp;
};

PclIcp4Dof::PclIcp4Dof(const pcl::PointCloud<pcl::PointXYZL>& model, const IcpConfig& cfg)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.cfg = cfg;
  for (const auto& q : model) m.model->push_back(pcl::PointXYZ(q.x, q.y, q.z));
  m.tree->setInputCloud(m.model);  // built once, shared by every alignment
  m.icp.setInputTarget(m.model);
  m.icp.setSearchMethodTarget(m.tree, true);
  m.icp.setTransformationEstimation(std::make_shared<TransformationEstimation4Dof>());
  m.icp.setTransformationEpsilon(cfg.translation_epsilon_m * cfg.translation_epsilon_m);  // m^2
  m.icp.setTransformationRotationEpsilon(std::cos(cfg.yaw_epsilon_rad));
}
PclIcp4Dof::~PclIcp4Dof() = default;

std::size_t PclIcp4Dof::memoryBytes() const {
  return impl_->model->size() * sizeof(pcl::PointXYZ) + kdTreeBytes(impl_->model->size());
}

Pose4D PclIcp4Dof::align(const Cloud& src, const Pose4D& init, int iters) {
  Impl& m = *impl_;
  *m.source = src;
  m.icp.setInputSource(m.source);
  const IcpConfig& c = m.cfg;
  const int shrink = std::max(1, iters / 2);
  const int steps[4] = {std::max(1, shrink / 3), std::max(1, shrink / 3),
                        std::max(1, shrink - 2 * (shrink / 3)), std::max(1, iters - shrink)};
  Eigen::Matrix4f T = init.isometry().matrix().cast<float>();
  Cloud aligned;
  for (int k = 0; k < 4; ++k) {
    const double a = std::min(1.0, k / 3.0);
    m.icp.setMaxCorrespondenceDistance(
        c.max_correspondence_start_m *
        std::pow(c.max_correspondence_end_m / c.max_correspondence_start_m, a));
    m.icp.setMaximumIterations(steps[k]);
    m.icp.align(aligned, T);
    T = m.icp.getFinalTransformation();
  }
  return Pose4D::fromIsometry(Eigen::Isometry3d(T.cast<double>()));
}

double PclIcp4Dof::rank(const Cloud& src, const Pose4D& T) const {
  if (src.empty()) return 1e9;
  const float far2 =
      float(impl_->cfg.max_correspondence_start_m * impl_->cfg.max_correspondence_start_m);
  const Eigen::Isometry3f M = T.isometry().cast<float>();
  pcl::Indices idx(1);
  std::vector<float> d2(1);
  double sum = 0;
  for (const auto& p : src) {
    const Eigen::Vector3f q = M * p.getVector3fMap();
    const pcl::PointXYZ pq(q.x(), q.y(), q.z());
    sum += impl_->tree->nearestKSearch(pq, 1, idx, d2) < 1 ? far2 : std::min(far2, d2[0]);
  }
  return sum / double(src.size());
}

namespace {

/// Same per-point filter and de-skew as VoxelMap::insertScan (its 32 time bins), points only.
void registerScan(const ScanInput& scan, const ScanFilterConfig& f, Cloud* world) {
  const auto& pts = *scan.points;
  const bool have_time = scan.point_time_s != nullptr && scan.point_time_s->size() == pts.size();
  const float span = scan.time_end_s - scan.time_start_s;
  const bool deskew = have_time && span > 0.f;
  const float min_r2 = float(f.min_range_m * f.min_range_m);
  const float max_r2 = float(f.max_range_m * f.max_range_m);
  constexpr int kBins = 32;
  Eigen::Isometry3f poses[kBins];
  if (deskew) {
    const Eigen::Quaternionf q0(scan.T_world_sensor_start.linear());
    const Eigen::Quaternionf q1(scan.T_world_sensor_end.linear());
    for (int b = 0; b < kBins; ++b) {
      const float a = (float(b) + 0.5f) / float(kBins);
      poses[b].setIdentity();
      poses[b].linear() = q0.slerp(a, q1).toRotationMatrix();
      poses[b].translation() = (1.f - a) * scan.T_world_sensor_start.translation() +
                               a * scan.T_world_sensor_end.translation();
    }
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const pcl::PointXYZ& p = pts[i];
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) ||
        (p.x == 0.f && p.y == 0.f && p.z == 0.f))
      continue;
    const Eigen::Vector3f ps(p.x, p.y, p.z);
    const float r2 = ps.squaredNorm();
    if (r2 < min_r2 || r2 > max_r2) continue;
    const Eigen::Vector3f pb = scan.T_body_sensor * ps;
    if ((pb.array() >= f.self_box_min_m.array()).all() &&
        (pb.array() <= f.self_box_max_m.array()).all())
      continue;
    // Points outside the scan's time span are dropped, as VoxelMap::insertScan does (never
    // clamped).
    if (have_time && !std::isfinite((*scan.point_time_s)[i])) continue;
    Eigen::Vector3f pw = scan.T_world_sensor_start * ps;
    if (deskew) {
      const float a = ((*scan.point_time_s)[i] - scan.time_start_s) / span;
      if (!(a >= -1e-4f && a <= 1.0001f)) continue;
      pw = poses[std::min(kBins - 1, std::max(0, int(a * kBins)))] * ps;
    }
    world->push_back(pcl::PointXYZ(pw.x(), pw.y(), pw.z()));
  }
}

// ================================================================= fair
class FairBaseline : public BenchPipeline {
 public:
  explicit FairBaseline(const PipelineConfig& cfg) : cfg_(cfg), matcher_(cfg.matcher) {
    icp_ = std::make_unique<PclIcp4Dof>(*matcher_.model(), cfg_.matcher.icp);
    matcher_.setAligner([this](const Cloud& src, const Pose4D& init,
                               int iters) { return icp_->align(src, init, iters); },
                        [this](const Cloud& src, const Pose4D& T) { return icp_->rank(src, T); });
  }

  void addScan(const ScanInput& scan, double) override {
    registerScan(scan, cfg_.registration.filter, pending_.get());
    sensor_ = scan.T_world_sensor_start.translation();
  }

  void evaluate(double stamp_s, EvalOut* out, StageMs* ms) override {
    const double t0 = threadCpuMs();
    // Map: VoxelGrid over the previous map and the points since, at the evaluation rate; then the
    // same distance bound as ours (max_distance_m from the sensor).
    *pending_ += *map_;
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    const float leaf = float(cfg_.registration.map.leaf_size_m);
    vg.setLeafSize(leaf, leaf, leaf);
    vg.setInputCloud(pending_);
    Cloud::Ptr voxels(new Cloud);
    vg.filter(*voxels);
    map_.reset(new Cloud);
    map_->reserve(voxels->size());
    const float max_d2 =
        float(cfg_.registration.map.max_distance_m * cfg_.registration.map.max_distance_m);
    for (const auto& p : *voxels)
      if ((p.getVector3fMap() - sensor_).squaredNorm() <= max_d2) map_->push_back(p);
    pending_.reset(new Cloud);
    const double t1 = threadCpuMs();
    // Ground: RANSAC on the same random subset size, perpendicular-plane model with the slope
    // limit, least-squares refit (optimize coefficients), then the same height rule.
    Cloud::Ptr sample(new Cloud);
    pcl::RandomSample<pcl::PointXYZ> rs;
    rs.setInputCloud(map_);
    rs.setSample(unsigned(cfg_.ground.sample_size));
    rs.setSeed(cfg_.ground.seed);
    rs.filter(*sample);
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setAxis(Eigen::Vector3f::UnitZ());
    seg.setEpsAngle(cfg_.ground.max_slope_deg * M_PI / 180.0);
    seg.setDistanceThreshold(cfg_.ground.distance_threshold_m);
    seg.setMaxIterations(cfg_.ground.iterations);
    seg.setOptimizeCoefficients(true);
    seg.setInputCloud(sample);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coeff;
    seg.segment(inliers, coeff);
    free_.reset(new Cloud);
    ground_.reset(new Cloud);
    const bool found = coeff.values.size() == 4 && inliers.indices.size() * map_->size() >=
                                                       std::size_t(cfg_.ground.min_inliers) *
                                                           std::max<std::size_t>(1, sample->size());
    Eigen::Vector4f plane = Eigen::Vector4f::Zero();
    if (found) {
      plane = Eigen::Vector4f(coeff.values[0], coeff.values[1], coeff.values[2], coeff.values[3]);
      plane /= plane.head<3>().norm();
      if (plane.z() < 0) plane = -plane;
    }
    const float cut = float(cfg_.ground.remove_below_m);
    for (const auto& p : *map_) {
      if (found && plane.head<3>().dot(p.getVector3fMap()) + plane[3] <= cut)
        ground_->push_back(p);
      else
        free_->push_back(p);
    }
    const double t2 = threadCpuMs();
    // Clusters: EuclideanClusterExtraction on a kd-tree.
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    ec.setClusterTolerance(cfg_.clustering.tolerance_m);
    ec.setMinClusterSize(cfg_.clustering.min_points);
    ec.setMaxClusterSize(cfg_.clustering.max_points);
    ec.setSearchMethod(tree);
    ec.setInputCloud(free_);
    std::vector<pcl::PointIndices> found_clusters;
    ec.extract(found_clusters);
    std::vector<std::vector<int>> clusters;
    for (const auto& c : found_clusters) clusters.emplace_back(c.indices.begin(), c.indices.end());
    tree_points_ = free_->size();
    const double t3 = threadCpuMs();
    const Evaluation ev = matcher_.evaluate(*free_, clusters, ground_.get(), stamp_s);
    const double t4 = threadCpuMs();
    out->accepted = ev.accepted;
    out->pose = ev.T_world_turbine;
    out->score_m2 = ev.have_match ? ev.best.score_m2 : 0;
    out->status = ev.status;
    out->map_points = map_->size();
    out->free_points = free_->size();
    out->clusters = clusters.size();
    ms->map = t1 - t0;
    ms->ground = t2 - t1;
    ms->cluster = t3 - t2;
    ms->match = t4 - t3;
  }

  std::size_t memoryBytes() const override {
    const auto& icp = matcher_.icp();  // the matcher's own kd-tree and grid (surface refinement)
    return (map_->size() + pending_->size() + free_->size() + ground_->size()) *
               sizeof(pcl::PointXYZ) +
           kdTreeBytes(tree_points_) + icp_->memoryBytes() +
           icp.target().size() * sizeof(pcl::PointXYZL) + kdTreeBytes(icp.target().size()) +
           icp.grid().cells() * sizeof(int);
  }

 private:
  PipelineConfig cfg_;
  TurbineMatcher matcher_;
  Cloud::Ptr map_{new Cloud}, pending_{new Cloud}, free_{new Cloud}, ground_{new Cloud};
  std::unique_ptr<PclIcp4Dof> icp_;
  Eigen::Vector3f sensor_ = Eigen::Vector3f::Zero();
  std::size_t tree_points_ = 0;
};

// ================================================================= naive (the old "baseline")
class NaiveBaseline : public BenchPipeline {
 public:
  explicit NaiveBaseline(const PipelineConfig& cfg) : cfg_(cfg), matcher_(cfg.matcher) {}
  void addScan(const ScanInput& scan, double) override {
    Cloud valid, world;
    removeInvalidPoints(*scan.points, &valid);
    Cloud ranged;
    for (const auto& p : valid) {
      const float r = p.getVector3fMap().norm();
      if (r >= cfg_.registration.filter.min_range_m && r <= cfg_.registration.filter.max_range_m)
        ranged.push_back(p);
    }
    pcl::transformPointCloud(ranged, world, scan.T_world_sensor_start.matrix());
    *map_ += world;
    pcl::VoxelGrid<pcl::PointXYZ> vg;
    vg.setInputCloud(map_);
    const float leaf = float(cfg_.registration.map.leaf_size_m);
    vg.setLeafSize(leaf, leaf, leaf);
    Cloud::Ptr filtered(new Cloud);
    vg.filter(*filtered);
    map_ = filtered;
  }
  std::size_t memoryBytes() const override {
    return map_->size() * sizeof(pcl::PointXYZ) + kdTreeBytes(tree_points_) +
           matcher_.model()->size() * sizeof(pcl::PointXYZ) + kdTreeBytes(matcher_.model()->size());
  }
  void evaluate(double, EvalOut* out, StageMs* ms) override {
    const double t0 = threadCpuMs();
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(cfg_.ground.distance_threshold_m);
    seg.setMaxIterations(cfg_.ground.iterations);
    seg.setInputCloud(map_);
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coeff;
    seg.segment(inliers, coeff);
    Cloud::Ptr free(new Cloud), ground(new Cloud);
    std::vector<bool> is_ground(map_->size(), false);
    for (int i : inliers.indices) is_ground[std::size_t(i)] = true;
    for (std::size_t i = 0; i < map_->size(); ++i)
      ((is_ground[i]) ? ground : free)->push_back((*map_)[i]);
    const double t1 = threadCpuMs();
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
    ec.setClusterTolerance(cfg_.clustering.tolerance_m);
    ec.setMinClusterSize(cfg_.clustering.min_points);
    ec.setMaxClusterSize(cfg_.clustering.max_points);
    ec.setSearchMethod(tree);
    ec.setInputCloud(free);
    std::vector<pcl::PointIndices> clusters;
    ec.extract(clusters);
    tree_points_ = free->size();
    const double t2 = threadCpuMs();
    Cloud::Ptr model(new Cloud);
    for (const auto& q : *matcher_.model()) model->push_back(pcl::PointXYZ(q.x, q.y, q.z));
    double best = 1e18;
    Pose4D best_pose;
    for (const auto& c : clusters) {
      Cloud::Ptr pts(new Cloud);
      for (int i : c.indices) pts->push_back((*free)[std::size_t(i)]);
      for (const Pose4D& g : matcher_.initialGuesses(*pts, ground.get())) {
        pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
        icp.setInputSource(pts);
        icp.setInputTarget(model);
        icp.setMaxCorrespondenceDistance(cfg_.matcher.icp.max_correspondence_start_m);
        icp.setMaximumIterations(cfg_.matcher.icp.max_iterations);
        Cloud aligned;
        icp.align(aligned, g.inverse().isometry().matrix().cast<float>());
        const double f = icp.getFitnessScore();
        if (f < best) {
          best = f;
          best_pose =
              Pose4D::fromIsometry(Eigen::Isometry3d(icp.getFinalTransformation().cast<double>()))
                  .inverse();
        }
      }
    }
    if (best < cfg_.matcher.max_score_m2) {
      const bool consistent =
          have_ &&
          std::hypot(best_pose.x - cand_.x, best_pose.y - cand_.y) <
              cfg_.matcher.stable_translation_m &&
          angleDiff(best_pose.yaw, cand_.yaw) < cfg_.matcher.stable_yaw_deg * M_PI / 180;
      stable_ = consistent ? stable_ + 1 : 1;
      cand_ = best_pose;
      have_ = true;
      if (stable_ >= cfg_.matcher.stable_evaluations) {
        accepted_ = true;
        accepted_pose_ = best_pose;
      }
    } else {
      stable_ = 0;
      have_ = false;
    }
    const double t3 = threadCpuMs();
    out->accepted = accepted_;
    out->pose = accepted_pose_;
    out->score_m2 = best;
    out->status = accepted_ ? "accepted" : "searching";
    out->map_points = map_->size();
    out->free_points = free->size();
    out->clusters = clusters.size();
    ms->map = 0;  // the naive map is re-filtered on every scan (registration)
    ms->ground = t1 - t0;
    ms->cluster = t2 - t1;
    ms->match = t3 - t2;
  }

 private:
  PipelineConfig cfg_;
  TurbineMatcher matcher_;
  Cloud::Ptr map_{new Cloud};
  bool have_ = false, accepted_ = false;
  int stable_ = 0;
  Pose4D cand_, accepted_pose_;
  std::size_t tree_points_ = 0;
};

}  // namespace

std::unique_ptr<BenchPipeline> makeFairBaseline(const PipelineConfig& cfg) {
  return std::make_unique<FairBaseline>(cfg);
}
std::unique_ptr<BenchPipeline> makeNaiveBaseline(const PipelineConfig& cfg) {
  return std::make_unique<NaiveBaseline>(cfg);
}

}  // namespace bench
}  // namespace turbine_matching
