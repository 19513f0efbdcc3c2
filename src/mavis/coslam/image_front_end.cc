#include "mavis/coslam/image_front_end.h"

#include "mavis/base/errors.h"

namespace mavis::coslam {

features::FeatureTrackerOptions ImageFrontEndOptions::DefaultTracker() {
  features::FeatureTrackerOptions o;
  o.detector.max_features = 500;  // per camera: 1000 for two cameras, as the thesis fork
  o.detector.min_distance_px = 8.0;
  o.klt.window_size_px = 21;
  o.klt.num_levels = 3;
  o.klt.max_forward_backward_error_px = 1.0;
  return o;
}

void ImageFrontEndOptions::Check() const {
  tracker.Check();
  orb.Check();
}

ImageFrontEnd::ImageFrontEnd(int num_cameras, const ImageFrontEndOptions& options)
    : options_(options) {
  options_.Check();
  MAVIS_CHECK(num_cameras > 0);
  for (int i = 0; i < num_cameras; ++i) trackers_.emplace_back(options_.tracker);
}

CameraFeatures ImageFrontEnd::Process(int camera, const cv::Mat& image) {
  MAVIS_CHECK(camera >= 0 && camera < num_cameras(), "camera {} of {}", camera, num_cameras());
  CameraFeatures out;
  if (image.empty()) {
    out.has_data = false;
    return out;
  }
  const std::vector<features::FeatureTrack>& tracks = trackers_[camera].Process(image);
  out.track_ids.reserve(tracks.size());
  out.uv_px.reserve(tracks.size());
  for (const features::FeatureTrack& t : tracks) {
    out.track_ids.push_back(t.id);
    out.uv_px.push_back(t.uv_px);
  }
  features::OrbDescriptors d = features::ComputeOrbDescriptors(image, out.uv_px, options_.orb);
  out.descriptors = d.descriptors;
  out.descriptor_valid = std::move(d.valid);
  return out;
}

}  // namespace mavis::coslam
