#include "mavis/recon/linear_mvs.h"

#include <algorithm>
#include <cmath>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::recon {

namespace {

struct Sample {
  float u, v;  // level pixels
  float b0, b1, b2;
  float intensity;
  float gradient;  // |grad I| at the sample
};

struct LevelSetup {
  int level = 0;
  Pinhole ref_camera;
  std::vector<Sample> samples;
  std::vector<int> triangle_begin;  // samples of triangle t: [begin[t], begin[t + 1])
  struct View {
    const cv::Mat* image = nullptr;
    Eigen::Matrix3d M;   // K_j R K_r^-1 (level)
    Eigen::Vector3d kt;  // K_j t (level)
  };
  std::vector<View> views;
  double density = 1.0;  // photo rows per vertex
};

// Bilinear (I, Iu, Iv) at (u, v); false outside [1, size - 2].
inline bool SampleImage(const cv::Mat& image, double u, double v, float out[3]) {
  if (!(u >= 1.0 && v >= 1.0 && u < image.cols - 2.0 && v < image.rows - 2.0)) return false;
  const int x = static_cast<int>(u), y = static_cast<int>(v);
  const float a = static_cast<float>(u - x), b = static_cast<float>(v - y);
  const float* p0 = image.ptr<float>(y) + 3 * x;
  const float* p1 = image.ptr<float>(y + 1) + 3 * x;
  const float w00 = (1 - a) * (1 - b), w01 = a * (1 - b), w10 = (1 - a) * b, w11 = a * b;
  for (int c = 0; c < 3; ++c) {
    out[c] = w00 * p0[c] + w01 * p0[3 + c] + w10 * p1[c] + w11 * p1[3 + c];
  }
  return true;
}

inline double Huber(double r, double k, double* weight) {
  const double a = std::abs(r);
  if (a <= k) {
    *weight = 1.0;
    return 0.5 * r * r;
  }
  *weight = k / a;
  return k * (a - 0.5 * k);
}

LevelSetup MakeLevel(const ImagePyramid& ref, const Pinhole& ref_camera,
                     const std::vector<NeighborView>& neighbors, const DepthMesh& mesh, int level,
                     double step_px) {
  LevelSetup s;
  s.level = level;
  const double factor = std::ldexp(1.0, -level);
  s.ref_camera = ref_camera.Scaled(factor);
  const cv::Mat& image = ref.levels[level];
  const Eigen::Matrix3d kinv = s.ref_camera.Kinv();
  for (const NeighborView& n : neighbors) {
    LevelSetup::View v;
    v.image = &n.image->levels[level];
    const Pinhole k = n.camera.Scaled(factor);
    v.M = k.K() * n.R_other_ref * kinv;
    v.kt = k.K() * n.t_other_ref;
    s.views.push_back(v);
  }
  // Samples on a global grid, each in the first triangle that contains it.
  const auto& tris = mesh.mesh.triangles;
  const auto& verts = mesh.mesh.vertices;
  s.triangle_begin.resize(tris.size() + 1, 0);
  for (std::size_t t = 0; t < tris.size(); ++t) {
    s.triangle_begin[t] = static_cast<int>(s.samples.size());
    Eigen::Vector2d p[3];
    for (int k = 0; k < 3; ++k) p[k] = (verts[tris[t][k]].array() + 0.5) * factor - 0.5;
    const Eigen::Vector2d lo = p[0].cwiseMin(p[1]).cwiseMin(p[2]);
    const Eigen::Vector2d hi = p[0].cwiseMax(p[1]).cwiseMax(p[2]);
    const Eigen::Vector2d e1 = p[1] - p[0], e2 = p[2] - p[0];
    const double den = e1.x() * e2.y() - e2.x() * e1.y();
    if (std::abs(den) < 1e-9) continue;
    const double y0 = std::ceil(lo.y() / step_px) * step_px;
    const double x0 = std::ceil(lo.x() / step_px) * step_px;
    for (double y = y0; y <= hi.y(); y += step_px) {
      for (double x = x0; x <= hi.x(); x += step_px) {
        const Eigen::Vector2d d(x - p[0].x(), y - p[0].y());
        const double b1 = (d.x() * e2.y() - e2.x() * d.y()) / den;
        const double b2 = (e1.x() * d.y() - d.x() * e1.y()) / den;
        const double b0 = 1.0 - b1 - b2;
        // Half-open on one side so a sample on a shared edge goes to one triangle only.
        if (b0 < 0.0 || b1 < 0.0 || b2 < 0.0 || b0 == 0.0) continue;
        float px[3];
        if (!SampleImage(image, x, y, px)) continue;
        s.samples.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(b0),
                             static_cast<float>(b1), static_cast<float>(b2), px[0],
                             std::hypot(px[1], px[2])});
      }
    }
  }
  s.triangle_begin[tris.size()] = static_cast<int>(s.samples.size());
  s.density = std::max(
      1.0, static_cast<double>(s.samples.size() * std::max<std::size_t>(1, s.views.size())) /
               std::max<std::size_t>(1, verts.size()));
  return s;
}

struct Hinge {
  int v[4];
  double c[4];  // residual = sum c_k rho_{v_k}
  double weight;
};

// Hinge rows: vertex opposite1 against the plane of triangle0 (in inverse depth).
std::vector<Hinge> MakeHinges(const DepthMesh& mesh, const LinearMvsOptions& o) {
  std::vector<Hinge> hinges;
  const auto& verts = mesh.mesh.vertices;
  for (const InteriorEdge& e : mesh.mesh.interior_edges) {
    const Eigen::Vector2d e1 = verts[e.v1] - verts[e.v0];
    const Eigen::Vector2d e2 = verts[e.opposite0] - verts[e.v0];
    const double den = e1.x() * e2.y() - e2.x() * e1.y();
    if (std::abs(den) < 1e-9) continue;  // sliver: no plane to extrapolate
    const Eigen::Vector3d b =
        Barycentric(verts[e.v0], verts[e.v1], verts[e.opposite0], verts[e.opposite1]);
    if (!b.allFinite() || b.cwiseAbs().maxCoeff() > 20.0) continue;
    Hinge h;
    h.v[0] = e.v0;
    h.v[1] = e.v1;
    h.v[2] = e.opposite0;
    h.v[3] = e.opposite1;
    h.c[0] = -b[0];
    h.c[1] = -b[1];
    h.c[2] = -b[2];
    h.c[3] = 1.0;
    h.weight = o.smooth_weight * (e.constrained ? o.edge_smooth_factor : 1.0);
    hinges.push_back(h);
  }
  return hinges;
}

class Problem {
 public:
  Problem(const DepthMesh& mesh, const LinearMvsOptions& o)
      : mesh_(mesh), o_(o), hinges_(MakeHinges(mesh, o)) {
    n_ = static_cast<int>(mesh.mesh.vertices.size());
  }

  // Energy and normal equations at rho; photo rows only when setup != nullptr.
  double Linearize(const std::vector<double>& rho, const LevelSetup* setup, double density,
                   double tikhonov_weight, double tikhonov_rho, std::vector<double>* photo_sq,
                   int* photo_rows) {
    triplets_.clear();
    gradient_ = Eigen::VectorXd::Zero(n_);
    double energy = 0.0;
    double sq = 0.0;
    int rows = 0;
    const auto& tris = mesh_.mesh.triangles;
    if (setup != nullptr) {
      const double k = o_.huber_intensity;
      for (std::size_t t = 0; t < tris.size(); ++t) {
        const Eigen::Vector3i& tri = tris[t];
        const double r0 = rho[tri[0]], r1 = rho[tri[1]], r2 = rho[tri[2]];
        Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
        Eigen::Vector3d g = Eigen::Vector3d::Zero();
        double tri_sq = 0.0;
        int tri_rows = 0;
        for (int i = setup->triangle_begin[t]; i < setup->triangle_begin[t + 1]; ++i) {
          const Sample& s = setup->samples[i];
          const double r = s.b0 * r0 + s.b1 * r1 + s.b2 * r2;
          if (r <= 0.0) continue;
          const Eigen::Vector3d beta(s.b0, s.b1, s.b2);
          for (const LevelSetup::View& view : setup->views) {
            const Eigen::Vector3d q = view.M * Eigen::Vector3d(s.u, s.v, 1.0) + r * view.kt;
            if (q.z() <= 1e-9) continue;
            const double x = q.x() / q.z(), y = q.y() / q.z();
            float px[3];
            if (!SampleImage(*view.image, x, y, px)) continue;
            const double res = px[0] - s.intensity;
            const double dx = (view.kt.x() - x * view.kt.z()) / q.z();
            const double dy = (view.kt.y() - y * view.kt.z()) / q.z();
            const double J = px[1] * dx + px[2] * dy;
            double w = 1.0;
            energy += o_.photo_weight * Huber(res, k, &w);
            w *= o_.photo_weight;
            H.noalias() += (w * J * J) * beta * beta.transpose();
            g.noalias() += (w * J * res) * beta;
            tri_sq += res * res;
            ++tri_rows;
          }
        }
        if (photo_sq != nullptr) (*photo_sq)[t] = tri_rows > 0 ? tri_sq / tri_rows : -1.0;
        sq += tri_sq;
        rows += tri_rows;
        if (tri_rows == 0) continue;
        for (int a = 0; a < 3; ++a) {
          gradient_[tri[a]] += g[a];
          for (int b = 0; b < 3; ++b) triplets_.emplace_back(tri[a], tri[b], H(a, b));
        }
      }
    }
    if (photo_rows != nullptr) *photo_rows = rows;
    last_photo_sq_ = sq;
    // Anchors.
    for (std::size_t a = 0; a < mesh_.anchor_vertex.size(); ++a) {
      const int v = mesh_.anchor_vertex[a];
      const double target = mesh_.anchor_inverse_depth[a];
      const double w = density * o_.anchor_weight * o_.anchor_weight / (target * target);
      const double e = rho[v] - target;
      energy += 0.5 * w * e * e;
      triplets_.emplace_back(v, v, w);
      gradient_[v] += w * e;
    }
    // Hinges, relative to the local inverse depth.
    for (const Hinge& h : hinges_) {
      double e = 0.0, mean = 0.0;
      for (int k = 0; k < 4; ++k) {
        e += h.c[k] * rho[h.v[k]];
        mean += 0.25 * rho[h.v[k]];
      }
      if (mean <= 0.0) continue;
      const double w = density * h.weight * h.weight / (mean * mean);
      energy += 0.5 * w * e * e;
      for (int a = 0; a < 4; ++a) {
        gradient_[h.v[a]] += w * h.c[a] * e;
        for (int b = 0; b < 4; ++b) triplets_.emplace_back(h.v[a], h.v[b], w * h.c[a] * h.c[b]);
      }
    }
    if (tikhonov_weight > 0.0) {
      const double w = density * tikhonov_weight / (tikhonov_rho * tikhonov_rho);
      for (int v = 0; v < n_; ++v) {
        const double e = rho[v] - tikhonov_rho;
        energy += 0.5 * w * e * e;
        triplets_.emplace_back(v, v, w);
        gradient_[v] += w * e;
      }
    }
    return energy;
  }

  // Solves (H + mu diag(H) + eps) delta = -g; false when the factorisation fails.
  bool Solve(double mu, Eigen::VectorXd* delta) {
    Eigen::SparseMatrix<double> H(n_, n_);
    H.setFromTriplets(triplets_.begin(), triplets_.end());
    Eigen::VectorXd diag = H.diagonal();
    const double eps = 1e-9 * std::max(1.0, diag.maxCoeff());
    for (int v = 0; v < n_; ++v) H.coeffRef(v, v) += mu * diag[v] + eps;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(H);
    if (solver.info() != Eigen::Success) return false;
    *delta = solver.solve(-gradient_);
    return solver.info() == Eigen::Success && delta->allFinite();
  }

  double last_photo_sq() const { return last_photo_sq_; }

 private:
  const DepthMesh& mesh_;
  const LinearMvsOptions& o_;
  std::vector<Hinge> hinges_;
  int n_ = 0;
  std::vector<Eigen::Triplet<double>> triplets_;
  Eigen::VectorXd gradient_;
  double last_photo_sq_ = 0.0;
};

struct RhoRange {
  double lo = 1e-6, hi = 1e6;
  void Clamp(std::vector<double>* rho) const {
    for (double& r : *rho) r = std::clamp(r, lo, hi);
  }
};

RhoRange AnchorRange(const DepthMesh& mesh) {
  RhoRange range;
  if (mesh.anchor_inverse_depth.empty()) return range;
  const auto [mn, mx] =
      std::minmax_element(mesh.anchor_inverse_depth.begin(), mesh.anchor_inverse_depth.end());
  range.lo = 0.5 * *mn;
  range.hi = 2.0 * *mx;
  return range;
}

double Median(std::vector<double> v) {
  MAVIS_CHECK(!v.empty());
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Levenberg-Marquardt iterations at one level; returns the photometric RMSE at the end.
void RunLevel(Problem* problem, const LevelSetup& setup, int iterations, const RhoRange& range,
              DepthMesh* mesh, LinearMvsSummary* summary) {
  std::vector<double>& rho = mesh->inverse_depth;
  double mu = 1e-3;
  double energy = problem->Linearize(rho, &setup, setup.density, 0.0, 1.0, nullptr, nullptr);
  for (int it = 0; it < iterations; ++it) {
    Eigen::VectorXd delta;
    if (!problem->Solve(mu, &delta)) break;
    std::vector<double> candidate = rho;
    for (std::size_t v = 0; v < rho.size(); ++v) candidate[v] += delta[v];
    range.Clamp(&candidate);
    const double candidate_energy =
        problem->Linearize(candidate, &setup, setup.density, 0.0, 1.0, nullptr, nullptr);
    if (candidate_energy < energy) {
      rho = std::move(candidate);
      energy = candidate_energy;
      mu = std::max(1e-6, mu / 3.0);
      ++summary->accepted_steps;
    } else {
      mu *= 8.0;
      ++summary->rejected_steps;
      energy = problem->Linearize(rho, &setup, setup.density, 0.0, 1.0, nullptr, nullptr);
    }
  }
}

void MarkTriangles(Problem* problem, const LevelSetup& setup, const Pinhole& ref_camera,
                   const LinearMvsOptions& o, DepthMesh* mesh, LinearMvsSummary* summary) {
  const std::size_t nt = mesh->mesh.triangles.size();
  std::vector<double> photo_sq(nt, -1.0);
  int rows = 0;
  problem->Linearize(mesh->inverse_depth, &setup, setup.density, 0.0, 1.0, &photo_sq, &rows);
  summary->final_photo_rmse = rows > 0 ? std::sqrt(problem->last_photo_sq() / rows) : 0.0;
  const double cos_grazing = std::cos(o.max_grazing_angle_deg * M_PI / 180.0);
  const double max_sq = o.max_photo_residual * o.max_photo_residual;
  int valid = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    const Eigen::Vector3i& tri = mesh->mesh.triangles[t];
    Eigen::Vector2d uv[3];
    double r[3];
    bool ok = true;
    for (int k = 0; k < 3; ++k) {
      uv[k] = mesh->mesh.vertices[tri[k]];
      r[k] = mesh->inverse_depth[tri[k]];
      ok = ok && r[k] > 0.0;
    }
    const int begin = setup.triangle_begin[t], end = setup.triangle_begin[t + 1];
    // Triangles with samples need a view that saw them, a small error and some texture (the
    // photometric term cannot place a blank sky or wall); tiny ones keep.
    if (ok && end > begin) {
      double gradient = 0.0;
      for (int i = begin; i < end; ++i) gradient += setup.samples[i].gradient;
      ok = photo_sq[t] >= 0.0 && photo_sq[t] <= max_sq &&
           gradient / (end - begin) >= o.min_texture_gradient;
    }
    if (ok) {
      const Plane plane = PlaneFromInverseDepths(ref_camera, uv, r);
      const Eigen::Vector3d ray = ref_camera.Ray((uv[0] + uv[1] + uv[2]) / 3.0).normalized();
      ok = plane.normal.allFinite() && std::abs(plane.normal.dot(ray)) >= cos_grazing;
    }
    mesh->triangle_valid[t] = ok ? 1 : 0;
    valid += ok ? 1 : 0;
  }
  summary->valid_triangle_fraction = nt > 0 ? static_cast<double>(valid) / nt : 0.0;
  summary->num_samples = static_cast<int>(setup.samples.size());
}

}  // namespace

void LinearMvsOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(pyramid_levels, 1);
  MAVIS_CHECK_OPTION_LE(pyramid_levels, 6);
  MAVIS_CHECK_OPTION_GE(iterations, 0);
  MAVIS_CHECK_OPTION_GT(sample_step_px, 0.0);
  MAVIS_CHECK_OPTION_GT(photo_weight, 0.0);
  MAVIS_CHECK_OPTION_GE(anchor_weight, 0.0);
  MAVIS_CHECK_OPTION_GE(smooth_weight, 0.0);
  MAVIS_CHECK_OPTION_GE(edge_smooth_factor, 0.0);
  MAVIS_CHECK_OPTION_GT(huber_intensity, 0.0);
  MAVIS_CHECK_OPTION_GT(max_photo_residual, 0.0);
  MAVIS_CHECK_OPTION_GT(max_grazing_angle_deg, 0.0);
  MAVIS_CHECK_OPTION_LE(max_grazing_angle_deg, 90.0);
  MAVIS_CHECK_OPTION_GE(min_texture_gradient, 0.0);
  MAVIS_CHECK_OPTION_GE(fine_iterations, -1);
}

ImagePyramid MakeImagePyramid(const cv::Mat& grey, int num_levels, double blur_sigma_px) {
  MAVIS_CHECK(grey.type() == CV_8UC1 && !grey.empty());
  MAVIS_CHECK(num_levels >= 1);
  ImagePyramid pyramid;
  cv::Mat level;
  grey.convertTo(level, CV_32F, 1.0 / 255.0);
  if (blur_sigma_px > 0.0) cv::GaussianBlur(level, level, cv::Size(0, 0), blur_sigma_px);
  for (int l = 0; l < num_levels; ++l) {
    if (l > 0) cv::pyrDown(level, level);
    cv::Mat gx, gy;
    // Central differences: d/du of the bilinear image at pixel centres.
    cv::Sobel(level, gx, CV_32F, 1, 0, 1, 0.5);
    cv::Sobel(level, gy, CV_32F, 0, 1, 1, 0.5);
    cv::Mat packed;
    cv::merge(std::vector<cv::Mat>{level, gx, gy}, packed);
    pyramid.levels.push_back(packed);
  }
  return pyramid;
}

LinearMvsSummary SolveLinearMvs(const ImagePyramid& ref, const Pinhole& ref_camera,
                                const std::vector<NeighborView>& neighbors, DepthMesh* mesh,
                                const LinearMvsOptions& options) {
  options.Check();
  MAVIS_CHECK(mesh != nullptr && !mesh->anchor_vertex.empty(), "linear MVS needs anchors");
  LinearMvsSummary summary;
  Problem problem(*mesh, options);
  const int levels = std::min<int>(options.pyramid_levels, static_cast<int>(ref.levels.size()));
  const RhoRange range = AnchorRange(*mesh);

  // Initialisation: anchors + hinges + a weak pull to the median, one linear solve.
  const double rho_median = Median(mesh->anchor_inverse_depth);
  mesh->inverse_depth.assign(mesh->mesh.vertices.size(), rho_median);
  problem.Linearize(mesh->inverse_depth, nullptr, 1.0, 1e-3, rho_median, nullptr, nullptr);
  Eigen::VectorXd delta;
  if (problem.Solve(0.0, &delta)) {
    for (std::size_t v = 0; v < mesh->inverse_depth.size(); ++v) {
      mesh->inverse_depth[v] += delta[v];
    }
  }
  range.Clamp(&mesh->inverse_depth);

  const LevelSetup finest = MakeLevel(ref, ref_camera, neighbors, *mesh, 0, options.sample_step_px);
  {
    int rows = 0;
    problem.Linearize(mesh->inverse_depth, &finest, finest.density, 0.0, 1.0, nullptr, &rows);
    summary.initial_photo_rmse = rows > 0 ? std::sqrt(problem.last_photo_sq() / rows) : 0.0;
  }
  for (int level = levels - 1; level >= 0; --level) {
    if (level == 0) {
      const int steps = options.fine_iterations >= 0 ? options.fine_iterations : options.iterations;
      RunLevel(&problem, finest, steps, range, mesh, &summary);
    } else {
      const LevelSetup setup =
          MakeLevel(ref, ref_camera, neighbors, *mesh, level, options.sample_step_px);
      RunLevel(&problem, setup, options.iterations, range, mesh, &summary);
    }
  }
  MarkTriangles(&problem, finest, ref_camera, options, mesh, &summary);
  return summary;
}

LinearMvsSummary LinearMvsStep(const ImagePyramid& ref, const Pinhole& ref_camera,
                               const std::vector<NeighborView>& neighbors, int level,
                               DepthMesh* mesh, const LinearMvsOptions& options) {
  options.Check();
  MAVIS_CHECK(mesh != nullptr && level >= 0 && level < static_cast<int>(ref.levels.size()));
  LinearMvsSummary summary;
  Problem problem(*mesh, options);
  const LevelSetup setup =
      MakeLevel(ref, ref_camera, neighbors, *mesh, level, options.sample_step_px);
  int rows = 0;
  problem.Linearize(mesh->inverse_depth, &setup, setup.density, 0.0, 1.0, nullptr, &rows);
  summary.initial_photo_rmse = rows > 0 ? std::sqrt(problem.last_photo_sq() / rows) : 0.0;
  Eigen::VectorXd delta;
  if (problem.Solve(0.0, &delta)) {
    for (std::size_t v = 0; v < mesh->inverse_depth.size(); ++v) {
      mesh->inverse_depth[v] += delta[v];
    }
    ++summary.accepted_steps;
  }
  problem.Linearize(mesh->inverse_depth, &setup, setup.density, 0.0, 1.0, nullptr, &rows);
  summary.final_photo_rmse = rows > 0 ? std::sqrt(problem.last_photo_sq() / rows) : 0.0;
  summary.num_samples = static_cast<int>(setup.samples.size());
  return summary;
}

}  // namespace mavis::recon
