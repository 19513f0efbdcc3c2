#include "mavis/pipelines/internal/capture_reconstruction.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "mavis/geometry/trajectory.h"
#include "mavis/io/tum_trajectory.h"
#include "mavis/recon/sfm_problem.h"

namespace mavis::pipelines::internal {
namespace {

constexpr double kPi = 3.14159265358979323846;

SparseCamera MakeSparseCamera(const nbv::CameraView& c) {
  SparseCamera camera;
  camera.id = 1;
  camera.width = c.width;
  camera.height = c.height;
  camera.fx = c.fx;
  camera.fy = c.fy;
  camera.cx = c.cx;
  camera.cy = c.cy;
  return camera;
}

// Pairs (i, j), i < j, of each image with its nearest views whose optical axes agree.
std::vector<std::pair<int, int>> PosePairs(const std::vector<SE3d>& T_world_cams, int neighbors,
                                           double max_axis_angle_deg) {
  const double cos_max = std::cos(max_axis_angle_deg * kPi / 180.0);
  std::vector<std::pair<int, int>> pairs;
  const int n = static_cast<int>(T_world_cams.size());
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d axis_i = T_world_cams[i].rotation() * Eigen::Vector3d::UnitZ();
    std::vector<std::pair<double, int>> near;
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const Eigen::Vector3d axis_j = T_world_cams[j].rotation() * Eigen::Vector3d::UnitZ();
      if (axis_i.dot(axis_j) < cos_max) continue;
      near.emplace_back((T_world_cams[i].translation() - T_world_cams[j].translation()).norm(), j);
    }
    std::sort(near.begin(), near.end());
    for (int k = 0; k < std::min<int>(neighbors, static_cast<int>(near.size())); ++k) {
      pairs.emplace_back(std::min(i, near[k].second), std::max(i, near[k].second));
    }
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace

CaptureReconstruction ReconstructCapture(const CaptureReconstructionOptions& options,
                                         CaptureState* state) {
  const int n = static_cast<int>(state->images.size());
  for (int i = static_cast<int>(state->features.size()); i < n; ++i) {
    state->features.push_back(recon::DetectSiftFeatures(state->images[i], options.sift));
  }
  const SparseCamera camera = MakeSparseCamera(options.camera);
  for (const auto& [i, j] :
       PosePairs(state->T_world_cams, options.match_neighbors, options.match_max_axis_angle_deg)) {
    if (state->pairs.count({i, j}) != 0) continue;
    const std::vector<recon::FeatureMatch> putative = recon::MatchDescriptors(
        state->features[i].descriptors, state->features[j].descriptors, options.matching);
    state->pairs[{i, j}] = recon::VerifyMatches(i, j, camera, camera, state->features[i],
                                                state->features[j], putative, options.matching);
  }
  recon::SfmProblem problem;
  problem.cameras = {camera};
  for (int i = 0; i < n; ++i) {
    recon::SfmImage image;
    image.name = fmt::format("image_{:04d}.png", i);
    image.camera_index = 0;
    image.uv_px = state->features[i].uv_px;
    image.colors = state->features[i].colors;
    problem.images.push_back(std::move(image));
  }
  for (const auto& [key, pair] : state->pairs) {
    if (pair.verified) problem.pairs.push_back(pair);
  }
  std::vector<std::optional<SE3d>> known;
  for (const SE3d& T : state->T_world_cams) known.emplace_back(T.inverse());
  CaptureReconstruction result;
  recon::SfmResult sfm = recon::RunKnownPoseSfm(problem, known, options.sfm);
  if (!sfm.report.success) {
    result.failure = sfm.report.message.empty() ? "known-pose SfM failed" : sfm.report.message;
    return result;
  }
  result.model = std::move(sfm.model);
  std::vector<cv::Mat> images = state->images;
  for (int i = 0; i < n; ++i) {
    if (!result.model.images[i].registered) images[i] = cv::Mat();
  }
  recon::DenseOptions dense = options.dense;
  dense.keep_depth_maps = dense.keep_depth_maps || options.reuse_depth_maps;
  const auto t = std::chrono::steady_clock::now();
  result.dense = recon::ReconstructDense(result.model, images, dense, {},
                                         options.reuse_depth_maps ? &state->depth_maps : nullptr);
  result.mvs_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
  for (const recon::DepthMeshStats& s : result.dense.images) {
    result.num_reused_depth_maps += s.reused ? 1 : 0;
  }
  if (options.reuse_depth_maps) {
    state->depth_maps = result.dense.depth_maps;
    if (!options.dense.keep_depth_maps) result.dense.depth_maps.clear();
  }
  return result;
}

CaptureReconstructionOptions ReconstructionOptionsOf(const ActiveModelOptions& options,
                                                     bool reuse_depth_maps) {
  CaptureReconstructionOptions out{.camera = options.camera,
                                   .match_neighbors = options.match_neighbors,
                                   .match_max_axis_angle_deg = options.match_max_axis_angle_deg,
                                   .sift = options.sift,
                                   .matching = options.matching,
                                   .sfm = options.sfm,
                                   .dense = options.dense,
                                   .reuse_depth_maps = reuse_depth_maps};
  if (out.dense.surface_region.isEmpty()) out.dense.surface_region = options.RegionOfInterest();
  return out;
}

void WriteCapturePoses(const std::filesystem::path& file, const std::vector<SE3d>& T_world_cams) {
  Trajectory poses;
  for (std::size_t i = 0; i < T_world_cams.size(); ++i) {
    poses.push_back(StampedPose{.t_ns = static_cast<Timestamp>(i) * 1'000'000'000,
                                .T_world_x = T_world_cams[i]});
  }
  io::WriteTumTrajectory(
      file, poses,
      io::TumWriteOptions{.time_decimals = 0, .comment = "T_world_cam of every image; t = index"});
}

}  // namespace mavis::pipelines::internal
