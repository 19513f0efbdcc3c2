#include "commands/eval_report.h"

#include <cstdlib>
#include <fstream>
#include <optional>
#include <system_error>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "mavis/base/errors.h"
#include "mavis/io/tum_trajectory.h"

namespace mavis::apps {

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

constexpr char kPython[] = "/usr/bin/python3";
constexpr char kPlotScript[] = "scripts/plot_trajectory_eval.py";

Json StatisticsJson(const eval::ErrorStatistics& s) {
  return Json{{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
              {"std", s.std},     {"min", s.min},   {"max", s.max},   {"sse", s.sse}};
}

Json MatchJson(const eval::TrajectoryMatch& match, const eval::AlignmentOptions& alignment,
               const eval::AssociationOptions& association, const EvalReport& report) {
  const Sim3d& S = match.alignment.S_ref_est;
  const Eigen::Quaterniond& q = S.rotation().quaternion();
  return Json{
      {"reference", report.reference_name},
      {"estimate", report.estimate_name},
      {"num_reference_poses", match.num_reference_poses},
      {"num_estimate_poses", match.num_estimate_poses},
      {"association",
       {{"max_diff_s", association.max_diff_s},
        {"offset_s", association.offset_s},
        {"num_matches", match.association.size()},
        {"num_shared_partners", match.association.num_shared_partners}}},
      {"alignment",
       {{"mode", eval::AlignmentModeName(alignment.mode)},
        {"num_poses_requested", alignment.num_poses},
        {"num_poses_used", match.alignment.num_poses_used},
        {"scale", S.scale()},
        {"rotation_wxyz", {q.w(), q.x(), q.y(), q.z()}},
        {"translation_m", {S.translation().x(), S.translation().y(), S.translation().z()}}}},
  };
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw UserError(fmt::format("cannot write {}", path.string()));
}

void WriteErrorsCsv(const fs::path& path, const std::vector<Timestamp>& t_ns,
                    const std::vector<double>& translation_m,
                    const std::vector<double>& rotation_deg) {
  std::string text = "# t_s,translation_error_m,rotation_error_deg\n";
  for (std::size_t k = 0; k < t_ns.size(); ++k) {
    text += fmt::format("{},{},{}\n", FormatSeconds(t_ns[k]), translation_m[k], rotation_deg[k]);
  }
  WriteText(path, text);
}

void PrintTable(const std::string& title, const eval::ErrorStatistics& translation,
                const eval::ErrorStatistics& rotation) {
  fmt::print("{}\n", title);
  fmt::print("  {:<15}{:>11}{:>11}{:>11}{:>11}{:>11}{:>11}{:>8}\n", "", "rmse", "mean", "median",
             "std", "min", "max", "count");
  for (const auto& [name, s] :
       {std::pair{"translation (m)", &translation}, std::pair{"rotation (deg)", &rotation}}) {
    fmt::print("  {:<15}{:>11.6f}{:>11.6f}{:>11.6f}{:>11.6f}{:>11.6f}{:>11.6f}{:>8}\n", name,
               s->rmse, s->mean, s->median, s->std, s->min, s->max, s->count);
  }
}

std::string AlignmentSummary(const eval::TrajectoryMatch& match,
                             const eval::AlignmentOptions& alignment) {
  if (alignment.mode == eval::AlignmentMode::kNone) return "no alignment";
  return fmt::format("{} alignment on {} poses, scale {:.6f}",
                     eval::AlignmentModeName(alignment.mode), match.alignment.num_poses_used,
                     match.alignment.S_ref_est.scale());
}

std::string ShellQuote(const std::string& s) {
  std::string quoted = "'";
  for (const char c : s) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

// The figure script lives in the source tree, which an installed or out-of-tree binary does not
// know: MAVIS_SOURCE_DIR (environment, then the compile definition), the working directory, then
// the folders above the executable.
std::optional<fs::path> FindPlotScript() {
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("MAVIS_SOURCE_DIR"))
    candidates.push_back(fs::path(env) / kPlotScript);
#ifdef MAVIS_SOURCE_DIR
  candidates.push_back(fs::path(MAVIS_SOURCE_DIR) / kPlotScript);
#endif
  candidates.push_back(fs::current_path() / kPlotScript);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (fs::path dir = exe.parent_path(); !dir.empty() && dir != dir.root_path();
         dir = dir.parent_path()) {
      candidates.push_back(dir / kPlotScript);
    }
  }
  for (const fs::path& candidate : candidates) {
    if (fs::exists(candidate, ec)) return candidate;
  }
  return std::nullopt;
}

void MakeFigure(const fs::path& out_dir, const std::string& metric, const std::string& title) {
  const std::optional<fs::path> script = FindPlotScript();
  if (!script) {
    spdlog::warn("no figure: {} not found (set MAVIS_SOURCE_DIR to the mavis source tree)",
                 kPlotScript);
    return;
  }
  if (!fs::exists(kPython)) {
    spdlog::warn("no figure: {} not found (apt-get install python3-matplotlib)", kPython);
    return;
  }
  const fs::path png = out_dir / (metric + ".png");
  const std::string command = fmt::format(
      "{} {} --reference {} --estimate {} --errors {} --metric {} --title {} --out {}", kPython,
      ShellQuote(script->string()), ShellQuote((out_dir / (metric + "_reference.tum")).string()),
      ShellQuote((out_dir / (metric + "_estimate.tum")).string()),
      ShellQuote((out_dir / (metric + "_errors.csv")).string()), metric == "ate" ? "ATE" : "RPE",
      ShellQuote(title), ShellQuote(png.string()));
  const int status = std::system(command.c_str());
  if (status != 0) {
    spdlog::warn("no figure: {} exited with status {} (needs python3-matplotlib)", script->string(),
                 status);
    return;
  }
  spdlog::info("wrote {}", png.string());
}

void WriteRunFiles(const EvalReport& report, const std::string& metric, const Json& json,
                   const eval::TrajectoryMatch& match, const std::vector<Timestamp>& t_ns,
                   const std::vector<double>& translation_m,
                   const std::vector<double>& rotation_deg, const std::string& title) {
  std::error_code ec;
  fs::create_directories(report.out_dir, ec);
  if (ec)
    throw UserError(fmt::format("cannot create {}: {}", report.out_dir.string(), ec.message()));
  WriteText(report.out_dir / (metric + ".json"), json.dump(2) + "\n");
  WriteErrorsCsv(report.out_dir / (metric + "_errors.csv"), t_ns, translation_m, rotation_deg);
  io::WriteTrajectory(report.out_dir / (metric + "_reference.tum"), match.reference,
                      io::TrajectoryFormat::kTum);
  io::WriteTrajectory(report.out_dir / (metric + "_estimate.tum"), match.aligned_estimate,
                      io::TrajectoryFormat::kTum);
  if (report.figure) MakeFigure(report.out_dir, metric, title);
}

void ThrowUnlessOk(const eval::TrajectoryMatch& match, const EvalReport& report) {
  if (match.status == eval::EvalStatus::kOk) return;
  throw UserError(
      fmt::format("{} vs {}: {}", report.estimate_name, report.reference_name, match.reason));
}

}  // namespace

Trajectory ReadTrajectoryForEval(const TrajectoryInput& input) {
  try {
    return io::ReadTrajectory(input.path, input.format, input.kitti_times);
  } catch (const InputError& e) {
    // Only TUM files are read again leniently; every other error stands.
    const bool may_be_tum =
        input.format == io::TrajectoryFormat::kAuto || input.format == io::TrajectoryFormat::kTum;
    if (!may_be_tum || e.message().find("repeat of the previous") == std::string::npos) throw;
    spdlog::info("{}; keeping the first pose of each repeated stamp (evo keeps both)", e.what());
    return io::ReadTumTrajectory(input.path, {.drop_duplicate_stamps = true});
  }
}

eval::AteResult RunAte(const Trajectory& reference, const Trajectory& estimate,
                       const eval::AteOptions& options, const EvalReport& report) {
  eval::AteResult result = eval::ComputeAte(reference, estimate, options);
  ThrowUnlessOk(result.match, report);
  const std::string title = fmt::format(
      "ATE of {} against {} ({}, {} of {} estimate poses matched)", report.estimate_name,
      report.reference_name, AlignmentSummary(result.match, options.alignment),
      result.match.association.size(), result.match.num_estimate_poses);
  PrintTable(title, result.translation_m, result.rotation_deg);
  if (report.out_dir.empty()) return result;

  Json json{{"metric", "ate"}};
  json.update(MatchJson(result.match, options.alignment, options.association, report));
  json["translation_m"] = StatisticsJson(result.translation_m);
  json["rotation_deg"] = StatisticsJson(result.rotation_deg);
  WriteRunFiles(
      report, "ate", json, result.match, result.t_ns, result.translation_errors_m,
      result.rotation_errors_deg,
      fmt::format("ATE {}: rmse {:.4g} m ({})", report.estimate_name, result.translation_m.rmse,
                  AlignmentSummary(result.match, options.alignment)));
  return result;
}

eval::RpeResult RunRpe(const Trajectory& reference, const Trajectory& estimate,
                       const eval::RpeOptions& options, const EvalReport& report) {
  eval::RpeResult result = eval::ComputeRpe(reference, estimate, options);
  ThrowUnlessOk(result.match, report);
  const std::string delta =
      fmt::format("delta {} {}", options.delta, eval::DeltaUnitName(options.delta_unit));
  const std::string title = fmt::format(
      "RPE of {} against {} ({}, {}, {} pairs from {} matched poses)", report.estimate_name,
      report.reference_name, delta, AlignmentSummary(result.match, options.alignment),
      result.pairs.size(), result.match.association.size());
  PrintTable(title, result.translation_m, result.rotation_deg);
  if (report.out_dir.empty()) return result;

  Json json{{"metric", "rpe"}};
  json.update(MatchJson(result.match, options.alignment, options.association, report));
  json["delta"] = options.delta;
  json["delta_unit"] = eval::DeltaUnitName(options.delta_unit);
  json["pairs_from_reference"] = options.pairs_from_reference;
  json["num_pairs"] = result.pairs.size();
  json["translation_m"] = StatisticsJson(result.translation_m);
  json["rotation_deg"] = StatisticsJson(result.rotation_deg);
  WriteRunFiles(report, "rpe", json, result.match, result.t_ns, result.translation_errors_m,
                result.rotation_errors_deg,
                fmt::format("RPE {} ({}): rmse {:.4g} m", report.estimate_name, delta,
                            result.translation_m.rmse));
  return result;
}

}  // namespace mavis::apps
