// RecordVector (core/record_vector.h): the records' contents survive growth, copies and moves;
// capacity grows by at least half and is given back by trim() after a shorter pass.
#include "core/record_vector.h"

#include <catch2/catch.hpp>

#include <cstdint>

using sphdrop::RecordVector;

namespace {
struct Pair {
  std::uint32_t a, b;
  double factor;
};
}  // namespace

TEST_CASE("RecordVector keeps its records through growth, copies and moves", "[record_vector]") {
  RecordVector<Pair> v;
  CHECK(v.empty());
  std::size_t grown = 0, capacity = 0;
  for (std::uint32_t i = 0; i < 5000; ++i) {
    const std::size_t at = v.size();
    v.resize(at + 4);  // as a pass extends by a particle's listed count, then gives back
    v[at] = {i, i + 1, 0.5 * i};
    v.resize(at + 1);
    if (v.capacity() != capacity) {
      if (capacity) CHECK(v.capacity() >= capacity + capacity / 2);
      capacity = v.capacity();
      ++grown;
    }
  }
  CHECK(v.size() == 5000);
  CHECK(grown < 30);  // geometric growth: a few dozen reallocations for 5000 records at most
  bool intact = true;
  for (std::uint32_t i = 0; i < 5000; ++i)
    intact = intact && v[i].a == i && v[i].b == i + 1 && v[i].factor == 0.5 * i;
  CHECK(intact);

  RecordVector<Pair> copy = v;
  REQUIRE(copy.size() == v.size());
  CHECK(copy.data() != v.data());
  CHECK(copy[4321].factor == v[4321].factor);
  RecordVector<Pair> moved = std::move(copy);
  CHECK(moved.size() == 5000);
  CHECK(moved[4999].b == 5000);
  CHECK(copy.empty());  // NOLINT: a moved-from RecordVector is empty

  v.clear();
  CHECK(v.empty());
  CHECK(v.capacity() >= 5000);  // clear keeps the memory for the next pass
  v.resize(100);
  v.trim();  // far more capacity than the pass used: given back
  CHECK(v.capacity() < 1200);
  CHECK(v.size() == 100);
  const std::size_t kept = v.capacity();
  v.trim();  // within the slack: kept
  CHECK(v.capacity() == kept);
}
