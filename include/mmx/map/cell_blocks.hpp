#pragma once
// Sparse cell storage of the voxel map: the grid's cells in blocks of 8 x 8 x 8, a block
// allocated when a cell of it is first written, so that memory follows the observed volume
// instead of the grid's (the scene's) volume.
//
// The grid keeps its flat index space (GridGeometry::index, x fastest); a cell (x, y, z) lives
// in block (x >> 3, y >> 3, z >> 3) at offset ((z & 7) * 8 + (y & 7)) * 8 + (x & 7). The block
// table is a flat array of block pointers over the grid at block granularity (8 bytes per 512
// cells: 0.1 % of the 17 bytes per cell the channels take), so a lookup is one load and a
// multiply-add, no hashing. An unallocated entry points at one shared, read-only block holding the
// prior (unknown, l0, prior thermal variance, no temperature), so readers never branch on
// allocation; writers call touch() first. Inside a block the channels are parallel arrays,
// as they were over the dense grid, so that loops reading one channel stay on few lines.
#include <atomic>
#include <cassert>
#include <cstdint>
#include <memory>
#include <vector>

#include "mmx/common/types.hpp"
#include "mmx/map/grid.hpp"

namespace mmx {

/// One block of cells, channels as parallel arrays indexed by CellBlock::offset.
struct CellBlock {
  // 8^3: on the office (bench_map) 2.35 MiB against the dense grid's 2.74, integration at
  // 0.99-1.17x the speed of the same update over dense arrays (BM_DenseReference) once the
  // traversal steps through the blocks; 16^3 held 4.05 MiB, 4^3 1.66 MiB but was slower.
  static constexpr int kShift = 3;
  static constexpr int kEdge = 1 << kShift;
  static constexpr int kMask = kEdge - 1;
  static constexpr int kCells = kEdge * kEdge * kEdge;

  float log_odds[kCells];      // natural-log odds, eq. (1)
  float thermal_mean[kCells];  // s_hat (degC), NaN without an estimate
  float thermal_var[kCells];   // sigma_m^2 (degC^2), the prior without an estimate
  // Frame stamps of the map update; atomic so that parallel beams claim a cell exactly once.
  // 16 bits: two tags a frame, folded every 32760 frames (VoxelMap::nextStamp).
  using Stamp = std::uint16_t;
  std::atomic<Stamp> stamp[kCells];
  std::uint8_t flags[kCells];  // VoxelMap::kKnown | VoxelMap::kTemperature
  int origin[3];               // coordinates of cell offset 0 (set at allocation)

  static int offset(int x, int y, int z) {
    return (((z & kMask) << kShift | (y & kMask)) << kShift) | (x & kMask);
  }
  /// Coordinates of the cell at offset o.
  Vec3i cellAt(int o) const {
    return Vec3i(origin[0] + (o & kMask), origin[1] + ((o >> kShift) & kMask),
                 origin[2] + (o >> (2 * kShift)));
  }
  /// Every cell at the prior.
  void fillPrior(float l0, float thermal_prior_variance);
};

/// A cell as a traversal over the blocks sees it (BlockStepper): its block id and its
/// coordinates inside the block.
struct BlockCell {
  std::int64_t block;
  int local[3];  // 0 .. CellBlock::kMask
  int offset() const {
    return ((local[2] << CellBlock::kShift | local[1]) << CellBlock::kShift) | local[0];
  }
};

/// The stepping of traverseCursor (grid.hpp) over BlockCells, fixed for one segment. A step
/// along an axis moves the coordinate and, when it leaves the block, the block id, without a
/// branch (which would mispredict about every eighth step) and without the shifts and
/// multiplies of looking the block up from the cell's coordinates.
struct BlockStepper {
  BlockCell start;
  int unit[3];                 // -1, 0 or 1 per axis
  std::int64_t block_axis[3];  // block-id stride of each axis

  BlockCell first() const { return start; }
  template <int A>
  void step(BlockCell& c) const {
    const int l = c.local[A] + unit[A];  // -1 .. kEdge
    c.local[A] = l & CellBlock::kMask;
    // l >> kShift: -1 or 1 when the step left the block, else 0.
    c.block += (l >> CellBlock::kShift) * block_axis[A];
  }
};

/// The block table of one grid. Thread-safety: touch() may be called concurrently from any
/// number of threads (a block is installed by compare-and-swap; its content, the prior, does
/// not depend on which thread installs it); the const members may run concurrently with each
/// other and with touch() of other blocks. Not copyable.
class CellBlocks {
 public:
  CellBlocks() = default;
  CellBlocks(const GridGeometry& g, float l0, float thermal_prior_variance);
  ~CellBlocks();
  CellBlocks(CellBlocks&&) noexcept;
  CellBlocks& operator=(CellBlocks&&) noexcept;
  CellBlocks(const CellBlocks&) = delete;
  CellBlocks& operator=(const CellBlocks&) = delete;

  /// Bytes of one entry of the table and of one allocated block.
  static constexpr std::int64_t kTableEntryBytes = sizeof(void*);
  static constexpr std::int64_t kBlockBytes = sizeof(CellBlock);  // 17 bytes a cell + 12
  /// Entries of the table for a grid of these dimensions.
  static std::int64_t tableEntries(const Vec3i& dims);

  const GridGeometry& geometry() const { return geometry_; }
  const Vec3i& blockDims() const { return block_dims_; }
  std::int64_t numBlocks() const { return num_blocks_; }

  /// Block id of cell (x, y, z) (inside the grid).
  std::int64_t blockOf(int x, int y, int z) const {
    assert(geometry_.inside(Vec3i(x, y, z)));
    return (static_cast<std::int64_t>(z >> CellBlock::kShift) * block_dims_.y() +
            (y >> CellBlock::kShift)) *
               block_dims_.x() +
           (x >> CellBlock::kShift);
  }
  /// The stepper from cell c (inside the grid) by unit[i] along axis i.
  BlockStepper stepper(const Vec3i& c, const int unit[3]) const {
    BlockStepper k;
    k.start.block = blockOf(c.x(), c.y(), c.z());
    k.block_axis[0] = 1;
    k.block_axis[1] = block_dims_.x();
    k.block_axis[2] = static_cast<std::int64_t>(block_dims_.x()) * block_dims_.y();
    for (int i = 0; i < 3; ++i) {
      k.start.local[i] = c[i] & CellBlock::kMask;
      k.unit[i] = unit[i];
    }
    return k;
  }
  /// Coordinates of the first cell of block b.
  Vec3i blockOrigin(std::int64_t b) const {
    const std::int64_t plane = static_cast<std::int64_t>(block_dims_.x()) * block_dims_.y();
    const int z = static_cast<int>(b / plane);
    const std::int64_t r = b - z * plane;
    return Vec3i(static_cast<int>(r % block_dims_.x()), static_cast<int>(r / block_dims_.x()), z) *
           CellBlock::kEdge;
  }
  /// Block b for reading: the shared prior block when b is not allocated.
  const CellBlock* block(std::int64_t b) const {
    assert(b >= 0 && b < num_blocks_);
    return table_[b].load(std::memory_order_acquire);
  }
  bool allocated(std::int64_t b) const { return block(b) != prior_.get(); }
  /// The table itself and the prior block, for hot loops that look a block up per cell (a
  /// load hits L1; cheaper than a mispredicted "same block as before?" branch).
  const std::atomic<CellBlock*>* table() const { return table_.get(); }
  const CellBlock* priorBlock() const { return prior_.get(); }
  /// Block b for writing, allocated (at the prior) if it was not. Thread-safe.
  CellBlock* touch(std::int64_t b) {
    CellBlock* p = table_[b].load(std::memory_order_acquire);
    return p != prior_.get() ? p : allocate(b);
  }
  /// Blocks allocated so far.
  std::int64_t allocatedBlocks() const { return allocated_.load(std::memory_order_relaxed); }
  /// Bytes held: the table plus the allocated blocks.
  std::int64_t bytes() const {
    return num_blocks_ * kTableEntryBytes + (allocatedBlocks() + 1) * kBlockBytes;
  }

  /// Coordinates of flat index i, without the integer divisions of GridGeometry::coords
  /// (the per-cell accessors take flat indices).
  Vec3i coords(std::int64_t i) const {
    std::int64_t z = static_cast<std::int64_t>(static_cast<double>(i) * inv_plane_);
    if (z * plane_ > i) --z;
    if ((z + 1) * plane_ <= i) ++z;
    const std::int64_t r = i - z * plane_;
    std::int64_t y = static_cast<std::int64_t>(static_cast<double>(r) * inv_dx_);
    if (y * dx_ > r) --y;
    if ((y + 1) * dx_ <= r) ++y;
    return Vec3i(static_cast<int>(r - y * dx_), static_cast<int>(y), static_cast<int>(z));
  }

  /// The cell at coordinates c (inside the grid) for reading: its block and offset.
  const CellBlock* cell(const Vec3i& c, int& offset) const {
    offset = CellBlock::offset(c.x(), c.y(), c.z());
    return block(blockOf(c.x(), c.y(), c.z()));
  }
  /// The cell of flat index i for reading: its block and offset.
  const CellBlock* cell(std::int64_t i, int& offset) const {
    const Vec3i c = coords(i);
    offset = CellBlock::offset(c.x(), c.y(), c.z());
    return block(blockOf(c.x(), c.y(), c.z()));
  }

  /// fn(std::int64_t block_id, const CellBlock&) for every allocated block, in id order.
  template <class Fn>
  void forEachAllocated(Fn&& fn) const {
    const CellBlock* prior = prior_.get();
    for (std::int64_t b = 0; b < num_blocks_; ++b) {
      const CellBlock* p = table_[b].load(std::memory_order_acquire);
      if (p != prior) fn(b, *p);
    }
  }
  /// The same with mutable blocks (single-threaded use).
  template <class Fn>
  void forEachAllocatedMutable(Fn&& fn) {
    CellBlock* prior = prior_.get();
    for (std::int64_t b = 0; b < num_blocks_; ++b) {
      CellBlock* p = table_[b].load(std::memory_order_acquire);
      if (p != prior) fn(b, *p);
    }
  }

  /// fn(std::int64_t index, const CellBlock&, int offset) for every cell of the grid in an
  /// allocated block, blocks in id order, cells in flat-index order within a block.
  template <class Fn>
  void forEachAllocatedCell(Fn&& fn) const {
    forEachAllocated([&](std::int64_t b, const CellBlock& blk) {
      const Vec3i o = blockOrigin(b);
      const Vec3i hi = (o + Vec3i::Constant(CellBlock::kEdge)).cwiseMin(geometry_.dims);
      for (int z = o.z(); z < hi.z(); ++z)
        for (int y = o.y(); y < hi.y(); ++y)
          for (int x = o.x(); x < hi.x(); ++x)
            fn(geometry_.index(x, y, z), blk, CellBlock::offset(x, y, z));
    });
  }

 private:
  CellBlock* allocate(std::int64_t b);

  GridGeometry geometry_;
  Vec3i block_dims_ = Vec3i::Zero();
  std::int64_t num_blocks_ = 0;
  std::int64_t plane_ = 1, dx_ = 1;
  double inv_plane_ = 1.0, inv_dx_ = 1.0;
  float l0_ = 0.0f, prior_var_ = 1.0f;
  std::unique_ptr<CellBlock> prior_;
  std::unique_ptr<std::atomic<CellBlock*>[]> table_;
  std::atomic<std::int64_t> allocated_{0};
};

}  // namespace mmx
