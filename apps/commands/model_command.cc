// mavis model SCENARIO.yaml --out RUN: active image-based modeling in the simulated structure
// scene (pipelines/active_model.h): an initial circle of images, then up to max_iterations
// rounds of reconstruct -> coverage -> next-best views -> capture, each model evaluated against
// the ground truth. The camera follows each plan kinematically.

#include <filesystem>
#include <memory>
#include <set>
#include <string>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/pipelines/active_model.h"
#include "mavis/pipelines/capture_plan_model.h"
#include "mavis/pipelines/run_folder.h"

namespace mavis::apps {
namespace {

struct ModelArgs {
  std::string scenario;
  std::string out;
  int iterations = -1;  // < 0: the scenario's
  bool overwrite = false;
  std::string baseline;  // non-empty: fly this hand-designed plan (or "all") instead of the loop
};

int Line(const YAML::Node& node) { return node.Mark().line + 1; }

void RejectUnknownKeys(const YAML::Node& map, const std::set<std::string>& known,
                       const std::filesystem::path& file, const std::string& where) {
  for (const auto& entry : map) {
    const std::string key = entry.first.as<std::string>();
    if (known.count(key) == 0) {
      std::string names;
      for (const std::string& k : known) names += (names.empty() ? "" : ", ") + k;
      throw InputError(file, Line(entry.first),
                       fmt::format("unknown key '{}' in {}; known: {}", key, where, names));
    }
  }
}

template <typename T>
void Read(const YAML::Node& map, const char* key, const std::filesystem::path& file, T* value) {
  const YAML::Node node = map[key];
  if (!node) return;
  try {
    *value = node.as<T>();
  } catch (const YAML::Exception&) {
    throw InputError(file, Line(node), fmt::format("'{}' has the wrong type", key));
  }
}

pipelines::ActiveModelOptions LoadScenario(const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::ParserException& e) {
    throw InputError(file, e.mark.line + 1, e.msg);
  } catch (const YAML::Exception& e) {
    throw InputError(file, 0, e.what());
  }
  if (!root.IsMap()) throw InputError(file, 0, "expected a map at the top level");
  RejectUnknownKeys(root,
                    {"name",
                     "scene_seed",
                     "texel_scale",
                     "initial_views",
                     "circle_radius_m",
                     "circle_height_m",
                     "look_at",
                     "max_iterations",
                     "views_per_iteration",
                     "min_coverage_gain",
                     "region_half_size_m",
                     "region_half_size_y_m",
                     "tau_m",
                     "selection",
                     "match_neighbors",
                     "max_features",
                     "image_scale",
                     "poisson_depth",
                     "poisson_density_quantile",
                     "surface_max_distance_m",
                     "safety_margin_m",
                     "plane_spacing_m"},
                    file, "the scenario");
  pipelines::ActiveModelOptions o;
  Read(root, "scene_seed", file, &o.scene_seed);
  Read(root, "texel_scale", file, &o.texel_scale);
  Read(root, "initial_views", file, &o.initial_views);
  Read(root, "circle_radius_m", file, &o.circle_radius_m);
  Read(root, "circle_height_m", file, &o.circle_height_m);
  if (const YAML::Node look = root["look_at"]) {
    if (!look.IsSequence() || look.size() != 3) {
      throw InputError(file, Line(look), "look_at needs 3 values [x, y, z]");
    }
    for (int k = 0; k < 3; ++k) o.look_at_world[k] = look[k].as<double>();
  }
  Read(root, "max_iterations", file, &o.max_iterations);
  Read(root, "views_per_iteration", file, &o.views_per_iteration);
  Read(root, "min_coverage_gain", file, &o.min_coverage_gain);
  Read(root, "region_half_size_m", file, &o.region_half_size_m);
  Read(root, "region_half_size_y_m", file, &o.region_half_size_y_m);
  Read(root, "tau_m", file, &o.tau_m);
  Read(root, "match_neighbors", file, &o.match_neighbors);
  Read(root, "max_features", file, &o.sift.max_features);
  Read(root, "image_scale", file, &o.dense.image_scale);
  Read(root, "poisson_depth", file, &o.dense.poisson_depth);
  Read(root, "poisson_density_quantile", file, &o.dense.poisson_density_quantile);
  Read(root, "surface_max_distance_m", file, &o.dense.surface_max_distance_m);
  Read(root, "safety_margin_m", file, &o.planner.candidates.safety_margin_m);
  Read(root, "plane_spacing_m", file, &o.planner.plane_spacing_m);
  std::string selection = "reconstructability";
  Read(root, "selection", file, &selection);
  try {
    o.planner.selection.criterion = nbv::ParseSelectionCriterion(selection);
  } catch (const InvalidOptions& e) {
    throw InputError(file, Line(root["selection"]), e.what());
  }
  return o;
}

// The thesis' Tables 6.2/6.3: each baseline plan through the same reconstruction and evaluation.
void RunBaselines(const ModelArgs& args, const pipelines::ActiveModelOptions& options) {
  std::vector<nbv::BaselinePlanKind> kinds;
  if (args.baseline == "all") {
    kinds = nbv::AllBaselinePlanKinds();
  } else {
    kinds = {nbv::ParseBaselinePlanKind(args.baseline)};
  }
  pipelines::PrepareRunFolder(args.out, args.overwrite);
  std::string table =
      "plan,images,registered,path_m,min_distance_m,mean_m,rms_m,completeness_tau,"
      "completeness_2tau,observable_completeness_tau,observable_completeness_2tau,recon_s,"
      "wall_s,failure\n";
  for (nbv::BaselinePlanKind kind : kinds) {
    const pipelines::CapturePlanModelResult r = pipelines::RunBaselineModel(options, kind);
    pipelines::WriteCapturePlanModelRun(std::filesystem::path(args.out) / r.name, r);
    table += fmt::format(
        "{},{},{},{:.1f},{:.2f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.1f},{:.1f},{}\n",
        r.name, r.T_world_cams.size(), r.num_registered, r.path_length_m, r.min_distance_to_scene_m,
        r.accuracy.mean_m, r.accuracy.rms_m, r.accuracy.completeness_tau,
        r.accuracy.completeness_2tau, r.observable.completeness_tau, r.observable.completeness_2tau,
        r.recon_s, r.wall_s, r.failure);
    pipelines::WriteTextFile(std::filesystem::path(args.out) / "baselines.csv", table);
    if (!r.failure.empty()) {
      fmt::print("{}: {} images, reconstruction failed: {}\n", r.name, r.T_world_cams.size(),
                 r.failure);
      continue;
    }
    fmt::print(
        "{}: {} images, path {:.0f} m (closest approach {:.2f} m): mean {:.3f} m, RMS {:.3f} m, "
        "completeness of the observable surface {:.1f}% / {:.1f}% at tau / 2 tau (of all {:.1f}% "
        "/ {:.1f}%); wall {:.0f} s\n",
        r.name, r.T_world_cams.size(), r.path_length_m, r.min_distance_to_scene_m,
        r.accuracy.mean_m, r.accuracy.rms_m, 100.0 * r.observable.completeness_tau,
        100.0 * r.observable.completeness_2tau, 100.0 * r.accuracy.completeness_tau,
        100.0 * r.accuracy.completeness_2tau, r.wall_s);
  }
}

void RunModelCommand(const ModelArgs& args) {
  pipelines::ActiveModelOptions options = LoadScenario(args.scenario);
  if (args.iterations >= 0) options.max_iterations = args.iterations;
  options.Check();  // before the run folder is made
  if (!args.baseline.empty()) {
    RunBaselines(args, options);
    return;
  }
  pipelines::PrepareRunFolder(args.out, args.overwrite);
  const pipelines::ActiveModelResult result = pipelines::RunActiveModel(options);
  pipelines::WriteActiveModelRun(args.out, result);
  const pipelines::ActiveIteration& last = result.iterations.back();
  fmt::print(
      "{} images, flight {:.0f} m (closest approach {:.2f} m), {} iteration(s): {}\n"
      "final model: mean {:.3f} m, RMS {:.3f} m, completeness of the observable surface {:.1f}% "
      "/ {:.1f}% at {:.3f} / {:.3f} m (of the whole mesh {:.1f}% / {:.1f}%); wall {:.0f} s\n",
      result.T_world_cams.size(), result.flight_length_m, result.min_distance_to_scene_m,
      result.iterations.size() - 1, result.stop_reason, last.accuracy.mean_m, last.accuracy.rms_m,
      100.0 * last.observable.completeness_tau, 100.0 * last.observable.completeness_2tau,
      last.accuracy.tau_m, 2.0 * last.accuracy.tau_m, 100.0 * last.accuracy.completeness_tau,
      100.0 * last.accuracy.completeness_2tau, result.wall_s);
}

}  // namespace

void RegisterModelCommand(CLI::App& app) {
  auto args = std::make_shared<ModelArgs>();
  CLI::App* cmd = app.add_subcommand(
      "model", "Active image-based modeling: capture, reconstruct, plan next-best views, repeat");
  cmd->add_option("scenario", args->scenario, "scenario YAML (scenarios/structure_active.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "run folder")->required();
  cmd->add_option("--iterations", args->iterations, "plans to fly (default: the scenario's)");
  cmd->add_flag("--overwrite", args->overwrite, "write into an existing run folder");
  cmd->add_option("--baseline", args->baseline,
                  "fly a hand-designed plan instead of the loop: grid_downward, "
                  "grid_multi_angle, rectangle_dense, rectangle_sparse, two_circles or all");
  cmd->callback([args] { RunModelCommand(*args); });
}

}  // namespace mavis::apps
