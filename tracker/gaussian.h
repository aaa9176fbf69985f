#pragma once
// Small Gaussian helpers shared by the EKF comparators: factor an innovation covariance (repairing
// it when it is not positive definite), Mahalanobis distance, log-density, chi-square gates.
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "tracker/comparator.h"

namespace skytrack::tracker {

// Chi-square quantiles for the Mahalanobis gate: P(chi2_k <= q) = p.
// Values from the standard tables (e.g. Abramowitz and Stegun, Table 26.8).
inline constexpr double kChi2Dof2P99 = 9.2103;    // k = 2, p = 0.99
inline constexpr double kChi2Dof4P99 = 13.2767;   // k = 4, p = 0.99
inline constexpr double kChi2Dof4P999 = 18.4668;  // k = 4, p = 0.999

// A factored innovation covariance S = L L^T of dimension N, with log det S.
template <int N>
struct FactoredCovariance {
  Eigen::Matrix<double, N, N> L = Eigen::Matrix<double, N, N>::Identity();
  double log_det = 0;

  // Squared Mahalanobis distance nu^T S^-1 nu.
  double Mahalanobis2(const Eigen::Matrix<double, N, 1>& nu) const {
    return L.template triangularView<Eigen::Lower>().solve(nu).squaredNorm();
  }
  // log N(nu; 0, S) = -1/2 (N log 2pi + log det S + nu^T S^-1 nu)
  // (multivariate normal density; paper section 3.1).
  double LogDensity(const Eigen::Matrix<double, N, 1>& nu) const {
    constexpr double kLog2Pi = 1.8378770664093453;
    return -0.5 * (N * kLog2Pi + log_det + Mahalanobis2(nu));
  }
};

// Symmetrises `P` in place and makes it positive definite when it is not: eigenvalues below
// `min_eig` are raised to it. Non-finite entries make the function return false (the caller
// resets). Each repair is counted in `health`. `llt` (when not null) is left holding the Cholesky
// factorisation of the final P (the test's own when P needed no repair).
template <int N>
bool RepairCovariance(Eigen::Matrix<double, N, N>* P, double min_eig, NumericalHealth* health,
                      Eigen::LLT<Eigen::Matrix<double, N, N>>* llt = nullptr) {
  if (!P->allFinite()) {
    ++health->non_finite;
    return false;
  }
  *P = 0.5 * (*P + P->transpose());
  Eigen::LLT<Eigen::Matrix<double, N, N>> local;
  Eigen::LLT<Eigen::Matrix<double, N, N>>& test = llt ? *llt : local;
  test.compute(*P);
  if (test.info() == Eigen::Success && test.matrixL().toDenseMatrix().diagonal().minCoeff() > 0) {
    return true;
  }
  ++health->non_positive_definite;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(*P);
  Eigen::Matrix<double, N, 1> d = eig.eigenvalues().cwiseMax(min_eig);
  *P = eig.eigenvectors() * d.asDiagonal() * eig.eigenvectors().transpose();
  *P = 0.5 * (*P + P->transpose());
  if (llt) llt->compute(*P);
  return true;
}

// Factors S (repairing it first when needed). Returns false only for non-finite S.
template <int N>
bool Factor(Eigen::Matrix<double, N, N> S, double min_eig, NumericalHealth* health,
            FactoredCovariance<N>* out) {
  Eigen::LLT<Eigen::Matrix<double, N, N>> llt;
  if (!RepairCovariance<N>(&S, min_eig, health, &llt)) return false;
  if (llt.info() != Eigen::Success) {
    // Repair guarantees PD up to rounding; a last resort keeps the filter alive.
    ++health->non_positive_definite;
    S += Eigen::Matrix<double, N, N>::Identity() * (min_eig + 1e-9 * S.trace());
    llt.compute(S);
  }
  out->L = llt.matrixL();
  out->log_det = 2.0 * out->L.diagonal().array().log().sum();
  return std::isfinite(out->log_det);
}

}  // namespace skytrack::tracker
