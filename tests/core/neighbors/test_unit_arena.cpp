// The blocks that hold coded neighbour lists: lists stay whole and where they were written,
// blocks are reused by the next build, and what holds no list is freed.
#include "core/neighbors/unit_arena.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

using sphdrop::UnitArena;

namespace {
/// Writes `count` lists of `length` units (list i's units all equal i) and returns where each starts.
std::vector<const std::uint16_t*> write_lists(UnitArena& arena, std::size_t count, std::size_t length) {
  std::vector<const std::uint16_t*> starts;
  for (std::size_t i = 0; i < count; ++i) {
    std::uint16_t* room = arena.room(3 * length);  // as the build asks: room for the worst case
    for (std::size_t k = 0; k < length; ++k) room[k] = static_cast<std::uint16_t>(i);
    arena.commit(length);
    starts.push_back(room);
  }
  return starts;
}

bool intact(const std::vector<const std::uint16_t*>& starts, std::size_t length) {
  for (std::size_t i = 0; i < starts.size(); ++i)
    for (std::size_t k = 0; k < length; ++k)
      if (starts[i][k] != static_cast<std::uint16_t>(i)) return false;
  return true;
}
}  // namespace

TEST_CASE("a unit arena keeps every list whole in blocks it reuses", "[neighbors][arena]") {
  UnitArena arena;
  CHECK(arena.bytes() == 0);
  // 1000 lists of 100 units: 100,000 units; each block takes 32,768 / 300 rooms' worth, so
  // lists of 100 fill it to within 300 units of its end
  auto starts = write_lists(arena, 1000, 100);
  CHECK(intact(starts, 100));
  const std::size_t blocks = arena.bytes() / (2 * UnitArena::kBlockUnits);
  CHECK(blocks >= 4);
  CHECK(blocks <= 4);  // 100,000 units in blocks of 32,768 less at most 300 each: 4
  // the next build overwrites the same blocks, and frees those it does not reach
  arena.restart();
  starts = write_lists(arena, 200, 100);
  arena.release_unused();
  CHECK(intact(starts, 100));
  CHECK(arena.bytes() == 2 * UnitArena::kBlockUnits);
  // a list longer than a block gets a block of its own, and the others stay intact
  arena.restart();
  auto before = write_lists(arena, 10, 50);
  std::uint16_t* long_list = arena.room(3 * 20'000);
  for (std::size_t k = 0; k < 60'000; ++k) long_list[k] = 7;
  arena.commit(60'000);
  CHECK(intact(before, 50));
  CHECK(arena.bytes() >= 2 * (UnitArena::kBlockUnits + 60'000));
  arena.clear();
  CHECK(arena.bytes() == 0);
}
