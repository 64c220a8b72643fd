// Parameter names of every pipeline stage, shared by the ROS loader (nodelets) and the YAML loader
// (offline tools): templated on the source, which provides get(key, T*) and check(msg).
// ROS-free. Keys are relative to the stage's section/namespace; units are in config/matching.yaml.
#pragma once

#include <turbine_description/load.h>

#include "turbine_matching/pipeline.h"

namespace turbine_matching {

template <typename Src>
void loadFilter(Src& p, ScanFilterConfig* c) {
  p.get("filter/min_range_m", &c->min_range_m);
  p.get("filter/max_range_m", &c->max_range_m);
  p.get("filter/self_box_min_m", &c->self_box_min_m);
  p.get("filter/self_box_max_m", &c->self_box_max_m);
}
template <typename Src>
void loadMap(Src& p, VoxelMapConfig* c) {
  p.get("map/leaf_size_m", &c->leaf_size_m);
  p.get("map/max_distance_m", &c->max_distance_m);
  p.get("map/max_voxels", &c->max_voxels);
  p.get("map/max_points_per_voxel", &c->max_points_per_voxel);
  p.get("map/prune_every_scans", &c->prune_every_scans);
}
template <typename Src>
void loadGround(Src& p, GroundRemovalConfig* c) {
  p.get("ground/distance_threshold_m", &c->distance_threshold_m);
  p.get("ground/max_slope_deg", &c->max_slope_deg);
  p.get("ground/remove_below_m", &c->remove_below_m);
  p.get("ground/iterations", &c->iterations);
  p.get("ground/sample_size", &c->sample_size);
  p.get("ground/min_inliers", &c->min_inliers);
  p.get("ground/seed", &c->seed);
}
template <typename Src>
void loadClustering(Src& p, ClusteringConfig* c) {
  p.get("clustering/tolerance_m", &c->tolerance_m);
  p.get("clustering/min_points", &c->min_points);
  p.get("clustering/max_points", &c->max_points);
}
/// The matcher's turbine: every dimension under `turbine/` (the launch files load it from
/// turbine_description's config/turbines/*.yaml or the farm file). The offline tools take the
/// dimensions from the bag's truth file instead and do not call this.
template <typename Src>
void loadMatcherTurbine(Src& p, MatcherConfig* c) {
  turbine_description::loadDimensions(p, "turbine/", &c->turbine);
}
template <typename Src>
void loadMatcher(Src& p, MatcherConfig* c) {
  p.get("model_with_nacelle", &c->turbine.with_nacelle);
  p.get("model_spacing_m", &c->model_spacing_m);
  p.get("icp_voxel_m", &c->icp_voxel_m);
  p.get("coarse_max_points", &c->coarse_max_points);
  p.get("fine_max_points", &c->fine_max_points);
  p.get("yaw_hypotheses", &c->yaw_hypotheses);
  p.get("coarse_iterations", &c->coarse_iterations);
  p.get("icp/max_iterations", &c->icp.max_iterations);
  p.get("icp/max_correspondence_start_m", &c->icp.max_correspondence_start_m);
  p.get("icp/max_correspondence_end_m", &c->icp.max_correspondence_end_m);
  p.get("acceptance/max_score_m2", &c->max_score_m2);
  p.get("acceptance/inlier_distance_m", &c->inlier_distance_m);
  p.get("acceptance/min_inlier_fraction", &c->min_inlier_fraction);
  p.get("acceptance/min_front_back_margin_m2", &c->min_front_back_margin_m2);
  p.get("acceptance/min_disc_radius_fraction", &c->min_disc_radius_fraction);
  p.get("acceptance/min_disc_sectors", &c->min_disc_sectors);
  p.get("acceptance/min_tower_points", &c->min_tower_points);
  p.get("acceptance/extent_margin_m", &c->extent_margin_m);
  p.get("acceptance/stable_evaluations", &c->stable_evaluations);
  p.get("acceptance/stable_translation_m", &c->stable_translation_m);
  p.get("acceptance/stable_yaw_deg", &c->stable_yaw_deg);
  p.get("acceptance/track_gate_m", &c->track_gate_m);
  p.get("states/track_gate_yaw_deg", &c->track_gate_yaw_deg);
  p.get("states/max_scan_gap_s", &c->max_scan_gap_s);
  p.get("states/stale_after_s", &c->stale_after_s);
  p.get("states/lost_after_evaluations", &c->lost_after_evaluations);
  p.get("states/recheck_every_evaluations", &c->recheck_every_evaluations);
  p.get("states/better_elsewhere_margin_m2", &c->better_elsewhere_margin_m2);
  p.get("rotor_from_recent", &c->rotor_from_recent);
  p.get("recent_neighbourhood_m", &c->recent_neighbourhood_m);
  p.get("current_frame/enabled", &c->track_current_frame);
  p.get("current_frame/min_height_m", &c->current_min_height_m);
  p.get("current_frame/min_tower_points", &c->current_min_tower_points);
  p.get("current_frame/max_shift_m", &c->current_max_shift_m);
  p.get("current_frame/max_shift_deg", &c->current_max_shift_deg);
  p.get("prior/enabled", &c->prior_enabled);
  p.get("prior/x_m", &c->prior_x_m);
  p.get("prior/y_m", &c->prior_y_m);
  p.get("prior/radius_m", &c->prior_radius_m);
  p.get("merge_gap_m", &c->merge_gap_m);
  p.get("ground_ring_min_m", &c->ground_ring_min_m);
  p.get("ground_ring_max_m", &c->ground_ring_max_m);
  p.get("ground_min_points", &c->ground_min_points);
  p.get("ground_max_correction_m", &c->ground_max_correction_m);
}

}  // namespace turbine_matching
