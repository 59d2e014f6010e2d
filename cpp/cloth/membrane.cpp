#include "cloth/membrane.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "cloth/barrier.hpp"

namespace dwnb::cloth {

namespace {
using Mat32 = Eigen::Matrix<double, 3, 2>;
// Keeps the largest eigenvalue of F^T F smooth where both are equal; adds at most
// sqrt(kSmoothing) to it, so the limit stays conservative.
constexpr double kSmoothing = 1e-6;

Mat32 deformation(const Vec3 &x0, const Vec3 &x1, const Vec3 &x2, const Mat2 &dm_inv) {
  Mat32 ds;
  ds.col(0) = x1 - x0;
  ds.col(1) = x2 - x0;
  return ds * dm_inv;
}

// d vec(F) / d(x0, x1, x2), vec column-major.
Eigen::Matrix<double, 6, 9> deformation_jacobian(const Mat2 &dm_inv) {
  Eigen::Matrix<double, 3, 2> S;
  S << -1, -1, 1, 0, 0, 1;
  const Eigen::Matrix<double, 3, 2> D = S * dm_inv;
  Eigen::Matrix<double, 6, 9> B = Eigen::Matrix<double, 6, 9>::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int a = 0; a < 3; ++a) B(3 * j + a, 3 * i + a) = D(i, j);
  return B;
}

Vec<6> flat(const Mat32 &M) { return Eigen::Map<const Vec<6>>(M.data()); }

// StVK: psi, dpsi/dF and d2psi/dF2 (vec column-major).
double stvk(const Mat32 &F, double mu, double lambda, Vec<6> *grad, Mat<6> *hess) {
  const Mat2 E = 0.5 * (F.transpose() * F - Mat2::Identity());
  const double trE = E.trace();
  const Mat2 S = 2 * mu * E + lambda * trE * Mat2::Identity();
  if (grad) *grad = flat(F * S);
  if (hess) {
    for (int k = 0; k < 6; ++k) {
      Mat32 dF = Mat32::Zero();
      dF.data()[k] = 1;
      const Mat2 dE = 0.5 * (dF.transpose() * F + F.transpose() * dF);
      const Mat2 dS = 2 * mu * dE + lambda * dE.trace() * Mat2::Identity();
      hess->col(k) = flat(dF * S + F * dS);
    }
  }
  return mu * E.squaredNorm() + 0.5 * lambda * trE * trE;
}

// Smoothed largest eigenvalue of C = F^T F = [[a, b], [b, c]] and its derivatives w.r.t. vec(F).
double largest_eigenvalue(const Mat32 &F, Vec<6> *grad, Mat<6> *hess, double smoothing = kSmoothing) {
  const Vec3 f1 = F.col(0), f2 = F.col(1);
  const double a = f1.dot(f1), b = f1.dot(f2), c = f2.dot(f2);
  const double delta = 0.5 * (a - c);
  const double z = delta * delta + b * b + smoothing, q = std::sqrt(z);
  const double l = 0.5 * (a + c) + q;
  if (!grad) return l;
  // derivatives w.r.t. y = (a, b, c)
  const Vec3 dz(delta, 2 * b, -delta);
  Mat3 d2z;
  d2z << 0.5, 0, -0.5, 0, 2, 0, -0.5, 0, 0.5;
  const Vec3 gy = Vec3(0.5, 0, 0.5) + dz / (2 * q);
  // dy/dF
  Eigen::Matrix<double, 6, 3> Jy = Eigen::Matrix<double, 6, 3>::Zero();
  Jy.block<3, 1>(0, 0) = 2 * f1;
  Jy.block<3, 1>(0, 1) = f2;
  Jy.block<3, 1>(3, 1) = f1;
  Jy.block<3, 1>(3, 2) = 2 * f2;
  *grad = Jy * gy;
  if (hess) {
    const Mat3 Hy = d2z / (2 * q) - dz * dz.transpose() / (4 * q * z);
    *hess = Jy * Hy * Jy.transpose();
    const Mat3 I = Mat3::Identity();
    hess->block<3, 3>(0, 0) += 2 * gy[0] * I;
    hess->block<3, 3>(0, 3) += gy[1] * I;
    hess->block<3, 3>(3, 0) += gy[1] * I;
    hess->block<3, 3>(3, 3) += 2 * gy[2] * I;
  }
  return l;
}

// The tension-field relaxation of StVK (membrane.hpp): psi, dpsi/dF and d2psi/dF2.
double tension_field(const Mat32 &F, double mu, double lambda, Vec<6> *grad, Mat<6> *hess) {
  const double a = F.col(0).squaredNorm(), b = F.col(0).dot(F.col(1)), c = F.col(1).squaredNorm();
  const double delta = 0.5 * (a - c), q = std::sqrt(delta * delta + b * b);
  const double e1 = 0.5 * (0.5 * (a + c) + q - 1), e2 = 0.5 * (0.5 * (a + c) - q - 1);
  const double nu = lambda / (2 * mu + lambda);
  if (e2 >= -nu * e1) return stvk(F, mu, lambda, grad, hess);  // taut (e1 >= 0 follows)
  if (grad) grad->setZero();
  if (hess) hess->setZero();
  if (e1 <= 0) return 0;  // slack
  // wrinkled: uniaxial tension along the first principal direction; e1 - e2 > 0, so
  // q > 0 and the unsmoothed eigenvalue is smooth here
  const double k = 2 * mu * (1 + nu * nu) + lambda * (1 - nu) * (1 - nu);
  Vec<6> gl;
  Mat<6> Hl;
  largest_eigenvalue(F, grad ? &gl : nullptr, hess ? &Hl : nullptr, 0.0);
  if (grad) *grad = 0.5 * k * e1 * gl;  // de1/dF = dl1/dF / 2
  if (hess) *hess = 0.25 * k * gl * gl.transpose() + 0.5 * k * e1 * Hl;
  return 0.5 * k * e1 * e1;
}
}  // namespace

MembraneRest membrane_rest(const Vec2 &X0, const Vec2 &X1, const Vec2 &X2, const char *what) {
  Mat2 dm;
  dm.col(0) = X1 - X0;
  dm.col(1) = X2 - X0;
  const double det = dm.determinant();
  const double scale = std::max({dm.col(0).squaredNorm(), dm.col(1).squaredNorm(), (X2 - X1).squaredNorm()});
  if (!std::isfinite(det) || !(std::abs(det) > 1e-12 * scale) || !(scale > 0)) {
    throw std::invalid_argument(std::string(what) + ": degenerate rest triangle (area " +
                                std::to_string(0.5 * std::abs(det)) + " m^2)");
  }
  return {dm.inverse(), 0.5 * std::abs(det)};
}

ElementValue<9> membrane_energy(const Vec3 &x0, const Vec3 &x1, const Vec3 &x2, const MembraneRest &rest,
                                const MembraneMaterial &m, Order order, bool project) {
  const Mat32 F = deformation(x0, x1, x2, rest.dm_inverse);
  const double scale = rest.area * m.thickness;
  Vec<6> gF, gl;
  Mat<6> HF, Hl;
  const bool g = wants_gradient(order), h = wants_hessian(order);
  ElementValue<9> out;
  double psi = m.model == MembraneModel::TensionField
                   ? tension_field(F, m.lame_mu(), m.lame_lambda(), g ? &gF : nullptr, h ? &HF : nullptr)
                   : stvk(F, m.lame_mu(), m.lame_lambda(), g ? &gF : nullptr, h ? &HF : nullptr);
  if (m.strain_limit > 1) {
    const double s2 = m.strain_limit * m.strain_limit, sa = 0.5 * (1 + m.strain_limit);
    const double ghat = s2 - sa * sa;
    const double l = largest_eigenvalue(F, g ? &gl : nullptr, h ? &Hl : nullptr);
    const double gap = s2 - l;
    if (gap <= 0) {
      out.value = std::numeric_limits<double>::infinity();
      return out;
    }
    if (gap < ghat) {
      const double k = m.young_modulus;
      psi += k * barrier(gap, ghat);
      if (g) gF -= k * barrier_first_derivative(gap, ghat) * gl;
      if (h) HF += k * (barrier_second_derivative(gap, ghat) * gl * gl.transpose() - barrier_first_derivative(gap, ghat) * Hl);
    }
  }
  out.value = scale * psi;
  if (!g) return out;
  const Eigen::Matrix<double, 6, 9> B = deformation_jacobian(rest.dm_inverse);
  out.gradient = scale * B.transpose() * gF;
  if (!h) return out;
  if (project) HF = project_psd<6>(HF);
  out.hessian = scale * B.transpose() * HF * B;
  return out;
}

double max_stretch(const Vec3 &x0, const Vec3 &x1, const Vec3 &x2, const MembraneRest &rest) {
  const Mat32 F = deformation(x0, x1, x2, rest.dm_inverse);
  const double a = F.col(0).squaredNorm(), b = F.col(0).dot(F.col(1)), c = F.col(1).squaredNorm();
  const double delta = 0.5 * (a - c);
  return std::sqrt(0.5 * (a + c) + std::sqrt(delta * delta + b * b));
}

}  // namespace dwnb::cloth
