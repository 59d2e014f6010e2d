// The cloth solver's failures, typed so that callers can tell them apart from bad
// input (std::invalid_argument, raised before anything is simulated) and from each
// other: a StepFailed step may succeed when retried smaller (dwnb.drape takes it as two
// half steps), other SolverErrors mean the state itself cannot be stepped from.
// The bindings register them as dwnb._core.cloth.SolverError (a RuntimeError) and
// StepFailed (a SolverError).
#pragma once
#include <stdexcept>

namespace dwnb::cloth {

// The solver cannot go on from its state (a step starts from an intersecting state or
// one within the thickness).
struct SolverError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A step that could not finish: Newton did not converge within max_newton_iterations,
// the kinematic vertices could not reach their targets within max_kinematic_stages,
// no CCD-safe or finite motion was left. The solver is left as it was before the step.
struct StepFailed : SolverError {
  using SolverError::SolverError;
};

}  // namespace dwnb::cloth
