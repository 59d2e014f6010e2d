#include "cloth/contact_potential.hpp"

#include <cmath>
#include <limits>

#include "cloth/mollifier.hpp"

namespace dwnb::cloth {

namespace {
Vec3 row(const double *X, std::int32_t i) { return Vec3(X[3 * i], X[3 * i + 1], X[3 * i + 2]); }
}  // namespace

StencilDistance stencil_distance(const ContactStencil &c, const double *X, Order order) {
  const Vec3 a = row(X, c.v[0]), b = row(X, c.v[1]), p = row(X, c.v[2]), q = row(X, c.v[3]);
  if (c.kind == ContactKind::FaceVertex) return point_triangle_distance(a, b, p, q, point_triangle_type(a, b, p, q), order);
  return edge_edge_distance(a, b, p, q, edge_edge_type(a, b, p, q), order);
}

namespace {
template <int K>
Mat<12> project_block(const Mat<12> &H, const std::array<int, 4> &idx) {
  Mat<3 * K> S;
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b) S.template block<3, 3>(3 * a, 3 * b) = H.block<3, 3>(3 * idx[a], 3 * idx[b]);
  S = project_psd<3 * K>(S);
  Mat<12> out = Mat<12>::Zero();
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b) out.block<3, 3>(3 * idx[a], 3 * idx[b]) = S.template block<3, 3>(3 * a, 3 * b);
  return out;
}
}  // namespace

Mat<12> project_psd_free(const Mat<12> &H, const std::array<bool, 4> &free) {
  std::array<int, 4> idx{};
  int k = 0;
  for (int a = 0; a < 4; ++a)
    if (free[a]) idx[k++] = a;
  switch (k) {
    case 0: return Mat<12>::Zero();
    case 1: return project_block<1>(H, idx);
    case 2: return project_block<2>(H, idx);
    case 3: return project_block<3>(H, idx);
    default: return project_psd<12>(H);
  }
}

double stencil_squared_distance(const ContactStencil &c, const double *X) {
  const Vec3 a = row(X, c.v[0]), b = row(X, c.v[1]), p = row(X, c.v[2]), q = row(X, c.v[3]);
  if (c.kind == ContactKind::FaceVertex) return point_triangle_squared_distance(a, b, p, q);
  return edge_edge_squared_distance(a, b, p, q);
}

ContactValue contact_potential(const ContactStencil &c, const double *X, const BarrierParams &params, Order order) {
  ContactValue out;
  const double d2 = stencil_squared_distance(c, X);
  if (params.offset(d2) >= params.activation()) {  // inactive: no derivatives to compute
    out.geometry.squared_distance = d2;
    out.distance = std::sqrt(d2);
    return out;
  }
  out.geometry = stencil_distance(c, X, order);
  const StencilDistance &sd = out.geometry;
  out.distance = std::sqrt(sd.squared_distance);
  const double s = params.offset(sd.squared_distance), shat = params.activation();
  if (s >= shat) return out;
  if (s <= 0) {
    out.value = std::numeric_limits<double>::infinity();
    return out;
  }
  const double b = barrier(s, shat);
  MollifierValue m;
  if (c.kind == ContactKind::EdgeEdge && c.eps_x > 0) {
    m = edge_edge_mollifier(row(X, c.v[0]), row(X, c.v[1]), row(X, c.v[2]), row(X, c.v[3]), c.eps_x, order);
  }
  out.mollifier = m.value;
  out.value = m.value * b;
  if (!wants_gradient(order)) return out;
  const double b1 = barrier_first_derivative(s, shat);
  out.gradient = m.value * b1 * sd.gradient + b * m.gradient;
  if (!wants_hessian(order)) return out;
  const double b2 = barrier_second_derivative(s, shat);
  out.hessian = m.value * (b2 * sd.gradient * sd.gradient.transpose() + b1 * sd.hessian);
  if (m.value != 1.0 || m.gradient.squaredNorm() > 0) {
    const Mat<12> cross = m.gradient * sd.gradient.transpose();
    out.hessian += b1 * (cross + cross.transpose()) + b * m.hessian;
  }
  return out;
}

}  // namespace dwnb::cloth
