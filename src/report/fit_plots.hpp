// The plots of a fit report, each an inline <svg>: every joint's angle over time against its
// range, the per-frame link-direction error, floor and self penetration, the feet's height, which
// foot geoms touch the floor, and skating. Values come from FitFolder::validation's per-frame
// report and from the trajectory itself.
#pragma once

#include <string>
#include <vector>

#include "report/fit_folder.hpp"

namespace kinefit::internal {

// One small plot per hinge and slide joint (degrees; metres for slides), its range shaded.
std::vector<std::string> jointAnglePlots(const FitFolder& folder);

// Per-frame mean link-direction error [deg] with the check's threshold; "" without keypoints.
std::string linkErrorPlot(const FitFolder& folder);

// Floor penetration and self-penetration per frame [mm] with their thresholds.
std::string penetrationPlot(const FitFolder& folder);

// Height above the floor of each foot body's lowest geom point [mm] (its lowest foot geom).
std::string footHeightPlot(const FitFolder& folder);

// Which foot geoms touch the floor, frame by frame; "" without a floor.
std::string footContactTimeline(const FitFolder& folder);

// The fastest planted foot's travel per frame [mm/frame] with the skating threshold.
std::string skatingPlot(const FitFolder& folder);

// A per-frame array of validation.report["per_frame"][key] in SI units; NaN where null.
std::vector<double> perFrameValues(const FitFolder& folder, const std::string& key);

}  // namespace kinefit::internal
