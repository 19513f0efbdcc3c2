// `mavis eval ate|rpe REF EST`: trajectory metrics with evo's definitions (docs/eval.md).

#include <memory>
#include <string>

#include <CLI/CLI.hpp>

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

}  // namespace

void RegisterEvalCommand(CLI::App& app) {
  CLI::App* eval =
      app.add_subcommand("eval", "Trajectory metrics: ATE and RPE as evo computes them");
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
}

}  // namespace mavis::apps
