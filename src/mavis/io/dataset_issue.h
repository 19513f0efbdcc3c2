#pragma once

// DatasetIssue and IssueLog: how the EuRoC readers report problems. The same parsing code serves
// two callers: the reader (ReadEurocDataset), which throws on the first error and keeps only
// warnings, and the checker (CheckEurocDataset), which collects every problem and goes on. So the
// checker says "usable" exactly when the reader would succeed.
//
// Severity: an error is a problem the reader refuses (bad row, unordered stamps, bad YAML, an
// image that cannot be decoded); a warning is one it tolerates and reports (a row whose image is
// missing is dropped, a gap in a stream, a sensor folder it does not know).

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "mavis/base/errors.h"

namespace mavis::io {

enum class IssueSeverity { kWarning, kError };

struct DatasetIssue {
  std::filesystem::path path;
  std::int64_t line = 0;  // 1-based; 0 means the whole file
  IssueSeverity severity = IssueSeverity::kError;
  std::string message;

  // "path:line: message" ("path: message" for line 0), the form of InputError::what().
  std::string ToString() const;
  // "path:line" ("path" for line 0).
  std::string Location() const;
};

class IssueLog {
 public:
  enum class Mode { kThrowOnError, kCollect };

  // In kCollect mode at most `max_issues_per_file` issues are kept per file; the rest are
  // counted and summarised by AddSuppressedSummaries(). Counts always include every issue.
  explicit IssueLog(Mode mode = Mode::kThrowOnError, int max_issues_per_file = 20);

  // Throws `error` in kThrowOnError mode, records it otherwise.
  void Error(const InputError& error);
  void Error(const std::filesystem::path& path, std::int64_t line, const std::string& message);
  void Warning(const std::filesystem::path& path, std::int64_t line, const std::string& message);

  // Appends one issue per file whose issues were cut ("... and 12 more problems in this file").
  void AddSuppressedSummaries();

  Mode mode() const { return mode_; }
  bool collecting() const { return mode_ == Mode::kCollect; }
  int num_errors() const { return num_errors_; }
  int num_warnings() const { return num_warnings_; }
  const std::vector<DatasetIssue>& issues() const { return issues_; }

 private:
  void Add(DatasetIssue issue);

  struct Suppressed {
    int count = 0;
    bool has_error = false;
  };

  Mode mode_;
  int max_issues_per_file_;
  int num_errors_ = 0;
  int num_warnings_ = 0;
  std::vector<DatasetIssue> issues_;
  std::map<std::filesystem::path, int> kept_per_file_;
  std::map<std::filesystem::path, Suppressed> suppressed_;
};

}  // namespace mavis::io
