#pragma once

// CheckEurocDataset: reads a whole EuRoC/ASL dataset without stopping at the first problem and
// lists every one as "path:line: what is wrong", for `mavis dataset check`. It runs the very
// parsing code of ReadEurocDataset in collecting mode, so "usable" (no errors) means exactly
// that ReadEurocDataset succeeds and every listed image decodes.
//
// Errors: malformed, out-of-order or duplicated rows, NaN values, wrong column counts, bad or
// incomplete sensor.yaml, unknown camera models, T_BS that is not a rigid transform, images that
// do not decode or whose size differs from the calibration; in mavis' streams also a sonar
// `valid` other than 0 or 1, a negative valid range, a depth PNG that is missing or not 16-bit
// single-channel, a depth folder without depth_scale.
// Warnings: rows whose image is missing (the reader drops them), gaps longer than gap_periods
// periods, a measured rate more than 10 % off the declared one, sensor folders without data.csv
// or of a kind mavis does not read, a last line without line end, a sonar dropout (valid 0)
// whose range is not 0.
//
// A dataset root may hold several vehicles (mav0, mav1, ...: the simulator's export);
// CheckEurocDataset checks one (options.mav_folder), CheckEurocMavFolders every one.

#include <filesystem>
#include <string>
#include <vector>

#include "mavis/io/dataset_issue.h"

namespace mavis::io {

struct EurocCheckOptions {
  bool decode_images = true;        // decode every image; false: only check that they exist
  double gap_periods = 1.5;         // an interval longer than this many periods is a gap
  int max_issues_per_file = 20;     // further issues of a file are counted, not listed
  std::string mav_folder = "mav0";  // the vehicle checked when the path is a dataset root

  void Check() const;
};

struct EurocCheckReport {
  std::filesystem::path path;
  std::vector<DatasetIssue> issues;  // in reading order: folder by folder, line by line
  int num_errors = 0;
  int num_warnings = 0;

  bool usable() const { return num_errors == 0; }
  // "usable: 0 errors, 5 warnings" or "not usable: 3 errors, 1 warning".
  std::string Summary() const;
};

// Never throws for problems in the dataset (they are issues); throws InvalidOptions for bad
// options.
EurocCheckReport CheckEurocDataset(const std::filesystem::path& path,
                                   const EurocCheckOptions& options = {});

// One report per vehicle folder of `root` (ListEurocMavFolders order, report.path = the mav
// folder); a root without mav<N> folders (a mav folder itself, or no dataset at all) gives the
// one report of CheckEurocDataset(root). options.mav_folder is ignored.
std::vector<EurocCheckReport> CheckEurocMavFolders(const std::filesystem::path& root,
                                                   const EurocCheckOptions& options = {});

}  // namespace mavis::io
