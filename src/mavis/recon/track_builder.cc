#include "mavis/recon/track_builder.h"

#include <algorithm>
#include <iterator>
#include <numeric>

namespace mavis::recon {

namespace {

int FindRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

FeatureTracks BuildTracks(const SfmProblem& problem) {
  problem.CheckConsistent();
  const int num_images = static_cast<int>(problem.images.size());
  std::vector<int> offset(num_images + 1, 0);
  for (int i = 0; i < num_images; ++i) {
    offset[i + 1] = offset[i] + static_cast<int>(problem.images[i].uv_px.size());
  }
  int result_conflicts = 0;
  std::vector<int> parent(offset.back());
  std::iota(parent.begin(), parent.end(), 0);
  // Each set keeps the sorted images it spans; two sets that share an image are not joined, so
  // that a wrong match cannot chain true tracks into one large inconsistent component. Pairs with
  // the most matches go first: their matches are the most reliable.
  std::vector<std::vector<int>> images_of(parent.size());
  for (int i = 0; i < num_images; ++i) {
    for (int node = offset[i]; node < offset[i + 1]; ++node) images_of[node] = {i};
  }
  std::vector<int> order;
  for (int p = 0; p < static_cast<int>(problem.pairs.size()); ++p) {
    if (problem.pairs[p].verified) order.push_back(p);
  }
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return problem.pairs[a].inliers.size() > problem.pairs[b].inliers.size();
  });
  std::vector<int> merged;
  for (const int p : order) {
    const ImagePairMatches& pair = problem.pairs[p];
    for (const FeatureMatch& m : pair.inliers) {
      const int a = FindRoot(parent, offset[pair.image1] + m.feature1);
      const int b = FindRoot(parent, offset[pair.image2] + m.feature2);
      if (a == b) continue;
      const std::vector<int>& ia = images_of[a];
      const std::vector<int>& ib = images_of[b];
      merged.clear();
      std::set_union(ia.begin(), ia.end(), ib.begin(), ib.end(), std::back_inserter(merged));
      if (merged.size() != ia.size() + ib.size()) {
        ++result_conflicts;
        continue;
      }
      const int root = std::min(a, b), child = std::max(a, b);
      parent[child] = root;
      images_of[root] = merged;
      images_of[child].clear();
    }
  }
  // Components in the order of their smallest node, so that track ids are deterministic.
  std::vector<int> component_of_root(parent.size(), -1);
  std::vector<std::vector<TrackObservation>> components;
  std::vector<int> size(parent.size(), 0);
  for (int node = 0; node < static_cast<int>(parent.size()); ++node) ++size[FindRoot(parent, node)];
  for (int i = 0; i < num_images; ++i) {
    for (int node = offset[i]; node < offset[i + 1]; ++node) {
      const int root = FindRoot(parent, node);
      if (size[root] < 2) continue;
      if (component_of_root[root] < 0) {
        component_of_root[root] = static_cast<int>(components.size());
        components.emplace_back();
      }
      components[component_of_root[root]].push_back({i, node - offset[i]});
    }
  }
  FeatureTracks result;
  result.num_conflicting_matches = result_conflicts;
  result.track_of_feature.resize(num_images);
  for (int i = 0; i < num_images; ++i) {
    result.track_of_feature[i].assign(problem.images[i].uv_px.size(), -1);
  }
  for (std::vector<TrackObservation>& component : components) {
    // Observations come sorted by image: an image appearing twice is dropped from the track.
    std::vector<TrackObservation> track;
    for (std::size_t k = 0; k < component.size();) {
      std::size_t end = k + 1;
      while (end < component.size() && component[end].image == component[k].image) ++end;
      if (end == k + 1) {
        track.push_back(component[k]);
      } else {
        result.num_dropped_observations += static_cast<int>(end - k);
      }
      k = end;
    }
    if (track.size() < 2) continue;
    const int id = static_cast<int>(result.tracks.size());
    for (const TrackObservation& o : track) result.track_of_feature[o.image][o.feature] = id;
    result.tracks.push_back(std::move(track));
  }
  return result;
}

}  // namespace mavis::recon
