// The temporal term of KinePose (SPEC.md, "Losses"): the summed absolute change of every fit
// parameter between frames, averaged over a patch of M frames, with forward differences on the
// first frame, central ones inside and backward ones on the last. The absolute value is
// smoothed, sqrt(d^2 + e^2) - e, so that SLSQP sees a differentiable objective.
#pragma once

namespace kinefit::internal {

// T = (1/M) sum_f sum_p sabs(D_fp) [rad], params row-major M x P. With previous non-null (P
// values of the frame before the patch, held fixed) adds the stitch (1/M) sum_p sabs(x_0p -
// previous_p). With grad non-null (M x P), adds weight * dT/dparams into it. M = 1 has no
// differences, only the stitch.
double temporalTerm(const double* params, int frames, int count, const double* previous, double smoothing,
                    double weight, double* grad);

// sqrt(x^2 + e^2) - e and its derivative; the plain |x| (subgradient 0 at 0) when e = 0.
double smoothAbs(double x, double smoothing);
double smoothAbsDerivative(double x, double smoothing);

}  // namespace kinefit::internal
