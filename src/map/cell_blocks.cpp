#include "mmx/map/cell_blocks.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace mmx {

void CellBlock::fillPrior(float l0, float thermal_prior_variance) {
  for (int k = 0; k < kCells; ++k) {
    log_odds[k] = l0;
    thermal_mean[k] = std::numeric_limits<float>::quiet_NaN();
    thermal_var[k] = thermal_prior_variance;
    stamp[k].store(0, std::memory_order_relaxed);
    flags[k] = 0;
  }
}

std::int64_t CellBlocks::tableEntries(const Vec3i& dims) {
  std::int64_t n = 1;
  for (int a = 0; a < 3; ++a)
    n *= (static_cast<std::int64_t>(dims[a]) + CellBlock::kMask) >> CellBlock::kShift;
  return n;
}

CellBlocks::CellBlocks(const GridGeometry& g, float l0, float thermal_prior_variance)
    : geometry_(g), l0_(l0), prior_var_(thermal_prior_variance) {
  for (int a = 0; a < 3; ++a) block_dims_[a] = (g.dims[a] + CellBlock::kMask) >> CellBlock::kShift;
  num_blocks_ = tableEntries(g.dims);
  dx_ = g.dims.x();
  plane_ = static_cast<std::int64_t>(g.dims.x()) * g.dims.y();
  inv_dx_ = 1.0 / static_cast<double>(dx_);
  inv_plane_ = 1.0 / static_cast<double>(plane_);
  prior_.reset(new CellBlock);
  prior_->fillPrior(l0_, prior_var_);
  for (int& a : prior_->origin) a = -1;
  table_.reset(new std::atomic<CellBlock*>[static_cast<std::size_t>(num_blocks_)]);
  for (std::int64_t b = 0; b < num_blocks_; ++b)
    table_[b].store(prior_.get(), std::memory_order_relaxed);
}

CellBlocks::~CellBlocks() {
  if (!table_) return;
  forEachAllocatedMutable([](std::int64_t, CellBlock& blk) { delete &blk; });
}

CellBlocks::CellBlocks(CellBlocks&& o) noexcept { *this = std::move(o); }

CellBlocks& CellBlocks::operator=(CellBlocks&& o) noexcept {
  if (this == &o) return *this;
  if (table_) forEachAllocatedMutable([](std::int64_t, CellBlock& blk) { delete &blk; });
  geometry_ = o.geometry_;
  block_dims_ = o.block_dims_;
  num_blocks_ = o.num_blocks_;
  plane_ = o.plane_;
  dx_ = o.dx_;
  inv_plane_ = o.inv_plane_;
  inv_dx_ = o.inv_dx_;
  l0_ = o.l0_;
  prior_var_ = o.prior_var_;
  prior_ = std::move(o.prior_);
  table_ = std::move(o.table_);
  allocated_.store(o.allocated_.load(std::memory_order_relaxed), std::memory_order_relaxed);
  o.num_blocks_ = 0;
  o.allocated_.store(0, std::memory_order_relaxed);
  return *this;
}

CellBlock* CellBlocks::allocate(std::int64_t b) {
  // Every thread that finds the block missing fills one at the prior; one wins the
  // compare-and-swap, the others free theirs and take the winner's. Same content either way.
  CellBlock* expected = prior_.get();
  CellBlock* fresh = new CellBlock;
  fresh->fillPrior(l0_, prior_var_);
  const Vec3i o = blockOrigin(b);
  for (int a = 0; a < 3; ++a) fresh->origin[a] = o[a];
  if (table_[b].compare_exchange_strong(expected, fresh, std::memory_order_acq_rel,
                                        std::memory_order_acquire)) {
    allocated_.fetch_add(1, std::memory_order_relaxed);
    return fresh;
  }
  delete fresh;
  return expected;
}

}  // namespace mmx
