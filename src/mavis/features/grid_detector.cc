#include "mavis/features/grid_detector.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "mavis/base/errors.h"

namespace mavis::features {
namespace {

// Local maxima kept per cell: enough to step around a neighbour that is too close.
constexpr int kCandidatesPerCell = 6;

struct CellCandidates {
  int cell = 0;
  std::vector<Corner> corners;  // best first
};

// cv::cornerMinEigenVal(image, block, ksize = 3) on `rect`, whose support (rect grown by
// block / 2 + 1) must lie inside the image: Sobel gradients scaled by 1 / (4 block 255), summed
// unnormalised over the block, smaller eigenvalue of [[a, b], [b, c]]. Integer sums make the
// values exact (OpenCV's differ by float rounding only), and no per-call allocation of whole
// images keeps a call on one grid cell cheap.
void MinEigenScores(const cv::Mat& image, const cv::Rect& rect, int block,
                    std::vector<float>* score) {
  const int h = block / 2;
  const int gx0 = rect.x - h, gy0 = rect.y - h;
  const int gw = rect.width + 2 * h, gh = rect.height + 2 * h;
  // Gradient products on the grown rectangle (|d| <= 1020, so block^2 d^2 fits in 32 bits up
  // to block 31), then their box sums along rows, then along columns.
  std::vector<std::int32_t> xx(gw * gh), xy(gw * gh), yy(gw * gh);
  for (int y = 0; y < gh; ++y) {
    const unsigned char* r0 = image.ptr<unsigned char>(gy0 + y - 1) + gx0;
    const unsigned char* r1 = image.ptr<unsigned char>(gy0 + y) + gx0;
    const unsigned char* r2 = image.ptr<unsigned char>(gy0 + y + 1) + gx0;
    std::int32_t* pxx = &xx[y * gw];
    std::int32_t* pxy = &xy[y * gw];
    std::int32_t* pyy = &yy[y * gw];
    for (int x = 0; x < gw; ++x) {
      const int dx =
          (r0[x + 1] - r0[x - 1]) + 2 * (r1[x + 1] - r1[x - 1]) + (r2[x + 1] - r2[x - 1]);
      const int dy = (r2[x - 1] + 2 * r2[x] + r2[x + 1]) - (r0[x - 1] + 2 * r0[x] + r0[x + 1]);
      pxx[x] = dx * dx;
      pxy[x] = dx * dy;
      pyy[x] = dy * dy;
    }
  }
  const int w = rect.width;
  std::vector<std::int32_t> rxx(w * gh), rxy(w * gh), ryy(w * gh);
  for (int y = 0; y < gh; ++y) {
    for (int x = 0; x < w; ++x) {
      std::int32_t a = 0, b = 0, c = 0;
      for (int k = 0; k < block; ++k) {
        a += xx[y * gw + x + k];
        b += xy[y * gw + x + k];
        c += yy[y * gw + x + k];
      }
      rxx[y * w + x] = a;
      rxy[y * w + x] = b;
      ryy[y * w + x] = c;
    }
  }
  const double scale = 1.0 / (4.0 * block * 255.0);
  const double scale2 = scale * scale;
  score->resize(static_cast<size_t>(w) * rect.height);
  for (int y = 0; y < rect.height; ++y) {
    for (int x = 0; x < w; ++x) {
      std::int32_t a = 0, b = 0, c = 0;
      for (int k = 0; k < block; ++k) {
        a += rxx[(y + k) * w + x];
        b += rxy[(y + k) * w + x];
        c += ryy[(y + k) * w + x];
      }
      const double half_diff = 0.5 * static_cast<double>(a - c);
      const double l = 0.5 * static_cast<double>(a + c) -
                       std::sqrt(half_diff * half_diff + static_cast<double>(b) * b);
      (*score)[y * w + x] = static_cast<float>(scale2 * l);
    }
  }
}

}  // namespace

void GridDetectorOptions::Check() const {
  MAVIS_CHECK_OPTION_GE(cell_size_px, 0);
  MAVIS_CHECK_OPTION_GT(max_features, 0);
  MAVIS_CHECK_OPTION_GE(min_distance_px, 0.0);
  MAVIS_CHECK_OPTION_GE(quality_level, 0.0);
  MAVIS_CHECK_OPTION_LT(quality_level, 1.0);
  MAVIS_CHECK_OPTION_GE(min_corner_gradient, 0.0);
  MAVIS_CHECK_OPTION_GE(block_size, 3);
  MAVIS_CHECK_OPTION_LE(block_size, 31);
  if (block_size % 2 == 0) {
    throw InvalidOptions(fmt::format("invalid option: block_size = {}, must be odd", block_size));
  }
  MAVIS_CHECK_OPTION_GE(border_px, 0);
  MAVIS_CHECK_OPTION_GE(fast_threshold, 1);
  MAVIS_CHECK_OPTION_LE(fast_threshold, 254);
  MAVIS_CHECK_OPTION_GE(subpixel_half_window_px, 2);
  MAVIS_CHECK_OPTION_LE(subpixel_half_window_px, 15);
}

int DetectorGrid::CellOf(const Eigen::Vector2d& uv) const {
  const int col = std::clamp(static_cast<int>(std::floor(uv.x() / cell_width_px)), 0, cols - 1);
  const int row = std::clamp(static_cast<int>(std::floor(uv.y() / cell_height_px)), 0, rows - 1);
  return row * cols + col;
}

GridDetector::GridDetector(const GridDetectorOptions& options) : options_(options) {
  options_.Check();
}

double GridDetector::ScoreToGradient(double score) {
  return 0.5 * 255.0 * std::sqrt(std::max(score, 0.0));
}

double GridDetector::GradientToScore(double gradient) {
  const double g = gradient / 255.0;
  return 4.0 * g * g;
}

void GridDetector::Refine(const cv::Mat& image, std::vector<Corner>* corners) const {
  std::vector<cv::Point2f> points;
  points.reserve(corners->size());
  for (const Corner& c : *corners) {
    points.emplace_back(static_cast<float>(c.uv_px.x()), static_cast<float>(c.uv_px.y()));
  }
  const int h = options_.subpixel_half_window_px;
  cv::cornerSubPix(image, points, cv::Size(h, h), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01));
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d refined(points[i].x, points[i].y);
    // A saddle-free window (an edge) lets the refinement slide along it: keep the pixel.
    if (refined.allFinite() && (refined - (*corners)[i].uv_px).cwiseAbs().maxCoeff() <= h) {
      (*corners)[i].uv_px = refined;
    }
  }
}

DetectorGrid GridDetector::Grid(const cv::Size& image_size) const {
  MAVIS_CHECK(image_size.width > 0 && image_size.height > 0, "empty image size");
  double cell = options_.cell_size_px;
  if (cell <= 0.0) {
    cell = std::sqrt(static_cast<double>(image_size.area()) / options_.max_features);
  }
  DetectorGrid grid;
  grid.cols = std::max(1, static_cast<int>(std::lround(image_size.width / cell)));
  grid.rows = std::max(1, static_cast<int>(std::lround(image_size.height / cell)));
  grid.cell_width_px = static_cast<double>(image_size.width) / grid.cols;
  grid.cell_height_px = static_cast<double>(image_size.height) / grid.rows;
  return grid;
}

std::vector<Corner> GridDetector::Detect(const cv::Mat& image,
                                         std::span<const Eigen::Vector2d> existing,
                                         const cv::Mat& mask) const {
  MAVIS_CHECK(!image.empty(), "GridDetector needs a non-empty image");
  MAVIS_CHECK(image.type() == CV_8UC1, "GridDetector needs an 8-bit grey image, got {}",
              cv::typeToString(image.type()));
  MAVIS_CHECK(mask.empty() || (mask.type() == CV_8UC1 && mask.size() == image.size()),
              "GridDetector mask must be CV_8UC1 of the image size {}x{}, got {} {}x{}", image.cols,
              image.rows, cv::typeToString(mask.type()), mask.cols, mask.rows);
  auto allowed = [&](int u, int v) { return mask.empty() || mask.at<unsigned char>(v, u) != 0; };
  const DetectorGrid grid = Grid(image.size());
  const int budget = options_.max_features - static_cast<int>(existing.size());
  if (budget <= 0) return {};

  std::vector<std::vector<Eigen::Vector2d>> taken(grid.num_cells());
  for (const Eigen::Vector2d& uv : existing) taken[grid.CellOf(uv)].push_back(uv);
  std::vector<int> empty_cells;
  for (int c = 0; c < grid.num_cells(); ++c) {
    if (taken[c].empty()) empty_cells.push_back(c);
  }
  if (empty_cells.empty()) return {};

  // The pixels where a corner may sit: inside the border, so that the tracker's window fits
  // and the score's support (block, Sobel, local-maximum ring) lies inside the image.
  const int b = std::max(options_.border_px, options_.block_size / 2 + 3);
  const cv::Rect valid(b, b, image.cols - 2 * b, image.rows - 2 * b);
  if (valid.width <= 0 || valid.height <= 0) return {};
  auto cell_rect = [&](int c) {
    const int col = c % grid.cols;
    const int row = c / grid.cols;
    const int u0 = static_cast<int>(std::ceil(col * grid.cell_width_px - 1e-9));
    const int v0 = static_cast<int>(std::ceil(row * grid.cell_height_px - 1e-9));
    const int u1 = static_cast<int>(std::ceil((col + 1) * grid.cell_width_px - 1e-9));
    const int v1 = static_cast<int>(std::ceil((row + 1) * grid.cell_height_px - 1e-9));
    return cv::Rect(u0, v0, u1 - u0, v1 - v0) & valid;
  };

  std::vector<CellCandidates> cells;
  cells.reserve(empty_cells.size());
  const double floor_score = GradientToScore(options_.min_corner_gradient);
  const bool fast_response =
      options_.method == CornerMethod::kFast && options_.fast_score == FastScore::kFastResponse;
  std::vector<float> score;
  if (options_.method == CornerMethod::kShiTomasi) {
    for (int c : empty_cells) {
      const cv::Rect rect = cell_rect(c);
      if (rect.width <= 0 || rect.height <= 0) continue;
      // Scores on the cell plus a one-pixel ring, for the local-maximum test at its edge.
      const cv::Rect ring(rect.x - 1, rect.y - 1, rect.width + 2, rect.height + 2);
      MinEigenScores(image, ring, options_.block_size, &score);
      auto at = [&](int u, int v) { return score[(v - ring.y) * ring.width + (u - ring.x)]; };
      CellCandidates candidates{.cell = c, .corners = {}};
      for (int v = rect.y; v < rect.y + rect.height; ++v) {
        for (int u = rect.x; u < rect.x + rect.width; ++u) {
          const float s = at(u, v);
          if (s <= 0.0f || s < floor_score || !allowed(u, v)) continue;
          const bool is_max = s >= at(u - 1, v - 1) && s >= at(u, v - 1) && s >= at(u + 1, v - 1) &&
                              s >= at(u - 1, v) && s >= at(u + 1, v) && s >= at(u - 1, v + 1) &&
                              s >= at(u, v + 1) && s >= at(u + 1, v + 1);
          if (is_max) {
            candidates.corners.push_back({Eigen::Vector2d(u, v), static_cast<double>(s)});
          }
        }
      }
      if (!candidates.corners.empty()) cells.push_back(std::move(candidates));
    }
  } else {
    // One segment test over the whole image (with its own non-maximum suppression), then the
    // corners are binned into the empty cells.
    std::vector<cv::KeyPoint> keypoints;
    cv::FAST(image, keypoints, options_.fast_threshold, /*nonmaxSuppression=*/true);
    std::vector<int> slot(grid.num_cells(), -1);
    for (const cv::KeyPoint& kp : keypoints) {
      const int u = cvRound(kp.pt.x);
      const int v = cvRound(kp.pt.y);
      if (!valid.contains(cv::Point(u, v)) || !allowed(u, v)) continue;
      const Eigen::Vector2d uv(u, v);
      const int c = grid.CellOf(uv);
      if (!taken[c].empty()) continue;
      double s = kp.response;
      if (!fast_response) {
        MinEigenScores(image, cv::Rect(u, v, 1, 1), options_.block_size, &score);
        s = score[0];
        if (s <= 0.0 || s < floor_score) continue;
      }
      if (slot[c] < 0) {
        slot[c] = static_cast<int>(cells.size());
        cells.push_back({.cell = c, .corners = {}});
      }
      cells[slot[c]].corners.push_back({uv, s});
    }
    // cv::FAST reports corners row by row, so the cells come in image order; make it row-major
    // cell order as for Shi–Tomasi.
    std::sort(cells.begin(), cells.end(),
              [](const CellCandidates& a, const CellCandidates& b) { return a.cell < b.cell; });
  }
  double best_score = 0.0;
  for (CellCandidates& candidates : cells) {
    const int keep = std::min<int>(kCandidatesPerCell, static_cast<int>(candidates.corners.size()));
    std::partial_sort(candidates.corners.begin(), candidates.corners.begin() + keep,
                      candidates.corners.end(),
                      [](const Corner& a, const Corner& b) { return a.score > b.score; });
    candidates.corners.resize(keep);
    best_score = std::max(best_score, candidates.corners.front().score);
  }

  const double threshold = fast_response
                               ? options_.quality_level * best_score
                               : std::max(options_.quality_level * best_score, floor_score);
  // Strongest cells first (as goodFeaturesToTrack), so a weak corner never blocks a strong one.
  std::stable_sort(cells.begin(), cells.end(),
                   [](const CellCandidates& a, const CellCandidates& b) {
                     return a.corners.front().score > b.corners.front().score;
                   });

  const double min_d2 = options_.min_distance_px * options_.min_distance_px;
  const int reach_u = static_cast<int>(std::ceil(options_.min_distance_px / grid.cell_width_px));
  const int reach_v = static_cast<int>(std::ceil(options_.min_distance_px / grid.cell_height_px));
  auto far_enough = [&](const Eigen::Vector2d& uv, int cell) {
    const int col = cell % grid.cols;
    const int row = cell / grid.cols;
    for (int r = std::max(0, row - reach_v); r <= std::min(grid.rows - 1, row + reach_v); ++r) {
      for (int c = std::max(0, col - reach_u); c <= std::min(grid.cols - 1, col + reach_u); ++c) {
        for (const Eigen::Vector2d& p : taken[r * grid.cols + c]) {
          if ((p - uv).squaredNorm() < min_d2) return false;
        }
      }
    }
    return true;
  };

  std::vector<std::pair<int, Corner>> accepted;
  for (const CellCandidates& candidates : cells) {
    if (static_cast<int>(accepted.size()) >= budget) break;
    for (const Corner& corner : candidates.corners) {
      if (corner.score < threshold) break;
      if (!far_enough(corner.uv_px, candidates.cell)) continue;
      accepted.emplace_back(candidates.cell, corner);
      taken[candidates.cell].push_back(corner.uv_px);
      break;
    }
  }
  std::sort(accepted.begin(), accepted.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Corner> corners;
  corners.reserve(accepted.size());
  for (const auto& [cell, corner] : accepted) corners.push_back(corner);
  if (options_.subpixel && !corners.empty()) Refine(image, &corners);
  return corners;
}

}  // namespace mavis::features
