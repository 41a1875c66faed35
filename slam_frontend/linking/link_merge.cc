#include "slam_frontend/linking/link_merge.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <set>
#include <tuple>
#include <utility>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace link_internal {
namespace {

using Key = std::pair<image_t, point2D_t>;
using LandmarkPair = std::pair<size_t, size_t>;  // first < second.

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) {
    std::iota(parent_.begin(), parent_.end(), size_t{0});
  }
  size_t Find(size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  // The smaller root stays the root, so results do not depend on order.
  size_t Union(size_t a, size_t b) {
    a = Find(a);
    b = Find(b);
    if (b < a) std::swap(a, b);
    parent_[b] = a;
    return a;
  }

 private:
  std::vector<size_t> parent_;
};

struct KeyMatches {
  int own = -1;  // Landmark the keypoint observed before linking.
  std::vector<const Correspondence*> matches;
};

std::map<Key, KeyMatches> ByKeypoint(
    const std::vector<Correspondence>& matches,
    const std::map<image_t, const LinkImage*>& images) {
  std::map<Key, KeyMatches> keys;
  for (const Correspondence& c : matches) {
    KeyMatches& entry = keys[{c.image_id, c.point2D_idx}];
    entry.own = images.at(c.image_id)->landmark_of_keypoint[c.point2D_idx];
    entry.matches.push_back(&c);
  }
  return keys;
}

std::map<LandmarkPair, int> CountVotes(const std::map<Key, KeyMatches>& keys) {
  std::map<LandmarkPair, int> votes;
  const auto vote = [&](size_t a, size_t b) {
    if (a != b) ++votes[{std::min(a, b), std::max(a, b)}];
  };
  for (const auto& [key, entry] : keys) {
    if (entry.own >= 0) {
      for (const Correspondence* c : entry.matches)
        vote(entry.own, c->landmark);
      continue;
    }
    for (size_t i = 0; i < entry.matches.size(); ++i) {
      for (size_t j = i + 1; j < entry.matches.size(); ++j) {
        vote(entry.matches[i]->landmark, entry.matches[j]->landmark);
      }
    }
  }
  return votes;
}

// Pairs that are each other's strict best partner within the partner's
// frame group, with enough votes; most votes first.
std::vector<std::pair<int, LandmarkPair>> AcceptedPairs(
    const std::map<LandmarkPair, int>& votes,
    const std::vector<LinkLandmark>& landmarks, int min_votes) {
  struct Best {
    int votes = 0, second = 0;
    size_t partner = 0;
  };
  std::map<std::pair<size_t, int64_t>, Best> best;
  const auto offer = [&](size_t a, size_t b, int v) {
    Best& entry = best[{a, landmarks[b].frame_group}];
    if (v > entry.votes) {
      entry.second = entry.votes;
      entry.votes = v;
      entry.partner = b;
    } else if (v > entry.second) {
      entry.second = v;
    }
  };
  for (const auto& [pair, v] : votes) {
    offer(pair.first, pair.second, v);
    offer(pair.second, pair.first, v);
  }
  const auto is_best = [&](size_t a, size_t b) {
    const Best& entry = best.at({a, landmarks[b].frame_group});
    return entry.partner == b && entry.votes > entry.second;
  };
  std::vector<std::pair<int, LandmarkPair>> accepted;
  for (const auto& [pair, v] : votes) {
    if (v >= min_votes && is_best(pair.first, pair.second) &&
        is_best(pair.second, pair.first)) {
      accepted.push_back({v, pair});
    }
  }
  std::stable_sort(
      accepted.begin(), accepted.end(),
      [](const auto& a, const auto& b) { return a.first > b.first; });
  return accepted;
}

double ReprojectionError(const Reconstruction& model, const TrackElement& el,
                         const Eigen::Vector3d& xyz) {
  const Image& image = model.images.at(el.image_id);
  const Eigen::Vector3d in_cam = image.cam_from_world * xyz;
  if (!(in_cam.z() > 0)) return std::numeric_limits<double>::infinity();
  return (model.cameras.at(image.camera_id).ImgFromCam(in_cam) -
          image.points2D[el.point2D_idx].xy)
      .norm();
}

struct Pending {
  TrackElement element;
  double error_px = 0;
};

struct Candidate {
  TrackElement element;
  double error_px = 0;
  bool added = false;
};

// Member point ids, the survivor (longest track, then smallest id) first.
std::vector<point3D_t> SurvivorFirst(const std::vector<size_t>& members,
                                     const std::vector<LinkLandmark>& landmarks,
                                     const Reconstruction& model) {
  std::vector<point3D_t> ids;
  for (size_t m : members) ids.push_back(landmarks[m].id);
  std::sort(ids.begin(), ids.end());
  std::stable_sort(ids.begin(), ids.end(), [&](point3D_t a, point3D_t b) {
    return model.points3D.at(a).track.size() >
           model.points3D.at(b).track.size();
  });
  return ids;
}

// The members' observations (each with its error against its own point)
// and the new ones, flagged where each is the image's best.
std::vector<Candidate> Candidates(const std::vector<point3D_t>& ids,
                                  const std::vector<Pending>& pending,
                                  const Reconstruction& model,
                                  std::vector<char>* best) {
  std::vector<Candidate> candidates;
  for (point3D_t id : ids) {
    const Point3D& point = model.points3D.at(id);
    for (const TrackElement& el : point.track) {
      candidates.push_back({el, ReprojectionError(model, el, point.xyz)});
    }
  }
  for (const Pending& p : pending) {
    candidates.push_back({p.element, p.error_px, true});
  }
  std::map<image_t, size_t> best_of_image;
  for (size_t i = 0; i < candidates.size(); ++i) {
    auto [it, inserted] =
        best_of_image.emplace(candidates[i].element.image_id, i);
    if (!inserted && candidates[i].error_px < candidates[it->second].error_px) {
      it->second = i;
    }
  }
  best->assign(candidates.size(), 0);
  for (const auto& [image_id, i] : best_of_image) (*best)[i] = 1;
  return candidates;
}

// Rebuilds one component into its survivor, which keeps its id and
// position; one observation per image.
void RebuildComponent(const std::vector<size_t>& members,
                      const std::vector<Pending>& pending,
                      const std::vector<LinkLandmark>& landmarks,
                      Reconstruction* model, MergeStats* stats) {
  const std::vector<point3D_t> ids = SurvivorFirst(members, landmarks, *model);
  std::vector<char> best;
  const std::vector<Candidate> candidates =
      Candidates(ids, pending, *model, &best);
  const point3D_t survivor_id = ids.front();
  for (point3D_t id : ids) {
    for (const TrackElement& el : model->points3D.at(id).track) {
      model->images.at(el.image_id).points2D[el.point2D_idx].point3D_id =
          kInvalidPoint3DId;
    }
    if (id != survivor_id) model->points3D.erase(id);
  }
  Point3D& survivor = model->points3D.at(survivor_id);
  survivor.track.clear();
  double error_sum = 0;
  for (size_t i = 0; i < candidates.size(); ++i) {
    const Candidate& c = candidates[i];
    if (!best[i]) {
      stats->dropped += c.added ? 0 : 1;
      continue;
    }
    Point2D& point2D =
        model->images.at(c.element.image_id).points2D[c.element.point2D_idx];
    DCSLAM_CHECK(!point2D.HasPoint3D(),
                 "linker: keypoint " << c.element.point2D_idx << " of image "
                                     << c.element.image_id
                                     << " would observe two landmarks");
    point2D.point3D_id = survivor_id;
    survivor.track.push_back(c.element);
    error_sum += ReprojectionError(*model, c.element, survivor.xyz);
    stats->added += c.added ? 1 : 0;
  }
  survivor.error = error_sum / static_cast<double>(survivor.track.size());
  stats->merges += static_cast<int64_t>(ids.size()) - 1;
}

// Where each keypoint without a landmark goes: its match's component, the
// smallest-error match's when they ended in different ones.
std::map<size_t, std::vector<Pending>> PendingObservations(
    const std::map<Key, KeyMatches>& keys, UnionFind* components) {
  std::map<size_t, std::vector<Pending>> pending;
  for (const auto& [key, entry] : keys) {
    if (entry.own >= 0) continue;
    const Correspondence* best = entry.matches.front();
    for (const Correspondence* c : entry.matches) {
      if (std::tie(c->error_px, c->landmark) <
          std::tie(best->error_px, best->landmark)) {
        best = c;
      }
    }
    pending[components->Find(best->landmark)].push_back(
        {{key.first, key.second}, best->error_px});
  }
  return pending;
}

// Unions the accepted pairs in order, refusing one that would put two
// landmarks of one frame group together. Returns the landmarks merged.
std::set<size_t> Unite(
    const std::vector<std::pair<int, LandmarkPair>>& accepted,
    const std::vector<LinkLandmark>& landmarks, UnionFind* components,
    MergeStats* stats) {
  std::map<size_t, std::set<int64_t>> frame_groups;  // Per root.
  const auto groups_of = [&](size_t root) -> std::set<int64_t>& {
    auto it = frame_groups.find(root);
    if (it == frame_groups.end()) {
      it = frame_groups
               .emplace(root, std::set<int64_t>{landmarks[root].frame_group})
               .first;
    }
    return it->second;
  };
  std::set<size_t> touched;
  for (const auto& [v, pair] : accepted) {
    const size_t a = components->Find(pair.first);
    const size_t b = components->Find(pair.second);
    if (a == b) continue;
    std::set<int64_t>& ga = groups_of(a);
    std::set<int64_t>& gb = groups_of(b);
    const bool overlap = std::any_of(
        ga.begin(), ga.end(), [&](int64_t g) { return gb.count(g) > 0; });
    if (overlap) {
      ++stats->refused;
      continue;
    }
    std::set<int64_t> merged = ga;
    merged.insert(gb.begin(), gb.end());
    frame_groups.erase(a);
    frame_groups.erase(b);
    frame_groups[components->Union(a, b)] = std::move(merged);
    touched.insert(pair.first);
    touched.insert(pair.second);
  }
  return touched;
}

}  // namespace

MergeStats ApplyCorrespondences(
    const std::vector<Correspondence>& matches,
    const std::vector<LinkLandmark>& landmarks,
    const std::map<image_t, const LinkImage*>& images,
    const FragmentLinkerOptions& options, Reconstruction* model) {
  MergeStats stats;
  const std::map<Key, KeyMatches> keys = ByKeypoint(matches, images);
  const std::map<LandmarkPair, int> votes = CountVotes(keys);
  for (const auto& [pair, v] : votes) stats.votes += v;
  const auto accepted =
      AcceptedPairs(votes, landmarks, options.min_merge_votes);
  stats.refused = static_cast<int64_t>(votes.size() - accepted.size());

  UnionFind components(landmarks.size());
  const std::set<size_t> touched =
      Unite(accepted, landmarks, &components, &stats);
  const std::map<size_t, std::vector<Pending>> pending =
      PendingObservations(keys, &components);
  std::map<size_t, std::vector<size_t>> members;
  for (size_t t : touched) members[components.Find(t)].push_back(t);
  for (const auto& [root, list] : pending) {
    if (members.count(root) == 0) members[root] = {root};
  }
  const std::vector<Pending> none;
  for (const auto& [root, list] : members) {
    const auto it = pending.find(root);
    RebuildComponent(list, it == pending.end() ? none : it->second, landmarks,
                     model, &stats);
  }
  return stats;
}

}  // namespace link_internal
}  // namespace dcslam
