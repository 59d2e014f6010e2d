// Membrane elasticity of one triangle on its 2D rest shape: St. Venant-Kirchhoff
// with plane-stress Lame constants (or its tension-field relaxation, below), plus a
// strain-limiting barrier on the largest principal stretch (Codim-IPC's strain limit).
//
//   F = [x1 - x0, x2 - x0] Dm^-1 (3 by 2),  E = (F^T F - I) / 2,
//   psi = mu |E|^2 + lambda / 2 tr(E)^2,    energy = A h psi,
//   strain limit: A h Y b(s^2 - l1, s^2 - s_a^2), l1 the (smoothed) largest eigenvalue
//   of F^T F, s the strain limit, s_a = (1 + s) / 2 where the barrier starts.
#pragma once
#include "cloth/cloth_math.hpp"
#include "cloth/element_value.hpp"

namespace dwnb::cloth {

// StVK: the full energy above. TensionField: its relaxation over compressions (tension-field
// theory): with e1 >= e2 the principal Green strains and nu* = lambda / (2 mu + lambda),
//   e2 >= -nu* e1 (both principal stresses >= 0, taut):  StVK
//   e1 > 0, e2 < -nu* e1 (wrinkled, uniaxial tension):   Y* e1^2 / 2, Y* = 2 mu (1 + nu*^2) + lambda (1 - nu*)^2
//   e1 <= 0 (slack):                                      0
// = min over compressions d >= 0 of StVK(e - d): convex in F (a convex, increasing,
// symmetric function of the squared singular values), C^1, equal to StVK under tension.
// Compressed cloth costs no membrane energy; bending alone resists buckling.
enum class MembraneModel { StVK = 0, TensionField = 1 };

struct MembraneMaterial {
  double young_modulus = 0.821e6;  // Pa
  double poisson_ratio = 0.243;
  double thickness = 0.318e-3;     // m
  double strain_limit = 1.0608;    // largest allowed principal stretch; <= 1 turns it off
  MembraneModel model = MembraneModel::StVK;
  double lame_mu() const { return young_modulus / (2 * (1 + poisson_ratio)); }
  double lame_lambda() const { return young_modulus * poisson_ratio / (1 - poisson_ratio * poisson_ratio); }
};

struct MembraneRest {
  Mat2 dm_inverse;  // inverse of [X1 - X0, X2 - X0]
  double area = 0;  // m^2
};

// Throws std::invalid_argument naming `what` for a degenerate (near zero-area) rest triangle.
MembraneRest membrane_rest(const Vec2 &X0, const Vec2 &X1, const Vec2 &X2, const char *what);

// The element energy over (x0, x1, x2) and its derivatives; `project` makes the
// Hessian positive semi-definite (projected in deformation-gradient space). +inf
// when the strain limit is exceeded.
ElementValue<9> membrane_energy(const Vec3 &x0, const Vec3 &x1, const Vec3 &x2, const MembraneRest &rest,
                                const MembraneMaterial &material, Order order, bool project);

// The exact largest principal stretch sigma_1 of the triangle's deformation.
double max_stretch(const Vec3 &x0, const Vec3 &x1, const Vec3 &x2, const MembraneRest &rest);

}  // namespace dwnb::cloth
