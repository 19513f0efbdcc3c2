#pragma once

// The linear MVS step of the thesis (§4.3 of the notes, docs/mvs.md): the inverse depths of a
// DepthMesh are refined against 2-4 neighbour views by Gauss-Newton on
//   E = sum_samples,views huber(I_j(pi_j(X(p; rho))) - I_r(p))
//     + D sum_anchors (w_a (rho_v - rho_v^sfm) / rho_v^sfm)^2
//     + D sum_interior_edges (w_e (rho_4 - sum_k beta_k(p_4) rho_k) / rho_edge)^2,
// where X(p; rho) = K_r^-1 p / rho(p) and rho(p) is the barycentric mix of the triangle's
// vertices, the hinge term asks the vertex across an edge to lie on the plane of the other
// triangle (w_e is small on edges snapped to image edges), and D (photo samples per vertex) keeps
// the balance independent of the mesh density. Each step is one sparse Cholesky solve
// (Eigen::SimplicialLDLT) with Levenberg damping; coarse to fine over an image pyramid.

#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "mavis/recon/inverse_depth_mesh.h"
#include "mavis/recon/plane_homography.h"

namespace mavis::recon {

// Grey image pyramid with gradients: level L is CV_32FC3 (I, dI/du, dI/dv), I in [0, 1], at
// 2^-L of the size of level 0.
struct ImagePyramid {
  std::vector<cv::Mat> levels;
  int width(int level) const { return levels[level].cols; }
  int height(int level) const { return levels[level].rows; }
};

// grey: CV_8UC1. Level 0 is smoothed by blur_sigma_px (0: not).
ImagePyramid MakeImagePyramid(const cv::Mat& grey, int num_levels, double blur_sigma_px = 0.8);

struct NeighborView {
  const ImagePyramid* image = nullptr;
  Pinhole camera;  // at pyramid level 0
  Eigen::Matrix3d R_other_ref = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t_other_ref = Eigen::Vector3d::Zero();  // X_other = R X_ref + t
};

struct LinearMvsOptions {
  int pyramid_levels = 2;
  int iterations = 4;
  double sample_step_px = 2.0;
  double photo_weight = 1.0;
  double anchor_weight = 4.0;
  double smooth_weight = 0.3;
  double edge_smooth_factor = 0.05;
  double huber_intensity = 0.1;
  double max_photo_residual = 0.25;
  double max_grazing_angle_deg = 80.0;  // triangles seen more obliquely are not kept
  double min_texture_gradient = 0.004;  // mean |grad I| per pixel below which a triangle is dropped
  int fine_iterations = -1;             // steps at full resolution; < 0: `iterations`
  void Check() const;
};

struct LinearMvsSummary {
  double initial_photo_rmse = 0.0;  // at level 0 after the anchor/smoothness initialisation
  double final_photo_rmse = 0.0;
  int accepted_steps = 0;
  int rejected_steps = 0;
  int num_samples = 0;  // at level 0
  double valid_triangle_fraction = 0.0;
};

// Initialises mesh->inverse_depth from the anchors (smoothness-regularised interpolation) and
// runs the photometric Gauss-Newton. Marks triangles invalid that no neighbour sees, that keep a
// large photometric error, or that are seen at grazing angles.
LinearMvsSummary SolveLinearMvs(const ImagePyramid& ref, const Pinhole& ref_camera,
                                const std::vector<NeighborView>& neighbors, DepthMesh* mesh,
                                const LinearMvsOptions& options);

// One step: the same solver with the current inverse depths as the start (no initialisation),
// a single Gauss-Newton iteration at `level`. For tests and ablations.
LinearMvsSummary LinearMvsStep(const ImagePyramid& ref, const Pinhole& ref_camera,
                               const std::vector<NeighborView>& neighbors, int level,
                               DepthMesh* mesh, const LinearMvsOptions& options);

}  // namespace mavis::recon
