#include "slam_frontend/localization/group_bundle_adjustment.h"

namespace dcslam {

GroupIndex IndexGroup(const Map& map, int group) {
  GroupIndex g;
  for (const auto& kf : map.Keyframes()) {
    if (map.FrameGroup(kf->submap_id()) != group) continue;
    g.index[kf->id()] = static_cast<uint32_t>(g.keyframes.size());
    g.keyframes.push_back(kf);
  }
  return g;
}

std::vector<std::pair<uint32_t, uint32_t>> SubMapTies(const Map& map,
                                                      const GroupIndex& g) {
  std::vector<std::pair<uint32_t, uint32_t>> ties;
  for (const SubMap& submap : map.submaps()) {
    if (!submap.has_anchor || !submap.registered) continue;
    const auto a = g.index.find(submap.anchor_keyframe_id);
    const auto b = g.index.find(submap.first_keyframe_id);
    if (a != g.index.end() && b != g.index.end()) {
      ties.emplace_back(a->second, b->second);
    }
  }
  return ties;
}

bool BundleAdjustFrameGroup(Map* map, int frame_group,
                            const BundleAdjusterOptions& options) {
  const GroupIndex g = IndexGroup(*map, frame_group);
  if (g.keyframes.size() < 2) return false;
  BundleProblem problem;
  for (const auto& kf : g.keyframes) {
    problem.cam_from_world.push_back(kf->cam_from_world);
    problem.pose_fixed.push_back(0);
  }
  problem.pose_fixed[0] = 1;  // The group's oldest keyframe holds the gauge.
  std::vector<std::shared_ptr<Landmark>> landmarks;
  std::vector<std::pair<Keyframe*, uint32_t>> observation_of;
  for (const auto& landmark : map->Landmarks()) {
    const uint32_t p = static_cast<uint32_t>(landmarks.size());
    size_t added = 0;
    for (const auto& [kf_id, obs] : landmark->observations()) {
      const auto it = g.index.find(kf_id);
      if (it == g.index.end()) continue;
      BundleProblem::Obs o;
      o.pose = it->second;
      o.point = p;
      o.obs = FeatureObservation(obs.keyframe->camera(),
                                 obs.keyframe->features(), obs.feature);
      problem.observations.push_back(o);
      observation_of.emplace_back(obs.keyframe, obs.feature);
      ++added;
    }
    if (added == 0) continue;
    landmarks.push_back(landmark);
    problem.points.push_back(landmark->position);
  }
  // Registered sub-maps without shared landmarks stay tied to their parent.
  for (const auto& [a, b] : SubMapTies(*map, g)) {
    BundleProblem::RelativePose tie;
    tie.pose_a = a;
    tie.pose_b = b;
    tie.b_from_a =
        problem.cam_from_world[b] * problem.cam_from_world[a].Inverse();
    tie.sqrt_information.setZero();
    tie.sqrt_information.diagonal() << Eigen::Vector3d::Constant(1.0 / 0.01),
        Eigen::Vector3d::Constant(1.0 / 0.02);
    problem.relative_poses.push_back(tie);
  }
  if (problem.observations.empty()) return false;
  std::vector<char> is_outlier;
  const StereoCamera camera = g.keyframes[0]->camera().pinhole;
  AdjustBundle(camera, options, &problem, &is_outlier);
  map->correction_epoch++;
  for (size_t i = 0; i < g.keyframes.size(); ++i) {
    g.keyframes[i]->cam_from_world = problem.cam_from_world[i];
  }
  for (size_t o = 0; o < is_outlier.size(); ++o) {
    if (!is_outlier[o]) continue;
    const auto [kf, feature] = observation_of[o];
    if (kf->landmark(feature) == landmarks[problem.observations[o].point]) {
      map->EraseObservation(kf, feature);
    }
  }
  for (size_t p = 0; p < landmarks.size(); ++p) {
    if (landmarks[p]->bad) continue;
    landmarks[p]->position = problem.points[p];
    landmarks[p]->UpdateNormalAndDepth();
  }
  return true;
}

}  // namespace dcslam
