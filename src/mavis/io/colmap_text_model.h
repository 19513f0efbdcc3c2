#pragma once

// COLMAP's text model (COLMAP 3.8, `colmap model_converter --output_type TXT`): cameras.txt,
// images.txt and points3D.txt in one folder, read and written as COLMAP does.
//
//   cameras.txt   CAMERA_ID MODEL WIDTH HEIGHT PARAMS[]
//   images.txt    IMAGE_ID QW QX QY QZ TX TY TZ CAMERA_ID NAME     (T_cam_world)
//                 then one line of POINTS2D[] as (X, Y, POINT3D_ID), POINT3D_ID -1 if none
//   points3D.txt  POINT3D_ID X Y Z R G B ERROR TRACK[] as (IMAGE_ID, POINT2D_IDX)
//
// Camera models: SIMPLE_PINHOLE, PINHOLE, SIMPLE_RADIAL, RADIAL and OPENCV are read (all map to
// pinhole + radtan); PINHOLE (no distortion) or OPENCV is written. COLMAP puts pixel (0, 0) at
// the corner of the top-left pixel, mavis (OpenCV) at its centre: principal points and 2D points
// are shifted by 0.5 px on the way in and out. Only registered images are written; every image
// read is registered. Errors are InputError naming the file and line.

#include <filesystem>

#include "mavis/geometry/point_cloud.h"
#include "mavis/geometry/sparse_model.h"

namespace mavis::io {

SparseModel ReadColmapTextModel(const std::filesystem::path& folder);

// Creates the folder if needed. Track elements must refer to registered images (MAVIS_CHECK).
void WriteColmapTextModel(const std::filesystem::path& folder, const SparseModel& model);

// The 3D points with their colours and an `error_px` field (mean reprojection error).
PointCloud SparsePointCloud(const SparseModel& model);
// Binary little-endian PLY of SparsePointCloud.
void WriteSparsePly(const std::filesystem::path& path, const SparseModel& model);

}  // namespace mavis::io
