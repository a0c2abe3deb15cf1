#pragma once
// MarginalizationPrior: what a set of residual blocks says about the states that are kept once
// some states are eliminated, as one linear cost function (VINS' MarginalizationFactor, GTSAM's
// LinearContainerFactor).
//
// At the current values (the linearization point x0, fixed from then on) each residual block i
// gives r_i and tangent Jacobians J_i (robust losses applied the way Ceres applies them). With
// the tangent of the marginalized states m first and the kept states k after:
//
//   H = sum J_i^T J_i,  b = sum J_i^T r_i,
//   H* = H_kk - H_km H_mm^+ H_mk,   b* = b_k - H_km H_mm^+ b_m     (Schur complement)
//
// H* = V diag(l) V^T; eigenvalues below `relative_eigen_threshold * max(l)` are dropped, so a
// direction the residuals did not observe (a gauge, or z of a planar fix) gets no information
// instead of a huge spurious one. With J* = diag(sqrt(l)) V^T and r0 = diag(1/sqrt(l)) V^T b*,
//
//   residual(x) = r0 + J* (x [-] x0)   (rank rows)
//
// has gradient b* and Hessian H* at x0: the quadratic the eliminated states left behind.
// x [-] x0 uses each kept block's manifold (Euclidean where none). Its Jacobian is exact for
// PoseManifold blocks (Jr^-1 on the rotation part) and the first-order identity elsewhere.

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace pidloc {

// One parameter block taking part: its values, ambient size, and manifold (nullptr: Euclidean).
struct MarginalizationBlock {
  double* values = nullptr;
  int ambient_size = 0;
  const ceres::Manifold* manifold = nullptr;
};

// One residual block to linearize; `blocks` in the order the cost function expects them. Every
// pointer must be one of the MarginalizationBlock values.
struct MarginalizationResidual {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;
  std::vector<double*> blocks;
};

class MarginalizationPrior final : public ceres::CostFunction {
 public:
  // Eliminates the blocks in `marginalized` (values pointers). Returns nullptr when nothing is
  // kept or the kept states received no information. Throws std::invalid_argument for an
  // unknown block pointer or a residual block that fails to evaluate.
  static std::unique_ptr<MarginalizationPrior> create(
      const std::vector<MarginalizationBlock>& blocks,
      const std::vector<MarginalizationResidual>& residuals,
      const std::vector<double*>& marginalized, double relative_eigen_threshold = 1e-10);

  // Kept blocks, in the order of this cost function's parameter blocks.
  const std::vector<MarginalizationBlock>& keptBlocks() const { return kept_; }
  std::vector<double*> keptValues() const;
  // Linearization point (ambient values of the kept blocks, concatenated).
  const Eigen::VectorXd& linearizationPoint() const { return x0_; }
  // H* and b* in the kept tangent, and the number of directions kept.
  Eigen::MatrixXd hessian() const { return jacobian_.transpose() * jacobian_; }
  Eigen::VectorXd gradient() const { return jacobian_.transpose() * r0_; }
  int rank() const { return static_cast<int>(r0_.size()); }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  MarginalizationPrior(std::vector<MarginalizationBlock> kept, Eigen::VectorXd x0,
                       Eigen::MatrixXd jacobian, Eigen::VectorXd r0);
  int tangentSize(int block) const;

  std::vector<MarginalizationBlock> kept_;
  std::vector<int> ambient_offsets_, tangent_offsets_;
  Eigen::VectorXd x0_;
  Eigen::MatrixXd jacobian_;  // rank x kept tangent
  Eigen::VectorXd r0_;
};

}  // namespace pidloc
