#pragma once

// Feature tracks: the connected components of the verified matches over all image pairs (union
// find on (image, feature) nodes), pairs with the most matches first. A match that would put two
// features of one image into a track (a repeated structure or a wrong match) is not applied, so
// one wrong match cannot chain true tracks together.

#include <vector>

#include "mavis/recon/sfm_problem.h"

namespace mavis::recon {

struct TrackObservation {
  int image = 0;
  int feature = 0;
};

struct FeatureTracks {
  std::vector<std::vector<TrackObservation>> tracks;  // >= 2 observations in distinct images
  std::vector<std::vector<int>> track_of_feature;     // [image][feature]: track index or -1
  int num_conflicting_matches = 0;                    // matches not applied (see above)
  int num_dropped_observations = 0;                   // left in a conflicting component
};

FeatureTracks BuildTracks(const SfmProblem& problem);

}  // namespace mavis::recon
