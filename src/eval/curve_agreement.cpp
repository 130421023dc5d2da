#include "eval/curve_agreement.hpp"

#include <cmath>
#include <limits>

#include "kinefit/error.hpp"

namespace kinefit::internal {

CurveAgreement curveAgreement(const Eigen::VectorXd& fit, const Eigen::VectorXd& reference, double flat) {
  if (fit.size() != reference.size() || fit.size() == 0) {
    throw Error("curve agreement: the curves have " + std::to_string(fit.size()) + " and " +
                std::to_string(reference.size()) + " values; expected the same number, at least 1");
  }
  CurveAgreement a;
  a.frames = static_cast<int>(fit.size());
  const double n = static_cast<double>(fit.size());
  const Eigen::VectorXd difference = fit - reference;
  a.offset = difference.mean();
  a.offset_free_sd = std::sqrt((difference.array() - a.offset).square().sum() / n);
  a.rms = std::sqrt(difference.squaredNorm() / n);
  a.fit_range = fit.maxCoeff() - fit.minCoeff();
  a.reference_range = reference.maxCoeff() - reference.minCoeff();
  const Eigen::ArrayXd x = fit.array() - fit.mean(), y = reference.array() - reference.mean();
  const double sx = std::sqrt(x.square().sum() / n), sy = std::sqrt(y.square().sum() / n);
  a.reference_flat = sy < flat;
  a.correlation = sx < flat || sy < flat ? std::numeric_limits<double>::quiet_NaN()
                                         : (x * y).sum() / n / (sx * sy);
  return a;
}

bool curvesAgree(const CurveAgreement& agreement, double min_correlation, double max_sd) {
  const bool correlated = agreement.reference_flat || agreement.correlation >= min_correlation;  // NaN fails
  return correlated && agreement.offset_free_sd <= max_sd;
}

}  // namespace kinefit::internal
