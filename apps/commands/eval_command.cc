// `mavis eval ate|rpe REF EST`: trajectory metrics with evo's definitions (docs/eval.md);
// `mavis eval model MODEL GROUND_TRUTH`: surface accuracy and completeness (docs/mvs.md).

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "mavis/base/errors.h"
#include "mavis/eval/model_accuracy.h"
#include "mavis/eval/observable_surface.h"
#include "mavis/io/ply.h"

#include "commands/commands.h"
#include "commands/eval_report.h"

namespace mavis::apps {

namespace {

struct EvalArgs {
  std::string reference;
  std::string estimate;
  std::string ref_format = "auto";
  std::string est_format = "auto";
  std::string kitti_times;
  double max_diff_s = 0.01;
  double offset_s = 0.0;
  std::string align;
  int n_align = -1;
  std::string out;
  bool no_figure = false;
  // rpe only
  double delta = 1.0;
  std::string delta_unit = "frames";
  bool pairs_from_reference = false;
};

struct EvalInputs {
  Trajectory reference;
  Trajectory estimate;
  EvalReport report;
  eval::AssociationOptions association;
  eval::AlignmentOptions alignment;
};

EvalInputs LoadInputs(const EvalArgs& args) {
  EvalInputs inputs;
  inputs.reference = ReadTrajectoryForEval(
      {args.reference, io::ParseTrajectoryFormat(args.ref_format), args.kitti_times});
  inputs.estimate = ReadTrajectoryForEval(
      {args.estimate, io::ParseTrajectoryFormat(args.est_format), args.kitti_times});
  inputs.report.reference_name = std::filesystem::path(args.reference).filename().string();
  inputs.report.estimate_name = std::filesystem::path(args.estimate).filename().string();
  inputs.report.out_dir = args.out;
  inputs.report.figure = !args.no_figure;
  inputs.association = {.max_diff_s = args.max_diff_s, .offset_s = args.offset_s};
  inputs.alignment = {.mode = eval::ParseAlignmentMode(args.align), .num_poses = args.n_align};
  return inputs;
}

void RunEvalAte(const EvalArgs& args) {
  const EvalInputs in = LoadInputs(args);
  RunAte(in.reference, in.estimate, {.association = in.association, .alignment = in.alignment},
         in.report);
}

void RunEvalRpe(const EvalArgs& args) {
  const EvalInputs in = LoadInputs(args);
  eval::RpeOptions options;
  options.association = in.association;
  options.alignment = in.alignment;
  options.delta = args.delta;
  options.delta_unit = eval::ParseDeltaUnit(args.delta_unit);
  options.pairs_from_reference = args.pairs_from_reference;
  RunRpe(in.reference, in.estimate, options, in.report);
}

void AddCommonOptions(CLI::App* cmd, EvalArgs* args) {
  cmd->add_option("REF", args->reference, "reference (ground-truth) trajectory file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("EST", args->estimate, "estimated trajectory file")
      ->required()
      ->check(CLI::ExistingFile);
  const auto formats = CLI::IsMember({"auto", "tum", "euroc", "csv", "kitti"});
  cmd->add_option("--ref-format", args->ref_format, "format of REF")
      ->check(formats)
      ->capture_default_str();
  cmd->add_option("--est-format", args->est_format, "format of EST")
      ->check(formats)
      ->capture_default_str();
  cmd->add_option("--kitti-times", args->kitti_times,
                  "times.txt giving the stamps of KITTI pose files (default: index * 0.1 s)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--max-diff", args->max_diff_s,
                  "max. stamp difference for associating poses, s (evo --t_max_diff)")
      ->capture_default_str();
  cmd->add_option("--t-offset", args->offset_s,
                  "added to the estimate's stamps before association, s (evo --t_offset)")
      ->capture_default_str();
  cmd->add_option("--align", args->align,
                  "none, se3 (evo -a), sim3 (evo -as), scale (evo -s), origin (evo "
                  "--align_origin) or translation")
      ->check(CLI::IsMember({"none", "se3", "sim3", "scale", "origin", "translation"}))
      ->capture_default_str();
  cmd->add_option("--n-align", args->n_align,
                  "fit the alignment on the first N associated poses; -1 = all (evo --n_to_align)")
      ->capture_default_str();
  cmd->add_option("--out", args->out,
                  "folder for <metric>.json, <metric>_errors.csv, the registered trajectories "
                  "(TUM) and <metric>.png");
  cmd->add_flag("--no-figure", args->no_figure, "do not call the plotting script");
}

struct ModelArgs {
  std::string model;
  std::string ground_truth;
  eval::ModelAccuracyOptions options;
  std::string json;
  std::string accuracy_reference;
  std::string observable_in;
};

void RunEvalModel(const ModelArgs& args) {
  args.options.Check();
  const TriangleMesh model = io::ReadPlyMesh(args.model);
  if (model.vertices.empty()) throw InputError(args.model, 0, "the model has no vertices");
  TriangleMesh gt = io::ReadPlyMesh(args.ground_truth);
  if (gt.triangles.empty()) {
    throw InputError(args.ground_truth, 0, "the ground truth must be a mesh with faces");
  }
  if (!args.observable_in.empty()) {
    const TriangleMesh scene = io::ReadPlyMesh(args.observable_in);
    if (scene.triangles.empty()) {
      throw InputError(args.observable_in, 0, "the scene for --observable-in must have faces");
    }
    eval::ObservableSurface observable = eval::ExtractObservableSurface(gt, scene);
    fmt::print(
        "observable    {:.1f} of {:.1f} m^2 of the ground truth ({:.1f} %) touch the free "
        "space of {}\n",
        observable.observable_area_m2, observable.target_area_m2,
        100.0 * observable.observable_fraction(), args.observable_in);
    if (observable.mesh.triangles.empty()) {
      throw InputError(args.ground_truth, 0, "no face of the ground truth is observable");
    }
    gt = std::move(observable.mesh);
  }
  TriangleMesh reference;
  if (!args.accuracy_reference.empty()) {
    reference = io::ReadPlyMesh(args.accuracy_reference);
    if (reference.triangles.empty()) {
      throw InputError(args.accuracy_reference, 0, "the accuracy reference must have faces");
    }
  }
  const eval::ModelAccuracy a = eval::EvaluateModelAccuracy(
      model, gt, args.options, args.accuracy_reference.empty() ? nullptr : &reference);
  fmt::print("model         {} ({} vertices, {} faces)\n", args.model, model.vertices.size(),
             model.triangles.size());
  fmt::print("ground truth  {} ({} faces)\n", args.ground_truth, gt.triangles.size());
  fmt::print("samples       {} model ({} cropped), {} ground truth, spacing {:.4f} m\n",
             a.num_model_samples, a.num_cropped_samples, a.num_gt_samples, a.sample_spacing_m);
  fmt::print("accuracy      mean {:.4f} m, RMS {:.4f} m, median {:.4f} m, 90% {:.4f} m\n", a.mean_m,
             a.rms_m, a.median_m, a.p90_m);
  fmt::print("completeness  {:.1f} % within tau = {} m, {:.1f} % within 2 tau\n",
             100.0 * a.completeness_tau, a.tau_m, 100.0 * a.completeness_2tau);
  if (!args.json.empty()) {
    const nlohmann::json j = {{"model", args.model},
                              {"ground_truth", args.ground_truth},
                              {"observable_in", args.observable_in},
                              {"tau_m", a.tau_m},
                              {"sample_spacing_m", a.sample_spacing_m},
                              {"mean_m", a.mean_m},
                              {"rms_m", a.rms_m},
                              {"median_m", a.median_m},
                              {"p90_m", a.p90_m},
                              {"model_within_tau", a.model_within_tau},
                              {"completeness_tau", a.completeness_tau},
                              {"completeness_2tau", a.completeness_2tau},
                              {"completeness_mean_m", a.completeness_mean_m},
                              {"num_model_samples", a.num_model_samples},
                              {"num_cropped_samples", a.num_cropped_samples},
                              {"num_gt_samples", a.num_gt_samples}};
    std::ofstream out(args.json);
    if (!out) throw InputError(args.json, 0, "cannot write the JSON file");
    out << j.dump(2) << "\n";
  }
}

void AddModelCommand(CLI::App* eval) {
  auto args = std::make_shared<ModelArgs>();
  CLI::App* cmd = eval->add_subcommand(
      "model", "Surface accuracy (model -> ground truth) and completeness (ground truth -> model)");
  cmd->add_option("MODEL", args->model, "reconstructed mesh or point cloud (PLY)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("GROUND_TRUTH", args->ground_truth, "ground-truth mesh (PLY with faces)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--tau", args->options.tau_m, "completeness threshold tau, m (also 2 tau)")
      ->capture_default_str();
  cmd->add_option("--spacing", args->options.sample_spacing_m,
                  "surface sample spacing, m (0: tau / 2)")
      ->capture_default_str();
  cmd->add_option("--crop-margin", args->options.crop_margin_m,
                  "ignore model parts outside the ground truth's box grown by this, m (< 0: none)")
      ->capture_default_str();
  cmd->add_option("--accuracy-reference", args->accuracy_reference,
                  "measure accuracy against this mesh (e.g. the whole scene) instead")
      ->check(CLI::ExistingFile);
  cmd->add_option("--observable-in", args->observable_in,
                  "keep only the ground truth a camera could see in this scene (PLY with the "
                  "ground; docs/eval.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--seed", args->options.seed, "sampling seed")->capture_default_str();
  cmd->add_option("--json", args->json, "also write the numbers to this JSON file");
  cmd->callback([args] { RunEvalModel(*args); });
}

}  // namespace

void RegisterEvalCommand(CLI::App& app) {
  CLI::App* eval = app.add_subcommand(
      "eval", "Metrics: trajectories (ATE and RPE as evo computes them) and surface models");
  eval->require_subcommand(1);

  auto ate_args = std::make_shared<EvalArgs>();
  ate_args->align = "se3";
  CLI::App* ate = eval->add_subcommand(
      "ate", "Absolute trajectory error (evo_ape: translation part, plus rotation angle)");
  AddCommonOptions(ate, ate_args.get());
  ate->callback([ate_args] { RunEvalAte(*ate_args); });

  auto rpe_args = std::make_shared<EvalArgs>();
  rpe_args->align = "none";
  CLI::App* rpe = eval->add_subcommand(
      "rpe", "Relative pose error (evo_rpe with consecutive pairs): drift per delta");
  AddCommonOptions(rpe, rpe_args.get());
  rpe->add_option("--delta", rpe_args->delta, "pair spacing, in --delta-unit")
      ->capture_default_str();
  rpe->add_option("--delta-unit", rpe_args->delta_unit,
                  "frames (f) or metres of travelled path (m), as evo's --delta_unit")
      ->check(CLI::IsMember({"frames", "f", "m", "meters", "metres"}))
      ->capture_default_str();
  rpe->add_flag("--pairs-from-reference", rpe_args->pairs_from_reference,
                "choose the pairs on the reference instead of the estimate");
  rpe->callback([rpe_args] { RunEvalRpe(*rpe_args); });

  AddModelCommand(eval);
}

}  // namespace mavis::apps
