// Essential-graph optimization and global BA of LoopCloser.
#include <numeric>
#include <unordered_map>

#include "slam_frontend/localization/loop_closer.h"

namespace dcslam {
namespace {

// Keyframes of a frame group, ordered by id, with their index.
struct GroupIndex {
  std::vector<std::shared_ptr<Keyframe>> keyframes;
  std::unordered_map<uint64_t, uint32_t> index;
};

GroupIndex IndexGroup(const Map& map, int group) {
  GroupIndex g;
  for (const auto& kf : map.Keyframes()) {
    if (map.FrameGroup(kf->submap_id()) != group) continue;
    g.index[kf->id()] = static_cast<uint32_t>(g.keyframes.size());
    g.keyframes.push_back(kf);
  }
  return g;
}

// Registered sub-maps are tied to their parent's last keyframe by the
// constant-velocity bridge: (anchor index, first keyframe index).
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

// Fixes one pose in every connected component that has no fixed pose.
void FixComponents(size_t n,
                   const std::vector<std::pair<uint32_t, uint32_t>>& links,
                   std::vector<char>* fixed) {
  std::vector<uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  for (const auto& [a, b] : links) parent[find(a)] = find(b);
  std::vector<char> component_fixed(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if ((*fixed)[i]) component_fixed[find(i)] = 1;
  }
  for (size_t i = 0; i < n; ++i) {
    const uint32_t root = find(i);
    if (!component_fixed[root]) {
      (*fixed)[i] = 1;
      component_fixed[root] = 1;
    }
  }
}

}  // namespace

void LoopCloser::OptimizeEssentialGraph(
    int frame_group, Keyframe* fixed_keyframe,
    const std::map<uint64_t, Rigid3d>& original,
    const std::map<uint64_t, std::set<uint64_t>>& new_links,
    const std::map<uint64_t, uint64_t>& corrected_by) {
  const GroupIndex g = IndexGroup(*map_, frame_group);
  const size_t n = g.keyframes.size();
  std::vector<Rigid3d> poses(n), before(n), measured(n);
  for (size_t i = 0; i < n; ++i) {
    poses[i] = before[i] = g.keyframes[i]->cam_from_world;
    const auto it = original.find(g.keyframes[i]->id());
    measured[i] = it != original.end() ? it->second : poses[i];
  }
  std::vector<PoseGraphEdge> edges;
  std::vector<std::pair<uint32_t, uint32_t>> links;
  std::set<std::pair<uint32_t, uint32_t>> added;
  auto add_edge = [&](uint32_t a, uint32_t b, bool from_corrected) {
    if (a == b) return;
    const auto key = std::minmax(a, b);
    if (!added.insert(key).second) return;
    PoseGraphEdge edge;
    edge.a = a;
    edge.b = b;
    edge.b_from_a = from_corrected ? poses[b] * poses[a].Inverse()
                                   : measured[b] * measured[a].Inverse();
    edges.push_back(edge);
    links.emplace_back(a, b);
  };
  // The loop's new links first: they carry the corrected relative poses,
  // and a pair is only added once.
  for (const auto& [id, others] : new_links) {
    if (!g.index.count(id)) continue;
    for (uint64_t other : others) {
      if (g.index.count(other)) {
        add_edge(g.index.at(id), g.index.at(other), true);
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    Keyframe* kf = g.keyframes[i].get();
    const uint32_t a = static_cast<uint32_t>(i);
    if (kf->parent() != nullptr && g.index.count(kf->parent()->id())) {
      add_edge(g.index.at(kf->parent()->id()), a, false);
    }
    for (const auto& [id, other] : kf->loop_edges()) {
      if (g.index.count(id)) add_edge(a, g.index.at(id), false);
    }
    for (Keyframe* other :
         kf->CovisiblesWithMinWeight(options_.min_essential_weight)) {
      if (g.index.count(other->id()))
        add_edge(a, g.index.at(other->id()), false);
    }
  }
  for (const auto& [a, b] : SubMapTies(*map_, g)) add_edge(a, b, false);

  std::vector<char> fixed(n, 0);
  if (g.index.count(fixed_keyframe->id())) {
    fixed[g.index.at(fixed_keyframe->id())] = 1;
  }
  FixComponents(n, links, &fixed);
  if (edges.empty()) return;
  OptimizePoseGraph(edges, fixed, options_.pose_graph, &poses);

  for (size_t i = 0; i < n; ++i) g.keyframes[i]->cam_from_world = poses[i];
  for (const auto& landmark : map_->Landmarks()) {
    const auto by = corrected_by.find(landmark->id());
    const Keyframe* reference = landmark->reference_keyframe;
    uint64_t anchor_id = 0;
    if (by != corrected_by.end()) {
      anchor_id = by->second;
    } else if (reference != nullptr) {
      anchor_id = reference->id();
    } else {
      continue;
    }
    if (!g.index.count(anchor_id)) continue;
    const uint32_t r = g.index.at(anchor_id);
    landmark->position = poses[r].Inverse() * (before[r] * landmark->position);
    landmark->UpdateNormalAndDepth();
  }
}

void LoopCloser::GlobalBundleAdjustment(int frame_group) {
  const GroupIndex g = IndexGroup(*map_, frame_group);
  if (g.keyframes.size() < 2) return;
  BundleProblem problem;
  for (const auto& kf : g.keyframes) {
    problem.cam_from_world.push_back(kf->cam_from_world);
    problem.pose_fixed.push_back(0);
  }
  problem.pose_fixed[0] = 1;  // The group's oldest keyframe holds the gauge.
  std::vector<std::shared_ptr<Landmark>> landmarks;
  std::vector<std::pair<Keyframe*, uint32_t>> observation_of;
  for (const auto& landmark : map_->Landmarks()) {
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
  for (const auto& [a, b] : SubMapTies(*map_, g)) {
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
  if (problem.observations.empty()) return;
  std::vector<char> is_outlier;
  const StereoCamera camera = g.keyframes[0]->camera().pinhole;
  AdjustBundle(camera, options_.global_ba, &problem, &is_outlier);
  stats_.num_global_bundle_adjustments++;
  map_->correction_epoch++;
  for (size_t i = 0; i < g.keyframes.size(); ++i) {
    g.keyframes[i]->cam_from_world = problem.cam_from_world[i];
  }
  for (size_t o = 0; o < is_outlier.size(); ++o) {
    if (!is_outlier[o]) continue;
    const auto [kf, feature] = observation_of[o];
    if (kf->landmark(feature) == landmarks[problem.observations[o].point]) {
      map_->EraseObservation(kf, feature);
    }
  }
  for (size_t p = 0; p < landmarks.size(); ++p) {
    if (landmarks[p]->bad) continue;
    landmarks[p]->position = problem.points[p];
    landmarks[p]->UpdateNormalAndDepth();
  }
}

void LoopCloser::FinalBundleAdjustment() {
  std::lock_guard<std::mutex> lock(map_->mutex());
  std::set<int> groups;
  for (const auto& kf : map_->Keyframes()) {
    groups.insert(map_->FrameGroup(kf->submap_id()));
  }
  for (int group : groups) GlobalBundleAdjustment(group);
}

}  // namespace dcslam
