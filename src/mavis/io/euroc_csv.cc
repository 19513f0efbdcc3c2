#include "mavis/io/euroc_csv.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string_view>

#include <fmt/format.h>

#include "mavis/base/errors.h"
#include "mavis/io/field_reader.h"

namespace mavis::io {

namespace {

// Calls parse(FieldReader&) -> Row for every data line and keeps the rows whose stamps increase
// strictly. A row that fails (FieldReader or parse throw InputError) goes to the log; in
// collecting mode it is skipped and the next stamp is compared with the last good one.
template <typename Row, typename Parse>
std::vector<Row> ParseRows(std::string_view text, const std::filesystem::path& csv,
                           std::size_t num_fields, const Parse& parse, IssueLog& log,
                           std::vector<std::int64_t>* lines) {
  std::vector<Row> rows;
  if (lines != nullptr) lines->clear();
  rows.reserve(text.size() / 64);
  Timestamp previous_t_ns = 0;
  std::int64_t previous_line = 0;
  std::size_t pos = 0;
  for (std::int64_t line_no = 1; pos < text.size(); ++line_no) {
    std::size_t end = text.find('\n', pos);
    const bool unterminated = end == std::string_view::npos;
    if (unterminated) end = text.size();
    const std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    if (IsCommentOrBlank(line)) continue;
    if (unterminated) {
      // Legal, but EuRoC tools end every line; a cut in the last number would parse silently.
      log.Warning(csv, line_no, "the last line has no line end (is the file truncated?)");
    }
    // Some writers put the header without '#'; a first line starting with a letter is one.
    if (line_no == 1 && std::isalpha(static_cast<unsigned char>(line.front()))) continue;
    try {
      const FieldReader fields(line, csv, line_no);
      if (fields.size() != num_fields) {
        fields.Fail(fmt::format("expected {} fields, got {}{}", num_fields, fields.size(),
                                unterminated ? " (the file ends in the middle of this line)" : ""));
      }
      Row row = parse(fields);
      if (row.t_ns < 0) fields.Fail(0, fmt::format("negative timestamp {}", row.t_ns));
      if (previous_line > 0 && row.t_ns <= previous_t_ns) {
        fields.Fail(0, row.t_ns == previous_t_ns
                           ? fmt::format("duplicated timestamp {} (also on line {})", row.t_ns,
                                         previous_line)
                           : fmt::format("timestamp {} is before {} on line {}", row.t_ns,
                                         previous_t_ns, previous_line));
      }
      previous_t_ns = row.t_ns;
      previous_line = line_no;
      rows.push_back(std::move(row));
      if (lines != nullptr) lines->push_back(line_no);
    } catch (const InputError& error) {
      log.Error(error);
    }
  }
  return rows;
}

ImuSample ParseImu(const FieldReader& f) {
  return {.t_ns = f.TimestampNs(0), .omega_body = f.Vector3(1), .accel_body = f.Vector3(4)};
}

EurocImageRow ParseImage(const FieldReader& f) {
  EurocImageRow row{.t_ns = f.TimestampNs(0), .filename = f.String(1)};
  if (row.filename.empty()) f.Fail(1, "empty image file name");
  if (std::any_of(row.filename.begin(), row.filename.end(),
                  [](char c) { return static_cast<unsigned char>(c) < 0x20; })) {
    f.Fail(1, "image file name holds control characters");
  }
  if (row.filename.find("..") != std::string::npos || row.filename.front() == '/') {
    f.Fail(1, fmt::format("image file name '{}' leaves the data/ folder", row.filename));
  }
  return row;
}

PositionSample ParsePosition(const FieldReader& f) {
  return {.t_ns = f.TimestampNs(0), .p_world_sensor = f.Vector3(1)};
}

GroundTruthSample ParseGroundTruth(const FieldReader& f) {
  GroundTruthSample s;
  s.t_ns = f.TimestampNs(0);
  const Eigen::Vector3d p = f.Vector3(1);
  const Eigen::Quaterniond q(f.Double(4), f.Double(5), f.Double(6), f.Double(7));
  // Files carry 6 or more decimals; a norm this far from 1 is a wrong column, not rounding.
  const double norm = q.norm();
  if (std::abs(norm - 1.0) > 1e-2) {
    f.Fail(4, fmt::format("quaternion (w x y z) has norm {:.6g}, expected 1", norm));
  }
  s.T_world_body = SE3d(q, p);
  s.v_world_body = f.Vector3(8);
  s.gyro_bias = f.Vector3(11);
  s.accel_bias = f.Vector3(14);
  return s;
}

RangeSample ParseRange(const FieldReader& f) {
  RangeSample s{.t_ns = f.TimestampNs(0), .range_m = f.Double(1), .valid = true};
  const std::int64_t valid = f.Int64(2);
  if (valid != 0 && valid != 1) f.Fail(2, fmt::format("valid must be 0 or 1, got {}", valid));
  s.valid = valid == 1;
  // A dropout's range carries no meaning (writers put 0); a valid one is a distance.
  if (s.valid && s.range_m < 0.0) f.Fail(1, fmt::format("negative range {} m", s.range_m));
  return s;
}

AltitudeSample ParseAltitude(const FieldReader& f) {
  return {.t_ns = f.TimestampNs(0), .altitude_m = f.Double(1)};
}

NavdataSample ParseNavdata(const FieldReader& f) {
  return {.t_ns = f.TimestampNs(0),
          .v_body = f.Vector3(1),
          .rpy_rad = f.Vector3(4),
          .altitude_m = f.Double(7)};
}

}  // namespace

std::string ReadEurocTextFile(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path, 0, "is a folder, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "cannot read file");
  return std::move(buffer).str();
}

std::vector<ImuSample> ParseEurocImuCsv(std::string_view text, const std::filesystem::path& csv,
                                        IssueLog& log, std::vector<std::int64_t>* lines) {
  return ParseRows<ImuSample>(text, csv, 7, ParseImu, log, lines);
}

std::vector<ImuSample> ReadEurocImuCsv(const std::filesystem::path& csv, IssueLog& log,
                                       std::vector<std::int64_t>* lines) {
  return ParseEurocImuCsv(ReadEurocTextFile(csv), csv, log, lines);
}

std::vector<EurocImageRow> ParseEurocImageCsv(std::string_view text,
                                              const std::filesystem::path& csv, IssueLog& log,
                                              std::vector<std::int64_t>* lines) {
  return ParseRows<EurocImageRow>(text, csv, 2, ParseImage, log, lines);
}

std::vector<EurocImageRow> ReadEurocImageCsv(const std::filesystem::path& csv, IssueLog& log,
                                             std::vector<std::int64_t>* lines) {
  return ParseEurocImageCsv(ReadEurocTextFile(csv), csv, log, lines);
}

std::vector<PositionSample> ParseEurocPositionCsv(std::string_view text,
                                                  const std::filesystem::path& csv, IssueLog& log,
                                                  std::vector<std::int64_t>* lines) {
  return ParseRows<PositionSample>(text, csv, 4, ParsePosition, log, lines);
}

std::vector<PositionSample> ReadEurocPositionCsv(const std::filesystem::path& csv, IssueLog& log,
                                                 std::vector<std::int64_t>* lines) {
  return ParseEurocPositionCsv(ReadEurocTextFile(csv), csv, log, lines);
}

std::vector<GroundTruthSample> ParseEurocGroundTruthCsv(std::string_view text,
                                                        const std::filesystem::path& csv,
                                                        IssueLog& log,
                                                        std::vector<std::int64_t>* lines) {
  return ParseRows<GroundTruthSample>(text, csv, 17, ParseGroundTruth, log, lines);
}

std::vector<GroundTruthSample> ReadEurocGroundTruthCsv(const std::filesystem::path& csv,
                                                       IssueLog& log,
                                                       std::vector<std::int64_t>* lines) {
  return ParseEurocGroundTruthCsv(ReadEurocTextFile(csv), csv, log, lines);
}

std::vector<RangeSample> ParseEurocRangeCsv(std::string_view text, const std::filesystem::path& csv,
                                            IssueLog& log, std::vector<std::int64_t>* lines) {
  return ParseRows<RangeSample>(text, csv, 3, ParseRange, log, lines);
}

std::vector<RangeSample> ReadEurocRangeCsv(const std::filesystem::path& csv, IssueLog& log,
                                           std::vector<std::int64_t>* lines) {
  return ParseEurocRangeCsv(ReadEurocTextFile(csv), csv, log, lines);
}

std::vector<AltitudeSample> ParseEurocAltitudeCsv(std::string_view text,
                                                  const std::filesystem::path& csv, IssueLog& log,
                                                  std::vector<std::int64_t>* lines) {
  return ParseRows<AltitudeSample>(text, csv, 2, ParseAltitude, log, lines);
}

std::vector<AltitudeSample> ReadEurocAltitudeCsv(const std::filesystem::path& csv, IssueLog& log,
                                                 std::vector<std::int64_t>* lines) {
  return ParseEurocAltitudeCsv(ReadEurocTextFile(csv), csv, log, lines);
}

std::vector<NavdataSample> ParseEurocNavdataCsv(std::string_view text,
                                                const std::filesystem::path& csv, IssueLog& log,
                                                std::vector<std::int64_t>* lines) {
  return ParseRows<NavdataSample>(text, csv, 8, ParseNavdata, log, lines);
}

std::vector<NavdataSample> ReadEurocNavdataCsv(const std::filesystem::path& csv, IssueLog& log,
                                               std::vector<std::int64_t>* lines) {
  return ParseEurocNavdataCsv(ReadEurocTextFile(csv), csv, log, lines);
}

std::vector<ImuSample> ReadEurocImuCsv(const std::filesystem::path& csv) {
  IssueLog log;
  return ReadEurocImuCsv(csv, log);
}

std::vector<EurocImageRow> ReadEurocImageCsv(const std::filesystem::path& csv) {
  IssueLog log;
  return ReadEurocImageCsv(csv, log);
}

std::vector<PositionSample> ReadEurocPositionCsv(const std::filesystem::path& csv) {
  IssueLog log;
  return ReadEurocPositionCsv(csv, log);
}

std::vector<GroundTruthSample> ReadEurocGroundTruthCsv(const std::filesystem::path& csv) {
  IssueLog log;
  return ReadEurocGroundTruthCsv(csv, log);
}

std::vector<RangeSample> ReadEurocRangeCsv(const std::filesystem::path& csv) {
  IssueLog log;
  return ReadEurocRangeCsv(csv, log);
}

std::vector<AltitudeSample> ReadEurocAltitudeCsv(const std::filesystem::path& csv) {
  IssueLog log;
  return ReadEurocAltitudeCsv(csv, log);
}

std::vector<NavdataSample> ReadEurocNavdataCsv(const std::filesystem::path& csv) {
  IssueLog log;
  return ReadEurocNavdataCsv(csv, log);
}

}  // namespace mavis::io
