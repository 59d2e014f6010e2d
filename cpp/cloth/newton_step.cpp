// One time step: the start-state checks, barrier stiffness, lagged friction, the
// kinematic stages and projected Newton with a CCD-bounded backtracking line search.

#include <cstdio>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "cloth/cloth_solver.hpp"

namespace dwnb::cloth {

namespace {
using Clock = std::chrono::steady_clock;
double now_s() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }
Vec3 row(const std::vector<double> &X, std::int32_t i) { return Vec3(X[3 * i], X[3 * i + 1], X[3 * i + 2]); }
}  // namespace

void ClothSolver::compute_kappa(StepStats *stats) {
  // Balance the barrier's gradient against the rest of the potential's at x_t
  // (IPC's initial stiffness), within [kappa_min, kappa_max].
  auto saved_friction = std::move(friction_);
  friction_.clear();
  kappa_ = 0;
  EvalRequest request;
  request.order = Order::Gradient;
  request.stats = stats;
  EvalResult at_xt;
  evaluate(X_, request, at_xt);
  const VecX &gE = at_xt.gradient;
  friction_ = std::move(saved_friction);
  // The barrier's own gradient, summed directly: as the difference of two parallel
  // evaluations (kappa 1 minus kappa 0) it was thread-order round-off when no contact
  // was active, and -gB.gE / |gB|^2 of that noise picked kappa_min or kappa_max at random.
  VecX gB = VecX::Zero(static_cast<Eigen::Index>(ndof_));
  std::vector<ContactStencil> contacts;
  collect_contacts(X_, contacts, stats);
  for (const ContactStencil &c : contacts) {
    const ContactValue cv = contact_potential(c, X_.data(), barrier_, Order::Gradient);
    if (cv.gradient.squaredNorm() == 0) continue;
    for (int a = 0; a < 4; ++a)
      if (dof_[c.v[a]] >= 0) gB.segment<3>(dof_[c.v[a]]) += cv.gradient.segment<3>(3 * a);
  }
  double k = kappa_min_;
  const double bb = gB.squaredNorm();
  if (bb > 0) k = -gB.dot(gE) / bb;
  kappa_ = std::clamp(k, kappa_min_, kappa_max_);
}

void ClothSolver::build_friction(StepStats *stats) {
  friction_.clear();
  if (material_.friction <= 0) return;
  std::vector<ContactStencil> contacts;
  collect_contacts(X_, contacts, stats);
  for (const ContactStencil &c : contacts) {
    const ContactValue cv = contact_potential(c, X_.data(), barrier_, Order::Value);
    if (!(cv.distance < barrier_.active_distance()) || !(cv.distance > 0)) continue;
    const double s = barrier_.offset(cv.geometry.squared_distance);
    const double force = -kappa_ * cv.mollifier * barrier_first_derivative(s, barrier_.activation()) * 2 * cv.distance;
    if (!(force > 0)) continue;
    Vec3 r = Vec3::Zero();
    for (int a = 0; a < 4; ++a) r += cv.geometry.weights[a] * row(X_, c.v[a]);
    FrictionStencil f;
    f.v = c.v;
    f.w = cv.geometry.weights;
    f.normal = r / r.norm();
    f.normal_force = force;
    friction_.push_back(f);
  }
}

void ClothSolver::newton(StepStats &st) {
  // The cloth's own system and the one with the kinematic motion's unknowns each keep
  // their symbolic analysis: a step alternating between them does not analyse anew.
  std::unique_ptr<NewtonLinearSolver> &solver = ndof_ == ndof_cloth_ ? linear_solver_ : kinematic_linear_solver_;
  if (!solver) {
    LinearSolveOptions options;
    options.reuse_symbolic = settings_.reuse_symbolic;
    options.reuse_factorization = settings_.reuse_factorization;
    options.pcg_max_iterations = settings_.pcg_max_iterations;
    options.pcg_tolerance = settings_.pcg_tolerance;
    options.blas_threads = settings_.blas_threads;
    options.ordering = settings_.cholesky_ordering;
    solver = std::make_unique<NewtonLinearSolver>(settings_.linear_solver, options);
  }
  NewtonLinearSolver &linear = *solver;
  const Eigen::SparseMatrix<double> &C = constant_hessian();
  const int analyses0 = linear.analyses(), factorizations0 = linear.factorizations(), pcg0 = linear.pcg_iterations();
  const double factor_time0 = linear.time_factorization(), analysis_time0 = linear.time_analysis();
  const auto n_dof = static_cast<Eigen::Index>(ndof_);
  // The Newton evaluations: gradient and Hessian (without the constant part, added
  // below) over the stencils of the current iterate; `ev` keeps its buffers across
  // iterations.
  EvalRequest newton_eval;
  newton_eval.order = Order::Hessian;
  newton_eval.skip_constant_hessian = true;
  newton_eval.stats = &st;
  EvalResult ev;
  const VecX &g = ev.gradient;
  std::vector<double> P(X_.size(), 0.0), trial(X_.size());
  const double dt = settings_.dt;
  double prev_gap = std::numeric_limits<double>::infinity();
  const double gap_eps = 1e-9 * (bbox_diagonal_ + barrier_.dmin);
  // The stencils at X_ (a static sweep), then after each iteration those of its
  // swept segment, which hold the accepted point.
  std::vector<ContactStencil> here, swept;
  collect_contacts(X_, here, &st);
  int stalled = 0, prev_contacts = -1, ccd_limited_here = 0;
  double last_alpha = 1, last_pinf_dt = 0;
  double prev_kappa = kappa_;
  for (int it = 0;; ++it) {
    if (it >= settings_.max_newton_iterations) {
      // At the cap within 10x the tolerance (the same slack the line search allows when
      // round-off hides the last decrease): a pair held at the thickness keeps cutting
      // the steps short; the iterate is CCD-safe, so end the solve there.
      if (!settings_.strict_convergence && it > 0 && last_pinf_dt <= 10 * settings_.newton_tolerance) {
        ++st.stall_stops;
        break;
      }
      char why[200];
      std::snprintf(why, sizeof why,
                    "; %d of them cut short by CCD, last step fraction %.3g, last |p|_inf / dt %.3g m/s, "
                    "smallest gap above the thickness %.3g m, kappa %.3g)",
                    ccd_limited_here, last_alpha, last_pinf_dt, prev_gap, kappa_);
      throw StepFailed("cloth step: Newton did not converge in " + std::to_string(it) +
                       " iterations (max_newton_iterations" + why);
    }
    newton_eval.candidates = &here;
    // Newton with the exact Hessian when it is positive definite (the mass term usually
    // makes it so), which converges much faster than per-element projection where the
    // membrane is compressed; projected Newton when the factorisation says it is not.
    const bool exact = settings_.exact_hessian_first;
    newton_eval.project = !exact;
    evaluate(X_, newton_eval, ev);
    double E = ev.energy;
    const double dmin_now = ev.min_distance;
    const int contacts_now = ev.num_contacts;
    if (!std::isfinite(E)) throw StepFailed("cloth step: the incremental potential is not finite at an iterate");
    double ts = now_s();
    linear.assemble(n_dof, ev.hessian, C);
    VecX p;
    bool ok = linear.solve(-g, p) && g.dot(p) < 0;
    if (!ok && exact) {
      ++st.projected_iterations;
      st.time_solve += now_s() - ts;
      newton_eval.project = true;
      evaluate(X_, newton_eval, ev);
      E = ev.energy;
      ts = now_s();
      linear.assemble(n_dof, ev.hessian, C);
      ok = linear.solve(-g, p);
    } else if (!exact) {
      ++st.projected_iterations;
    }
    if (!ok) {
      // The projected Hessian plus the mass matrix is positive definite in exact
      // arithmetic, but barrier terms at tiny distances can be 1e12 times the mass
      // terms and round-off then breaks the factorisation. Shift the diagonal
      // (always in the pattern), growing the shift relative to the largest diagonal
      // entry, Levenberg-Marquardt style; as a last resort take the diagonally scaled
      // gradient, a descent direction the CCD line search still keeps safe.
      if (!g.allFinite()) throw StepFailed("cloth step: the gradient is not finite");
      const double max_diag = linear.max_abs_diagonal();
      if (!std::isfinite(max_diag)) throw StepFailed("cloth step: the Hessian is not finite");
      double shift = std::max(1e-8 * average_mass_, 1e-14 * max_diag);
      for (int attempt = 0; attempt < 6 && !ok; ++attempt, shift *= 100.0) {
        linear.shift_diagonal(shift);
        ok = linear.solve(-g, p, false) && g.dot(p) < 0;
      }
      if (!ok) {
        p.resize(g.size());
        for (Eigen::Index k = 0; k < g.size(); ++k) p[k] = -g[k] / std::max(linear.diagonal(k), average_mass_);
      }
    }
    st.time_solve += now_s() - ts;
    ++st.newton_iterations;
    const double pinf = p.lpNorm<Eigen::Infinity>();
    // Converged: the step the factorisation gave is still taken (CCD-bounded, if it
    // lowers the energy) rather than thrown away, and Newton ends after it.
    bool converged = pinf / dt <= settings_.newton_tolerance;
    // Scene-scaled decrement test (docs/cloth.md, "Convergence"): the Newton decrement
    // -g.p = p^T H p (twice the decrease the quadratic model predicts; >= p^T M p) is
    // below the energy of moving all the free mass by newton_tolerance * dt, i.e. the
    // step's energy-norm RMS velocity is below newton_tolerance, and no vertex moves
    // faster than newton_relative_tolerance * the bounding-box diagonal (IPC's eps_d).
    const double decrement = -g.dot(p);
    const double v_tol_dt = settings_.newton_tolerance * dt;
    const double v_rel_dt = settings_.newton_relative_tolerance * bbox_diagonal_ * dt;
    if (!converged && !settings_.strict_convergence && pinf <= v_rel_dt &&
        decrement <= free_mass_ * v_tol_dt * v_tol_dt) {
      ++st.decrement_stops;
      converged = true;
    }
    std::fill(P.begin(), P.end(), 0.0);
    for (std::size_t i = 0; i < n_ + m_; ++i)  // cloth, and the kinematic unknowns of kinematic_newton()
      if (dof_[i] >= 0)
        for (int k = 0; k < 3; ++k) P[3 * i + k] = p[dof_[i] + k];
    // One sweep: the CCD bound and every stencil the line search can meet.
    double alpha = sweep(X_, &P, &swept, &st);
    if (alpha < 1) {
      ++st.ccd_limited_steps;
      ++ccd_limited_here;
    }
    last_pinf_dt = pinf / dt;
    if (converged && !(alpha > 0)) break;
    if (!(alpha > 0)) throw StepFailed("cloth step: CCD allows no motion (a pair is at the thickness)");
    const double slope = g.dot(p);
    bool accepted = false;
    double E_accepted = E;
    const double alpha_full = alpha;
    for (int ls = 0; ls < (converged ? 3 : 60); ++ls) {  // a converged step: a few tries, it is tiny
      for (std::size_t i = 0; i < X_.size(); ++i) trial[i] = X_[i] + alpha * P[i];
      const double Et = energy(trial, &swept, &st);
      if (Et <= E + 1e-4 * alpha * std::min(slope, 0.0)) {
        accepted = true;
        E_accepted = Et;
        break;
      }
      alpha *= 0.5;
      ++st.line_search_halvings;
    }
    if (!accepted) {
      // Round-off can hide the last decrease near the optimum.
      if (converged || pinf / dt <= 10 * settings_.newton_tolerance) break;
      if (!settings_.strict_convergence && pinf <= v_rel_dt && decrement <= 100 * free_mass_ * v_tol_dt * v_tol_dt) break;
      throw StepFailed("cloth step: line search found no decrease (|p|_inf / dt = " + std::to_string(pinf / dt) + " m/s)");
    }
    last_alpha = alpha;
    X_.swap(trial);
    here.swap(swept);
    if (converged) break;
    // Adaptive stiffness (IPC): a gap that keeps shrinking below eps doubles kappa.
    const double gap = dmin_now - barrier_.dmin;
    if (prev_gap < gap_eps && gap < gap_eps && gap < prev_gap) kappa_ = std::min(2 * kappa_, kappa_max_);
    prev_gap = gap;
    // Stall (docs/cloth.md, "Convergence"): full, uncut Newton steps that lower the
    // energy by a negligible fraction with the same active contacts and kappa (the
    // linear tail of projected Newton on compressed cloth) end Newton after
    // stall_iterations in a row. The accepted iterate is CCD-safe like any other.
    const bool full_step = alpha_full >= 1 && alpha == alpha_full;
    const bool tiny = E - E_accepted <= settings_.stall_relative_decrease * std::abs(E);
    if (full_step && tiny && contacts_now == prev_contacts && kappa_ == prev_kappa) {
      ++stalled;
    } else {
      stalled = 0;
    }
    prev_contacts = contacts_now;
    prev_kappa = kappa_;
    if (!settings_.strict_convergence && settings_.stall_iterations > 0 && stalled >= settings_.stall_iterations) {
      ++st.stall_stops;
      break;
    }
  }
  st.symbolic_analyses += linear.analyses() - analyses0;
  st.factorizations += linear.factorizations() - factorizations0;
  st.pcg_iterations += linear.pcg_iterations() - pcg0;
  st.time_factorization += linear.time_factorization() - factor_time0;
  st.time_analysis += linear.time_analysis() - analysis_time0;
}

StepStats ClothSolver::step(const double *obstacle_t1, const double *fixed_t1, const double *carry) {
  // A step that fails leaves the solver as it was before it (positions of cloth and
  // obstacles, velocities, barrier stiffness), so that the caller can retry it.
  const std::vector<double> X0 = X_, V0 = V_;
  const double kappa0 = kappa_;
  try {
    return step_once(obstacle_t1, fixed_t1, carry);
  } catch (...) {
    X_ = X0;
    V_ = V0;
    kappa_ = kappa0;
    throw;
  }
}

StepStats ClothSolver::step_once(const double *obstacle_t1, const double *fixed_t1, const double *carry) {
  StepStats st;
  const double t_begin = now_s();
  // Kinematic targets.
  std::vector<double> target = X_;
  if (obstacle_t1) {
    for (std::size_t i = 0; i < 3 * m_; ++i) {
      if (!std::isfinite(obstacle_t1[i])) throw std::invalid_argument("obstacle_vertices: row " + std::to_string(i / 3) + " is not finite");
      target[3 * n_ + i] = obstacle_t1[i];
    }
  }
  if (fixed_t1) {
    for (std::size_t k = 0; k < fixed_.size(); ++k)
      for (int j = 0; j < 3; ++j) {
        if (!std::isfinite(fixed_t1[3 * k + j])) throw std::invalid_argument("fixed_positions: row " + std::to_string(k) + " is not finite");
        target[3 * fixed_[k] + j] = fixed_t1[3 * k + j];
      }
  }
  if (carry) {
    for (std::size_t i = 0; i < 3 * n_; ++i)
      if (!std::isfinite(carry[i])) throw std::invalid_argument("carry: row " + std::to_string(i / 3) + " is not finite");
  }
  if (settings_.check_intersections) check_start_state(false, &st);
  Xt_ = X_;
  xhat_.resize(3 * n_);
  for (std::size_t i = 0; i < 3 * n_; ++i) xhat_[i] = X_[i] + settings_.dt * V_[i];
  compute_kappa(&st);
  build_friction(&st);
  // The kinematic vertices' motion: inside Newton (kinematic_motion.cpp), or in
  // CCD-limited stages where that is off or could not finish (from where it got).
  bool moves = false;
  for (std::size_t i = 0; i < X_.size() && !moves; ++i) moves = dof_[i / 3] < 0 && target[i] != X_[i];
  if (!moves) {
    ++st.kinematic_stages;
    newton(st);
  } else if (!settings_.kinematic_in_newton || !kinematic_newton(st, target)) {
    if (settings_.kinematic_in_newton) ++st.staged_fallbacks;
    staged_motion(st, target, carry);
  }
  for (std::size_t i = 0; i < 3 * n_; ++i) V_[i] = (X_[i] - Xt_[i]) / settings_.dt;
  {
    EvalRequest request;
    request.stats = &st;
    EvalResult end;
    evaluate(X_, request, end);
    st.energy = end.energy;
    st.min_distance = end.min_distance;
    st.num_contacts = end.num_contacts;
  }
  st.max_strain = max_strain();
  for (std::size_t i = 0; i < n_; ++i) st.max_speed = std::max(st.max_speed, row(V_, static_cast<std::int32_t>(i)).norm());
  st.kappa = kappa_;
  st.time_total = now_s() - t_begin;
  return st;
}

void ClothSolver::staged_motion(StepStats &st, const std::vector<double> &target, const double *carry) {
  // Kinematic stages: move the scripted vertices as far as CCD allows, let Newton
  // push the cloth out of the way, and repeat until they reach their targets.
  std::vector<double> D(X_.size(), 0.0);
  std::string fractions;  // of the remaining motion each stage made, for the error below
  double remaining = 1;    // fraction of the step's kinematic motion still to do
  int blocked_stages = 0;  // stages in a row that could not move the kinematic vertices at all
  for (int stage = 0;; ++stage) {
    if (stage >= settings_.max_kinematic_stages) {
      throw StepFailed("cloth step: obstacles or fixed vertices could not reach their targets in " +
                       std::to_string(stage) + " CCD-safe stages (max_kinematic_stages; fraction of the "
                       "remaining motion made by each stage:" + fractions + ")");
    }
    bool any = false;
    for (std::size_t i = 0; i < X_.size(); ++i) {
      D[i] = dof_[i / 3] < 0 ? target[i] - X_[i] : 0.0;  // only the kinematic vertices move here
      any = any || D[i] != 0;
    }
    double alpha = 1;
    if (any) {
      // Scripted vertices may also over-stretch the cloth past the strain limit: a
      // candidate motion's stage is shortened until the potential is finite again.
      std::vector<double> trial(X_.size());
      bool over_stretched = false;
      auto feasible = [&](const std::vector<double> &M, double a) {
        for (int k = 0; k <= 40; ++k, a *= 0.5) {
          for (std::size_t i = 0; i < X_.size(); ++i) trial[i] = X_[i] + a * M[i];
          if (std::isfinite(energy(trial, nullptr, &st))) return a;
        }
        over_stretched = true;
        return 0.0;
      };
      const double ccd_alpha = std::min(1.0, ccd_step_bound(X_, D, &st));
      alpha = ccd_alpha > 0 ? feasible(D, ccd_alpha) : 0.0;
      auto consider = [&](std::vector<double> &M) {
        double a = std::min(1.0, ccd_step_bound(X_, M, &st));
        if (!(a > alpha)) return;
        a = feasible(M, a);
        if (a > alpha) {
          D.swap(M);
          alpha = a;
          ++st.carried_stages;
        }
      };
      if (alpha < 1) {
        // Cloth resting on a moving obstacle (pressed to the thickness by gravity or
        // seams) blocks it: try carrying the cloth in contact along with the obstacle
        // part it touches, which the CCD bound of the combined motion then checks.
        const std::vector<double> plain = D;
        std::vector<double> C = carried_motion(plain, &st);
        consider(C);
        if (carry && alpha < 1) {
          // the caller's carry, for the part of the motion still to do
          std::vector<double> H = plain;
          for (std::size_t v = 0; v < n_; ++v) {
            if (dof_[v] < 0) continue;
            for (int j = 0; j < 3; ++j) H[3 * v + j] = remaining * carry[3 * v + j];
          }
          consider(H);
        }
      }
      if (!(alpha > 0)) {
        // No motion at all this stage: let Newton push the cloth off the obstacle (the
        // barrier's gradient is steep at the thickness) and try again, a few times.
        if (++blocked_stages >= 3) {
          if (ccd_alpha > 0 && over_stretched)
            throw StepFailed("cloth step: kinematic vertices exceed the strain limit however little they move");
          throw StepFailed("cloth step: a kinematic vertex is at the thickness and cannot move");
        }
        alpha = 0;
      } else {
        blocked_stages = 0;
      }
      {
        char buf[32];
        std::snprintf(buf, sizeof buf, " %.3g", alpha);
        fractions += buf;
      }
      for (std::size_t i = 0; i < X_.size(); ++i) {
        const bool kinematic = dof_[i / 3] < 0;
        X_[i] = alpha >= 1 && kinematic && D[i] != 0 ? target[i] : X_[i] + alpha * D[i];
      }
    }
    remaining *= 1 - alpha;
    ++st.kinematic_stages;
    newton(st);
    if (alpha >= 1) break;
  }
}

std::vector<double> ClothSolver::carried_motion(const std::vector<double> &D, StepStats *stats) {
  // D moves the kinematic vertices only. Each free cloth vertex of a contact stencil
  // (within dmin + dhat) whose other side is kinematic gets that side's mean motion;
  // a vertex in several stencils takes the largest.
  std::vector<ContactStencil> contacts;
  collect_contacts(X_, contacts, stats);
  std::vector<double> C = D, best(n_, 0.0);
  auto kinematic = [&](std::int32_t v) { return dof_[v] < 0; };
  for (const ContactStencil &c : contacts) {
    const int split = c.kind == ContactKind::FaceVertex ? 1 : 2;  // first side: [0, split), second: [split, 4)
    for (int side = 0; side < 2; ++side) {
      const int a0 = side == 0 ? 0 : split, a1 = side == 0 ? split : 4;  // the cloth side
      const int b0 = side == 0 ? split : 0, b1 = side == 0 ? 4 : split;  // the kinematic side
      bool other_kinematic = true, mine_free = false;
      for (int k = b0; k < b1; ++k) other_kinematic = other_kinematic && kinematic(c.v[k]);
      for (int k = a0; k < a1; ++k) mine_free = mine_free || !kinematic(c.v[k]);
      if (!other_kinematic || !mine_free) continue;
      Vec3 m = Vec3::Zero();
      for (int k = b0; k < b1; ++k) m += row(D, c.v[k]);
      m /= static_cast<double>(b1 - b0);
      const double size = m.norm();
      for (int k = a0; k < a1; ++k) {
        const std::int32_t v = c.v[k];
        if (kinematic(v) || static_cast<std::size_t>(v) >= n_ || size <= best[v]) continue;
        best[v] = size;
        for (int j = 0; j < 3; ++j) C[3 * v + j] = m[j];
      }
    }
  }
  return C;
}

std::vector<StepStats> ClothSolver::simulate(int num_steps, const double *obstacle_frames, const double *fixed_frames,
                                             std::vector<double> *frames_out, const StepCallback &callback,
                                             bool *cancelled) {
  std::vector<StepStats> out;
  if (cancelled) *cancelled = false;
  for (int s = 0; s < num_steps; ++s) {
    out.push_back(step(obstacle_frames ? obstacle_frames + 3 * m_ * s : nullptr,
                       fixed_frames ? fixed_frames + 3 * fixed_.size() * s : nullptr));
    if (frames_out) frames_out->insert(frames_out->end(), X_.begin(), X_.begin() + 3 * n_);
    if (callback && !callback(s, out.back())) {
      if (cancelled) *cancelled = true;
      break;
    }
  }
  return out;
}

}  // namespace dwnb::cloth
