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

double temporalTerm(const double* params, int frames, int count, const double* previous, const double* next,
                    double smoothing, double weight, double* grad) {
  const double scale = 1.0 / frames;
  // Frame -1 is previous, frame M is next.
  auto at = [&](int f, int p) { return f < 0 ? previous[p] : f >= frames ? next[p] : params[f * count + p]; };
  auto addGradient = [&](int f, int p, double g) {
    if (f >= 0 && f < frames) grad[f * count + p] += g;
  };
  double total = 0;
  for (int f = 0; f < frames; ++f) {
    const int lo = f > 0 || previous ? f - 1 : f;
    const int hi = f < frames - 1 || next ? f + 1 : f;
    if (lo == hi) continue;
    const double factor = lo < f && hi > f ? 0.5 : 1.0;
    for (int p = 0; p < count; ++p) {
      const double d = factor * (at(hi, p) - at(lo, p));
      total += smoothAbs(d, smoothing);
      if (grad) {
        const double g = weight * scale * factor * smoothAbsDerivative(d, smoothing);
        addGradient(hi, p, g);
        addGradient(lo, p, -g);
      }
    }
  }
  return scale * total;
}

}  // namespace kinefit::internal
