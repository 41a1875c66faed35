#include "slam_frontend/features/keypoint_distribution.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <queue>

#include "colmap_ext/util/check.h"

namespace dcslam {
namespace {

struct Node {
  Eigen::Vector2f min, max;
  int begin = 0, end = 0;  // Range of QuadtreeBuilder::order_.
  int depth = 0;
  int id = 0;  // Creation order, the final tie-break.
  int size() const { return end - begin; }
};

// Heap order: the top is the shallowest node, then the most populated one.
struct SplitsLater {
  bool operator()(const Node& a, const Node& b) const {
    if (a.depth != b.depth) return a.depth > b.depth;
    if (a.size() != b.size()) return a.size() < b.size();
    return a.id > b.id;
  }
};

class QuadtreeBuilder {
 public:
  QuadtreeBuilder(const std::vector<DistributionCandidate>& candidates,
                  const Eigen::Vector2f& min, const Eigen::Vector2f& max)
      : pts_(candidates.size()), order_(candidates.size()) {
    for (size_t i = 0; i < candidates.size(); ++i) {
      pts_[i] = candidates[i].pt.cwiseMax(min).cwiseMin(max);
    }
    std::iota(order_.begin(), order_.end(), 0);
    scratch_.resize(order_.size());
  }

  // Splits `node` into nx x ny equal cells, stably regrouping its range of
  // order_ by cell (counting sort); returns the non-empty children.
  std::vector<Node> Split(const Node& node, int nx, int ny) {
    const Eigen::Vector2f extent = node.max - node.min;
    const int num_cells = nx * ny;
    std::vector<int> cell_of(node.size());
    std::vector<int> start(num_cells + 1, 0);
    for (int k = 0; k < node.size(); ++k) {
      const Eigen::Vector2f rel =
          (pts_[order_[node.begin + k]] - node.min).cwiseQuotient(extent);
      const int cx = std::clamp(static_cast<int>(rel.x() * nx), 0, nx - 1);
      const int cy = std::clamp(static_cast<int>(rel.y() * ny), 0, ny - 1);
      cell_of[k] = cy * nx + cx;
      ++start[cell_of[k] + 1];
    }
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (int k = 0; k < node.size(); ++k) {
      scratch_[node.begin + fill[cell_of[k]]++] = order_[node.begin + k];
    }
    std::copy(scratch_.begin() + node.begin, scratch_.begin() + node.end,
              order_.begin() + node.begin);
    std::vector<Node> children;
    for (int c = 0; c < num_cells; ++c) {
      if (start[c + 1] == start[c]) continue;
      Node child;
      const Eigen::Vector2f step(extent.x() / nx, extent.y() / ny);
      child.min =
          node.min + Eigen::Vector2f((c % nx) * step.x(), (c / nx) * step.y());
      child.max = child.min + step;
      child.begin = node.begin + start[c];
      child.end = node.begin + start[c + 1];
      child.depth = node.depth + 1;
      child.id = next_id_++;
      children.push_back(child);
    }
    return children;
  }

  // Strongest candidate of the node (lowest index among equals).
  int Best(const Node& node,
           const std::vector<DistributionCandidate>& candidates) const {
    int best = order_[node.begin];
    for (int k = node.begin + 1; k < node.end; ++k) {
      const int i = order_[k];
      const float r = candidates[i].response, rb = candidates[best].response;
      if (r > rb || (r == rb && i < best)) best = i;
    }
    return best;
  }

 private:
  std::vector<Eigen::Vector2f> pts_;
  std::vector<int> order_, scratch_;
  int next_id_ = 1;
};

}  // namespace

std::vector<int> DistributeQuadtree(
    const std::vector<DistributionCandidate>& candidates,
    const Eigen::Vector2f& min, const Eigen::Vector2f& max, int budget) {
  DCSLAM_CHECK((max - min).minCoeff() > 0, "DistributeQuadtree: empty box "
                                               << min.transpose() << " - "
                                               << max.transpose());
  const int n = static_cast<int>(candidates.size());
  if (budget <= 0 || n == 0) return {};
  std::vector<int> picked(n);
  std::iota(picked.begin(), picked.end(), 0);
  if (n <= budget) return picked;

  QuadtreeBuilder tree(candidates, min, max);
  const Eigen::Vector2f extent = max - min;
  const float aspect = extent.x() / extent.y();
  Node root;
  root.min = min;
  root.max = max;
  root.end = n;
  const int nx = std::max(1, static_cast<int>(std::lround(aspect)));
  const int ny = std::max(1, static_cast<int>(std::lround(1.f / aspect)));

  std::vector<Node> leaves;  // Final: one candidate or too small to split.
  std::priority_queue<Node, std::vector<Node>, SplitsLater> open;
  auto add = [&](const Node& node) {
    const bool tiny = (node.max - node.min).maxCoeff() < 1e-3f;
    if (node.size() == 1 || tiny) {
      leaves.push_back(node);
    } else {
      open.push(node);
    }
  };
  for (const Node& child : tree.Split(root, nx, ny)) add(child);
  while (!open.empty() &&
         static_cast<int>(leaves.size() + open.size()) < budget) {
    const Node node = open.top();
    open.pop();
    for (const Node& child : tree.Split(node, 2, 2)) add(child);
  }
  for (; !open.empty(); open.pop()) leaves.push_back(open.top());

  picked.clear();
  for (const Node& leaf : leaves) picked.push_back(tree.Best(leaf, candidates));
  if (static_cast<int>(picked.size()) > budget) {
    std::stable_sort(picked.begin(), picked.end(), [&](int a, int b) {
      const float ra = candidates[a].response, rb = candidates[b].response;
      return ra > rb || (ra == rb && a < b);
    });
    picked.resize(budget);
  }
  std::sort(picked.begin(), picked.end());
  return picked;
}

}  // namespace dcslam
