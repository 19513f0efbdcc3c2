// mavis dataset info PATH | mavis dataset check PATH: inspect an EuRoC/ASL dataset.
//   info   prints streams, counts, rates (measured and declared), spans, gaps and calibration.
//   check  prints every problem as "path:line: what is wrong" (warnings as "path:line: warning:
//          what"), then a summary line; a dataset with errors is not usable and the command
//          fails with exit code 2 (a UserError).
// PATH is a dataset root or a mav folder. A root with several vehicles (mav0, mav1, ...: the
// simulator's export) is described and checked vehicle by vehicle; check then prints one summary
// line per vehicle and a last one for the whole root.

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include "commands/commands.h"
#include "mavis/base/errors.h"
#include "mavis/io/euroc_check.h"
#include "mavis/io/euroc_dataset.h"
#include "mavis/io/euroc_describe.h"

namespace mavis::apps {

namespace {

struct DatasetInfoArgs {
  std::string path;
  double gap_periods = 1.5;
};

struct DatasetCheckArgs {
  std::string path;
  bool quick = false;
  double gap_periods = 1.5;
  int max_issues_per_file = 20;
  bool errors_only = false;
};

void RunDatasetInfo(const DatasetInfoArgs& args) {
  const std::vector<std::filesystem::path> mavs = io::ListEurocMavFolders(args.path);
  if (mavs.empty()) {
    std::cout << io::DescribeEurocDataset(args.path, args.gap_periods).ToText() << std::flush;
    return;
  }
  for (std::size_t i = 0; i < mavs.size(); ++i) {
    std::cout << (i > 0 ? "\n" : "")
              << io::DescribeEurocDataset(mavs[i], args.gap_periods).ToText();
  }
  std::cout << std::flush;
}

void RunDatasetCheck(const DatasetCheckArgs& args) {
  const std::vector<io::EurocCheckReport> reports =
      io::CheckEurocMavFolders(args.path, {.decode_images = !args.quick,
                                           .gap_periods = args.gap_periods,
                                           .max_issues_per_file = args.max_issues_per_file});
  io::EurocCheckReport total;
  total.path = args.path;
  for (const io::EurocCheckReport& report : reports) {
    for (const io::DatasetIssue& issue : report.issues) {
      if (args.errors_only && issue.severity != io::IssueSeverity::kError) continue;
      // Compiler style, so editors jump to the line: "path:line: warning: what" for warnings.
      std::cout << (issue.severity == io::IssueSeverity::kWarning
                        ? fmt::format("{}: warning: {}", issue.Location(), issue.message)
                        : issue.ToString())
                << '\n';
    }
    if (reports.size() > 1) {
      std::cout << fmt::format("{}: {}", report.path.string(), report.Summary()) << '\n';
    }
    total.num_errors += report.num_errors;
    total.num_warnings += report.num_warnings;
  }
  std::cout << fmt::format(
                   "{}: {}{}", args.path, total.Summary(),
                   reports.size() > 1 ? fmt::format(" in {} vehicle folders", reports.size()) : "")
            << std::endl;
  if (!total.usable()) {
    throw UserError(fmt::format("{}: dataset not usable ({} error{})", args.path, total.num_errors,
                                total.num_errors == 1 ? "" : "s"));
  }
}

}  // namespace

void RegisterDatasetCommand(CLI::App& app) {
  CLI::App* dataset = app.add_subcommand("dataset", "Inspect EuRoC/ASL datasets (info, check)");
  dataset->require_subcommand(1);

  auto info_args = std::make_shared<DatasetInfoArgs>();
  CLI::App* info =
      dataset->add_subcommand("info", "Print streams, counts, rates, spans, gaps, calibration");
  // Paths are not CLI11-checked: a missing folder is an InputError, exit code 2 like bad data.
  info->add_option("path", info_args->path,
                   "dataset folder (holding mav0/, mav1/, ..., or a mav folder itself)")
      ->required();
  info->add_option("--gap-periods", info_args->gap_periods,
                   "an interval longer than this many sample periods counts as a gap")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  info->callback([info_args] { RunDatasetInfo(*info_args); });

  auto check_args = std::make_shared<DatasetCheckArgs>();
  CLI::App* check = dataset->add_subcommand(
      "check", "List every problem as path:line; exit code 2 when the dataset is not usable");
  check
      ->add_option("path", check_args->path,
                   "dataset folder (every mav0/, mav1/, ... is checked), or a mav folder itself")
      ->required();
  check
      ->add_flag("--quick", check_args->quick,
                 "only check that images exist instead of decoding every one")
      ->capture_default_str();
  check
      ->add_option("--gap-periods", check_args->gap_periods,
                   "an interval longer than this many sample periods is reported as a gap")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1e9));
  check
      ->add_option("--max-issues-per-file", check_args->max_issues_per_file,
                   "list at most this many problems per file (the rest are counted)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  check
      ->add_flag("--errors-only", check_args->errors_only,
                 "list errors only (warnings are still counted in the summary)")
      ->capture_default_str();
  check->callback([check_args] { RunDatasetCheck(*check_args); });
}

}  // namespace mavis::apps
