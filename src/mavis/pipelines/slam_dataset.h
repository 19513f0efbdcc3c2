#pragma once

// SlamDataset: one monocular image sequence on disk, as `mavis slam` reads it, from either of
//
//   EuRoC/ASL   DATASET/mav0/<camera>/{sensor.yaml, data.csv, data/*.png} (or a mav folder
//               itself; mav_folder picks mav1, ... of a multi-vehicle export); ground truth
//               from state_groundtruth_estimate0 (T_world_body), turned into T_world_cam with
//               the camera's T_body_cam.
//   KITTI       DATASET/sequences/NN/{calib.txt, times.txt, image_0/} and DATASET/poses/NN.txt
//               (or the sequence folder itself, poses found two levels up); the poses are
//               T_world_cam0 already. --camera cam1 (or image_1) reads image_1 with P1.
//
// The images are listed, not read: LoadImage(i) reads one as 8-bit grey and checks it against
// the camera (a file that does not decode, is empty or has the wrong size is an InputError
// naming the image and the file:line that lists it). Stamps must increase strictly; the
// readers reject anything else naming the file and line.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "mavis/base/timestamp.h"
#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/trajectory.h"

namespace mavis::pipelines {

enum class SlamDatasetFormat { kEuroc, kKitti };
const char* ToString(SlamDatasetFormat format);  // "euroc", "kitti"

struct SlamImageRef {
  Timestamp t_ns = 0;
  std::filesystem::path image;
  std::filesystem::path listed_in;  // data.csv or times.txt
  std::int64_t line = 0;            // line of listed_in that lists the image
};

struct SlamDataset {
  std::filesystem::path path;  // as given
  SlamDatasetFormat format = SlamDatasetFormat::kEuroc;
  std::string camera_name;  // "cam0", "image_0"
  std::shared_ptr<const CameraModel> camera;
  SE3d T_body_cam;  // EuRoC: sensor.yaml T_BS; KITTI: identity
  std::vector<SlamImageRef> images;
  // T_world_cam of the camera (EuRoC: at the ground-truth rate; KITTI: one per image). Empty
  // when the dataset has none.
  Trajectory ground_truth;
  std::string ground_truth_source;  // "state_groundtruth_estimate0", "poses/07.txt"
  std::vector<std::string> notes;   // tolerated oddities (dropped rows, cut poses)

  // Image i as CV_8UC1 of the camera's size; throws InputError as described above.
  cv::Mat LoadImage(std::size_t i) const;
};

struct SlamDatasetOptions {
  std::string camera;      // EuRoC: "cam0" (default: the first camera); KITTI: cam<N>/image_<N>
  std::string mav_folder;  // EuRoC only; empty: mav0
};

// Recognises the layout and reads it; throws InputError naming what is missing (a folder that is
// neither layout, a dataset without the camera, an empty image list).
SlamDataset OpenSlamDataset(const std::filesystem::path& path,
                            const SlamDatasetOptions& options = {});

// The ground truth (T_world_cam) at each stamp, interpolated (position linearly, rotation by
// slerp) between the two samples around it; stamps outside the ground truth's span, or in a gap
// longer than max_gap_ns, are skipped.
Trajectory GroundTruthAtStamps(const Trajectory& ground_truth, const std::vector<Timestamp>& t_ns,
                               Timestamp max_gap_ns = 100'000'000);

}  // namespace mavis::pipelines
