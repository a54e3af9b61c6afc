#pragma once
// The map over time, for replays (scripts/animate_run.py): every `every` simulated seconds,
// the cells whose state changed since the previous record, streamed to map_changes.bin and
// renamed into place on commit() like the other outputs.
//
// map_changes.bin, little endian, no padding:
//   header (60 bytes)
//     char[8]  magic "MMXMAPC1"
//     int32[3] dims (cells along x, y, z; flat index = (z * dims_y + y) * dims_x + x)
//     float64[3] origin (m, world: min corner of cell 0)
//     float64  resolution (m)
//     float32  occupied log-odds threshold (occupied: known and log-odds > this)
//     float32  free log-odds threshold (free: known and log-odds < this)
//   then one record per sample until the end of the file
//     float64  t (simulated s)
//     uint32   n (cells changed since the previous record; all known cells in the first)
//     n x 13 bytes: uint32 index, float32 log-odds, float32 temperature (degC, NaN = none),
//                   uint8 flags (bit 0 known, bit 1 has a temperature)
// A reader applies the records in order to an all-unknown map (log-odds 0 - or the prior -,
// no temperature) to get the map at each record's time.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "mmx/experiment/io.hpp"
#include "mmx/map/cell_blocks.hpp"

namespace mmx {

class VoxelMap;

class MapRecorder {
 public:
  /// every <= 0: off (nothing is written). Otherwise opens `path`'s temporary file and writes
  /// the header. Throws OutputError if the grid has more than 2^32 cells.
  MapRecorder(const VoxelMap& map, double every, const std::string& path);
  MapRecorder(const MapRecorder&) = delete;
  MapRecorder& operator=(const MapRecorder&) = delete;

  bool enabled() const { return file_ != nullptr; }
  /// Called after each map integration at simulated time t: writes a record when t has
  /// reached the next record time (the first frame always).
  void sample(const VoxelMap& map, double t);
  /// Writes a last record of what changed since the previous one (if anything did) and
  /// renames the file into place. No-op when off.
  void commit(const VoxelMap& map, double t);

  std::int64_t records() const { return records_; }

 private:
  void record(const VoxelMap& map, double t);

  std::unique_ptr<AtomicFile> file_;
  double every_ = 0.0;
  double next_t_ = 0.0;
  std::int64_t records_ = 0;
  // The state at the previous record, to find what changed: per map block, a copy made when
  // the block is first recorded (a block allocated later started at the prior), so the
  // snapshot's size follows the observed volume too.
  struct Snapshot {
    float log_odds[CellBlock::kCells], temperature[CellBlock::kCells];
    std::uint8_t flags[CellBlock::kCells];
  };
  struct Change {
    std::uint32_t index;
    float log_odds, temperature;
    std::uint8_t flags;
  };
  std::vector<std::unique_ptr<Snapshot>> snapshot_;  // per block id, null until recorded
  std::vector<Change> changes_;
  std::vector<char> buffer_;  // one record's bytes
};

}  // namespace mmx
