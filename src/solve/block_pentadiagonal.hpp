// The linear system of a window whose temporal terms reach two frames: first differences couple
// neighbours, second differences (acceleration) also frames two apart. Every coupling is
// diagonal (one variable with itself in another frame), the blocks on the diagonal are dense.
//
// Solved by conjugate gradients preconditioned with a block-tridiagonal majorant: each
// coupling c between frames f and f+2 comes from a term c (x_f - 2 x_{f+1} + x_{f+2})^2, whose
// cross product 2 x_f x_{f+2} is at most x_f^2 + x_{f+2}^2. Dropping the coupling and adding
// c to both diagonals leaves a matrix M >= A (M - A is a sum of c (x_f - x_{f+2})^2) that is
// block tridiagonal and factorised exactly in O(frames n^3) (block_tridiagonal.hpp). The
// eigenvalues of M^-1 A lie in (0, 1], near 1 wherever the data terms or first differences
// outweigh the second differences; there a few iterations, each one substitution with M's
// factor (O(frames n^2)), reach the tolerance. Along a variable no data term sees they fall to
// lambda / (lambda + 4 mu) for slow modes, and convergence is slow: callers cap the iterations
// (FastFitOptions::linear_iterations). Eliminating the pentadiagonal system directly (frames
// paired into blocks of 2n) would cost several times the factorisation.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "solve/block_tridiagonal.hpp"

namespace kinefit::internal {

struct BlockPentadiagonal {
  BlockPentadiagonal(int max_frames, int n);
  // System: diagonal[f] x_f + near[f-1] .* x_{f-1} + near[f] .* x_{f+1} + far[f-2] .* x_{f-2}
  // + far[f] .* x_{f+2} = rhs[f]; diagonal blocks symmetric (both triangles filled), far >= 0.
  std::vector<Eigen::MatrixXd> diagonal;
  std::vector<Eigen::VectorXd> near, far;
  std::vector<Eigen::VectorXd> rhs;
  std::vector<Eigen::VectorXd> solution;
  // Solves for the first frames blocks until the preconditioned residual falls below
  // tolerance times its start; returns the iterations (0 when far is zero: one exact solve),
  // or -1 when the preconditioner is not positive definite.
  int solve(int frames, int max_iterations, double tolerance);
  // The same system solved exactly, by block Cholesky elimination with the factor's two blocks
  // below each pivot (dense: elimination fills them): about three times the majorant's
  // factorisation, worth it where conjugate gradients converge slowly (second differences that
  // outweigh the first differences and the data). Returns 0, or -1 when A is not positive
  // definite.
  int solveExactly(int frames);

 private:
  void multiply(int frames, const std::vector<Eigen::VectorXd>& x, std::vector<Eigen::VectorXd>* y) const;
  BlockTridiagonal majorant_;
  // solveExactly's factor: the pivots' Cholesky factors and the blocks one and two frames below
  // each (allocated on first use).
  std::vector<Eigen::MatrixXd> pivot_, below1_, below2_;
  std::vector<Eigen::VectorXd> residual_, preconditioned_, direction_, product_;
};

}  // namespace kinefit::internal
