#include "mavis/coslam/camera_grouping.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include <fmt/format.h>

#include "mavis/base/errors.h"

namespace mavis::coslam {
namespace {

using BoolMatrix = Eigen::Matrix<bool, -1, -1>;

void CheckOverlap(const CameraOverlap& o, int n) {
  const auto fail = [](const std::string& message) {
    throw InputError("camera overlap", 0, message);
  };
  if (o.shared_points.rows() != n || o.shared_points.cols() != n || o.area_ratio.rows() != n ||
      o.area_ratio.cols() != n || static_cast<int>(o.p_world_cam.size()) != n) {
    fail(fmt::format("expected {} cameras, got shared {}x{}, area {}x{}, {} centres", n,
                     o.shared_points.rows(), o.shared_points.cols(), o.area_ratio.rows(),
                     o.area_ratio.cols(), o.p_world_cam.size()));
  }
  for (int i = 0; i < n; ++i) {
    if (!o.p_world_cam[i].allFinite()) fail(fmt::format("camera {} centre is not finite", i));
    for (int j = 0; j < n; ++j) {
      if (o.shared_points(i, j) != o.shared_points(j, i) || o.shared_points(i, j) < 0) {
        fail(fmt::format("shared points ({}, {}) not symmetric and >= 0", i, j));
      }
      const double a = o.area_ratio(i, j);
      if (!(a >= 0.0 && a <= 1.0) || a != o.area_ratio(j, i)) {
        fail(fmt::format("area ratio ({}, {}) = {} not symmetric and in [0, 1]", i, j, a));
      }
    }
  }
}

double MeanPairDistance(const std::vector<Eigen::Vector3d>& p) {
  double sum = 0.0;
  int count = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    for (size_t j = i + 1; j < p.size(); ++j) {
      sum += (p[i] - p[j]).norm();
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;
}

}  // namespace

void CameraGroupingOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(min_shared_points, 0);
  MAVIS_CHECK_OPTION_GE(min_area_ratio, 0.0);
  MAVIS_CHECK_OPTION_LE(min_area_ratio, 1.0);
  MAVIS_CHECK_OPTION_GE(merge_min_shared_points, min_shared_points);
  MAVIS_CHECK_OPTION_GE(merge_min_area_ratio, min_area_ratio);
  MAVIS_CHECK_OPTION_LE(merge_min_area_ratio, 1.0);
  MAVIS_CHECK_OPTION_GE(min_frames_between_merges, 0);
}

std::vector<std::vector<int>> ConnectedComponents(const BoolMatrix& adjacency) {
  const int n = static_cast<int>(adjacency.rows());
  MAVIS_CHECK(adjacency.cols() == n, "adjacency must be square");
  std::vector<int> label(n, -1);
  std::vector<std::vector<int>> components;
  for (int seed = 0; seed < n; ++seed) {
    if (label[seed] >= 0) continue;
    // Depth-first search with an explicit stack (CoSLAM recurses; cameras are few either way).
    std::vector<int> component, stack = {seed};
    label[seed] = static_cast<int>(components.size());
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      component.push_back(i);
      for (int j = 0; j < n; ++j) {
        if (label[j] < 0 && (adjacency(i, j) || adjacency(j, i))) {
          label[j] = label[seed];
          stack.push_back(j);
        }
      }
    }
    std::sort(component.begin(), component.end());
    components.push_back(std::move(component));
  }
  return components;
}

CameraGrouper::CameraGrouper(const CameraGroupingOptions& options) : options_(options) {
  options_.Check();
}

void CameraGrouper::set_initial_mean_distance(double distance_m) {
  if (!(distance_m > 0.0) || !std::isfinite(distance_m)) {
    throw InputError("camera overlap", 0,
                     fmt::format("initial mean distance {} must be > 0", distance_m));
  }
  initial_mean_distance_ = distance_m;
}

void CameraGrouper::Rejoin(int camera, int with_camera) {
  if (!has_previous_) return;
  const int n = static_cast<int>(last_.group_of_camera.size());
  if (camera < 0 || camera >= n || with_camera < 0 || with_camera >= n) {
    throw InputError("camera groups", 0,
                     fmt::format("cameras {} and {} of {}", camera, with_camera, n));
  }
  const int from = last_.group_of_camera[camera];
  const int to = last_.group_of_camera[with_camera];
  if (from == to) return;
  for (CameraGroup& g : last_.groups) {
    if (g.id == from) std::erase(g.cameras, camera);
    if (g.id == to) {
      g.cameras.push_back(camera);
      std::sort(g.cameras.begin(), g.cameras.end());
    }
  }
  std::erase_if(last_.groups, [](const CameraGroup& g) { return g.cameras.empty(); });
  last_.group_of_camera[camera] = to;
}

CameraGroupingResult CameraGrouper::Update(std::int64_t frame, const CameraOverlap& overlap) {
  if (num_cameras_ == 0) {
    num_cameras_ = static_cast<int>(overlap.p_world_cam.size());
    if (num_cameras_ == 0) throw InputError("camera overlap", 0, "no cameras");
  }
  CheckOverlap(overlap, num_cameras_);
  if (initial_mean_distance_ <= 0.0) initial_mean_distance_ = MeanPairDistance(overlap.p_world_cam);
  const int n = num_cameras_;

  const auto linked = [&](int i, int j, int min_shared, double min_area) {
    if (overlap.shared_points(i, j) <= min_shared || overlap.area_ratio(i, j) < min_area) {
      return false;
    }
    if (options_.max_distance_ratio > 0.0 && initial_mean_distance_ > 0.0) {
      const double d = (overlap.p_world_cam[i] - overlap.p_world_cam[j]).norm();
      if (d >= options_.max_distance_ratio * initial_mean_distance_) return false;
    }
    return true;
  };

  // Links inside a previous group use the keep thresholds; links across previous groups need
  // the merge thresholds and the merge interval. The first call has no previous groups: all
  // cameras start as one candidate group (initialisation from overlapping first views).
  const bool merge_allowed =
      !has_merged_ || frame - last_merge_frame_ >= options_.min_frames_between_merges;
  CameraGroupingResult result;
  BoolMatrix adjacency = BoolMatrix::Constant(n, n, false);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const bool same = !has_previous_ || last_.group_of_camera[i] == last_.group_of_camera[j];
      bool link = false;
      if (same) {
        link = linked(i, j, options_.min_shared_points, options_.min_area_ratio);
      } else if (linked(i, j, options_.merge_min_shared_points - 1,
                        options_.merge_min_area_ratio)) {
        // "at least merge_min_shared_points": linked() tests shared > its argument.
        link = merge_allowed;
        result.merge_blocked = result.merge_blocked || !merge_allowed;
      }
      adjacency(i, j) = adjacency(j, i) = link;
    }
  }
  const std::vector<std::vector<int>> components = ConnectedComponents(adjacency);

  // Stable ids and events. The components holding most cameras of an old group claim ids first,
  // so after a split the larger part keeps the old id.
  const int num_components = static_cast<int>(components.size());
  std::vector<std::map<int, int>> votes(num_components);  // old id -> cameras
  std::vector<int> order(num_components);
  for (int k = 0; k < num_components; ++k) {
    order[k] = k;
    if (has_previous_) {
      for (int c : components[k]) ++votes[k][last_.group_of_camera[c]];
    }
  }
  const auto max_votes = [&](int k) {
    int best = 0;
    for (const auto& [id, count] : votes[k]) best = std::max(best, count);
    return best;
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return max_votes(a) > max_votes(b); });
  std::vector<int> ids(num_components, -1);
  std::set<int> used_ids;
  for (int k : order) {
    int best = -1, best_votes = 0;
    for (const auto& [id, count] : votes[k]) {
      if (count > best_votes && used_ids.count(id) == 0) {
        best = id;
        best_votes = count;
      }
    }
    ids[k] = best >= 0 ? best : next_id_++;
    used_ids.insert(ids[k]);
  }
  result.group_of_camera.assign(n, -1);
  std::map<int, std::vector<int>> new_ids_of_old;  // old id -> new group ids holding its cameras
  for (int k = 0; k < num_components; ++k) {
    CameraGroup group;
    group.id = ids[k];
    group.cameras = components[k];
    for (int c : group.cameras) result.group_of_camera[c] = group.id;
    if (votes[k].size() > 1) {
      GroupEvent merge;
      merge.kind = GroupEvent::Kind::kMerge;
      for (const auto& [id, count] : votes[k]) merge.from_group_ids.push_back(id);
      merge.to_group_ids = {group.id};
      result.events.push_back(std::move(merge));
    }
    for (const auto& [id, count] : votes[k]) new_ids_of_old[id].push_back(group.id);
    result.groups.push_back(std::move(group));
  }
  for (auto& [old_id, new_ids] : new_ids_of_old) {
    if (new_ids.size() > 1) {
      GroupEvent split;
      split.kind = GroupEvent::Kind::kSplit;
      split.from_group_ids = {old_id};
      std::sort(new_ids.begin(), new_ids.end());
      split.to_group_ids = new_ids;
      result.events.push_back(std::move(split));
    }
  }
  for (const GroupEvent& e : result.events) {
    if (e.kind == GroupEvent::Kind::kMerge) {
      last_merge_frame_ = frame;
      has_merged_ = true;
    }
  }
  has_previous_ = true;
  last_ = result;
  return result;
}

}  // namespace mavis::coslam
