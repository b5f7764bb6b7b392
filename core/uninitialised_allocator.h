// An allocator whose resize() leaves new trivial elements uninitialised (default-initialised),
// for buffers that are written right after they grow: a frame's pixels, the pair records of a
// neighbour pass. Zero-filling them first was measurable (2 % of a run, in the pair records).
#pragma once

#include <memory>
#include <new>
#include <utility>
#include <vector>

namespace sphdrop {

template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* p) noexcept {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }
};

/// A vector that grows without zero-filling.
template <class T>
using UninitialisedVector = std::vector<T, UninitialisedAllocator<T>>;

}  // namespace sphdrop
