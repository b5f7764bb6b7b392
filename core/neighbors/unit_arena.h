// Storage for coded neighbour lists whose sizes are known only once they are coded: lists
// are appended one after the other into fixed blocks (64 KiB), a list never straddling two, so
// the buffers hold what was coded plus at most one list's worth of room at each block's end. No
// sizing pass (it could only bound a list's runs: 1.8 times its coded size for a lattice), no
// growth by doubling, no copy. The blocks are kept for the next build, which overwrites them.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace sphdrop {

class UnitArena {
 public:
  static constexpr std::size_t kBlockUnits = 32 * 1024;

  /// Starts over: the next lists overwrite the first blocks.
  void restart() {
    current_ = 0;
    used_ = 0;
  }
  /// Room for up to `wanted` units in one piece; commit() what was written.
  std::uint16_t* room(std::size_t wanted) {
    if (current_ < blocks_.size() && used_ + wanted <= blocks_[current_].size) return here();
    if (current_ < blocks_.size() && used_ > 0) ++current_;  // the rest of this block stays empty
    used_ = 0;
    if (current_ == blocks_.size()) blocks_.emplace_back();
    Block& block = blocks_[current_];
    if (block.size < wanted) {  // new, or too small for an unusually long list
      block.size = std::max(kBlockUnits, wanted);
      block.units = std::make_unique<std::uint16_t[]>(block.size);
    }
    return here();
  }
  void commit(std::size_t units) { used_ += units; }
  /// Frees the blocks the lists since restart() did not reach.
  void release_unused() {
    const std::size_t keep = current_ + (used_ > 0 ? 1 : 0);
    if (keep < blocks_.size()) blocks_.resize(keep);
  }
  void clear() {
    blocks_.clear();
    restart();
  }
  std::size_t bytes() const {
    std::size_t total = 0;
    for (const Block& block : blocks_) total += block.size * sizeof(std::uint16_t);
    return total;
  }

 private:
  struct Block {
    std::size_t size = 0;
    std::unique_ptr<std::uint16_t[]> units;
  };
  std::uint16_t* here() { return blocks_[current_].units.get() + used_; }
  std::vector<Block> blocks_;
  std::size_t current_ = 0, used_ = 0;
};

}  // namespace sphdrop
