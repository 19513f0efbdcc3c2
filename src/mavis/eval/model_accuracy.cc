#include "mavis/eval/model_accuracy.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>

#include <Eigen/Geometry>

#include "mavis/base/errors.h"

namespace mavis::eval {

namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double den = d1 - d3;
    return den != 0.0 ? Eigen::Vector3d(a + (d1 / den) * ab) : a;
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double den = d2 - d6;
    return den != 0.0 ? Eigen::Vector3d(a + (d2 / den) * ac) : a;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double den = (d4 - d3) + (d5 - d6);
    return den != 0.0 ? Eigen::Vector3d(b + ((d4 - d3) / den) * (c - b)) : b;
  }
  const double sum = va + vb + vc;
  if (sum == 0.0) return a;  // degenerate: a point or a segment seen edge-on
  const double v = vb / sum, w = vc / sum;
  return a + ab * v + ac * w;
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1)));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

double TotalArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    area += 0.5 * (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                      .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]])
                      .norm();
  }
  return area;
}

}  // namespace

struct SurfaceDistance::Impl {
  struct Node {
    Eigen::AlignedBox3d box;
    int left = -1, right = -1;  // children; leaves have left < 0
    int begin = 0, end = 0;     // primitive range for leaves
  };
  std::vector<Eigen::Vector3d> a, b, c;  // primitives (a == b == c for points)
  std::vector<Node> nodes;

  int Build(std::vector<int>& order, int begin, int end,
            const std::vector<Eigen::Vector3d>& centroids) {
    Node node;
    for (int i = begin; i < end; ++i) {
      node.box.extend(a[order[i]]);
      node.box.extend(b[order[i]]);
      node.box.extend(c[order[i]]);
    }
    const int index = static_cast<int>(nodes.size());
    nodes.push_back(node);
    if (end - begin <= 4) {
      nodes[index].begin = begin;
      nodes[index].end = end;
      return index;
    }
    Eigen::AlignedBox3d cbox;
    for (int i = begin; i < end; ++i) cbox.extend(centroids[order[i]]);
    int axis = 0;
    cbox.sizes().maxCoeff(&axis);
    const int mid = (begin + end) / 2;
    std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end,
                     [&](int x, int y) { return centroids[x][axis] < centroids[y][axis]; });
    const int left = Build(order, begin, mid, centroids);
    const int right = Build(order, mid, end, centroids);
    nodes[index].left = left;
    nodes[index].right = right;
    return index;
  }

  void Query(int n, const Eigen::Vector3d& p, double* best2) const {
    const Node& node = nodes[n];
    if (node.left < 0) {
      for (int i = node.begin; i < node.end; ++i) {
        const Eigen::Vector3d q = ClosestOnTriangle(p, a[i], b[i], c[i]);
        *best2 = std::min(*best2, (q - p).squaredNorm());
      }
      return;
    }
    const double dl = nodes[node.left].box.squaredExteriorDistance(p);
    const double dr = nodes[node.right].box.squaredExteriorDistance(p);
    const int first = dl <= dr ? node.left : node.right;
    const int second = dl <= dr ? node.right : node.left;
    if (std::min(dl, dr) < *best2) Query(first, p, best2);
    if (std::max(dl, dr) < *best2) Query(second, p, best2);
  }
};

SurfaceDistance::SurfaceDistance(const TriangleMesh& mesh) : impl_(new Impl) {
  MAVIS_CHECK(mesh.IsConsistent());
  std::vector<Eigen::Vector3d> a, b, c;
  if (mesh.triangles.empty()) {
    a = mesh.vertices;
  } else {
    for (const Eigen::Vector3i& t : mesh.triangles) {
      a.push_back(mesh.vertices[t[0]]);
      b.push_back(mesh.vertices[t[1]]);
      c.push_back(mesh.vertices[t[2]]);
    }
  }
  if (b.empty()) b = c = a;
  MAVIS_CHECK(!a.empty(), "distance to an empty mesh");
  std::vector<Eigen::Vector3d> centroids(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) centroids[i] = (a[i] + b[i] + c[i]) / 3.0;
  std::vector<int> order(a.size());
  std::iota(order.begin(), order.end(), 0);
  impl_->a = a;
  impl_->b = b;
  impl_->c = c;
  impl_->Build(order, 0, static_cast<int>(order.size()), centroids);
  // Store the primitives in leaf order so leaves index them directly.
  for (std::size_t i = 0; i < order.size(); ++i) {
    impl_->a[i] = a[order[i]];
    impl_->b[i] = b[order[i]];
    impl_->c[i] = c[order[i]];
  }
}

SurfaceDistance::~SurfaceDistance() { delete impl_; }

double SurfaceDistance::Distance(const Eigen::Vector3d& p) const {
  double best2 = std::numeric_limits<double>::infinity();
  impl_->Query(0, p, &best2);
  return std::sqrt(best2);
}

void ModelAccuracyOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(tau_m, 0.0);
  MAVIS_CHECK_OPTION_GE(sample_spacing_m, 0.0);
  MAVIS_CHECK_OPTION_GT(max_samples, 0);
}

std::vector<Eigen::Vector3d> SampleSurface(const TriangleMesh& mesh, double spacing_m,
                                           std::uint64_t seed) {
  MAVIS_CHECK(spacing_m > 0.0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<Eigen::Vector3d> samples;
  const double per_area = 1.0 / (spacing_m * spacing_m);
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d& a = mesh.vertices[t[0]];
    const Eigen::Vector3d& b = mesh.vertices[t[1]];
    const Eigen::Vector3d& c = mesh.vertices[t[2]];
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const double expected = area * per_area;
    int count = static_cast<int>(expected);
    if (uniform(rng) < expected - count) ++count;
    for (int k = 0; k < count; ++k) {
      double u = uniform(rng), v = uniform(rng);
      if (u + v > 1.0) {
        u = 1.0 - u;
        v = 1.0 - v;
      }
      samples.push_back(a + u * (b - a) + v * (c - a));
    }
  }
  return samples;
}

ModelAccuracy EvaluateModelAccuracy(const TriangleMesh& model, const TriangleMesh& ground_truth,
                                    const ModelAccuracyOptions& options,
                                    const TriangleMesh* accuracy_reference) {
  options.Check();
  MAVIS_CHECK(!ground_truth.triangles.empty(), "the ground truth needs faces");
  MAVIS_CHECK(!model.vertices.empty(), "the model is empty");
  MAVIS_CHECK(accuracy_reference == nullptr || !accuracy_reference->triangles.empty(),
              "the accuracy reference needs faces");
  ModelAccuracy out;
  out.tau_m = options.tau_m;
  double spacing = options.sample_spacing_m > 0.0 ? options.sample_spacing_m : 0.5 * options.tau_m;
  const double max_area = std::max(TotalArea(model), TotalArea(ground_truth));
  const double limit = static_cast<double>(options.max_samples);
  if (max_area / (spacing * spacing) > limit) spacing = std::sqrt(max_area / limit);
  out.sample_spacing_m = spacing;

  std::vector<Eigen::Vector3d> model_samples =
      model.triangles.empty() ? model.vertices : SampleSurface(model, spacing, options.seed);
  const std::vector<Eigen::Vector3d> gt_samples =
      SampleSurface(ground_truth, spacing, options.seed + 1);
  if (options.crop_margin_m >= 0.0) {
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& v : ground_truth.vertices) box.extend(v);
    box.min().array() -= options.crop_margin_m;
    box.max().array() += options.crop_margin_m;
    const std::size_t before = model_samples.size();
    model_samples.erase(std::remove_if(model_samples.begin(), model_samples.end(),
                                       [&](const Eigen::Vector3d& p) { return !box.contains(p); }),
                        model_samples.end());
    out.num_cropped_samples = static_cast<std::int64_t>(before - model_samples.size());
  }
  out.num_model_samples = static_cast<std::int64_t>(model_samples.size());
  out.num_gt_samples = static_cast<std::int64_t>(gt_samples.size());

  const SurfaceDistance to_gt(accuracy_reference != nullptr ? *accuracy_reference : ground_truth);
  std::vector<double> d(model_samples.size());
  double sum = 0.0, sum2 = 0.0;
  std::int64_t within = 0;
  for (std::size_t i = 0; i < model_samples.size(); ++i) {
    d[i] = to_gt.Distance(model_samples[i]);
    sum += d[i];
    sum2 += d[i] * d[i];
    within += d[i] <= options.tau_m ? 1 : 0;
  }
  if (!d.empty()) {
    const double n = static_cast<double>(d.size());
    out.mean_m = sum / n;
    out.rms_m = std::sqrt(sum2 / n);
    out.median_m = Percentile(d, 0.5);
    out.p90_m = Percentile(d, 0.9);
    out.model_within_tau = static_cast<double>(within) / n;
  }

  const SurfaceDistance to_model(model);
  std::int64_t c1 = 0, c2 = 0;
  double csum = 0.0;
  for (const Eigen::Vector3d& p : gt_samples) {
    const double e = to_model.Distance(p);
    csum += e;
    c1 += e <= options.tau_m ? 1 : 0;
    c2 += e <= 2.0 * options.tau_m ? 1 : 0;
  }
  if (!gt_samples.empty()) {
    const double n = static_cast<double>(gt_samples.size());
    out.completeness_tau = static_cast<double>(c1) / n;
    out.completeness_2tau = static_cast<double>(c2) / n;
    out.completeness_mean_m = csum / n;
  }
  return out;
}

}  // namespace mavis::eval
