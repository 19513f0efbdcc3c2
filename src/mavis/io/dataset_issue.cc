#include "mavis/io/dataset_issue.h"

#include <fmt/format.h>

namespace mavis::io {

std::string DatasetIssue::Location() const {
  return line > 0 ? fmt::format("{}:{}", path.string(), line) : path.string();
}

std::string DatasetIssue::ToString() const { return fmt::format("{}: {}", Location(), message); }

IssueLog::IssueLog(Mode mode, int max_issues_per_file)
    : mode_(mode), max_issues_per_file_(max_issues_per_file) {
  MAVIS_CHECK_OPTION_GT(max_issues_per_file, 0);
}

void IssueLog::Error(const InputError& error) {
  if (mode_ == Mode::kThrowOnError) throw error;
  Add({error.path(), error.line(), IssueSeverity::kError, error.message()});
}

void IssueLog::Error(const std::filesystem::path& path, std::int64_t line,
                     const std::string& message) {
  Error(InputError(path, line, message));
}

void IssueLog::Warning(const std::filesystem::path& path, std::int64_t line,
                       const std::string& message) {
  Add({path, line, IssueSeverity::kWarning, message});
}

void IssueLog::Add(DatasetIssue issue) {
  if (issue.severity == IssueSeverity::kError) {
    ++num_errors_;
  } else {
    ++num_warnings_;
  }
  int& kept = kept_per_file_[issue.path];
  if (kept >= max_issues_per_file_) {
    Suppressed& s = suppressed_[issue.path];
    ++s.count;
    s.has_error = s.has_error || issue.severity == IssueSeverity::kError;
    return;
  }
  ++kept;
  issues_.push_back(std::move(issue));
}

void IssueLog::AddSuppressedSummaries() {
  for (const auto& [path, s] : suppressed_) {
    // Pushed directly: the summary is not itself a problem and must not change the counts.
    issues_.push_back({path, 0, s.has_error ? IssueSeverity::kError : IssueSeverity::kWarning,
                       fmt::format("... and {} more problems in this file", s.count)});
  }
  suppressed_.clear();
}

}  // namespace mavis::io
