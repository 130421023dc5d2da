#include "solve/temporal_term.hpp"

#include <cmath>

namespace kinefit::internal {

double smoothAbs(double x, double smoothing) {
  // x^2 / (sqrt(x^2 + e^2) + e) equals sqrt(x^2 + e^2) - e without its cancellation near 0.
  return smoothing > 0 ? x * x / (std::sqrt(x * x + smoothing * smoothing) + smoothing) : std::abs(x);
}

double smoothAbsDerivative(double x, double smoothing) {
  if (smoothing > 0) return x / std::sqrt(x * x + smoothing * smoothing);
  return x > 0 ? 1.0 : (x < 0 ? -1.0 : 0.0);
}

double temporalTerm(const double* params, int frames, int count, const double* previous, double smoothing,
                    double weight, double* grad) {
  const double scale = 1.0 / frames;
  double total = 0;
  // Each frame's difference D_f = (x_hi - x_lo) * factor with (lo, hi, factor) chosen per frame.
  for (int f = 0; f < frames && frames > 1; ++f) {
    const int lo = f == 0 ? 0 : f - 1;
    const int hi = f == frames - 1 ? frames - 1 : f + 1;
    const double factor = (f == 0 || f == frames - 1) ? 1.0 : 0.5;
    for (int p = 0; p < count; ++p) {
      const double d = factor * (params[hi * count + p] - params[lo * count + p]);
      total += smoothAbs(d, smoothing);
      if (grad) {
        const double g = weight * scale * factor * smoothAbsDerivative(d, smoothing);
        grad[hi * count + p] += g;
        grad[lo * count + p] -= g;
      }
    }
  }
  if (previous) {
    for (int p = 0; p < count; ++p) {
      const double d = params[p] - previous[p];
      total += smoothAbs(d, smoothing);
      if (grad) grad[p] += weight * scale * smoothAbsDerivative(d, smoothing);
    }
  }
  return scale * total;
}

}  // namespace kinefit::internal
