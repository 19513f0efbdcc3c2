// flight_sweep OUT_DIR [--quick]
// flight_sweep --one SCENARIO altitude_m|contrast VALUE RUN_DIR: one flight of a sweep, written
//   as a run folder (with figures) to look at.
// The figures of docs/vo_flight.md against altitude and floor
// texture. Flies scenarios/ultralight_square.yaml (and a hover) in closed loop on the VO
// estimate:
//   - altitude: 0.3, 0.5, 0.75, 1, 1.5, 2, 3 m (start, mission and sonar range follow);
//   - texture: the floor's contrast scaled by 1, 0.5, 0.35, 0.25, 0.18, 0.12, 0.06 about its mean
//     (rich -> poor; the camera noise stays 1.5 DN, so the signal-to-noise ratio falls).
// Writes OUT_DIR/sweep_altitude.csv and sweep_texture.csv (one row per flight: the metrics of
// the targets); scripts/plot_flight.py --sweep OUT_DIR draws them. Progress goes to stderr.

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <opencv2/core.hpp>

#include "mavis/pipelines/flight_metrics.h"
#include "mavis/pipelines/run_folder.h"
#include "mavis/pipelines/vo_flight.h"
#include "mavis/pipelines/vo_flight_scenario.h"

namespace {

namespace fs = std::filesystem;
using mavis::pipelines::FlightMetrics;
using mavis::pipelines::FlightScenario;

// Scales the contrast of every texture used by a floor mesh (names floor*, plain*) about its
// mean colour.
void ScaleFloorContrast(mavis::sim::Scene* scene, double contrast) {
  std::vector<bool> done(scene->textures.size(), false);
  for (const mavis::sim::Mesh& mesh : scene->meshes) {
    if (mesh.name.rfind("floor", 0) != 0 && mesh.name.rfind("plain", 0) != 0) continue;
    const int t = scene->materials.at(mesh.material).texture;
    if (t < 0 || done[t]) continue;
    done[t] = true;
    cv::Mat& image = scene->textures[t].image;
    const cv::Scalar mean = cv::mean(image);
    cv::Mat f;
    image.convertTo(f, CV_32F);
    f = (f - mean) * contrast + mean;
    f.convertTo(image, image.type());
  }
}

struct Row {
  std::string axis;
  double value = 0.0;
  std::string mission;
  FlightMetrics metrics;
};

Row Fly(const std::string& file, const std::string& axis, double value,
        const std::function<void(FlightScenario*)>& edit,
        const std::function<void(mavis::sim::Scene*)>& edit_scene, const fs::path& run_dir = {}) {
  FlightScenario f = mavis::pipelines::LoadFlightScenario(file);
  edit(&f);
  mavis::sim::Scene scene = mavis::sim::BuildScenarioScene(f.scenario);
  if (edit_scene) edit_scene(&scene);
  const mavis::pipelines::VoFlightResult result =
      mavis::pipelines::RunVoFlight(f.scenario, std::move(scene), f.flight);
  Row row{axis, value, mavis::pipelines::MissionTypeName(f.flight.mission.type), {}};
  row.metrics =
      mavis::pipelines::ComputeFlightMetrics(result, {.settle_s = f.flight.settle_s,
                                                      .camera_blackouts = f.flight.camera_blackouts,
                                                      .mission = row.mission});
  if (!run_dir.empty()) {
    mavis::pipelines::PrepareRunFolder(run_dir, true);
    mavis::pipelines::WriteFlightRun(run_dir, result, row.metrics, file);
    std::cerr << mavis::pipelines::RunFigureScript("/usr/bin/python3", "scripts/plot_flight.py",
                                                   run_dir)
                     .message
              << "\n";
    std::cout << mavis::pipelines::FormatFlightSummary(row.metrics);
  }
  const FlightMetrics& m = row.metrics;
  std::cerr << fmt::format(
      "{} {} = {}: v rmse {:.3f} (vo {:.3f}), drift {:.2f} %, hover {:.3f}, wp {:.3f}, ok {}/{}\n",
      row.mission, axis, value, m.velocity_rmse_mps, m.vo_velocity_rmse_mps, m.drift_percent,
      m.hover_rms_m, m.max_waypoint_error_m, m.vo_status.count("ok") ? m.vo_status.at("ok") : 0,
      m.frames);
  return row;
}

void SetAltitude(FlightScenario* f, double altitude) {
  f->flight.mission.altitude_m = altitude;
  mavis::sim::VehicleOptions& v = f->scenario.world.vehicles.at(0);
  mavis::SE3d& T = v.quadrotor_options.T_world_body_initial;
  T = mavis::SE3d(T.rotation(),
                  Eigen::Vector3d(T.translation().x(), T.translation().y(), altitude));
}

void Write(const fs::path& path, const std::vector<Row>& rows) {
  std::ofstream out(path);
  out << "# axis,value,mission,velocity_rmse_mps,vo_velocity_rmse_mps,drift_percent,"
         "final_position_error_m,distance_m,hover_rms_m,max_waypoint_error_m,"
         "num_waypoints_reached,num_waypoints,tracking_rms_m,frames,frames_ok,share_ok,"
         "vo_ms_mean,mission_complete,aborted\n";
  for (const Row& r : rows) {
    const FlightMetrics& m = r.metrics;
    const int ok = m.vo_status.count("ok") ? m.vo_status.at("ok") : 0;
    out << fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", r.axis,
                       r.value, r.mission, m.velocity_rmse_mps, m.vo_velocity_rmse_mps,
                       m.drift_percent, m.final_position_error_m, m.distance_m, m.hover_rms_m,
                       m.max_waypoint_error_m, m.num_waypoints_reached, m.waypoints.size(),
                       m.tracking_rms_m, m.frames, ok,
                       m.frames > 0 ? static_cast<double>(ok) / m.frames : 0.0, m.vo_timing.mean_ms,
                       m.mission_complete ? 1 : 0, m.aborted ? 1 : 0);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: flight_sweep OUT_DIR [--quick]  (run from the project root)\n";
    return 2;
  }
  if (std::string(argv[1]) == "--one") {
    if (argc != 6) {
      std::cerr << "usage: flight_sweep --one SCENARIO altitude_m|contrast VALUE RUN_DIR\n";
      return 2;
    }
    const std::string axis = argv[3];
    const double value = std::stod(argv[4]);
    try {
      if (axis == "altitude_m") {
        Fly(
            argv[2], axis, value, [value](FlightScenario* f) { SetAltitude(f, value); }, {},
            argv[5]);
      } else {
        Fly(
            argv[2], axis, value, [](FlightScenario*) {},
            [value](mavis::sim::Scene* s) { ScaleFloorContrast(s, value); }, argv[5]);
      }
    } catch (const std::exception& e) {
      std::cerr << "flight_sweep: " << e.what() << "\n";
      return 1;
    }
    return 0;
  }
  const fs::path out = argv[1];
  const bool quick = argc > 2 && std::string(argv[2]) == "--quick";
  fs::create_directories(out);
  const std::string square = "scenarios/ultralight_square.yaml";
  const std::string hover = "scenarios/ultralight_hover.yaml";
  const auto hover_20s = [](FlightScenario* f) { f->scenario.duration_ns = 20'000'000'000; };
  try {
    std::vector<Row> altitude;
    const std::vector<double> altitudes =
        quick ? std::vector<double>{0.3, 1.0, 3.0}
              : std::vector<double>{0.3, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0};
    for (double a : altitudes) {
      altitude.push_back(
          Fly(square, "altitude_m", a, [a](FlightScenario* f) { SetAltitude(f, a); }, {}));
      altitude.push_back(Fly(hover, "altitude_m", a,
                             [&, a](FlightScenario* f) {
                               hover_20s(f);
                               SetAltitude(f, a);
                             },
                             {}));
    }
    Write(out / "sweep_altitude.csv", altitude);
    std::vector<Row> texture;
    const std::vector<double> contrasts =
        quick ? std::vector<double>{1.0, 0.12, 0.03}
              : std::vector<double>{1.0, 0.5, 0.35, 0.25, 0.18, 0.12, 0.06};
    for (double c : contrasts) {
      const auto scale = [c](mavis::sim::Scene* s) { ScaleFloorContrast(s, c); };
      texture.push_back(Fly(
          square, "contrast", c, [](FlightScenario*) {}, scale));
      texture.push_back(Fly(hover, "contrast", c, hover_20s, scale));
    }
    Write(out / "sweep_texture.csv", texture);
  } catch (const std::exception& e) {
    std::cerr << "flight_sweep: " << e.what() << "\n";
    return 1;
  }
  std::cout << "wrote " << (out / "sweep_altitude.csv").string() << " and "
            << (out / "sweep_texture.csv").string() << "\n";
  return 0;
}
