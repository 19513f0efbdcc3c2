#pragma once

// The homography estimator moved to geometry (mavis/geometry/homography.h) so that slam, recon
// and vo share one solver; these names keep vo code and tests unchanged.

#include "mavis/geometry/homography.h"

namespace mavis::vo {

using ::mavis::HomographyDlt;
using ::mavis::HomographyEstimator;
using ::mavis::HomographyEstimatorOptions;
using ::mavis::HomographyResult;
using ::mavis::RefineHomography;
using ::mavis::SymmetricTransferResiduals;

}  // namespace mavis::vo
