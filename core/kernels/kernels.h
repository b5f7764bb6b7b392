// Every smoothing kernel the engine can run with, chosen by name (`kernel.type`) once, where
// the dimension is chosen. A new kernel is one header with the interface of LucyKernel<D>
// (name, value, gradient factor, h derivative) and one entry in KernelList below; the schema's
// choices, the engine's dispatch and the kernel test suite follow from the list.
#pragma once

#include "core/kernels/lucy.h"
#include "core/kernels/wendland_c2.h"

#include <stdexcept>
#include <string>
#include <vector>

namespace sphdrop {

template <template <int> class... Kernels>
struct KernelTemplates {};

using KernelList = KernelTemplates<LucyKernel, WendlandC2Kernel>;

namespace detail {
template <int D, class F, template <int> class First, template <int> class... Rest>
decltype(auto) dispatch_kernel(const std::string& name, F&& f) {
  if (name == First<D>::name) return f(First<D>{});
  if constexpr (sizeof...(Rest) > 0)
    return dispatch_kernel<D, F, Rest...>(name, std::forward<F>(f));
  else
    throw std::invalid_argument("unknown kernel '" + name + "'");
}
template <int D, class F, template <int> class... Kernels>
decltype(auto) dispatch_kernel_list(const std::string& name, F&& f, KernelTemplates<Kernels...>) {
  return dispatch_kernel<D, F, Kernels...>(name, std::forward<F>(f));
}
template <template <int> class... Kernels>
std::vector<std::string> kernel_names_of(KernelTemplates<Kernels...>) {
  return {Kernels<2>::name...};
}
}  // namespace detail

/// Calls f(Kernel<D>{}) for the kernel named `name` (throws std::invalid_argument if unknown).
template <int D, class F>
decltype(auto) with_kernel(const std::string& name, F&& f) {
  return detail::dispatch_kernel_list<D>(name, std::forward<F>(f), KernelList{});
}

/// The names of every kernel, the first being the default.
inline std::vector<std::string> kernel_names() { return detail::kernel_names_of(KernelList{}); }

}  // namespace sphdrop
