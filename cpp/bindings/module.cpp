// dwnb._core: the compiled core. One define_<concept>() per folder of cpp/, called in order.
#include <nanobind/nanobind.h>
#include <tbb/global_control.h>

#include "bindings/bindings.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace {

// The process-wide cap on TBB's workers (the solver's assembly and CCD, the proximity
// queries, the renderer, Embree's BVH builds); null when there is none. Never destroyed
// at exit, where TBB's own teardown may already have run.
tbb::global_control *tbb_limit = nullptr;

size_t set_max_threads(int n) {
  delete tbb_limit;  // one control at a time: the newest decides
  tbb_limit = nullptr;
  if (n > 0)
    tbb_limit = new tbb::global_control(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(n));
  return tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
}

}  // namespace

NB_MODULE(_core, m) {
  m.doc() = "dwnb's C++ core: panel meshing (CGAL), proximity queries and rendering (Embree)";
  dwnb::bindings::define_mesh(m);
  dwnb::bindings::define_proximity(m);
  dwnb::bindings::define_render(m);
  dwnb::bindings::define_cloth(m);
  m.def("set_max_threads", &set_max_threads, "n"_a,
        "Cap the core's TBB workers in this process (the solver's assembly and CCD, the proximity queries, the "
        "renderer, Embree's BVH builds); n <= 0 lifts the cap. Returns the active limit. (The solver's BLAS "
        "threads are its own setting, SolverSettings.blas_threads.)");
  m.def("max_threads",
        [] { return tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism); },
        "The most TBB workers the core may use now.");
}
