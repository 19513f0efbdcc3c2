#pragma once

// Readers of the data.csv files of the EuRoC/ASL layout, one per stream kind:
//   cam*/data.csv                         timestamp [ns], filename
//   imu*/data.csv                         timestamp [ns], w_RS_S (3, rad/s), a_RS_S (3, m/s^2)
//   leica*/data.csv                       timestamp [ns], p_RS_R (3, m)
//   state_groundtruth_estimate*/data.csv  timestamp [ns], p_RS_R (3), q_RS (w x y z),
//                                         v_RS_R (3), b_w_RS_S (3), b_a_RS_S (3)
// and the mavis extensions of the layout (docs/io.md):
//   sonar*/data.csv                       timestamp [ns], range [m] (>= 0 when valid), valid (0|1)
//   altimeter*/data.csv                   timestamp [ns], altitude [m]
//   navdata*/data.csv                     timestamp [ns], v (3, m/s), roll pitch yaw (rad),
//                                         altitude [m]
//   <cam>_depth/data.csv                  like a camera's: timestamp [ns], filename
// Lines starting with '#' (the header) and blank lines are skipped. Every value is parsed
// strictly (FieldReader: no NaN, no trailing junk, exact field counts) and stamps must be
// strictly increasing. Errors read "data.csv:LINE: what is wrong".
//
// The plain forms throw InputError on the first problem. The IssueLog forms report problems to
// the log; in collecting mode a bad row is reported and skipped and reading goes on.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/io/dataset_issue.h"
#include "mavis/sensors/measurement.h"

namespace mavis::io {

// One row of a camera data.csv: the image is `filename` in the data/ folder beside the csv.
struct EurocImageRow {
  Timestamp t_ns = 0;
  std::string filename;
};

std::vector<ImuSample> ReadEurocImuCsv(const std::filesystem::path& csv);
std::vector<EurocImageRow> ReadEurocImageCsv(const std::filesystem::path& csv);
std::vector<PositionSample> ReadEurocPositionCsv(const std::filesystem::path& csv);
// Also reads OpenVINS' ground-truth csv, which uses the same columns.
std::vector<GroundTruthSample> ReadEurocGroundTruthCsv(const std::filesystem::path& csv);
std::vector<RangeSample> ReadEurocRangeCsv(const std::filesystem::path& csv);
std::vector<AltitudeSample> ReadEurocAltitudeCsv(const std::filesystem::path& csv);
std::vector<NavdataSample> ReadEurocNavdataCsv(const std::filesystem::path& csv);

// `lines`, when given, receives the 1-based line number of every returned row.
std::vector<ImuSample> ReadEurocImuCsv(const std::filesystem::path& csv, IssueLog& log,
                                       std::vector<std::int64_t>* lines = nullptr);
std::vector<EurocImageRow> ReadEurocImageCsv(const std::filesystem::path& csv, IssueLog& log,
                                             std::vector<std::int64_t>* lines = nullptr);
std::vector<PositionSample> ReadEurocPositionCsv(const std::filesystem::path& csv, IssueLog& log,
                                                 std::vector<std::int64_t>* lines = nullptr);
std::vector<GroundTruthSample> ReadEurocGroundTruthCsv(const std::filesystem::path& csv,
                                                       IssueLog& log,
                                                       std::vector<std::int64_t>* lines = nullptr);
std::vector<RangeSample> ReadEurocRangeCsv(const std::filesystem::path& csv, IssueLog& log,
                                           std::vector<std::int64_t>* lines = nullptr);
std::vector<AltitudeSample> ReadEurocAltitudeCsv(const std::filesystem::path& csv, IssueLog& log,
                                                 std::vector<std::int64_t>* lines = nullptr);
std::vector<NavdataSample> ReadEurocNavdataCsv(const std::filesystem::path& csv, IssueLog& log,
                                               std::vector<std::int64_t>* lines = nullptr);

// The same parsers on text already in memory; `csv` only names the source in messages.
std::vector<ImuSample> ParseEurocImuCsv(std::string_view text, const std::filesystem::path& csv,
                                        IssueLog& log, std::vector<std::int64_t>* lines = nullptr);
std::vector<EurocImageRow> ParseEurocImageCsv(std::string_view text,
                                              const std::filesystem::path& csv, IssueLog& log,
                                              std::vector<std::int64_t>* lines = nullptr);
std::vector<PositionSample> ParseEurocPositionCsv(std::string_view text,
                                                  const std::filesystem::path& csv, IssueLog& log,
                                                  std::vector<std::int64_t>* lines = nullptr);
std::vector<GroundTruthSample> ParseEurocGroundTruthCsv(std::string_view text,
                                                        const std::filesystem::path& csv,
                                                        IssueLog& log,
                                                        std::vector<std::int64_t>* lines = nullptr);
std::vector<RangeSample> ParseEurocRangeCsv(std::string_view text, const std::filesystem::path& csv,
                                            IssueLog& log,
                                            std::vector<std::int64_t>* lines = nullptr);
std::vector<AltitudeSample> ParseEurocAltitudeCsv(std::string_view text,
                                                  const std::filesystem::path& csv, IssueLog& log,
                                                  std::vector<std::int64_t>* lines = nullptr);
std::vector<NavdataSample> ParseEurocNavdataCsv(std::string_view text,
                                                const std::filesystem::path& csv, IssueLog& log,
                                                std::vector<std::int64_t>* lines = nullptr);

// Reads a whole (text) file; throws InputError(path, 0, ...) when it cannot be opened or read.
std::string ReadEurocTextFile(const std::filesystem::path& path);

}  // namespace mavis::io
