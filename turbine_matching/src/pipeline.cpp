#include "turbine_matching/pipeline.h"

#include <ctime>
#include <sstream>

namespace turbine_matching {

std::string validate(const PipelineConfig& c) {
  std::ostringstream e;
  e << validate(c.filter) << validate(c.map) << validate(c.ground) << validate(c.clustering)
    << validate(c.matcher);
  if (!(c.evaluation_period_s >= 0.0)) e << "evaluation_period_s must be >= 0; ";
  if (!(c.time_jump_back_s > 0.0)) e << "time_jump_back_s must be > 0; ";
  return e.str();
}

Pipeline::Pipeline(const PipelineConfig& cfg, pcl::PointCloud<pcl::PointXYZL>::ConstPtr model)
    : cfg_(cfg), map_(cfg.map), matcher_(cfg.matcher, std::move(model)) {}

void Pipeline::reset() {
  map_.clear();
  matcher_.reset();
  last_stamp_ = -1e300;
  last_eval_ = -1e300;
}

bool Pipeline::addScan(const ScanInput& scan, double stamp_s, ScanStats* stats) {
  bool ok = true;
  if (stamp_s < last_stamp_ - cfg_.time_jump_back_s) {
    reset();
    ok = false;
  }
  last_stamp_ = stamp_s;
  const ScanStats st = map_.insertScan(scan, cfg_.filter);
  if (stats) *stats = st;
  return ok;
}

bool Pipeline::evaluationDue(double stamp_s) const {
  return stamp_s - last_eval_ >= cfg_.evaluation_period_s;
}

void Pipeline::evaluate(double stamp_s, PipelineResult* out) {
  // Thread CPU time, not wall time (the machine may be loaded by other processes).
  auto now = [] {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
  };
  auto ms = [](double a, double b) { return b - a; };
  last_eval_ = stamp_s;
  const auto t0 = now();
  map_.extract(&out->map);
  const auto t1 = now();
  out->ground = removeGround(out->map, cfg_.ground, &out->ground_free, &out->ground_points);
  const auto t2 = now();
  out->clusters = euclideanClusters(out->ground_free, cfg_.clustering);
  const auto t3 = now();
  out->evaluation = matcher_.evaluate(out->ground_free, out->clusters, &out->ground_points);
  const auto t4 = now();
  out->ms_extract = ms(t0, t1);
  out->ms_ground = ms(t1, t2);
  out->ms_cluster = ms(t2, t3);
  out->ms_match = ms(t3, t4);
}

}  // namespace turbine_matching
