// Coverage evaluation and one next-best-view planning iteration on a synthetic stand-in for a
// reconstructed house: a 30 x 30 m ground at 0.2 m faces and an 8 x 6 x 4 m block at 0.1 m
// faces (about 66k faces, the size of a depth-9 Poisson surface of the structure scene), seen
// by the thesis' initial capture: 72 views on a circle of 12 m radius at 6 m height, 640 x 368.
// The target is <= 1 s of planning per iteration (DESIGN.md, nbv).
//
// With $MAVIS_NBV_OUT set, BM_PlanIteration also writes the data of the docs figure there
// (scripts/plot_nbv.py): faces_before.csv / faces_after.csv (centroid, normal, state of the
// faces near the house), views.csv (initial views), plan.csv (planned views in flight order) and
// path.csv (the flight path).

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <benchmark/benchmark.h>

#include "mavis/nbv/coverage.h"
#include "mavis/nbv/nbv_planner.h"

namespace {

using mavis::TriangleMesh;
using mavis::nbv::CameraView;

void AppendRect(const Eigen::Vector3d& corner, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
                int nu, int nv, TriangleMesh* mesh) {
  const int base = static_cast<int>(mesh->vertices.size());
  for (int j = 0; j <= nv; ++j) {
    for (int i = 0; i <= nu; ++i) {
      mesh->vertices.push_back(corner + u * (static_cast<double>(i) / nu) +
                               v * (static_cast<double>(j) / nv));
    }
  }
  for (int j = 0; j < nv; ++j) {
    for (int i = 0; i < nu; ++i) {
      const int p = base + j * (nu + 1) + i;
      mesh->triangles.emplace_back(p, p + 1, p + nu + 2);
      mesh->triangles.emplace_back(p, p + nu + 2, p + nu + 1);
    }
  }
}

const TriangleMesh& House() {
  static const TriangleMesh mesh = [] {
    TriangleMesh m;
    const Eigen::Vector3d X = Eigen::Vector3d::UnitX(), Y = Eigen::Vector3d::UnitY(),
                          Z = Eigen::Vector3d::UnitZ();
    AppendRect({-15, -15, 0}, 30 * X, 30 * Y, 150, 150, &m);
    // Walls wound for outward normals (u x v points out).
    AppendRect({-4, -3, 0}, 4 * Z, 6 * Y, 40, 60, &m);  // -x
    AppendRect({4, -3, 0}, 6 * Y, 4 * Z, 60, 40, &m);   // +x
    AppendRect({-4, -3, 0}, 8 * X, 4 * Z, 80, 40, &m);  // -y
    AppendRect({-4, 3, 0}, 4 * Z, 8 * X, 40, 80, &m);   // +y
    AppendRect({-4, -3, 4}, 8 * X, 6 * Y, 80, 60, &m);  // roof
    return m;
  }();
  return mesh;
}

CameraView Camera() {
  return CameraView{.fx = 530.0,
                    .fy = 530.0,
                    .cx = 319.5,
                    .cy = 183.5,
                    .width = 640,
                    .height = 368,
                    .T_world_cam = {}};
}

std::vector<CameraView> InitialCircle() {
  std::vector<CameraView> views;
  for (int i = 0; i < 72; ++i) {
    const double a = 2.0 * M_PI * i / 72;
    views.push_back(mavis::nbv::WithPose(
        Camera(), mavis::nbv::LookAt(Eigen::Vector3d(12 * std::cos(a), 12 * std::sin(a), 6),
                                     Eigen::Vector3d(0, 0, 1.5))));
  }
  return views;
}

void WriteFaces(const std::filesystem::path& file, const mavis::nbv::CoverageResult& coverage) {
  std::ofstream out(file);
  out << "x,y,z,nx,ny,nz,state\n";
  for (std::size_t f = 0; f < coverage.faces.size(); ++f) {
    const Eigen::Vector3d& c = coverage.geometry.centroids[f];
    const Eigen::Vector3d& n = coverage.geometry.normals[f];
    if (std::abs(c.x()) > 9.0 || std::abs(c.y()) > 9.0) continue;
    // Two faces in seven are plenty for a scatter plot (hashed: no stripes of the grid).
    if ((f * 2654435761u) % 7 > 1) continue;
    out << c.x() << ',' << c.y() << ',' << c.z() << ',' << n.x() << ',' << n.y() << ',' << n.z()
        << ',' << static_cast<int>(coverage.faces[f].state) << '\n';
  }
}

void WriteFigureData(const std::filesystem::path& dir, const mavis::nbv::CoverageResult& before,
                     const mavis::nbv::CoverageResult& after, const std::vector<CameraView>& views,
                     const mavis::nbv::NbvPlan& plan) {
  std::filesystem::create_directories(dir);
  WriteFaces(dir / "faces_before.csv", before);
  WriteFaces(dir / "faces_after.csv", after);
  auto write_pose = [](std::ofstream& out, const mavis::SE3d& T) {
    const Eigen::Vector3d p = T.translation();
    const Eigen::Vector3d a = T.rotation() * Eigen::Vector3d::UnitZ();
    out << p.x() << ',' << p.y() << ',' << p.z() << ',' << a.x() << ',' << a.y() << ',' << a.z();
  };
  std::ofstream v(dir / "views.csv");
  v << "x,y,z,ax,ay,az\n";
  for (const CameraView& view : views) {
    write_pose(v, view.T_world_cam);
    v << '\n';
  }
  std::ofstream p(dir / "plan.csv");
  p << "x,y,z,ax,ay,az,plane,gain_m2\n";
  for (const auto& view : plan.views) {
    write_pose(p, view.T_world_cam);
    p << ',' << view.plane_index << ',' << view.gain_m2 << '\n';
  }
  std::ofstream path(dir / "path.csv");
  path << "x,y,z\n";
  for (const Eigen::Vector3d& w : plan.path_world)
    path << w.x() << ',' << w.y() << ',' << w.z() << '\n';
  std::ofstream summary(dir / "summary.csv");
  summary << "stage,reconstructed,weak,unseen\n";
  const Eigen::Vector3d lo(-6, -5, -1), hi(6, 5, 8);
  for (const auto& [name, c] : {std::pair{"before", &before}, std::pair{"after", &after}}) {
    const mavis::nbv::CoverageSummary s = mavis::nbv::SummarizeInBox(*c, lo, hi);
    summary << name << ',' << s.reconstructed_fraction() << ',' << s.weak_fraction() << ','
            << s.unseen_fraction() << '\n';
  }
}

void BM_Coverage(benchmark::State& state) {
  const TriangleMesh& mesh = House();
  const std::vector<CameraView> views = InitialCircle();
  mavis::nbv::CoverageOptions options;
  options.num_threads = static_cast<int>(state.range(0));
  mavis::nbv::CoverageResult coverage;
  for (auto _ : state) {
    coverage = mavis::nbv::EvaluateCoverage(mesh, views, options);
    benchmark::DoNotOptimize(coverage.summary);
  }
  state.counters["faces"] = static_cast<double>(mesh.triangles.size());
  state.counters["reconstructed_pct"] = 100.0 * coverage.summary.reconstructed_fraction();
  state.counters["weak_pct"] = 100.0 * coverage.summary.weak_fraction();
  state.counters["unseen_pct"] = 100.0 * coverage.summary.unseen_fraction();
}
BENCHMARK(BM_Coverage)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_PlanIteration(benchmark::State& state) {
  const TriangleMesh& mesh = House();
  const std::vector<CameraView> views = InitialCircle();
  const mavis::nbv::CoverageResult coverage = mavis::nbv::EvaluateCoverage(mesh, views, {});
  mavis::nbv::NbvPlannerOptions options;
  options.region_min = Eigen::Vector3d(-6, -5, -1);
  options.region_max = Eigen::Vector3d(6, 5, 8);
  options.num_threads = static_cast<int>(state.range(0));
  mavis::nbv::NbvPlan plan;
  for (auto _ : state) {
    plan = mavis::nbv::PlanNextBestViews(mesh, coverage, views, Camera(),
                                         views.back().center_world(), options);
    benchmark::DoNotOptimize(plan.views);
  }
  state.counters["views"] = static_cast<double>(plan.views.size());
  state.counters["candidates"] = plan.num_candidates;
  state.counters["patches"] = plan.num_patches;
  state.counters["visibility_s"] = plan.timings.visibility_s;
  state.counters["selection_s"] = plan.timings.selection_s;
  state.counters["gain_m2"] = plan.expected_gain_m2;
  if (const char* out = std::getenv("MAVIS_NBV_OUT")) {
    std::vector<CameraView> after = views;
    for (const auto& v : plan.views) after.push_back(mavis::nbv::WithPose(Camera(), v.T_world_cam));
    WriteFigureData(out, coverage, mavis::nbv::EvaluateCoverage(mesh, after, {}), views, plan);
  }
}
BENCHMARK(BM_PlanIteration)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
