// The array types and helpers every bind_<concept>.cpp shares. Inputs must be
// C-contiguous CPU arrays of the exact dtype (the Python wrappers convert first), so
// the C++ core reads them in place.
#pragma once
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <utility>
#include <vector>

namespace dwnb::bindings {

namespace nb = nanobind;

using Rows3 = nb::ndarray<const double, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;         // #n by 3 float64
using Rows2 = nb::ndarray<const double, nb::shape<-1, 2>, nb::c_contig, nb::device::cpu>;         // #n by 2 float64
using Faces = nb::ndarray<const std::int64_t, nb::shape<-1, 3>, nb::c_contig, nb::device::cpu>;   // #F by 3 int64

// Hands a vector to NumPy without copying: the array owns it through a capsule.
// Extra: ndarray annotations of the result (a fixed shape, say), which the stubs show.
template <class T, class... Extra>
nb::ndarray<nb::numpy, T, Extra...> to_numpy(std::vector<T> &&v, std::initializer_list<std::size_t> shape) {
  auto *data = new std::vector<T>(std::move(v));
  nb::capsule owner(data, [](void *p) noexcept { delete static_cast<std::vector<T> *>(p); });
  return nb::ndarray<nb::numpy, T, Extra...>(data->data(), shape, owner);
}

}  // namespace dwnb::bindings
