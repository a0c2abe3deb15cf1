#include "pidloc/factors/marginalization_prior.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <map>
#include <stdexcept>

#include "pidloc/factors/pose_manifold.h"

namespace pidloc {
namespace {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

int tangentSizeOf(const MarginalizationBlock& block) {
  return block.manifold ? block.manifold->TangentSize() : block.ambient_size;
}

// Ceres' robust-loss correction (internal/corrector.cc): after it, plain Gauss-Newton on the
// corrected residual and Jacobian has the robustified cost's gradient and approximate Hessian.
void applyLoss(const ceres::LossFunction& loss, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
  const double s = r->squaredNorm();
  double rho[3];
  loss.Evaluate(s, rho);
  const double sqrt_rho1 = std::sqrt(std::max(rho[1], 0.0));
  double alpha = 0.0;
  if (s > 0.0 && rho[2] > 0.0) {
    const double d = 1.0 + 2.0 * s * rho[2] / rho[1];
    alpha = 1.0 - std::sqrt(d);
  }
  if (s > 0.0 && alpha != 0.0) {
    *j = sqrt_rho1 * (*j - (alpha / s) * (*r) * (r->transpose() * (*j)));
  } else {
    *j *= sqrt_rho1;
  }
  *r *= sqrt_rho1 / (1.0 - alpha);
}

// Pseudo-inverse of a symmetric positive semi-definite matrix, dropping tiny eigenvalues.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& h, double relative_threshold) {
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (h + h.transpose()));
  const double floor = relative_threshold * std::max(eigen.eigenvalues().maxCoeff(), 0.0);
  Eigen::VectorXd inverse = eigen.eigenvalues();
  for (int i = 0; i < inverse.size(); ++i) inverse(i) = inverse(i) > floor ? 1.0 / inverse(i) : 0.0;
  return eigen.eigenvectors() * inverse.asDiagonal() * eigen.eigenvectors().transpose();
}

}  // namespace

std::unique_ptr<MarginalizationPrior> MarginalizationPrior::create(
    const std::vector<MarginalizationBlock>& blocks,
    const std::vector<MarginalizationResidual>& residuals, const std::vector<double*>& marginalized,
    double relative_eigen_threshold) {
  // Tangent layout: marginalized blocks first, then kept blocks in the given order.
  std::vector<const MarginalizationBlock*> order;
  std::vector<MarginalizationBlock> kept;
  for (double* values : marginalized) {
    const auto it = std::find_if(blocks.begin(), blocks.end(),
                                 [&](const MarginalizationBlock& b) { return b.values == values; });
    if (it == blocks.end()) {
      throw std::invalid_argument(
          "MarginalizationPrior: a marginalized block is not among the given blocks");
    }
    order.push_back(&*it);
  }
  for (const MarginalizationBlock& block : blocks) {
    if (std::find(marginalized.begin(), marginalized.end(), block.values) == marginalized.end()) {
      order.push_back(&block);
      kept.push_back(block);
    }
  }
  std::map<const double*, int> offset;
  int size = 0, marginal_size = 0;
  for (size_t i = 0; i < order.size(); ++i) {
    offset[order[i]->values] = size;
    size += tangentSizeOf(*order[i]);
    if (i + 1 == marginalized.size()) marginal_size = size;
  }
  const int kept_size = size - marginal_size;

  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(size, size);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(size);
  for (const MarginalizationResidual& residual : residuals) {
    const int rows = residual.cost->num_residuals();
    const std::vector<int32_t>& sizes = residual.cost->parameter_block_sizes();
    if (sizes.size() != residual.blocks.size()) {
      throw std::invalid_argument(
          "MarginalizationPrior: residual block with " + std::to_string(residual.blocks.size()) +
          " parameter blocks, its cost function expects " + std::to_string(sizes.size()));
    }
    std::vector<RowMajorMatrix> ambient(sizes.size());
    std::vector<double*> jacobian_pointers(sizes.size());
    for (size_t i = 0; i < sizes.size(); ++i) {
      ambient[i].resize(rows, sizes[i]);
      jacobian_pointers[i] = ambient[i].data();
    }
    Eigen::VectorXd r(rows);
    if (!residual.cost->Evaluate(residual.blocks.data(), r.data(), jacobian_pointers.data())) {
      throw std::invalid_argument("MarginalizationPrior: a residual block failed to evaluate");
    }
    // Tangent Jacobian, one block column per parameter block, then the loss correction.
    Eigen::MatrixXd j = Eigen::MatrixXd::Zero(rows, size);
    for (size_t i = 0; i < sizes.size(); ++i) {
      const auto it = offset.find(residual.blocks[i]);
      if (it == offset.end()) {
        throw std::invalid_argument(
            "MarginalizationPrior: a residual block uses a parameter block not given");
      }
      const MarginalizationBlock& block =
          **std::find_if(order.begin(), order.end(),
                         [&](const MarginalizationBlock* o) { return o->values == it->first; });
      const int tangent = tangentSizeOf(block);
      if (block.manifold) {
        RowMajorMatrix plus(block.ambient_size, tangent);
        block.manifold->PlusJacobian(block.values, plus.data());
        j.middleCols(it->second, tangent) += ambient[i] * plus;
      } else {
        j.middleCols(it->second, tangent) += ambient[i];
      }
    }
    if (residual.loss) applyLoss(*residual.loss, &r, &j);
    h.noalias() += j.transpose() * j;
    b.noalias() += j.transpose() * r;
  }

  if (kept.empty() || kept_size == 0) return nullptr;

  const Eigen::MatrixXd h_mm_inverse =
      pseudoInverse(h.topLeftCorner(marginal_size, marginal_size), relative_eigen_threshold);
  const Eigen::MatrixXd h_km = h.bottomLeftCorner(kept_size, marginal_size);
  Eigen::MatrixXd h_schur =
      h.bottomRightCorner(kept_size, kept_size) - h_km * h_mm_inverse * h_km.transpose();
  const Eigen::VectorXd b_schur = b.tail(kept_size) - h_km * h_mm_inverse * b.head(marginal_size);
  h_schur = 0.5 * (h_schur + h_schur.transpose());

  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(h_schur);
  const double floor = relative_eigen_threshold * std::max(eigen.eigenvalues().maxCoeff(), 0.0);
  std::vector<int> keep;
  for (int i = 0; i < kept_size; ++i) {
    if (eigen.eigenvalues()(i) > floor && eigen.eigenvalues()(i) > 0.0) keep.push_back(i);
  }
  if (keep.empty()) return nullptr;
  const int rank = static_cast<int>(keep.size());
  Eigen::MatrixXd jacobian(rank, kept_size);
  Eigen::VectorXd r0(rank);
  for (int row = 0; row < rank; ++row) {
    const double lambda = eigen.eigenvalues()(keep[row]);
    const Eigen::VectorXd v = eigen.eigenvectors().col(keep[row]);
    jacobian.row(row) = std::sqrt(lambda) * v.transpose();
    r0(row) = v.dot(b_schur) / std::sqrt(lambda);
  }

  int ambient_total = 0;
  for (const MarginalizationBlock& block : kept) ambient_total += block.ambient_size;
  Eigen::VectorXd x0(ambient_total);
  int at = 0;
  for (const MarginalizationBlock& block : kept) {
    x0.segment(at, block.ambient_size) =
        Eigen::Map<const Eigen::VectorXd>(block.values, block.ambient_size);
    at += block.ambient_size;
  }
  return std::unique_ptr<MarginalizationPrior>(
      new MarginalizationPrior(std::move(kept), std::move(x0), std::move(jacobian), std::move(r0)));
}

MarginalizationPrior::MarginalizationPrior(std::vector<MarginalizationBlock> kept,
                                           Eigen::VectorXd x0, Eigen::MatrixXd jacobian,
                                           Eigen::VectorXd r0)
    : kept_(std::move(kept)),
      x0_(std::move(x0)),
      jacobian_(std::move(jacobian)),
      r0_(std::move(r0)) {
  int ambient = 0, tangent = 0;
  for (size_t i = 0; i < kept_.size(); ++i) {
    ambient_offsets_.push_back(ambient);
    tangent_offsets_.push_back(tangent);
    ambient += kept_[i].ambient_size;
    tangent += tangentSize(static_cast<int>(i));
    mutable_parameter_block_sizes()->push_back(kept_[i].ambient_size);
  }
  set_num_residuals(static_cast<int>(r0_.size()));
}

int MarginalizationPrior::tangentSize(int block) const {
  return tangentSizeOf(kept_[block]);
}

std::vector<double*> MarginalizationPrior::keptValues() const {
  std::vector<double*> values;
  for (const MarginalizationBlock& block : kept_) values.push_back(block.values);
  return values;
}

bool MarginalizationPrior::Evaluate(double const* const* parameters, double* residuals,
                                    double** jacobians) const {
  const int rank = static_cast<int>(r0_.size());
  Eigen::VectorXd delta(jacobian_.cols());
  std::vector<Eigen::MatrixXd> d_delta(kept_.size());  // d (x [-] x0) / d tangent of x
  for (size_t i = 0; i < kept_.size(); ++i) {
    const MarginalizationBlock& block = kept_[i];
    const int tangent = tangentSize(static_cast<int>(i));
    const double* x0 = x0_.data() + ambient_offsets_[i];
    if (block.manifold) {
      block.manifold->Minus(parameters[i], x0, delta.data() + tangent_offsets_[i]);
    } else {
      delta.segment(tangent_offsets_[i], tangent) =
          Eigen::Map<const Eigen::VectorXd>(parameters[i], tangent) -
          Eigen::Map<const Eigen::VectorXd>(x0, tangent);
    }
    d_delta[i] = Eigen::MatrixXd::Identity(tangent, tangent);
    if (dynamic_cast<const PoseManifold*>(block.manifold) != nullptr) {
      // Log(R0^T R Exp(w)) ~= theta + Jr^-1(theta) w.
      d_delta[i].bottomRightCorner<3, 3>() =
          rightJacobianInverseSO3(delta.segment<3>(tangent_offsets_[i] + 3));
    }
  }
  Eigen::Map<Eigen::VectorXd>{residuals, rank} = r0_ + jacobian_ * delta;
  if (jacobians == nullptr) return true;
  for (size_t i = 0; i < kept_.size(); ++i) {
    if (jacobians[i] == nullptr) continue;
    const MarginalizationBlock& block = kept_[i];
    const int tangent = tangentSize(static_cast<int>(i));
    const Eigen::MatrixXd tangent_jacobian =
        jacobian_.middleCols(tangent_offsets_[i], tangent) * d_delta[i];
    Eigen::Map<RowMajorMatrix> out(jacobians[i], rank, block.ambient_size);
    if (block.manifold) {
      // Ambient Jacobian whose product with PlusJacobian is the tangent one (MinusJacobian is
      // PlusJacobian's left inverse).
      RowMajorMatrix minus(tangent, block.ambient_size);
      block.manifold->MinusJacobian(parameters[i], minus.data());
      out = tangent_jacobian * minus;
    } else {
      out = tangent_jacobian;
    }
  }
  return true;
}

}  // namespace pidloc
