#include "mavis/features/matcher.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include <Eigen/Dense>

#include "mavis/base/errors.h"

namespace mavis::features {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct QueryBest {
  double d1 = kInf;
  double d2 = kInf;
  int train = -1;
};

struct TrainBest {
  double d = kInf;
  int query = -1;
};

// The running bests of every query and train row, fed one distance at a time; queries must come
// in ascending order for each train row so that ties keep the lower query index.
class Bests {
 public:
  Bests(int num_query, int num_train) : query_(num_query), train_(num_train) {}

  void Add(int i, int j, double d) {
    QueryBest& q = query_[i];
    if (d < q.d1) {
      q.d2 = q.d1;
      q.d1 = d;
      q.train = j;
    } else if (d < q.d2) {
      q.d2 = d;
    }
    TrainBest& t = train_[j];
    if (d < t.d) {
      t.d = d;
      t.query = i;
    }
  }

  std::vector<Match> Finish(const MatchOptions& options) const {
    std::vector<Match> matches;
    const bool ratio = options.max_ratio < 1.0;
    for (int i = 0; i < static_cast<int>(query_.size()); ++i) {
      const QueryBest& q = query_[i];
      if (q.train < 0 || q.d1 > options.max_distance) continue;
      if (ratio && std::isfinite(q.d2) && !(q.d1 < options.max_ratio * q.d2)) continue;
      if (options.mutual && train_[q.train].query != i) continue;
      matches.push_back({i, q.train, q.d1});
    }
    return matches;
  }

 private:
  std::vector<QueryBest> query_;
  std::vector<TrainBest> train_;
};

bool Valid(std::span<const std::uint8_t> valid, int i) { return valid.empty() || valid[i] != 0; }

void CheckDescriptors(const cv::Mat& query, const cv::Mat& train, int type, const char* who,
                      std::span<const std::uint8_t> query_valid,
                      std::span<const std::uint8_t> train_valid) {
  MAVIS_CHECK(query.empty() || query.type() == type, "{}: query descriptors of type {}", who,
              cv::typeToString(query.type()));
  MAVIS_CHECK(train.empty() || train.type() == type, "{}: train descriptors of type {}", who,
              cv::typeToString(train.type()));
  MAVIS_CHECK(query.empty() || train.empty() || query.cols == train.cols,
              "{}: descriptor widths {} and {} differ", who, query.cols, train.cols);
  MAVIS_CHECK(query_valid.empty() || static_cast<int>(query_valid.size()) == query.rows,
              "{}: {} validity flags for {} query rows", who, query_valid.size(), query.rows);
  MAVIS_CHECK(train_valid.empty() || static_cast<int>(train_valid.size()) == train.rows,
              "{}: {} validity flags for {} train rows", who, train_valid.size(), train.rows);
}

// Hamming distance of two rows of `bytes` bytes. The popcnt build is picked at run time, so
// the binary needs no -m flag and stays portable.
inline int HammingRow(const unsigned char* a, const unsigned char* b, int bytes) {
  int d = 0;
  int k = 0;
  for (; k + 8 <= bytes; k += 8) {
    std::uint64_t x, y;
    std::memcpy(&x, a + k, 8);
    std::memcpy(&y, b + k, 8);
    d += __builtin_popcountll(x ^ y);
  }
  for (; k < bytes; ++k) d += __builtin_popcount(static_cast<unsigned int>(a[k] ^ b[k]));
  return d;
}

void BruteForceHamming(const cv::Mat& query, const cv::Mat& train,
                       std::span<const std::uint8_t> query_valid,
                       std::span<const std::uint8_t> train_valid, Bests* bests) {
  const int bytes = query.cols;
  for (int i = 0; i < query.rows; ++i) {
    if (!Valid(query_valid, i)) continue;
    const unsigned char* q = query.ptr<unsigned char>(i);
    for (int j = 0; j < train.rows; ++j) {
      if (!Valid(train_valid, j)) continue;
      bests->Add(i, j, HammingRow(q, train.ptr<unsigned char>(j), bytes));
    }
  }
}

__attribute__((target("popcnt"))) void BruteForceHammingPopcnt(
    const cv::Mat& query, const cv::Mat& train, std::span<const std::uint8_t> query_valid,
    std::span<const std::uint8_t> train_valid, Bests* bests) {
  const int bytes = query.cols;
  for (int i = 0; i < query.rows; ++i) {
    if (!Valid(query_valid, i)) continue;
    const unsigned char* q = query.ptr<unsigned char>(i);
    if (bytes == 32) {
      std::uint64_t q0, q1, q2, q3;
      std::memcpy(&q0, q, 8);
      std::memcpy(&q1, q + 8, 8);
      std::memcpy(&q2, q + 16, 8);
      std::memcpy(&q3, q + 24, 8);
      for (int j = 0; j < train.rows; ++j) {
        if (!Valid(train_valid, j)) continue;
        const unsigned char* t = train.ptr<unsigned char>(j);
        std::uint64_t t0, t1, t2, t3;
        std::memcpy(&t0, t, 8);
        std::memcpy(&t1, t + 8, 8);
        std::memcpy(&t2, t + 16, 8);
        std::memcpy(&t3, t + 24, 8);
        const int d = __builtin_popcountll(q0 ^ t0) + __builtin_popcountll(q1 ^ t1) +
                      __builtin_popcountll(q2 ^ t2) + __builtin_popcountll(q3 ^ t3);
        bests->Add(i, j, d);
      }
      continue;
    }
    for (int j = 0; j < train.rows; ++j) {
      if (!Valid(train_valid, j)) continue;
      const unsigned char* t = train.ptr<unsigned char>(j);
      int d = 0;
      int k = 0;
      for (; k + 8 <= bytes; k += 8) {
        std::uint64_t x, y;
        std::memcpy(&x, q + k, 8);
        std::memcpy(&y, t + k, 8);
        d += __builtin_popcountll(x ^ y);
      }
      for (; k < bytes; ++k) d += __builtin_popcount(static_cast<unsigned int>(q[k] ^ t[k]));
      bests->Add(i, j, d);
    }
  }
}

bool HasPopcnt() {
  static const bool has = __builtin_cpu_supports("popcnt");
  return has;
}

double L2Row(const float* a, const float* b, int n) {
  double s = 0.0;
  for (int k = 0; k < n; ++k) {
    const double d = static_cast<double>(a[k]) - b[k];
    s += d * d;
  }
  return std::sqrt(s);
}

// Train indices bucketed on a grid of radius-sized cells, for the guided variants.
class PointGrid {
 public:
  PointGrid(std::span<const Eigen::Vector2d> uv, double cell) : cell_(cell) {
    for (int j = 0; j < static_cast<int>(uv.size()); ++j) {
      if (!uv[j].allFinite()) continue;
      cells_[Key(Cell(uv[j].x()), Cell(uv[j].y()))].push_back(j);
    }
  }

  // Indices within `radius` of p, ascending.
  void Near(const Eigen::Vector2d& p, std::span<const Eigen::Vector2d> uv, double radius,
            std::vector<int>* out) const {
    out->clear();
    const double r2 = radius * radius;
    const std::int64_t cx = Cell(p.x()), cy = Cell(p.y());
    for (std::int64_t y = cy - 1; y <= cy + 1; ++y) {
      for (std::int64_t x = cx - 1; x <= cx + 1; ++x) {
        const auto it = cells_.find(Key(x, y));
        if (it == cells_.end()) continue;
        for (int j : it->second) {
          if ((uv[j] - p).squaredNorm() <= r2) out->push_back(j);
        }
      }
    }
    std::sort(out->begin(), out->end());
  }

 private:
  std::int64_t Cell(double x) const { return static_cast<std::int64_t>(std::floor(x / cell_)); }
  static std::int64_t Key(std::int64_t x, std::int64_t y) {
    return (x + (1 << 20)) * (std::int64_t{1} << 22) + (y + (1 << 20));
  }
  double cell_;
  std::unordered_map<std::int64_t, std::vector<int>> cells_;
};

template <typename Distance>
std::vector<Match> Guided(int num_query, int num_train,
                          std::span<const Eigen::Vector2d> predicted_uv,
                          std::span<const Eigen::Vector2d> train_uv, double radius_px,
                          const MatchOptions& options, std::span<const std::uint8_t> query_valid,
                          std::span<const std::uint8_t> train_valid, const Distance& distance) {
  MAVIS_CHECK(static_cast<int>(predicted_uv.size()) == num_query,
              "{} predictions for {} query rows", predicted_uv.size(), num_query);
  MAVIS_CHECK(static_cast<int>(train_uv.size()) == num_train, "{} positions for {} train rows",
              train_uv.size(), num_train);
  MAVIS_CHECK(radius_px > 0.0 && std::isfinite(radius_px), "guided matching radius {} px",
              radius_px);
  options.Check();
  Bests bests(num_query, num_train);
  const PointGrid grid(train_uv, radius_px);
  std::vector<int> near;
  for (int i = 0; i < num_query; ++i) {
    if (!Valid(query_valid, i) || !predicted_uv[i].allFinite()) continue;
    grid.Near(predicted_uv[i], train_uv, radius_px, &near);
    for (int j : near) {
      if (Valid(train_valid, j)) bests.Add(i, j, distance(i, j));
    }
  }
  return bests.Finish(options);
}

}  // namespace

void MatchOptions::Check() const {
  MAVIS_CHECK_OPTION_GT(max_ratio, 0.0);
  MAVIS_CHECK_OPTION_GE(max_distance, 0.0);
}

int HammingDistance(const cv::Mat& a, int row_a, const cv::Mat& b, int row_b) {
  MAVIS_CHECK(a.type() == CV_8U && b.type() == CV_8U && a.cols == b.cols,
              "HammingDistance needs CV_8U rows of one width");
  MAVIS_CHECK(row_a >= 0 && row_a < a.rows && row_b >= 0 && row_b < b.rows, "row out of range");
  return HammingRow(a.ptr<unsigned char>(row_a), b.ptr<unsigned char>(row_b), a.cols);
}

std::vector<Match> MatchBinary(const cv::Mat& query, const cv::Mat& train,
                               const MatchOptions& options,
                               std::span<const std::uint8_t> query_valid,
                               std::span<const std::uint8_t> train_valid) {
  CheckDescriptors(query, train, CV_8U, "MatchBinary", query_valid, train_valid);
  options.Check();
  if (query.empty() || train.empty()) return {};
  Bests bests(query.rows, train.rows);
  if (HasPopcnt()) {
    BruteForceHammingPopcnt(query, train, query_valid, train_valid, &bests);
  } else {
    BruteForceHamming(query, train, query_valid, train_valid, &bests);
  }
  return bests.Finish(options);
}

std::vector<Match> MatchFloat(const cv::Mat& query, const cv::Mat& train,
                              const MatchOptions& options,
                              std::span<const std::uint8_t> query_valid,
                              std::span<const std::uint8_t> train_valid) {
  CheckDescriptors(query, train, CV_32F, "MatchFloat", query_valid, train_valid);
  options.Check();
  if (query.empty() || train.empty()) return {};
  MAVIS_CHECK(query.isContinuous() && train.isContinuous(), "MatchFloat needs continuous rows");
  using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const Eigen::Map<const RowMatrix> q(query.ptr<float>(), query.rows, query.cols);
  const Eigen::Map<const RowMatrix> t(train.ptr<float>(), train.rows, train.cols);
  const Eigen::VectorXf q2 = q.rowwise().squaredNorm();
  const Eigen::VectorXf t2 = t.rowwise().squaredNorm();
  Bests bests(query.rows, train.rows);
  // |a - b|^2 = |a|^2 + |b|^2 - 2 a.b by blocks of queries: one matrix product per block.
  constexpr int kBlock = 256;
  Eigen::MatrixXf dot;
  for (int i0 = 0; i0 < query.rows; i0 += kBlock) {
    const int n = std::min(kBlock, query.rows - i0);
    dot.noalias() = t * q.middleRows(i0, n).transpose();  // train x block
    for (int k = 0; k < n; ++k) {
      const int i = i0 + k;
      if (!Valid(query_valid, i)) continue;
      for (int j = 0; j < train.rows; ++j) {
        if (!Valid(train_valid, j)) continue;
        const float d2 = q2[i] + t2[j] - 2.0f * dot(j, k);
        bests.Add(i, j, std::sqrt(std::max(d2, 0.0f)));
      }
    }
  }
  return bests.Finish(options);
}

std::vector<Match> MatchBinaryGuided(const cv::Mat& query, const cv::Mat& train,
                                     std::span<const Eigen::Vector2d> predicted_uv,
                                     std::span<const Eigen::Vector2d> train_uv, double radius_px,
                                     const MatchOptions& options,
                                     std::span<const std::uint8_t> query_valid,
                                     std::span<const std::uint8_t> train_valid) {
  CheckDescriptors(query, train, CV_8U, "MatchBinaryGuided", query_valid, train_valid);
  const int bytes = query.cols;
  return Guided(query.rows, train.rows, predicted_uv, train_uv, radius_px, options, query_valid,
                train_valid, [&](int i, int j) {
                  return HammingRow(query.ptr<unsigned char>(i), train.ptr<unsigned char>(j),
                                    bytes);
                });
}

std::vector<Match> MatchFloatGuided(const cv::Mat& query, const cv::Mat& train,
                                    std::span<const Eigen::Vector2d> predicted_uv,
                                    std::span<const Eigen::Vector2d> train_uv, double radius_px,
                                    const MatchOptions& options,
                                    std::span<const std::uint8_t> query_valid,
                                    std::span<const std::uint8_t> train_valid) {
  CheckDescriptors(query, train, CV_32F, "MatchFloatGuided", query_valid, train_valid);
  const int n = query.cols;
  return Guided(query.rows, train.rows, predicted_uv, train_uv, radius_px, options, query_valid,
                train_valid,
                [&](int i, int j) { return L2Row(query.ptr<float>(i), train.ptr<float>(j), n); });
}

}  // namespace mavis::features
