// The linear solvers of the fast fit. One frame's Gauss-Newton system: a small dense Cholesky,
// or a no-fill-in factorisation when the system has the sparsity of the kinematic tree. A
// sequence's, whose temporal terms couple only neighbouring frames: a symmetric
// block-tridiagonal system with diagonal off-diagonal blocks, solved by block Cholesky
// elimination in O(frames * n^3), so cost grows linearly with sequence length.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace kinefit::internal {

// Cholesky factorisation A = L L^T in place for the small dense systems of one frame (tens of
// variables): reads the lower triangle of *a and overwrites it with L (the upper one is left
// alone); false when A is not positive definite. Unblocked: at these sizes Eigen's blocked LLT
// (used from 32 rows on) spends more on packing than on arithmetic.
bool choleskyInPlace(Eigen::MatrixXd* a);

// Solves L L^T x = b in place, with L from choleskyInPlace.
void choleskySolveInPlace(const Eigen::MatrixXd& l, Eigen::VectorXd* x);

// A = L^T D L in place for a matrix with the sparsity of a kinematic tree: entry (k, i), i < k,
// may be nonzero only when i is an ancestor of k (parent[k] < k, -1 at a root), as in the
// Gauss-Newton matrix of a frame whose every link lies along one chain. Eliminating from the
// leaves up then creates no fill-in (Featherstone's LTDL, MuJoCo's mj_factorM), so the cost is
// the sum of squared depths, not n^3 / 3. Reads and overwrites only those entries of the lower
// triangle (L's below the diagonal, D on it); false when a pivot is not positive.
bool treeFactorInPlace(const std::vector<int>& parent, Eigen::MatrixXd* a);

// Solves L^T D L x = b in place, with the factor from treeFactorInPlace.
void treeSolveInPlace(const std::vector<int>& parent, const Eigen::MatrixXd& factor, Eigen::VectorXd* x);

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
  // definite. Overwrites the lower triangle of each diagonal block with the Cholesky factor of
  // its pivot (the upper triangles are left alone).
  bool solve(int frames);
  // The two halves of solve: factor once, then substitute for as many right-hand sides as
  // needed (x may alias b).
  bool factor(int frames);
  void substitute(int frames, const std::vector<Eigen::VectorXd>& b, std::vector<Eigen::VectorXd>* x);

 private:
  Eigen::MatrixXd scaled_;  // L^-1 C of the previous pivot
  Eigen::VectorXd temp_;
};

}  // namespace kinefit::internal
