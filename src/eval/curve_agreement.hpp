// How closely two joint-angle curves agree, as biomechanists compare one inverse-kinematics
// tool's curves with another's: their correlation, and the spread of their difference once its
// mean (a constant offset, such as a different neutral pose) is taken out.
#pragma once

#include <Eigen/Core>

namespace kinefit::internal {

struct CurveAgreement {
  int frames = 0;
  double correlation = 0;     // Pearson's r; NaN when either curve is flat (no spread to correlate)
  double offset = 0;          // mean of fit - reference
  double offset_free_sd = 0;  // standard deviation of fit - reference (population, over frames)
  double rms = 0;             // root mean square of fit - reference
  double fit_range = 0;       // largest minus smallest value of each curve
  double reference_range = 0;
  bool reference_flat = false;  // the reference does not move (a locked coordinate)
};

// The agreement of two curves of the same length (>= 1), in their own unit. A curve whose
// standard deviation is below flat counts as flat.
CurveAgreement curveAgreement(const Eigen::VectorXd& fit, const Eigen::VectorXd& reference, double flat = 1e-12);

// Whether the curves meet r >= min_correlation and an offset-free SD <= max_sd (the curves'
// unit). A flat reference has no shape to correlate with: the SD alone decides; a flat fit of a
// moving reference fails.
bool curvesAgree(const CurveAgreement& agreement, double min_correlation, double max_sd);

}  // namespace kinefit::internal
