// Savitzky-Golay smoothing of fitted trajectories: local least-squares polynomial fits over a
// sliding window of frames.
//
// kinefit does not smooth unless asked: a long window blurs the flexion jumps at phase changes,
// as the reference tool's window-20 smoothing does (SPEC.md;
// docs/decisions/2026-12-14-no-smoothing-by-default.md). Use short windows (5-11 frames) and an
// order of 2-3 when smoothing at all.
#pragma once

#include <Eigen/Core>

#include "model/model.hpp"
#include "solve/sequence_fit.hpp"

namespace kinefit::internal {

// The window x window "hat" matrix of a least-squares polynomial of degree order fitted to window
// equally spaced samples: row i gives the fitted value at sample i as weights of the samples.
// Row (window - 1) / 2 is the classic Savitzky-Golay convolution kernel; the other rows evaluate
// the same fit off centre and handle the ends. Throws kinefit::Error unless window is odd,
// order >= 0 and window > order.
Eigen::MatrixXd savitzkyGolayWeights(int window, int order);

// Smooths one series (frames) with window and order: interior samples by the centred fit, the
// first and last (window - 1) / 2 samples by the polynomial fitted to the first / last window,
// evaluated there (no padding). Polynomials of degree <= order pass unchanged. window 1 (order 0)
// returns the series unchanged; a window longer than the series is a kinefit::Error.
Eigen::VectorXd savitzkyGolaySeries(const Eigen::VectorXd& series, int window, int order);

// Smooths a qpos trajectory (frames x nq): the root translation and every hinge and slide column
// with savitzkyGolaySeries, clamped to the joint's range afterwards (the fit never leaves it, a
// polynomial near a limit may overshoot); the root orientation in the tangent space of each
// frame (the rotation vectors Log(R_f^T R_j) of the window's frames j around frame f are smoothed
// and mapped back with R_f Exp(.)), so quaternions stay unit and a constant-rate rotation passes
// unchanged for order >= 1. Output quaternion signs are continuous over frames, the first one
// with the input's sign; window 1 returns qpos unchanged. Assumes the root turns less than pi within a window. Throws
// kinefit::Error for a bad window/order or a trajectory whose width is not nq.
QposTrajectory savitzkyGolay(const Model& model, const QposTrajectory& qpos, int window, int order);

}  // namespace kinefit::internal
