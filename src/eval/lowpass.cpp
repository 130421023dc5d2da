#include "eval/lowpass.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "kinefit/error.hpp"

namespace kinefit::internal {

namespace {

// A biquad in transposed direct form II, started at the steady state of a constant input x0.
struct Biquad {
  double b0, b1, b2, a1, a2;
  void run(std::vector<double>* x) const {
    if (x->empty()) return;
    const double x0 = x->front();
    // For a constant input c the output is c (unit gain at DC): z1 = c - b0 c, z2 = b2 c - a2 c.
    double z1 = x0 - b0 * x0, z2 = (b2 - a2) * x0;
    for (double& v : *x) {
      const double in = v, out = b0 * in + z1;
      z1 = b1 * in - a1 * out + z2;
      z2 = b2 * in - a2 * out;
      v = out;
    }
  }
};

Biquad butterworthLowpass(double cutoff_hz, double fps) {
  const double k = std::tan(M_PI * cutoff_hz / fps);  // bilinear transform, prewarped
  const double norm = 1 / (1 + std::sqrt(2.0) * k + k * k);
  Biquad q;
  q.b0 = k * k * norm;
  q.b1 = 2 * q.b0;
  q.b2 = q.b0;
  q.a1 = 2 * (k * k - 1) * norm;
  q.a2 = (1 - std::sqrt(2.0) * k + k * k) * norm;
  return q;
}

}  // namespace

void lowpassZeroPhase(std::vector<double>* x, double cutoff_hz, double fps) {
  if (!(fps > 0) || !(cutoff_hz > 0) || !(cutoff_hz < fps / 2)) {
    throw Error("low-pass: the cutoff " + std::to_string(cutoff_hz) + " Hz must lie between 0 and half the frame rate (" +
                std::to_string(fps / 2) + " Hz)");
  }
  const int n = static_cast<int>(x->size());
  if (n < 2) return;
  // Odd extension at both ends: 2 x[0] - x[k] before, 2 x[n-1] - x[n-1-k] after.
  const int pad = std::min(n - 1, std::max(9, static_cast<int>(std::ceil(3 * fps / cutoff_hz))));
  std::vector<double> padded;
  padded.reserve(static_cast<size_t>(n + 2 * pad));
  for (int k = pad; k >= 1; --k) padded.push_back(2 * x->front() - (*x)[k]);
  padded.insert(padded.end(), x->begin(), x->end());
  for (int k = 1; k <= pad; ++k) padded.push_back(2 * x->back() - (*x)[n - 1 - k]);
  const Biquad q = butterworthLowpass(cutoff_hz, fps);
  q.run(&padded);
  std::reverse(padded.begin(), padded.end());
  q.run(&padded);
  std::reverse(padded.begin(), padded.end());
  std::copy(padded.begin() + pad, padded.begin() + pad + n, x->begin());
}

void lowpassKeypoints(KeypointSequence* keypoints, double cutoff_hz) {
  std::vector<double> run;
  for (int k = 0; k < keypoints->keypoints; ++k) {
    for (int axis = 0; axis < 3; ++axis) {
      auto at = [&](int f) -> double& {
        return keypoints->xyz[(static_cast<size_t>(f) * keypoints->keypoints + k) * 3 + axis];
      };
      for (int f = 0; f < keypoints->frames;) {
        if (!keypoints->present(f, k)) {
          ++f;
          continue;
        }
        int end = f;
        run.clear();
        while (end < keypoints->frames && keypoints->present(end, k)) run.push_back(at(end++));
        lowpassZeroPhase(&run, cutoff_hz, keypoints->fps);
        for (int g = f; g < end; ++g) at(g) = run[static_cast<size_t>(g - f)];
        f = end;
      }
    }
  }
}

}  // namespace kinefit::internal
