#pragma once

// Descriptor matching: brute force (every query row against every train row) and guided (a
// query row only against the train points within radius_px of its predicted position, e.g. a
// map point reprojected with the predicted pose in SLAM tracking, or an epipolar-free SfM
// guess), for binary descriptors (ORB, Hamming distance in bits) and float ones (SIFT,
// Euclidean distance).
//
// A query's best train row is kept when
//  - Lowe's ratio test passes: best < max_ratio * second best (over the train rows it was
//    compared with; with a single candidate there is no second and the test passes);
//  - best <= max_distance;
//  - with mutual, the query is also the best of its train row among the queries compared with
//    it (cross check).
// Ties go to the lower index, so the result is deterministic: one Match per kept query, in
// ascending query order. Rows flagged invalid (e.g. OrbDescriptors::valid) take no part.

#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace mavis::features {

struct Match {
  int query = -1;
  int train = -1;
  double distance = 0.0;  // Hamming bits, or L2
};

struct MatchOptions {
  double max_ratio = 0.8;  // Lowe's ratio; >= 1 turns the test off
  bool mutual = false;
  double max_distance = std::numeric_limits<double>::infinity();

  void Check() const;
};

// `query`, `train`: CV_8U rows of equal width (any number of bytes; ORB: 32). Empty valid
// spans mean all rows valid; else one flag per row.
std::vector<Match> MatchBinary(const cv::Mat& query, const cv::Mat& train,
                               const MatchOptions& options = {},
                               std::span<const std::uint8_t> query_valid = {},
                               std::span<const std::uint8_t> train_valid = {});

// `query`, `train`: CV_32F rows of equal width (SIFT: 128).
std::vector<Match> MatchFloat(const cv::Mat& query, const cv::Mat& train,
                              const MatchOptions& options = {},
                              std::span<const std::uint8_t> query_valid = {},
                              std::span<const std::uint8_t> train_valid = {});

// Guided matching: query i is compared only with the train rows j whose train_uv[j] lies within
// radius_px of predicted_uv[i] (a non-finite prediction: query not matched). Sizes must agree
// with the descriptor rows (MAVIS_CHECK).
std::vector<Match> MatchBinaryGuided(const cv::Mat& query, const cv::Mat& train,
                                     std::span<const Eigen::Vector2d> predicted_uv,
                                     std::span<const Eigen::Vector2d> train_uv, double radius_px,
                                     const MatchOptions& options = {},
                                     std::span<const std::uint8_t> query_valid = {},
                                     std::span<const std::uint8_t> train_valid = {});
std::vector<Match> MatchFloatGuided(const cv::Mat& query, const cv::Mat& train,
                                    std::span<const Eigen::Vector2d> predicted_uv,
                                    std::span<const Eigen::Vector2d> train_uv, double radius_px,
                                    const MatchOptions& options = {},
                                    std::span<const std::uint8_t> query_valid = {},
                                    std::span<const std::uint8_t> train_valid = {});

// Hamming distance between two rows of `a` and `b` (CV_8U, same width).
int HammingDistance(const cv::Mat& a, int row_a, const cv::Mat& b, int row_b);

}  // namespace mavis::features
