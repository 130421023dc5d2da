// Solving the normal equations of a sequence fit, whose temporal terms couple only neighbouring
// frames: a symmetric block-tridiagonal system with diagonal off-diagonal blocks, solved by
// block Cholesky elimination in O(frames * n^3), so cost grows linearly with sequence length.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace kinefit {

// Preallocated for up to max_frames blocks of size n.
struct BlockTridiagonal {
  BlockTridiagonal(int max_frames, int n);
  // System: diagonal[f] x_f + coupling[f-1] .* x_{f-1} + coupling[f] .* x_{f+1} = rhs[f], where
  // coupling[f] (n) is the diagonal of the symmetric block between frames f and f+1.
  std::vector<Eigen::MatrixXd> diagonal;
  std::vector<Eigen::VectorXd> coupling;
  std::vector<Eigen::VectorXd> rhs;
  std::vector<Eigen::VectorXd> solution;
  // Solves for the first frames blocks; returns false when a pivot block is not positive
  // definite. Overwrites diagonal and rhs.
  bool solve(int frames);

 private:
  std::vector<Eigen::LLT<Eigen::MatrixXd>> factor_;
  Eigen::MatrixXd inverse_;
  Eigen::MatrixXd identity_;
};

}  // namespace kinefit
