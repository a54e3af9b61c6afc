#include "mmx/experiment/map_recorder.hpp"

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
  // Before the first frame every cell is unknown: its stored values are the ones to diff
  // against (log-odds at the prior, no temperature).
  log_odds_.assign(map.logOddsData(), map.logOddsData() + n);
  temperature_.assign(map.thermalMeanData(), map.thermalMeanData() + n);
  flags_.assign(map.flagsData(), map.flagsData() + n);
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
  const std::int64_t n = map.numCells();
  const float* lo = map.logOddsData();
  const float* temp = map.thermalMeanData();
  const std::uint8_t* fl = map.flagsData();
  buffer_.clear();
  std::uint32_t changed = 0;
  put(buffer_, t);
  put(buffer_, changed);  // patched below
  for (std::int64_t i = 0; i < n; ++i) {
    if (fl[i] == flags_[i] && sameBits(lo[i], log_odds_[i]) && sameBits(temp[i], temperature_[i]))
      continue;
    log_odds_[i] = lo[i];
    temperature_[i] = temp[i];
    flags_[i] = fl[i];
    put(buffer_, static_cast<std::uint32_t>(i));
    put(buffer_, lo[i]);
    put(buffer_, (fl[i] & VoxelMap::kTemperature) ? temp[i] : std::nanf(""));
    put(buffer_, fl[i]);
    ++changed;
  }
  // An empty record is still worth its 12 bytes on the schedule (the replay's clock), but
  // not as the last one.
  if (changed == 0 && records_ > 0 && t + 1e-9 < next_t_) return;
  std::memcpy(buffer_.data() + sizeof(double), &changed, sizeof(changed));
  file_->stream().write(buffer_.data(), static_cast<std::streamsize>(buffer_.size()));
  ++records_;
}

}  // namespace mmx
