// Per-stage microbenchmark (not a test): each hand-written stage against its PCL equivalent on
// identical inputs taken from a simulator bag (the map, ground-free cloud and turbine cluster at
// the end of the flight), thread CPU per repetition (p50 / p95 / max), and whether the outputs
// agree.
//
//   rosrun turbine_matching bench_stages --bag FILE.bag --config matching.yaml [--reps 15]
#include <pcl/filters/approximate_voxel_grid.h>
#include <pcl/filters/random_sample.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/octree/octree_pointcloud_voxelcentroid.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2/buffer_core.h>
#include <tf2_eigen/tf2_eigen.h>
#include <tf2_msgs/TFMessage.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "bag_tools.h"
#include "baselines.h"
#include "param_loader/strict_cli.h"
#include "turbine_matching/config_keys.h"
#include "yaml_source.h"

using namespace turbine_matching;
using bench::threadCpuMs;
using Cloud = pcl::PointCloud<pcl::PointXYZ>;

namespace {

using tools::YamlSource;

using tools::Dist;
using tools::distOf;

int g_reps = 15;
/// Evicts the caches (64 MiB touched) so no stage runs on data a previous repetition left hot: in
/// the pipeline every evaluation and scan finds its data cold.
void flushCaches() {
  static std::vector<char> junk(64 << 20);
  for (std::size_t i = 0; i < junk.size(); i += 64) junk[i] = char(junk[i] + 1);
}
/// Runs setup (untimed) + a cache flush + body (timed) g_reps times; prints one row.
Dist timeIt(const std::string& stage, const std::string& impl, const std::function<void()>& setup,
            const std::function<void()>& body, const std::string& same) {
  std::vector<double> ms;
  for (int r = 0; r < g_reps; ++r) {
    if (setup) setup();
    flushCaches();
    const double t0 = threadCpuMs();
    body();
    ms.push_back(threadCpuMs() - t0);
  }
  const Dist d = distOf(ms);
  std::printf("| %s | %s | %.2f | %.2f | %.2f | %s |\n", stage.c_str(), impl.c_str(), d.p50, d.p95,
              d.max, same.c_str());
  std::fflush(stdout);
  return d;
}

std::set<std::uint64_t> voxelKeys(const VoxelMap& ref, const Cloud& c) {
  std::set<std::uint64_t> out;
  for (const auto& p : c) {
    std::uint64_t k;
    if (ref.key(p.getVector3fMap(), &k)) out.insert(k);
  }
  return out;
}

std::string compareVoxels(const VoxelMap& ref, const Cloud& ours, const Cloud& other) {
  const auto a = voxelKeys(ref, ours), b = voxelKeys(ref, other);
  std::size_t common = 0;
  for (auto k : a) common += b.count(k);
  std::ostringstream s;
  s.precision(4);
  s << other.size() << " points, voxels in common with ours "
    << 100.0 * double(common) / double(std::max<std::size_t>(1, std::max(a.size(), b.size())))
    << " %";
  return s.str();
}

/// Partition equality: same clusters as sets of point indices.
std::string comparePartition(std::vector<std::vector<int>> a, std::vector<std::vector<int>> b) {
  for (auto& c : a) std::sort(c.begin(), c.end());
  for (auto& c : b) std::sort(c.begin(), c.end());
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  std::ostringstream s;
  s << b.size() << " clusters, " << (a == b ? "identical partition" : "DIFFERENT partition");
  return s.str();
}

struct Args {
  std::string bag, config;
};

/// The command line (strict flags, param_loader/strict_cli.h: '5x', 'nan', '0' are refused, not
/// read as 5); --reps sets g_reps. False with *status set: exit with it.
bool parseArgs(int argc, char** argv, Args* a, int* status) {
  static const char* kUsage =
      "usage: bench_stages --bag FILE.bag --config matching.yaml [--reps N]\n";
  try {
    namespace cli = param_loader::cli;
    cli::Args args(argc, argv);
    while (args.next()) {
      if (args.is("--bag"))
        a->bag = args.text();
      else if (args.is("--config"))
        a->config = args.text();
      else if (args.is("--reps"))
        g_reps = int(args.integer(1, 1000000));
      else
        args.unknown();
    }
    if (a->bag.empty() || a->config.empty())
      throw cli::UsageError("--bag and --config are required");
  } catch (const param_loader::cli::UsageError& e) {
    *status = param_loader::cli::usageError("bench_stages", e, kUsage);
    return false;
  }
  return true;
}

/// The pipeline sections of --config, then what the bag's truth file says (the points topic, the
/// frames, the turbine's size). False with *status set: exit with it.
bool loadConfig(const Args& a, PipelineConfig* cfg, std::string* topic, int* status) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(a.config);
  } catch (const YAML::Exception& e) {
    std::cerr << "bench_stages: cannot read --config " << a.config << ": " << e.what() << "\n";
    *status = 2;
    return false;
  }
  tools::PipelineSections sections(root);
  sections.load(cfg);
  const std::string errs = sections.errors();
  if (!errs.empty()) {
    std::cerr << "bench_stages: bad config " << a.config << ": " << errs << "\n";
    *status = 2;
    return false;
  }
  const std::string truth = a.bag.substr(0, a.bag.size() - 4) + ".truth.yaml";
  try {
    const YAML::Node t = YAML::LoadFile(truth);
    *topic = t["points_topic"].as<std::string>();
    tools::framesFromTruth(t, &cfg->registration);
    TurbineDimensions& d = cfg->matcher.turbine;
    if (t["hub_height"]) d.hub_height = t["hub_height"].as<double>();
    if (t["rotor_radius"]) d.rotor_radius = t["rotor_radius"].as<double>();
  } catch (const YAML::Exception&) {
  }
  return true;
}

/// The inputs: every scan of `topic` registered in the world frame as the map builder does (its
/// checks, conversion, poses, filter and de-skew), deduplicated only within 1 cm. False with
/// *status set when the bag cannot be read.
bool registeredScans(const std::string& bag_path, const std::string& topic,
                     const PipelineConfig& cfg, std::vector<Cloud>* scans_world, int* status) {
  rosbag::Bag bag;
  try {
    bag.open(bag_path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    std::cerr << "bench_stages: cannot open --bag " << bag_path << ": " << e.what() << "\n";
    *status = 1;
    return false;
  }
  tf2::BufferCore tfb(ros::Duration(1e6));
  tools::loadBagTf(bag, &tfb);
  ScanRegistrar reg(cfg.registration);
  for (const auto& m : rosbag::View(bag, rosbag::TopicQuery(topic))) {
    auto msg = m.instantiate<sensor_msgs::PointCloud2>();
    if (!msg) continue;
    ScanInput in;
    ScanResult r = reg.prepare(rawCloudOf(*msg), m.getTime().toSec(),
                               tools::bagTfLookup(tfb, msg->header.stamp), &in);
    if (!r.accepted()) continue;
    reg.commit(in, msg->header.stamp.toSec(), &r, false);  // the map below takes the points
    VoxelMapConfig one = cfg.registration.map;
    one.leaf_size_m = 0.01;
    VoxelMap tmp(one);
    tmp.insertScan(in, cfg.registration.filter);
    Cloud w;
    tmp.extract(&w);
    scans_world->push_back(w);
  }
  return true;
}

void printTableHead(const std::vector<Cloud>& scans_world, std::size_t period) {
  std::size_t raw = 0;
  for (const auto& s : scans_world) raw += s.size();
  std::printf(
      "inputs: %zu scans, %.0f registered points/scan; voxel stage = one evaluation period "
      "(the last %zu scans) on the map of the rest\n\n",
      scans_world.size(), double(raw) / double(scans_world.size()), period);
  std::printf(
      "| stage | implementation | CPU ms p50 | p95 | max | output |\n|---|---|---|---|---|---|\n");
}

// ================================================================= 1. voxel map
// Each voxel stage: the last `period` scans (one evaluation period) added to the map of the rest.

/// Ours: the incremental map, restored (untimed) to the map before the period. Returns its map.
Cloud benchOursVoxelMap(const VoxelMap& before, const std::vector<Cloud>& scans_world,
                        std::size_t period, const VoxelMapConfig& map_cfg) {
  const std::size_t n_scans = scans_world.size();
  Cloud ours_map;
  VoxelMap work(map_cfg);
  timeIt(
      "voxel map: 10 scans + extract", "ours (flat hash, incremental)", [&] { work = before; },
      [&] {
        for (std::size_t i = n_scans - period; i < n_scans; ++i)
          work.insertWorldPoints(scans_world[i]);
        work.extract(&ours_map);
      },
      "");
  std::printf("|  |  |  |  |  | %zu voxels |\n", ours_map.size());
  return ours_map;
}

/// pcl::VoxelGrid and pcl::ApproximateVoxelGrid over the previous map + the period's scans.
void benchPclVoxelGrids(const VoxelMap& before, const Cloud& before_map, const Cloud& ours_map,
                        const std::vector<Cloud>& scans_world, std::size_t period, float leaf) {
  const std::size_t n_scans = scans_world.size();
  Cloud::Ptr in(new Cloud);
  Cloud out;
  auto previous_map_and_period = [&] {
    *in = before_map;
    for (std::size_t i = n_scans - period; i < n_scans; ++i) *in += scans_world[i];
  };
  timeIt(
      "voxel map: 10 scans + extract", "pcl::VoxelGrid (previous map + 10 scans)",
      previous_map_and_period,
      [&] {
        pcl::VoxelGrid<pcl::PointXYZ> vg;
        vg.setLeafSize(leaf, leaf, leaf);
        vg.setInputCloud(in);
        vg.filter(out);
      },
      "");
  std::printf("|  |  |  |  |  | %s |\n", compareVoxels(before, ours_map, out).c_str());
  timeIt(
      "voxel map: 10 scans + extract", "pcl::ApproximateVoxelGrid (previous map + 10 scans)",
      previous_map_and_period,
      [&] {
        pcl::ApproximateVoxelGrid<pcl::PointXYZ> vg;
        vg.setLeafSize(leaf, leaf, leaf);
        vg.setInputCloud(in);
        vg.filter(out);
      },
      "");
  std::printf("|  |  |  |  |  | %s |\n", compareVoxels(before, ours_map, out).c_str());
}

/// The incremental octree: its state is rebuilt (untimed) from the map before the period.
void benchOctreeVoxelMap(const VoxelMap& before, const Cloud& before_map, const Cloud& ours_map,
                         const std::vector<Cloud>& scans_world, std::size_t period, float leaf) {
  const std::size_t n_scans = scans_world.size();
  std::unique_ptr<pcl::octree::OctreePointCloudVoxelCentroid<pcl::PointXYZ>> oct;
  Cloud::Ptr base_cloud(new Cloud(before_map));
  std::vector<Cloud::Ptr> chunks;
  for (std::size_t i = n_scans - period; i < n_scans; ++i)
    chunks.emplace_back(new Cloud(scans_world[i]));
  pcl::octree::OctreePointCloudVoxelCentroid<pcl::PointXYZ>::AlignedPointTVector centroids;
  timeIt(
      "voxel map: 10 scans + extract", "pcl::octree::OctreePointCloudVoxelCentroid (incremental)",
      [&] {
        oct = std::make_unique<pcl::octree::OctreePointCloudVoxelCentroid<pcl::PointXYZ>>(leaf);
        oct->defineBoundingBox(-1000, -1000, -200, 1000, 1000, 800);
        oct->setInputCloud(base_cloud);
        oct->addPointsFromInputCloud();
      },
      [&] {
        for (const auto& c : chunks)
          for (const auto& p : *c) oct->addPointToCloud(p, base_cloud);
        oct->getVoxelCentroids(centroids);
      },
      "");
  Cloud oc;
  for (const auto& p : centroids) oc.push_back(p);
  std::printf("|  |  |  |  |  | %s (octree voxels are aligned to its bounding box) |\n",
              compareVoxels(before, ours_map, oc).c_str());
}

/// All voxel rows; returns our map at the end of the flight (the input of the next stages).
Cloud benchVoxelMaps(const std::vector<Cloud>& scans_world, std::size_t period,
                     const VoxelMapConfig& map_cfg) {
  const std::size_t n_scans = scans_world.size();
  VoxelMap before(map_cfg);  // the map before the last period
  for (std::size_t i = 0; i + period < n_scans; ++i) before.insertWorldPoints(scans_world[i]);
  Cloud before_map;
  before.extract(&before_map);
  const Cloud ours_map = benchOursVoxelMap(before, scans_world, period, map_cfg);
  const float leaf = float(map_cfg.leaf_size_m);
  benchPclVoxelGrids(before, before_map, ours_map, scans_world, period, leaf);
  benchOctreeVoxelMap(before, before_map, ours_map, scans_world, period, leaf);
  return ours_map;
}

// ================================================================= 2. ground
/// The unit plane (normal up) of SACSegmentation's coefficients.
Eigen::Vector4f upwardUnitPlane(const pcl::ModelCoefficients& coeff) {
  Eigen::Vector4f pl(coeff.values[0], coeff.values[1], coeff.values[2], coeff.values[3]);
  pl /= pl.head<3>().norm();
  if (pl.z() < 0) pl = -pl;
  return pl;
}

/// pcl::SACSegmentation PERPENDICULAR_PLANE on a RandomSample of the map (`full` false, as
/// removeGround does) or on the whole map, + the split; compared with our plane.
void benchPclGround(const Cloud::Ptr& map, const GroundRemovalConfig& cfg, const GroundPlane& plane,
                    bool full) {
  pcl::ModelCoefficients coeff;
  pcl::PointIndices inl;
  Cloud free_pcl;
  timeIt(
      "ground (" + std::to_string(map->size()) + " points)",
      full ? "pcl::SACSegmentation PERPENDICULAR_PLANE (whole map) + split"
           : "pcl::RandomSample + SACSegmentation PERPENDICULAR_PLANE (optimized on the subset) "
             "+ split",
      nullptr,
      [&] {
        Cloud::Ptr sample(new Cloud);
        if (full) {
          sample = map;
        } else {
          pcl::RandomSample<pcl::PointXYZ> rs;
          rs.setInputCloud(map);
          rs.setSample(unsigned(cfg.sample_size));
          rs.setSeed(cfg.seed);
          rs.filter(*sample);
        }
        pcl::SACSegmentation<pcl::PointXYZ> seg;
        seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
        seg.setMethodType(pcl::SAC_RANSAC);
        seg.setAxis(Eigen::Vector3f::UnitZ());
        seg.setEpsAngle(cfg.max_slope_deg * M_PI / 180.0);
        seg.setDistanceThreshold(cfg.distance_threshold_m);
        seg.setMaxIterations(cfg.iterations);
        seg.setOptimizeCoefficients(true);
        seg.setInputCloud(sample);
        seg.segment(inl, coeff);
        free_pcl.clear();
        const Eigen::Vector4f pl = upwardUnitPlane(coeff);
        for (const auto& p : *map)
          if (pl.head<3>().dot(p.getVector3fMap()) + pl[3] > float(cfg.remove_below_m))
            free_pcl.push_back(p);
      },
      "");
  const Eigen::Vector4f pl = upwardUnitPlane(coeff);
  const double ang =
      std::acos(std::clamp(double(pl.head<3>().dot(plane.normal)), -1.0, 1.0)) * 180 / M_PI;
  // Height difference of the two planes under the turbine cluster's footprint (map centre).
  std::printf("|  |  |  |  |  | normal %.3f deg from ours, offset %.3f m, %zu free |\n", ang,
              std::abs(double(pl[3] - plane.d)), free_pcl.size());
}

/// The ground rows; *free_ours and *ground_ours: our split of the map (the next stages' input).
void benchGround(const Cloud::Ptr& map, const GroundRemovalConfig& cfg, Cloud* free_ours,
                 Cloud* ground_ours) {
  GroundPlane plane;
  timeIt(
      "ground (" + std::to_string(map->size()) + " points)",
      "shipped removeGround (= the PCL calls of the next row)", nullptr,
      [&] { plane = removeGround(*map, cfg, free_ours, ground_ours); }, "");
  std::printf("|  |  |  |  |  | slope %.3f deg, %zu ground / %zu free |\n", plane.slopeDeg(),
              ground_ours->size(), free_ours->size());
  for (int full = 0; full < 2; ++full) benchPclGround(map, cfg, plane, full != 0);
}

// ================================================================= 3. clusters
/// Ours against pcl::EuclideanClusterExtraction; returns our clusters (indices into free_cloud).
std::vector<std::vector<int>> benchClusters(const Cloud::Ptr& free_cloud,
                                            const ClusteringConfig& cfg) {
  std::vector<std::vector<int>> clusters_ours;
  timeIt(
      "clusters (" + std::to_string(free_cloud->size()) + " points)", "ours (hash grid)", nullptr,
      [&] { clusters_ours = euclideanClusters(*free_cloud, cfg); }, "");
  std::vector<pcl::PointIndices> found;
  timeIt(
      "clusters (" + std::to_string(free_cloud->size()) + " points)",
      "pcl::EuclideanClusterExtraction (kd-tree built inside)", nullptr,
      [&] {
        found.clear();
        pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
        auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
        ec.setClusterTolerance(cfg.tolerance_m);
        ec.setMinClusterSize(cfg.min_points);
        ec.setMaxClusterSize(cfg.max_points);
        ec.setSearchMethod(tree);
        ec.setInputCloud(free_cloud);
        ec.extract(found);
      },
      "");
  std::vector<std::vector<int>> pcl_clusters;
  for (const auto& c : found) pcl_clusters.emplace_back(c.indices.begin(), c.indices.end());
  std::printf("|  |  |  |  |  | %s |\n", comparePartition(clusters_ours, pcl_clusters).c_str());
  return clusters_ours;
}

// ================================================================= 4. nearest model point
/// Queries in the model frame: the fine cluster at the match, then 9 times displaced by up to the
/// first gate (ICP's range), seed 7.
std::vector<Eigen::Vector3f> nearestQueries(const Cloud& fine, const ClusterMatch& cm,
                                            const MatcherConfig& cfg) {
  std::vector<Eigen::Vector3f> queries;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-float(cfg.icp.max_correspondence_start_m),
                                          float(cfg.icp.max_correspondence_start_m));
  const Eigen::Isometry3f T = cm.T_world_turbine.inverse().isometry().cast<float>();
  for (int rep = 0; rep < 10; ++rep)
    for (const auto& p : fine)
      queries.push_back(T * p.getVector3fMap() +
                        (rep ? Eigen::Vector3f(u(rng), u(rng), u(rng)) : Eigen::Vector3f::Zero()));
  return queries;
}

pcl::PointXYZL modelPointAt(const Eigen::Vector3f& v) {
  pcl::PointXYZL q;
  q.x = v.x();
  q.y = v.y();
  q.z = v.z();
  return q;
}

/// How far the answers agree with the kd-tree's: our exact squared distances (`deferred` of
/// them asked the kd-tree), and the grid's nearest point and its extra distance.
void reportNearestAgreement(const Icp4Dof& icp, const std::vector<Eigen::Vector3f>& queries,
                            const std::vector<int>& grid_idx, const std::vector<int>& kd_idx,
                            const std::vector<float>& kd_d2, const std::vector<float>& ex_d2,
                            std::size_t deferred) {
  const auto& model = icp.target();
  std::size_t same_d2 = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) same_d2 += ex_d2[i] == kd_d2[i];
  std::printf(
      "|  |  |  |  |  | exact: the kd-tree's squared distance for %zu of %zu queries (%zu "
      "deferred to the kd-tree) |\n",
      same_d2, queries.size(), deferred);
  std::size_t same = 0;
  double worst = 0, sum_extra = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    if (grid_idx[i] < 0) continue;
    same += grid_idx[i] == kd_idx[i];
    const double dg = (model[std::size_t(grid_idx[i])].getVector3fMap() - queries[i]).norm();
    const double dk = (model[std::size_t(kd_idx[i])].getVector3fMap() - queries[i]).norm();
    worst = std::max(worst, dg - dk);
    sum_extra += dg - dk;
  }
  std::printf(
      "|  |  |  |  |  | grid = exact nearest for %.1f %% of queries; extra distance mean "
      "%.3f m, max %.3f m (bound: the cell diagonal, %.3f m) |\n",
      100.0 * double(same) / double(queries.size()), sum_extra / double(queries.size()), worst,
      std::sqrt(3.0) * icp.grid().resolution());
}

/// The nearest-point rows: ours (grid), the kd-tree, our exact search; the score's case (the
/// first `at_pose` queries); how far the answers agree; the kd-tree's build time.
void benchNearest(const Icp4Dof& icp, const std::vector<Eigen::Vector3f>& queries,
                  std::size_t at_pose) {
  const auto& model = icp.target();
  std::vector<int> grid_idx(queries.size()), kd_idx(queries.size());
  std::vector<float> kd_d2(queries.size());
  timeIt(
      "nearest model point (" + std::to_string(queries.size()) + " queries, " +
          std::to_string(model.size()) + " model points)",
      "ours (nearest-site grid, " + std::to_string(icp.grid().cells() * 4 / (1 << 20)) + " MiB)",
      nullptr,
      [&] {
        for (std::size_t i = 0; i < queries.size(); ++i)
          grid_idx[i] = icp.grid().nearest(queries[i]);
      },
      "");
  pcl::KdTreeFLANN<pcl::PointXYZL> tree;
  tree.setInputCloud(model.makeShared());
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  timeIt(
      "nearest model point", "pcl::KdTreeFLANN (exact)", nullptr,
      [&] {
        for (std::size_t i = 0; i < queries.size(); ++i) {
          tree.nearestKSearch(modelPointAt(queries[i]), 1, idx, d2);
          kd_idx[i] = idx[0];
          kd_d2[i] = d2[0];
        }
      },
      "");
  // The exact search the scores use (Icp4Dof::fitness): buckets within the grid's bound, the
  // kd-tree for queries farther than 1 m from the model.
  std::vector<float> ex_d2(queries.size());
  std::size_t deferred = 0;
  timeIt(
      "nearest model point", "ours exact (1 m buckets within the grid's bound; kd-tree beyond 1 m)",
      nullptr,
      [&] {
        deferred = 0;
        for (std::size_t i = 0; i < queries.size(); ++i) {
          int j;
          if (icp.exact().nearest(queries[i], &j, &ex_d2[i])) continue;
          ++deferred;
          icp.tree().nearestKSearch(modelPointAt(queries[i]), 1, idx, d2);
          ex_d2[i] = d2[0];
        }
      },
      "");
  const std::string score_case =
      "nearest model point, the score's case (" + std::to_string(at_pose) + " queries at the pose)";
  timeIt(
      score_case, "pcl::KdTreeFLANN (exact)", nullptr,
      [&] {
        for (std::size_t i = 0; i < at_pose; ++i)
          icp.tree().nearestKSearch(modelPointAt(queries[i]), 1, idx, d2);
      },
      "");
  timeIt(
      score_case, "ours exact", nullptr,
      [&] {
        for (std::size_t i = 0; i < at_pose; ++i) {
          int j;
          float sq;
          if (icp.exact().nearest(queries[i], &j, &sq)) continue;
          icp.tree().nearestKSearch(modelPointAt(queries[i]), 1, idx, d2);
        }
      },
      "");
  reportNearestAgreement(icp, queries, grid_idx, kd_idx, kd_d2, ex_d2, deferred);
  const double t0 = threadCpuMs();
  pcl::KdTreeFLANN<pcl::PointXYZL> t2;
  t2.setInputCloud(model.makeShared());
  std::printf("|  |  |  |  |  | kd-tree build: %.1f ms; grid build: measured at start-up |\n",
              threadCpuMs() - t0);
}

// ================================================================= 5. ICP (same guesses)
using Align = std::function<Pose4D(const Cloud&, const Pose4D&, int)>;
using Rank = std::function<double(const Cloud&, const Pose4D&)>;

/// The matcher's schedule with one ICP implementation: each guess aligned on the coarse cloud,
/// the best by `rank` refined on the fine cloud. Returns T_world_turbine.
Pose4D coarseFineSchedule(const std::vector<Pose4D>& guesses, const Cloud& coarse,
                          const Cloud& fine, const MatcherConfig& cfg, const Align& align,
                          const Rank& rank) {
  Pose4D best;
  double bf = 1e18;
  for (const Pose4D& g : guesses) {
    const Pose4D T = align(coarse, g.inverse(), cfg.coarse_iterations);
    const double f = rank(coarse, T);
    if (f < bf) {
      bf = f;
      best = T;
    }
  }
  return align(fine, best, cfg.icp.max_iterations).inverse();
}

/// Ours against pcl::IterativeClosestPoint with the same 4-DoF estimator, same guesses.
void benchIcp(const TurbineMatcher& matcher, const Cloud& cluster, const Cloud& fine,
              const Cloud& ground, const MatcherConfig& cfg) {
  const auto& icp = matcher.icp();
  const std::vector<Pose4D> guesses = matcher.initialGuesses(cluster, &ground);
  Cloud coarse;
  thinCloud(cluster, cfg.icp_voxel_m, cfg.coarse_max_points, &coarse);
  Pose4D p_ours, p_pcl;
  timeIt(
      "ICP: " + std::to_string(guesses.size()) + " coarse hypotheses (" +
          std::to_string(coarse.size()) + " pts) + fine (" + std::to_string(fine.size()) + " pts)",
      "ours (4-DoF, grid correspondences)", nullptr,
      [&] {
        p_ours = coarseFineSchedule(
            guesses, coarse, fine, cfg,
            [&](const Cloud& s, const Pose4D& i, int it) { return icp.align(s, i, nullptr, it); },
            [&](const Cloud& s, const Pose4D& T) { return icp.fitnessApprox(s, T); });
      },
      "");
  bench::PclIcp4Dof pcl_icp(icp.target(), cfg.icp);
  timeIt(
      "ICP", "pcl::IterativeClosestPoint + the 4-DoF estimator (kd-tree built once)", nullptr,
      [&] {
        p_pcl = coarseFineSchedule(
            guesses, coarse, fine, cfg,
            [&](const Cloud& s, const Pose4D& i, int it) { return pcl_icp.align(s, i, it); },
            [&](const Cloud& s, const Pose4D& T) { return pcl_icp.rank(s, T); });
      },
      "");
  std::printf(
      "|  |  |  |  |  | poses differ by %.3f m horizontally, %.3f m vertically, %.3f deg "
      "yaw; exact fitness ours %.4f / PCL %.4f m^2 |\n",
      std::hypot(p_ours.x - p_pcl.x, p_ours.y - p_pcl.y), std::abs(p_ours.z - p_pcl.z),
      angleDiff(p_ours.yaw, p_pcl.yaw) * 180 / M_PI,
      icp.fitness(fine, p_ours.inverse(), cfg.inlier_distance_m),
      icp.fitness(fine, p_pcl.inverse(), cfg.inlier_distance_m));
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  PipelineConfig cfg;
  std::string topic;
  std::vector<Cloud> scans_world;  // each scan's points after the filter, world frame
  int status = 0;
  if (!parseArgs(argc, argv, &args, &status) || !loadConfig(args, &cfg, &topic, &status) ||
      !registeredScans(args.bag, topic, cfg, &scans_world, &status))
    return status;
  const std::size_t period = 10;  // 10 Hz scans, one evaluation per second
  printTableHead(scans_world, period);

  Cloud::Ptr map(new Cloud(benchVoxelMaps(scans_world, period, cfg.registration.map)));
  Cloud free_ours, ground_ours;
  benchGround(map, cfg.ground, &free_ours, &ground_ours);
  Cloud::Ptr free_cloud(new Cloud(free_ours));
  const std::vector<std::vector<int>> clusters_ours = benchClusters(free_cloud, cfg.clustering);

  // The first cluster (the turbine) as the matcher sees it, matched once.
  TurbineMatcher matcher(cfg.matcher);
  Cloud cluster;
  for (int i : clusters_ours.at(0)) cluster.push_back((*free_cloud)[std::size_t(i)]);
  Cloud fine;
  thinCloud(cluster, cfg.matcher.icp_voxel_m, cfg.matcher.fine_max_points, &fine);
  const ClusterMatch cm = matcher.matchCluster(cluster, nullptr, &ground_ours);
  const std::vector<Eigen::Vector3f> queries = nearestQueries(fine, cm, cfg.matcher);
  // The scores' case: the fine cluster at the matched pose (the first fine.size() queries).
  benchNearest(matcher.icp(), queries, std::min(fine.size(), queries.size()));
  benchIcp(matcher, cluster, fine, ground_ours, cfg.matcher);
  return 0;
}
