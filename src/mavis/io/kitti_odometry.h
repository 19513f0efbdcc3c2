#pragma once

// The KITTI odometry benchmark layout:
//   sequences/NN/calib.txt     "P0: 12 values" .. "P3:", optionally "Tr:" (velodyne -> camera 0)
//   sequences/NN/times.txt     one stamp per frame, seconds from the start of the sequence
//   sequences/NN/image_0/      000000.png, 000001.png, ... (left grey camera, rectified)
//   poses/NN.txt               per frame the row-major 3x4 [R|t] of T_world_cam0, world = the
//                              camera-0 frame of frame 0 (x right, y down, z forward, metres)
// Frame i of every file is row i of the others.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavis/base/timestamp.h"
#include "mavis/cameras/camera_model.h"
#include "mavis/geometry/se3.h"
#include "mavis/geometry/trajectory.h"

namespace mavis::io {

// Poses T_world_cam0, one per line; rotations are re-orthonormalised, and a matrix further than
// 1e-3 from a rotation is an InputError naming file:line.
std::vector<SE3d> ReadKittiPoses(const std::filesystem::path& path);

// Stamps of times.txt ("1.038752e-01" seconds per line) as ns; they must increase.
std::vector<Timestamp> ReadKittiTimes(const std::filesystem::path& path);

// One rectified camera of calib.txt: P_i = K_i [I | t_i], with t_i the position of camera 0 in
// camera i (p_cami = p_cam0 + t_i for rectified cameras).
struct KittiCamera {
  int index = 0;                  // i of P_i
  Eigen::Matrix<double, 3, 4> P;  // as in the file, pixels
  Eigen::Matrix3d K;              // fx 0 cx; 0 fy cy; 0 0 1
  Eigen::Vector3d t_cami_cam0;    // metres
  double baseline_m = 0.0;        // x offset of camera i right of camera 0 (P1: 0.537)

  CameraParameters parameters() const;  // pinhole, no distortion, size unknown (0 x 0)
};

struct KittiCalibration {
  std::vector<KittiCamera> cameras;  // in file order, P0 first
  std::optional<SE3d> T_cam0_velo;   // "Tr:" when the file has it
  CameraParameters camera0;          // cameras[0].parameters(); KittiSequence fills the size

  const KittiCamera* camera(int index) const;  // nullptr when absent
};

// Requires P0; P1..P3 and Tr are optional, other keys are ignored. Every P must be a rectified
// projection K [I | t] with fx, fy > 0 and no skew.
KittiCalibration ReadKittiCalibration(const std::filesystem::path& path);

struct KittiFrame {
  int index = 0;
  Timestamp t_ns = 0;
  std::filesystem::path image;  // sequences/NN/image_0/NNNNNN.png
};

// A sequence folder, cut to the images actually present: times.txt and the poses file may cover
// more frames (a clip of a longer sequence), never fewer.
struct KittiSequence {
  std::filesystem::path dir;
  KittiCalibration calibration;
  std::vector<KittiFrame> frames;  // 0..N-1, contiguous
  Trajectory ground_truth;         // T_world_cam0 at the frame stamps; empty without poses
  std::string note;                // says when times or poses were cut to the images
};

// Reads sequences/NN/ (calib.txt, times.txt, `image_folder`) and, when `poses` is not empty, the
// poses file. The image names must run 000000.png.. without gaps; camera 0's size comes from the
// first image.
KittiSequence ReadKittiSequence(const std::filesystem::path& sequence_dir,
                                const std::filesystem::path& poses = {},
                                const std::string& image_folder = "image_0");

// Writes 12 values per pose, each in the shortest form that reads back to the same double.
void WriteKittiPoses(const std::filesystem::path& path, const std::vector<SE3d>& poses);
void WriteKittiPoses(const std::filesystem::path& path, const Trajectory& trajectory);
// Writes exact decimal seconds (9 decimals), which ReadKittiTimes reads back to the ns.
void WriteKittiTimes(const std::filesystem::path& path, const std::vector<Timestamp>& stamps);

}  // namespace mavis::io
