#include "slam_frontend/localization/loop_closer.h"

#include <algorithm>

#include "colmap_ext/geometry/alignment.h"
#include "colmap_ext/util/check.h"
#include "colmap_ext/util/timer.h"

namespace dcslam {

void LoopCloserOptions::Check() const {
  DCSLAM_CHECK(min_keyframes_between_loops >= 0,
               "Loop.min_keyframes_between_loops must be >= 0");
  DCSLAM_CHECK(consistency >= 1, "Loop.consistency must be >= 1");
  DCSLAM_CHECK(
      min_bow_matches > 0 && min_ransac_inliers >= 3 && min_loop_inliers > 0,
      "Loop: minimum match counts must be positive");
  DCSLAM_CHECK(ransac_error_fraction_of_depth > 0,
               "Loop.ransac_error_fraction_of_depth must be > 0");
  DCSLAM_CHECK(projection_radius > 0, "Loop.projection_radius must be > 0");
  DCSLAM_CHECK(max_drift_fraction > 0 && min_drift_allowance_m >= 0 &&
                   max_drift_deg_per_m >= 0 && min_drift_allowance_deg >= 0,
               "Loop: drift allowances must be positive");
  DCSLAM_CHECK(min_merge_inliers > 0, "Loop.min_merge_inliers must be > 0");
  pose_graph.Check();
  global_ba.Check();
  matcher.Check();
}

LoopCloser::LoopCloser(const LoopCloserOptions& options, Map* map,
                       const Vocabulary* vocabulary)
    : options_(options),
      map_(map),
      vocabulary_(vocabulary),
      matcher_(options.matcher),
      database_(vocabulary->NumWords()) {
  options_.Check();
}

void LoopCloser::InsertKeyframe(std::shared_ptr<Keyframe> keyframe) {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    queue_.push_back(std::move(keyframe));
  }
  queue_cv_.notify_one();
}

void LoopCloser::Run() {
  std::unique_lock<std::mutex> lock(queue_mutex_);
  while (true) {
    queue_cv_.wait(lock, [this] { return !queue_.empty() || finish_; });
    if (queue_.empty()) break;
    std::shared_ptr<Keyframe> keyframe = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    Process(keyframe);
    lock.lock();
  }
}

void LoopCloser::Finish() {
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    finish_ = true;
  }
  queue_cv_.notify_all();
}

void LoopCloser::ProcessQueued() {
  while (true) {
    std::shared_ptr<Keyframe> keyframe;
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (queue_.empty()) return;
      keyframe = std::move(queue_.front());
      queue_.pop_front();
    }
    Process(keyframe);
  }
}

void LoopCloser::Process(const std::shared_ptr<Keyframe>& keyframe) {
  Timer timer;
  std::vector<std::shared_ptr<Keyframe>> candidates;
  {
    std::lock_guard<std::mutex> lock(map_->mutex());
    if (keyframe->bad) return;
    if (options_.enabled) candidates = DetectCandidates(keyframe);
  }
  bool closed = false;
  for (const auto& candidate : candidates) {
    Candidate loop;
    std::lock_guard<std::mutex> lock(map_->mutex());
    if (keyframe->bad || candidate->bad) continue;
    if (!Verify(keyframe, candidate, &loop)) continue;
    stats_.num_verified++;
    if (map_->FrameGroup(keyframe->submap_id()) ==
        map_->FrameGroup(candidate->submap_id())) {
      CorrectLoop(keyframe, loop);
    } else {
      MergeGroups(keyframe, loop);
    }
    last_loop_keyframe_id_ = keyframe->id();
    consistent_groups_.clear();
    closed = true;
    break;
  }
  if (closed && options_.global_bundle_adjustment) {
    Timer gba;
    std::lock_guard<std::mutex> lock(map_->mutex());
    GlobalBundleAdjustment(map_->FrameGroup(keyframe->submap_id()));
    timer_.Add("global_ba", gba.ElapsedMs());
  }
  database_.Add(keyframe->id(), keyframe->features().bow);
  timer_.Add("loop_closing", timer.ElapsedMs());
}

// ORB-SLAM2's DetectLoop: candidates score at least as well as the
// keyframe's worst covisible neighbour, are not its neighbours, and belong
// to candidate groups seen for `consistency` consecutive keyframes.
std::vector<std::shared_ptr<Keyframe>> LoopCloser::DetectCandidates(
    const std::shared_ptr<Keyframe>& keyframe) {
  if (keyframe->id() <
          last_loop_keyframe_id_ +
              static_cast<uint64_t>(options_.min_keyframes_between_loops) &&
      last_loop_keyframe_id_ > 0) {
    return {};
  }
  if (map_->NumKeyframes() < 10) return {};
  stats_.num_queries++;
  const BowVector& bow = keyframe->features().bow;
  double min_score = 1.0;
  std::unordered_set<uint64_t> exclude{keyframe->id()};
  for (Keyframe* neighbor : keyframe->Covisibles()) {
    exclude.insert(neighbor->id());
    if (neighbor->bad) continue;
    min_score =
        std::min(min_score, Vocabulary::Score(bow, neighbor->features().bow));
  }
  if (keyframe->Covisibles().empty()) min_score = 0.0;
  int max_common = 0;
  for (const auto& [id, count] : database_.CommonWordCounts(bow)) {
    if (exclude.count(id) == 0) max_common = std::max(max_common, count);
  }
  const int min_common = static_cast<int>(0.8 * max_common);
  std::vector<std::shared_ptr<Keyframe>> scored;
  for (const auto& [id, score] :
       database_.Query(bow, std::max(1, min_common), 20, exclude)) {
    if (score < min_score) continue;
    std::shared_ptr<Keyframe> candidate = map_->GetKeyframe(id);
    if (candidate != nullptr && !candidate->bad) scored.push_back(candidate);
  }

  // Consistency of candidate groups (candidate + its covisibles).
  std::vector<ConsistentGroup> current_groups;
  std::vector<std::shared_ptr<Keyframe>> accepted;
  for (const auto& candidate : scored) {
    ConsistentGroup group;
    group.keyframes.insert(candidate->id());
    for (Keyframe* neighbor : candidate->Covisibles()) {
      group.keyframes.insert(neighbor->id());
    }
    int count = 0;
    for (const ConsistentGroup& previous : consistent_groups_) {
      const bool shared = std::any_of(
          group.keyframes.begin(), group.keyframes.end(),
          [&](uint64_t id) { return previous.keyframes.count(id) > 0; });
      if (shared) count = std::max(count, previous.count + 1);
    }
    group.count = std::max(count, 1);
    if (group.count >= options_.consistency) accepted.push_back(candidate);
    current_groups.push_back(std::move(group));
  }
  consistent_groups_ = std::move(current_groups);
  stats_.num_candidates += static_cast<int>(accepted.size());
  return accepted;
}

// BoW matches -> 3D-3D RANSAC -> pose-only optimization in the candidate's
// frame -> projection search of the candidate's neighbourhood -> again.
bool LoopCloser::Verify(const std::shared_ptr<Keyframe>& keyframe,
                        const std::shared_ptr<Keyframe>& candidate,
                        Candidate* result) {
  std::vector<std::shared_ptr<Landmark>> matches;
  if (matcher_.SearchByBow(*keyframe, *candidate, options_.bow_nn_ratio,
                           &matches) < options_.min_bow_matches) {
    return false;
  }
  std::vector<Eigen::Vector3d> src, dst;
  double mean_depth = 0.0;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (matches[i] == nullptr || matches[i]->bad) continue;
    // SearchByBow only matches features that have a landmark.
    const auto& own = keyframe->landmark(i);
    if (own == nullptr || own->bad) continue;
    const Eigen::Vector3d& point = own->position;
    src.push_back(matches[i]->position);
    dst.push_back(point);
    mean_depth += (keyframe->cam_from_world * point).z();
  }
  if (static_cast<int>(src.size()) < options_.min_ransac_inliers) return false;
  mean_depth /= src.size();
  RansacAlignmentOptions ransac;
  ransac.max_error = options_.ransac_error_fraction_of_depth * mean_depth;
  ransac.max_num_trials = 300;
  ransac.random_seed = keyframe->id();
  const RansacAlignmentResult aligned =
      EstimateAlignmentRansac(AlignmentModel::kRigid3, src, dst, ransac);
  if (!aligned.success ||
      static_cast<int>(aligned.num_inliers) < options_.min_ransac_inliers) {
    return false;
  }
  // dst = T * src maps the candidate's world into the keyframe's.
  const Sim3d& current_from_candidate = aligned.dst_from_src;
  result->keyframe = candidate;
  result->cam_from_world =
      keyframe->cam_from_world * Rigid3d(current_from_candidate.rotation,
                                         current_from_candidate.translation);
  result->matches = matches;

  auto optimize = [&]() {
    std::vector<Eigen::Vector3d> points;
    std::vector<Observation> observations;
    std::vector<size_t> feature_of;
    for (size_t i = 0; i < result->matches.size(); ++i) {
      if (result->matches[i] == nullptr) continue;
      points.push_back(result->matches[i]->position);
      observations.push_back(
          FeatureObservation(keyframe->camera(), keyframe->features(), i));
      feature_of.push_back(i);
    }
    if (observations.size() < 3) return 0;
    std::vector<char> outlier(observations.size(), 0);
    const PoseOptimizerResult r =
        OptimizePose(keyframe->camera().pinhole, points, observations,
                     PoseOptimizerOptions(), &result->cam_from_world, &outlier);
    for (size_t k = 0; k < outlier.size(); ++k) {
      if (outlier[k]) result->matches[feature_of[k]].reset();
    }
    return r.num_inliers;
  };
  if (optimize() < options_.min_ransac_inliers) return false;

  std::vector<Keyframe*> neighborhood = candidate->Covisibles();
  neighborhood.push_back(candidate.get());
  result->neighborhood_landmarks = UniqueLandmarks(neighborhood);
  matcher_.SearchByProjection(*keyframe, result->cam_from_world,
                              result->neighborhood_landmarks,
                              options_.projection_radius, &result->matches);
  result->num_inliers = optimize();
  if (map_->FrameGroup(keyframe->submap_id()) !=
      map_->FrameGroup(candidate->submap_id())) {
    return result->num_inliers >= options_.min_merge_inliers;
  }
  if (result->num_inliers < options_.min_loop_inliers) return false;
  if (!IsPlausibleDrift(*keyframe, *candidate, result->cam_from_world)) {
    stats_.num_rejected_drift++;
    return false;
  }
  return true;
}

bool LoopCloser::IsPlausibleDrift(const Keyframe& keyframe,
                                  const Keyframe& candidate,
                                  const Rigid3d& corrected) const {
  // Path length along the group's keyframes between the two.
  const int group = map_->FrameGroup(keyframe.submap_id());
  double path_m = 0.0;
  bool started = false;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  for (const auto& kf : map_->Keyframes()) {
    if (kf->id() < candidate.id() || kf->id() > keyframe.id()) continue;
    if (map_->FrameGroup(kf->submap_id()) != group) continue;
    const Eigen::Vector3d center = kf->Center();
    if (started) path_m += (center - previous).norm();
    previous = center;
    started = true;
  }
  const Rigid3d correction = corrected * keyframe.cam_from_world.Inverse();
  const double shift_m =
      (corrected.Inverse().translation - keyframe.Center()).norm();
  const double angle_deg =
      Eigen::AngleAxisd(correction.rotation).angle() * 180.0 / M_PI;
  const double max_shift_m = std::max(options_.min_drift_allowance_m,
                                      options_.max_drift_fraction * path_m);
  const double max_angle_deg = std::max(options_.min_drift_allowance_deg,
                                        options_.max_drift_deg_per_m * path_m);
  return shift_m <= max_shift_m && angle_deg <= max_angle_deg;
}

}  // namespace dcslam
