// A growable array of trivially copyable records, for the pairs the neighbour passes record for
// the passes after them. resize() leaves new elements uninitialised and, while the capacity
// suffices, only moves the end, inline: std::vector's resize (even with UninitialisedAllocator)
// is an out-of-line call, and a pass makes two for each first particle (0.5 % of the paper's
// run on one thread, 1 % with grad_h: docs/performance.md).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

namespace sphdrop {

template <class T>
class RecordVector {
  static_assert(std::is_trivially_copyable_v<T> && alignof(T) <= alignof(std::max_align_t),
                "records are plain data that malloc aligns");

 public:
  RecordVector() = default;
  RecordVector(const RecordVector& other) {
    reserve(other.size_);
    if (other.size_) std::memcpy(data_, other.data_, other.size_ * sizeof(T));
    size_ = other.size_;
  }
  RecordVector(RecordVector&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)),
        size_(std::exchange(other.size_, 0)),
        capacity_(std::exchange(other.capacity_, 0)) {}
  RecordVector& operator=(RecordVector other) noexcept {
    swap(other);
    return *this;
  }
  ~RecordVector() { std::free(data_); }

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  bool empty() const { return size_ == 0; }
  T* data() { return data_; }
  const T* data() const { return data_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }
  T* begin() { return data_; }
  T* end() { return data_ + size_; }
  const T* begin() const { return data_; }
  const T* end() const { return data_ + size_; }

  /// n elements, the new ones uninitialised; the capacity grows by at least half when it must.
  void resize(std::size_t n) {
    if (n > capacity_) grow(n);
    size_ = n;
  }
  void reserve(std::size_t n) {
    if (n > capacity_) reallocate(n);
  }
  void clear() { size_ = 0; }
  void swap(RecordVector& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(size_, other.size_);
    std::swap(capacity_, other.capacity_);
  }
  /// Gives back the capacity beyond size + size/2 + 1024 (after a pass that recorded fewer
  /// pairs than the one before), keeping an eighth more.
  void trim() {
    if (capacity_ <= size_ + size_ / 2 + 1024) return;
    reallocate(size_ + size_ / 8 + 64);
  }

 private:
  [[gnu::noinline]] void grow(std::size_t n) { reallocate(std::max(n, capacity_ + capacity_ / 2)); }
  void reallocate(std::size_t n) {  // n >= size_
    T* fresh = static_cast<T*>(std::malloc(n * sizeof(T)));
    if (!fresh) throw std::bad_alloc();
    if (size_) std::memcpy(fresh, data_, size_ * sizeof(T));
    std::free(data_);
    data_ = fresh;
    capacity_ = n;
  }

  T* data_ = nullptr;
  std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace sphdrop
