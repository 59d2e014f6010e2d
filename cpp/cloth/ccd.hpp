// Narrow-phase continuous collision detection: additive CCD (ACCD, Li, Kaufman and
// Jiang 2021, Algorithm 1) for a point-triangle or edge-edge stencil moving
// linearly from x to x + dx over t in [0, 1].
//
// ACCD advances t by steps that provably cannot close the remaining gap
// d - dmin (each step is eta (d - dmin) / l_p, l_p an upper bound on the relative
// speed), so the trajectory up to the returned time never comes within dmin; it
// stops once the gap has shrunk to (1 - eta) of its starting value.
#pragma once
#include <array>
#include <limits>

#include "cloth/cloth_math.hpp"
#include "cloth/contact_potential.hpp"

namespace dwnb::cloth {

// A time t* <= tmax such that the stencil stays farther than dmin from itself on
// [0, t*], or +inf when it does so on all of [0, tmax]. 0 when it already starts
// within dmin. max_iterations bounds the work: hitting it returns the (safe) time reached.
// initial_squared_distance: the stencil's squared distance at x when the caller has it
// (< 0: computed here).
double additive_ccd(const std::array<Vec3, 4> &x, const std::array<Vec3, 4> &dx, ContactKind kind, double dmin,
                    double tmax = 1.0, double eta = 0.9, int max_iterations = 1000000,
                    double initial_squared_distance = -1);

}  // namespace dwnb::cloth
