// The temporal term of KinePose (SPEC.md, "Losses"): the summed absolute change of every fit
// parameter between frames, averaged over a patch of M frames, with forward differences on the
// first frame of a sequence, central ones inside and backward ones on its last. The absolute value is
// smoothed, sqrt(d^2 + e^2) - e, so that SLSQP sees a differentiable objective.
#pragma once

namespace kinefit::internal {

// T = (1/M) sum_f sum_p sabs(D_fp) [rad], params row-major M x P, with D_fp the change of
// parameter p at frame f: central, (x_{f+1} - x_{f-1}) / 2, where the frame has both
// neighbours, forward or backward where it has one. previous and next (P values each, or null)
// are the frames just before and after the patch, held fixed: with them the patch's first and
// last frames get central differences too, so a patch is stitched to both sides and only the
// sequence's own first and last frames have one-sided differences. A frame without neighbours
// adds nothing. With grad non-null (M x P), adds weight * dT/dparams into it.
double temporalTerm(const double* params, int frames, int count, const double* previous, const double* next,
                    double smoothing, double weight, double* grad);

// sqrt(x^2 + e^2) - e and its derivative; the plain |x| (subgradient 0 at 0) when e = 0.
double smoothAbs(double x, double smoothing);
double smoothAbsDerivative(double x, double smoothing);

}  // namespace kinefit::internal
