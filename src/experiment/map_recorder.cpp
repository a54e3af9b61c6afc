#include "mmx/experiment/map_recorder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

#include "mmx/map/voxel_map.hpp"

namespace mmx {

namespace {

template <class T>
void put(std::vector<char>& buf, const T& v) {
  const char* p = reinterpret_cast<const char*>(&v);
  buf.insert(buf.end(), p, p + sizeof(T));  // the platform is little endian (x86-64, arm64)
}

// Bitwise equality, so that NaN == NaN (no temperature) and -0 != 0 never matter.
bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

}  // namespace

MapRecorder::MapRecorder(const VoxelMap& map, double every, const std::string& path)
    : every_(every) {
  if (!(every > 0.0)) return;
  const std::int64_t n = map.numCells();
  if (n > std::int64_t(std::numeric_limits<std::uint32_t>::max()))
    throw OutputError(path + ": the map has more cells than a 32-bit index addresses");
  file_ = std::make_unique<AtomicFile>(path, true);
  // The map as it is now is what the first record diffs against: the blocks already written
  // copied, every other block at the prior (copied when first allocated).
  static_assert(sizeof(Snapshot::flags) == CellBlock::kCells, "snapshot of one block");
  snapshot_.resize(static_cast<std::size_t>(map.blocks().numBlocks()));
  map.blocks().forEachAllocated([&](std::int64_t b, const CellBlock& blk) {
    auto& snap = snapshot_[static_cast<std::size_t>(b)];
    snap = std::make_unique<Snapshot>();
    std::memcpy(snap->log_odds, blk.log_odds, sizeof snap->log_odds);
    std::memcpy(snap->temperature, blk.thermal_mean, sizeof snap->temperature);
    std::memcpy(snap->flags, blk.flags, sizeof snap->flags);
  });
  const GridGeometry& g = map.geometry();
  std::vector<char> h;
  h.insert(h.end(), {'M', 'M', 'X', 'M', 'A', 'P', 'C', '1'});
  for (int k = 0; k < 3; ++k) put(h, static_cast<std::int32_t>(g.dims[k]));
  for (int k = 0; k < 3; ++k) put(h, g.origin[k]);
  put(h, g.resolution);
  put(h, map.occupiedLogOdds());
  put(h, map.freeLogOdds());
  file_->stream().write(h.data(), static_cast<std::streamsize>(h.size()));
}

void MapRecorder::sample(const VoxelMap& map, double t) {
  if (!file_ || t + 1e-9 < next_t_) return;
  record(map, t);
  // The next record time on the fixed schedule, however late this frame came.
  while (next_t_ <= t + 1e-9) next_t_ += every_;
}

void MapRecorder::commit(const VoxelMap& map, double t) {
  if (!file_) return;
  record(map, t);
  file_->commit();
}

void MapRecorder::record(const VoxelMap& map, double t) {
  // Only allocated blocks can differ from the snapshot (a block never written is at the
  // prior, as its snapshot); the changes go out in flat-index order.
  const CellBlocks& blocks = map.blocks();
  changes_.clear();
  blocks.forEachAllocated([&](std::int64_t b, const CellBlock& blk) {
    auto& snap = snapshot_[static_cast<std::size_t>(b)];
    if (!snap) {
      snap = std::make_unique<Snapshot>();
      for (int o = 0; o < CellBlock::kCells; ++o) {
        snap->log_odds[o] = static_cast<float>(map.config().log_odds_prior);
        snap->temperature[o] = std::numeric_limits<float>::quiet_NaN();
        snap->flags[o] = 0;
      }
    }
    const Vec3i lo = blocks.blockOrigin(b);
    const Vec3i hi = (lo + Vec3i::Constant(CellBlock::kEdge)).cwiseMin(map.geometry().dims);
    for (int z = lo.z(); z < hi.z(); ++z)
      for (int y = lo.y(); y < hi.y(); ++y)
        for (int x = lo.x(); x < hi.x(); ++x) {
          const int o = CellBlock::offset(x, y, z);
          if (blk.flags[o] == snap->flags[o] && sameBits(blk.log_odds[o], snap->log_odds[o]) &&
              sameBits(blk.thermal_mean[o], snap->temperature[o]))
            continue;
          snap->log_odds[o] = blk.log_odds[o];
          snap->temperature[o] = blk.thermal_mean[o];
          snap->flags[o] = blk.flags[o];
          changes_.push_back({static_cast<std::uint32_t>(map.geometry().index(x, y, z)),
                              blk.log_odds[o], blk.thermal_mean[o], blk.flags[o]});
        }
  });
  std::sort(changes_.begin(), changes_.end(),
            [](const Change& a, const Change& b) { return a.index < b.index; });
  buffer_.clear();
  const std::uint32_t changed = static_cast<std::uint32_t>(changes_.size());
  put(buffer_, t);
  put(buffer_, changed);
  for (const Change& c : changes_) {
    put(buffer_, c.index);
    put(buffer_, c.log_odds);
    put(buffer_, (c.flags & VoxelMap::kTemperature) ? c.temperature : std::nanf(""));
    put(buffer_, c.flags);
  }
  // An empty record is still worth its 12 bytes on the schedule (the replay's clock), but
  // not as the last one.
  if (changed == 0 && records_ > 0 && t + 1e-9 < next_t_) return;
  file_->stream().write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  ++records_;
}

}  // namespace mmx
