// Essential-graph optimization and global BA of LoopCloser.
#include <numeric>
#include <unordered_map>

#include "slam_frontend/localization/group_bundle_adjustment.h"
#include "slam_frontend/localization/loop_closer.h"

namespace dcslam {
namespace {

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
  if (BundleAdjustFrameGroup(map_, frame_group, options_.global_ba)) {
    stats_.num_global_bundle_adjustments++;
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
