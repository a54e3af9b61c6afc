#include "mmx/map/voxel_map.hpp"

#include <omp.h>

#include <algorithm>
#include <cstring>
#include <sstream>

namespace mmx {

namespace {

float logit(double p) { return static_cast<float>(std::log(p / (1.0 - p))); }

bool sameModel(const PinholeModel& a, const PinholeModel& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy;
}

}  // namespace

namespace {

// Direct-mapped memo of the spatial entropy quanta keyed by the float's bits: log-odds take
// few distinct values (sums of the hit and miss steps, clamped), so exp/log1p run rarely. An
// entry packs key and value in one atomic word; any thread may (re)write it with the same
// pure value, so the result never depends on the interleaving.
template <class Compute>
inline std::int64_t memoQuanta(std::atomic<std::uint64_t>* memo, int memo_bits, std::uint64_t empty,
                               float l, Compute&& compute) {
  std::uint32_t bits;
  std::memcpy(&bits, &l, sizeof bits);
  const std::size_t slot = (bits * 2654435761u) >> (32 - memo_bits);
  const std::uint64_t entry = memo[slot].load(std::memory_order_relaxed);
  if (static_cast<std::uint32_t>(entry >> 32) == bits && entry != empty)
    return static_cast<std::int64_t>(entry & 0xFFFFFFFFu);
  const std::int64_t q = compute(l);
  memo[slot].store((std::uint64_t(bits) << 32) | std::uint64_t(q), std::memory_order_relaxed);
  return q;
}

}  // namespace

// The free-space (miss) update of a range of beams, kept out of integrate() so that the
// traversal loop gets the registers to itself: pointers copied into locals, nothing that a
// store to the flags could alias.
struct VoxelMap::MissKernel {
  GridGeometry geometry;
  CellBlocks* blocks;
  std::atomic<std::uint64_t>* memo;
  CellBlock::Stamp miss_tag;  // hit tag = miss_tag - 1
  float step, lmin, lmax;
  float free_lo, occ_lo;  // class thresholds (free below, occupied above)
  // Log-odds of a cell that a miss leaves as it is: known, at the lower clamp (NaN, matching
  // nothing, when the clamp is the prior, where an unknown cell would be skipped too).
  float at_clamp;
  // MapConfig::hit_keep_distance (0: off) and the beams it applies to (keeps[k], see
  // integrate(); read only when keep > 0).
  double keep;
  const std::uint8_t* keeps;

  // Where along beam k (from o) a cell that has held a return stops being cleared: its return
  // less than `keep` beyond the cell's exit.
  double keepFrom(const Vec3& o, const Vec3* ends, int k) const {
    return keep > 0.0 && keeps[k] ? (ends[k] - o).norm() - keep
                                  : std::numeric_limits<double>::infinity();
  }

  // One thread: beams [begin, end) from o to ends[k] where clears[k]. Two loops: the traversal
  // only claims cells (block lookup once per block crossed, allocating it on first write,
  // clamp and stamp tests, tag), then the claimed cells are updated, which keeps the traversal
  // loop small enough for the registers.
  void run(const Vec3& o, const Vec3* ends, const std::uint8_t* clears, int begin, int end,
           std::vector<Claim>& claimed, std::vector<std::int64_t>& changed,
           std::int64_t& entropy_delta, std::int64_t& count) const {
    claimed.clear();
    CellBlocks* const bl = blocks;
    const CellBlock::Stamp tag = miss_tag;
    const float clamp_floor = at_clamp;
    const std::atomic<CellBlock*>* const table = bl->table();
    const CellBlock* const prior = bl->priorBlock();
    // The stepper hands the block id and the offset; one table load per cell (an L1 hit), the
    // block allocated on first write.
    double keep_from = std::numeric_limits<double>::infinity();
    const auto claim = [bl, table, prior, tag, clamp_floor, &claimed, &keep_from](
                           const BlockCell& c, double, double t1) {
      CellBlock* blk = table[c.block].load(std::memory_order_acquire);
      if (blk == prior) blk = bl->touch(c.block);
      const int off = c.offset();
      // Most cells a beam crosses in explored space are free at the clamp, which a miss leaves
      // as it is: nothing to do (no write, no entropy change, no class change). Such a cell
      // holds no return of this frame (the hits came first and lifted theirs).
      if (blk->log_odds[off] == clamp_floor) return true;
      if (t1 > keep_from && (blk->flags[off] & kHit)) return true;
      std::atomic<CellBlock::Stamp>& st = blk->stamp[off];
      if ((st.load(std::memory_order_relaxed) | 1u) == tag) return true;  // a return, or done
      st.store(tag, std::memory_order_relaxed);
      claimed.push_back({blk, off});
      return true;
    };
    const auto stepper = [bl](const Vec3i& c, const int unit[3]) { return bl->stepper(c, unit); };
    for (int k = begin; k < end; ++k)
      if (clears[k]) {
        keep_from = keepFrom(o, ends, k);
        traverseCursor(geometry, o, ends[k], stepper, claim);
      }
    std::int64_t delta = 0;
    for (const Claim& cl : claimed) delta += update(cl.block, cl.offset, changed);
    entropy_delta += delta;
    count += static_cast<std::int64_t>(claimed.size());
  }

  // A cell of the passes below packed in one word: block id << kOffsetBits | offset.
  static constexpr int kOffsetBits = 3 * CellBlock::kShift;
  static_assert(CellBlock::kCells == 1 << kOffsetBits, "an offset fills kOffsetBits");

  // Several threads, pass 1 of 2 (nothing written that another thread reads): the cells that
  // beams [begin, end) may change (not holding a return, not at the clamp), packed as block id
  // and offset, appended to s.bucket[block id % kBuckets]. A direct-mapped filter drops most
  // repeats (neighbouring beams share their first cells); those left are dropped in pass 2.
  void gather(const Vec3& o, const Vec3* ends, const std::uint8_t* clears, int begin, int end,
              MissScratch& s) const {
    const CellBlocks* const bl = blocks;
    const CellBlock::Stamp tag = miss_tag;
    const float clamp_floor = at_clamp;
    const std::atomic<CellBlock*>* const table = bl->table();
    std::uint64_t* const seen = s.filter.data();
    std::vector<std::uint64_t>* const bucket = s.bucket;
    double keep_from = std::numeric_limits<double>::infinity();
    const auto gatherCell = [table, tag, clamp_floor, seen, bucket, &keep_from](const BlockCell& c,
                                                                                double, double t1) {
      const CellBlock* blk = table[c.block].load(std::memory_order_acquire);
      const int off = c.offset();
      // An unallocated block reads as the prior, never at the clamp (at_clamp is NaN when the
      // clamp is the prior) and never stamped.
      if (blk->log_odds[off] == clamp_floor) return true;
      if (t1 > keep_from && (blk->flags[off] & kHit)) return true;
      if ((blk->stamp[off].load(std::memory_order_relaxed) | 1u) == tag) return true;
      const std::uint64_t key =
          static_cast<std::uint64_t>(c.block) << kOffsetBits | static_cast<unsigned>(off);
      const std::size_t slot = (key * 0x9E3779B97F4A7C15ull) >> (64 - MissScratch::kFilterBits);
      if (seen[slot] == key) return true;
      seen[slot] = key;
      bucket[c.block & (MissScratch::kBuckets - 1)].push_back(key);
      return true;
    };
    const auto stepper = [bl](const Vec3i& c, const int unit[3]) { return bl->stepper(c, unit); };
    for (int k = begin; k < end; ++k)
      if (clears[k]) {
        keep_from = keepFrom(o, ends, k);
        traverseCursor(geometry, o, ends[k], stepper, gatherCell);
      }
  }

  // Pass 2: the cells of bucket b of every thread's lists. Only this thread touches the blocks
  // of the bucket in this pass, so a plain stamp test and store claims a cell once.
  void apply(const std::vector<MissScratch>& all, int b, std::vector<std::int64_t>& changed,
             std::int64_t& entropy_delta, std::int64_t& count) const {
    const CellBlock::Stamp tag = miss_tag;
    std::int64_t delta = 0, n = 0;
    for (const MissScratch& s : all)
      for (const std::uint64_t key : s.bucket[b]) {
        CellBlock* blk = blocks->touch(static_cast<std::int64_t>(key >> kOffsetBits));
        const int off = static_cast<int>(key & (CellBlock::kCells - 1));
        std::atomic<CellBlock::Stamp>& st = blk->stamp[off];
        if (st.load(std::memory_order_relaxed) == tag) continue;
        st.store(tag, std::memory_order_relaxed);
        delta += update(blk, off, changed);
        ++n;
      }
    entropy_delta += delta;
    count += n;
  }

  // The miss update of one claimed cell, eq. (3); its entropy change in quanta.
  std::int64_t update(CellBlock* blk, int off, std::vector<std::int64_t>& changed) const {
    std::uint8_t& fl = blk->flags[off];
    float& lo = blk->log_odds[off];
    const bool was_known = fl & kKnown;
    fl |= kKnown;
    const float before = lo;
    const float after = std::clamp(before + step, lmin, lmax);
    lo = after;
    if (!was_known || (before < free_lo) != (after < free_lo) ||
        (before > occ_lo) != (after > occ_lo))
      changed.push_back(geometry.index(blk->cellAt(off)));
    auto quanta = [](float l) { return toQuanta(binaryEntropyBitsFromLogOdds(l)); };
    return memoQuanta(memo, kMemoBits, kMemoEmpty, after, quanta) -
           memoQuanta(memo, kMemoBits, kMemoEmpty, before, quanta);
  }
};

std::int64_t VoxelMap::spatialQuantaMemo(float l) const {
  return memoQuanta(entropy_memo_.get(), kMemoBits, kMemoEmpty, l,
                    [this](float x) { return spatialQuanta(x); });
}

VoxelMap::VoxelMap(const MapConfig& config, const Vec3& bounds_min, const Vec3& bounds_max)
    : config_(config) {
  const MapConfig& c = config_;
  if (!(c.resolution > 0.0) || !(c.margin >= 0.0))
    throw std::invalid_argument("map: resolution must be > 0 and margin >= 0");
  if (!(c.log_odds_min < c.log_odds_max) || c.log_odds_prior < c.log_odds_min ||
      c.log_odds_prior > c.log_odds_max || !(c.log_odds_hit > c.log_odds_prior) ||
      !(c.log_odds_miss < c.log_odds_prior))
    throw std::invalid_argument(
        "map: need log_odds_min <= log_odds_prior <= log_odds_max and miss < prior < hit");
  if (c.threads < 0) throw std::invalid_argument("map: threads must be >= 0");
  if (!(c.thermal_prior_variance > 0.0) || !(c.thermal_min_variance > 0.0))
    throw std::invalid_argument("map: thermal variances must be > 0");
  if (!(bounds_min.array() <= bounds_max.array()).all())
    throw std::invalid_argument("map: bounds_min must not exceed bounds_max");

  // kScene: the grid is shifted by half a cell so that the faces of the bounds (a scene's
  // floor and outer walls) lie at cell centres, not on cell boundaries where rounding would
  // split their returns between two layers of cells; the margin is rounded up to whole cells
  // for the same reason. That alignment is taken from the ground truth: it flatters every
  // strategy, and kBox / kAroundStart do without it. Dimensions are computed in double first
  // so that a huge request is reported, not overflowed.
  Vec3 origin, extent;
  if (c.extent == MapExtent::kScene) {
    const double margin = std::ceil(c.margin / c.resolution - 1e-9) * c.resolution;
    origin = bounds_min - Vec3::Constant(margin + 0.5 * c.resolution);
    extent = bounds_max - bounds_min + Vec3::Constant(2.0 * margin + c.resolution);
  } else {
    // World-aligned cells: the map frame's cell faces at whole multiples of the resolution.
    for (int a = 0; a < 3; ++a) {
      origin[a] = std::floor(bounds_min[a] / c.resolution) * c.resolution;
      extent[a] = std::ceil(bounds_max[a] / c.resolution) * c.resolution - origin[a];
    }
  }
  Vec3i dims;
  double cells = 1.0;
  for (int a = 0; a < 3; ++a) {
    const double n = std::max(1.0, std::ceil(extent[a] / c.resolution - 1e-9));
    cells *= n;
    dims[a] = n > 2e9 ? 0 : static_cast<int>(n);
  }
  // The storage to start with: the block table (8 bytes per 8^3 cells) and the prior block.
  double table_entries = 1.0;
  for (int a = 0; a < 3; ++a)
    table_entries *=
        std::ceil(std::max(1.0, std::ceil(extent[a] / c.resolution - 1e-9)) / CellBlock::kEdge);
  const double bytes_needed = table_entries * static_cast<double>(CellBlocks::kTableEntryBytes) +
                              static_cast<double>(CellBlocks::kBlockBytes);
  const double budget = c.memory_budget_mb * 1024.0 * 1024.0;
  if (bytes_needed > budget || dims.minCoeff() == 0) {
    std::ostringstream s;
    s << "map: a grid of " << std::ceil(extent.x() / c.resolution) << " x "
      << std::ceil(extent.y() / c.resolution) << " x " << std::ceil(extent.z() / c.resolution)
      << " cells (" << cells << ") at resolution " << c.resolution << " m needs a block table of "
      << bytes_needed << " bytes (" << bytes_needed / (1024.0 * 1024.0)
      << " MiB) before any cell is stored, over the memory "
      << "budget of " << budget << " bytes (memory_budget_mb = " << c.memory_budget_mb << ")";
    throw MapBudgetError(s.str(), static_cast<std::int64_t>(std::min(bytes_needed, 9.0e18)),
                         static_cast<std::int64_t>(std::min(budget, 9.0e18)));
  }
  geometry_ = GridGeometry(origin, c.resolution, dims);

  hit_ = static_cast<float>(c.log_odds_hit);
  miss_ = static_cast<float>(c.log_odds_miss);
  lmin_ = static_cast<float>(c.log_odds_min);
  lmax_ = static_cast<float>(c.log_odds_max);
  l0_ = static_cast<float>(c.log_odds_prior);
  occupied_log_odds_ = logit(c.occupied_probability);
  free_log_odds_ = logit(c.free_probability);
  firm_free_log_odds_ =
      std::min(free_log_odds_,
               static_cast<float>(2.0 * (c.log_odds_miss - c.log_odds_prior) + c.log_odds_prior));

  blocks_ = CellBlocks(geometry_, l0_, static_cast<float>(c.thermal_prior_variance));

  entropy_memo_.reset(new std::atomic<std::uint64_t>[kMemoSize]);
  for (std::size_t k = 0; k < kMemoSize; ++k)
    entropy_memo_[k].store(kMemoEmpty, std::memory_order_relaxed);

  const std::int64_t n = geometry_.numCells();
  spatial_entropy_q_ = n * spatialQuanta(l0_);
  thermal_entropy_q_ = n * thermalQuanta(static_cast<float>(c.thermal_prior_variance));
}

void VoxelMap::checkBudget() const {
  const double budget = config_.memory_budget_mb * 1024.0 * 1024.0;
  const double bytes = static_cast<double>(blocks_.bytes());
  if (bytes <= budget) return;
  std::ostringstream s;
  s << "map: the observed volume needs " << blocks_.allocatedBlocks() << " blocks of "
    << CellBlock::kCells << " cells, " << bytes << " bytes (" << bytes / (1024.0 * 1024.0)
    << " MiB) with the block table, over the memory budget of " << budget
    << " bytes (memory_budget_mb = " << config_.memory_budget_mb << ") after " << frames_
    << " frames";
  throw MapBudgetError(s.str(), static_cast<std::int64_t>(bytes),
                       static_cast<std::int64_t>(std::min(budget, 9.0e18)));
}

double VoxelMap::spatialEntropyFull() const {
  // Allocated cells by their terms, every other cell of the grid at the prior.
  std::int64_t q = 0, counted = 0;
  blocks_.forEachAllocatedCell([&](std::int64_t, const CellBlock& b, int o) {
    q += spatialQuanta(b.log_odds[o]);
    ++counted;
  });
  return fromQuanta(q + (numCells() - counted) * spatialQuanta(l0_));
}

double VoxelMap::thermalEntropyFull() const {
  std::int64_t q = 0, counted = 0;
  blocks_.forEachAllocatedCell([&](std::int64_t, const CellBlock& b, int o) {
    q += thermalQuanta(b.thermal_var[o]);
    ++counted;
  });
  return fromQuanta(q + (numCells() - counted) *
                            thermalQuanta(static_cast<float>(config_.thermal_prior_variance)));
}

double VoxelMap::thermalMeasurementVariance(double p_occupied, double r_m) const {
  return thermalNoiseVariance(config_.thermal_noise, config_.thermal_noise_sigma0,
                              config_.thermal_noise_sigma_per_m, config_.thermal_min_variance,
                              p_occupied, r_m);
}

void VoxelMap::nextStamp() {
  // Two tags per frame, hit even and miss = hit + 1. Stamp 0 marks a cell never observed, 1 one
  // observed before the last wrap-around of the tags, when every other stamp is folded to 1 so no
  // old tag can match.
  if (miss_tag_ >= 0xFFF0u) {
    blocks_.forEachAllocatedMutable([](std::int64_t, CellBlock& b) {
      for (auto& st : b.stamp)
        if (st.load(std::memory_order_relaxed) != 0) st.store(1, std::memory_order_relaxed);
    });
    miss_tag_ = 1;
  }
  hit_tag_ = static_cast<CellBlock::Stamp>(miss_tag_ + 1);
  miss_tag_ = static_cast<CellBlock::Stamp>(miss_tag_ + 2);
}

void VoxelMap::cacheRays(const PinholeModel& m, PinholeModel& cached, std::vector<Vec3>& rays) {
  if (!rays.empty() && sameModel(m, cached)) return;
  cached = m;
  rays = pixelRays(m);
}

// The beams whose misses leave once-hit cells as they are (MapConfig::hit_keep_distance):
// every beam with a return in the grid, or with hit_keep_grazing_deg only those meeting their
// surface at more than that angle from its normal. The normal is the cross product of the
// image's two tangents at the pixel, central differences of the neighbouring returns (one-sided
// where one neighbour has none); a pixel without a returning neighbour along either image axis
// has no normal and clears as without the rule. Independent per pixel.
void VoxelMap::markKeepingBeams(const CameraFrame& tof, int threads) {
  const int w = tof.model.width, h = tof.model.height, n = w * h;
  tof_keeps_.resize(static_cast<std::size_t>(n));
  const double grazing_deg = config_.hit_keep_grazing_deg;
  // |cos| of the angle between beam and normal below this: grazing.
  const double max_cos = std::cos(grazing_deg * kDegToRad);
  const Mat3 R_world_cam = tof.T_world_cam.linear();
  const auto returned = [&](int u, int v) {
    return u >= 0 && u < w && v >= 0 && v < h && tof_clears_[static_cast<std::size_t>(v * w + u)] &&
           tof.values[static_cast<std::size_t>(v * w + u)] <= tof.max_range;
  };
  const auto point = [&](int u, int v) -> const Vec3& {
    return tof_points_world_[static_cast<std::size_t>(v * w + u)];
  };
  // Tangent along (du, dv) at (u, v); false without a returning neighbour that way.
  const auto tangent = [&](int u, int v, int du, int dv, Vec3& t) {
    const bool ahead = returned(u + du, v + dv), behind = returned(u - du, v - dv);
    if (!ahead && !behind) return false;
    t = (ahead ? point(u + du, v + dv) : point(u, v)) -
        (behind ? point(u - du, v - dv) : point(u, v));
    return true;
  };
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int k = 0; k < n; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    std::uint8_t keeps = tof_hit_cell_[kk] >= 0;
    if (keeps && grazing_deg > 0.0) {
      const int u = k % w, v = k / w;
      Vec3 tu, tv;
      keeps = 0;
      if (tangent(u, v, 1, 0, tu) && tangent(u, v, 0, 1, tv)) {
        const Vec3 normal = tu.cross(tv);
        const double len = normal.norm();
        const Vec3 ray = R_world_cam * tof_rays_cam_[kk];
        keeps = len > 0.0 && std::abs(normal.dot(ray)) < max_cos * len;
      }
    }
    tof_keeps_[kk] = keeps;
  }
}

IntegrateStats VoxelMap::integrate(const CameraFrame& tof, const CameraFrame* thermal) {
  IntegrateStats stats;
  ++frames_;
  nextStamp();
  const CellBlock::Stamp hit_tag = hit_tag_;
  const CellBlock::Stamp miss_tag = miss_tag_;

  cacheRays(tof.model, tof_model_, tof_rays_cam_);
  const int n_tof = tof.model.numPixels();
  stats.tof_beams = n_tof;
  if (static_cast<int>(tof.values.size()) != n_tof)
    throw std::invalid_argument("map: ToF frame has " + std::to_string(tof.values.size()) +
                                " values for " + std::to_string(n_tof) + " pixels");
  tof_points_world_.resize(static_cast<std::size_t>(n_tof));
  tof_hit_cell_.resize(static_cast<std::size_t>(n_tof));
  tof_hit_block_.resize(static_cast<std::size_t>(n_tof));
  tof_hit_offset_.resize(static_cast<std::size_t>(n_tof));
  hit_changed_.assign(static_cast<std::size_t>(n_tof), 0);
  changed_.clear();
  ++change_sets_;

  const Mat3 R_world_cam = tof.T_world_cam.linear();
  const Vec3 o_world = tof.T_world_cam.translation();

  // Returns, their cells, and the segments that clear free space. A range below min_range is
  // not a valid return (dropped); a range beyond max_range is no return (cleared up to
  // max_range or dropped, config.no_return). Independent per pixel; a return's block is
  // allocated here (thread-safe, the same blocks whatever the threads).
  const bool clear_no_return = config_.no_return == NoReturn::kClear;
  const double max_range = tof.max_range;
  const double min_range = tof.min_range;
  tof_clear_end_.resize(static_cast<std::size_t>(n_tof));
  tof_clears_.resize(static_cast<std::size_t>(n_tof));
  tof_deep_.resize(static_cast<std::size_t>(n_tof));
  const double res = geometry_.resolution;
  const int max_threads = threads_override_ > 0  ? threads_override_
                          : config_.threads == 0 ? omp_get_max_threads()
                                                 : config_.threads;
  const int threads = n_tof >= 512 ? std::max(1, max_threads) : 1;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1)
  for (int k = 0; k < n_tof; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    const float r = tof.values[kk];
    tof_hit_cell_[kk] = -1;
    tof_clears_[kk] = 0;
    tof_deep_[kk] = 0;
    const bool is_return = r >= min_range && r <= max_range;
    if (!is_return && (r < min_range || !clear_no_return)) continue;
    const Vec3 ray_world = R_world_cam * tof_rays_cam_[kk];
    const Vec3 end = o_world + (is_return ? static_cast<double>(r) : max_range) * ray_world;
    tof_clears_[kk] = 1;
    tof_clear_end_[kk] = end;
    if (!is_return) continue;
    tof_points_world_[kk] = end;
    const Vec3i c = geometry_.cellOf(end);
    if (geometry_.inside(c)) {
      tof_hit_cell_[kk] = geometry_.index(c);
      tof_hit_block_[kk] = blocks_.touch(blocks_.blockOf(c.x(), c.y(), c.z()));
      tof_hit_offset_[kk] = CellBlock::offset(c.x(), c.y(), c.z());
      // Deep inside the cell: the return moved by up to the margin either way along its beam
      // stays in the cell's box.
      const double m = config_.surface_margin0 + config_.surface_margin_per_m * r;
      const Vec3 lo = geometry_.origin + c.cast<double>() * res;
      // Combined as integers, without branches (they mispredict).
      unsigned deep = 1;
      for (int i = 0; i < 3; ++i) {
        const double e = m * std::abs(ray_world[i]);
        deep &= static_cast<unsigned>(end[i] - e >= lo[i]) &
                static_cast<unsigned>(end[i] + e < lo[i] + res);
      }
      tof_deep_[kk] = deep != 0;
    }
  }

  if (config_.hit_keep_distance > 0.0) markKeepingBeams(tof, threads);

  // Thermal association (Sect. III-B) before the occupancy update, because case 2 must see
  // the map of frames up to t-1. The naive association runs after it (below).
  thermal_obs_.clear();
  const bool first_occupied = config_.thermal_association == ThermalAssociation::kFirstOccupied;
  if (thermal != nullptr) {
    cacheRays(thermal->model, thermal_model_, thermal_rays_cam_);
    const int n_th = thermal->model.numPixels();
    if (static_cast<int>(thermal->values.size()) != n_th)
      throw std::invalid_argument("map: thermal frame has " +
                                  std::to_string(thermal->values.size()) + " values for " +
                                  std::to_string(n_th) + " pixels");
  }
  if (thermal != nullptr && !first_occupied) {
    const int n_th = thermal->model.numPixels();
    thermal_best_tof_.assign(static_cast<std::size_t>(n_th), -1);
    thermal_best_range_.assign(static_cast<std::size_t>(n_th),
                               std::numeric_limits<float>::infinity());
    const Isometry3 T_th_world = thermal->T_world_cam.inverse();

    // Case 1: project each ToF return into the thermal image; the thermal pixel sees the
    // nearest of the returns that fall into it.
    for (int k = 0; k < n_tof; ++k) {
      if (tof_hit_cell_[static_cast<std::size_t>(k)] < 0) continue;
      const Vec3 p_th = T_th_world * tof_points_world_[static_cast<std::size_t>(k)];
      int u = 0, v = 0;
      if (!thermal->model.project(p_th, u, v)) continue;
      const float range = static_cast<float>(p_th.norm());
      if (!(range >= thermal->min_range && range <= thermal->max_range)) continue;
      const std::size_t j = static_cast<std::size_t>(v * thermal->model.width + u);
      if (!CameraFrame::isReturn(thermal->values[j])) continue;
      if (range < thermal_best_range_[j]) {
        thermal_best_range_[j] = range;
        thermal_best_tof_[j] = k;
      }
    }

    for (int j = 0; j < n_th; ++j) {
      const float s = thermal->values[static_cast<std::size_t>(j)];
      if (!CameraFrame::isReturn(s)) continue;
      const int k = thermal_best_tof_[static_cast<std::size_t>(j)];
      if (k >= 0) {
        thermal_obs_.push_back({tof_hit_cell_[static_cast<std::size_t>(k)], j, 1, s,
                                thermal_best_range_[static_cast<std::size_t>(j)], 0.0f});
        ++stats.thermal_case1;
        continue;
      }
      // Case 2: the first cell known occupied (frames up to t-1) within thermal range.
      if (associateFirstOccupied(*thermal, j)) ++stats.thermal_case2;
    }
  }

  // Occupancy, hits first: one hit update per cell holding at least one return, eq. (3),
  // claimed like the misses below.
  std::int64_t spatial_delta = 0, hits = 0;
  const float hit_step = hit_ - l0_;
#pragma omp parallel for schedule(static) num_threads(threads) if (threads > 1) \
    reduction(+ : spatial_delta, hits)
  for (int k = 0; k < n_tof; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    if (tof_hit_cell_[kk] < 0) continue;
    CellBlock* const blk = tof_hit_block_[kk];
    const int o = tof_hit_offset_[kk];
    std::atomic<CellBlock::Stamp>& st = blk->stamp[o];
    CellBlock::Stamp seen = st.load(std::memory_order_relaxed);
    if (seen == hit_tag) continue;
    if (!st.compare_exchange_strong(seen, hit_tag, std::memory_order_relaxed)) continue;
    const bool was_known = blk->flags[o] & kKnown;
    float& l = blk->log_odds[o];
    const float l_before = l;
    // A return confirmed by a later frame before misses cleared the cell is a surface: hit
    // again while occupied (this frame's hits are claimed once per cell). A stray return of
    // range noise in a cell that beams keep crossing finds it free and does not count.
    const bool confirmed = was_known && l_before > occupied_log_odds_;
    blk->flags[o] |= kKnown | kHit | (confirmed ? kSurface : 0);
    const std::int64_t before = spatialQuantaMemo(l);
    l = std::clamp(l + hit_step, lmin_, lmax_);
    spatial_delta += spatialQuantaMemo(l) - before;
    ++hits;
    hit_changed_[static_cast<std::size_t>(k)] =
        !was_known || (l_before < free_log_odds_) != (l < free_log_odds_) ||
        (l_before > occupied_log_odds_) != (l > occupied_log_odds_);
  }
  stats.hit_cells = hits;
  // A return deep inside its cell makes it a surface whichever beam claimed the cell above.
  for (int k = 0; k < n_tof; ++k) {
    const std::size_t kk = static_cast<std::size_t>(k);
    if (tof_deep_[kk]) tof_hit_block_[kk]->flags[tof_hit_offset_[kk]] |= kSurface;
  }

  // Misses: every cell a beam passes through before its return (or up to max_range for a
  // beam without return), once per frame, never a cell holding a return. Beams run in
  // parallel; a cell is claimed by exactly one beam through a compare-and-swap on its
  // stamp, and the update does not depend on which beam claims it, so the result (and the
  // integer entropy sum) is the same for any number of threads.
  const MissKernel kernel{geometry_,
                          &blocks_,
                          entropy_memo_.get(),
                          miss_tag,
                          miss_ - l0_,
                          lmin_,
                          lmax_,
                          free_log_odds_,
                          occupied_log_odds_,
                          lmin_ < l0_ ? lmin_ : std::numeric_limits<float>::quiet_NaN(),
                          config_.hit_keep_distance,
                          tof_keeps_.data()};
  std::int64_t misses = 0;
  const Vec3* ends = tof_clear_end_.data();
  const std::uint8_t* clears = tof_clears_.data();
  if (miss_scratch_.size() < static_cast<std::size_t>(threads))
    miss_scratch_.resize(static_cast<std::size_t>(threads));
  for (auto& m : miss_scratch_) m.changed.clear();
  if (threads > 1) {
    // Pass 1: chunks of contiguous beams handed out dynamically, so that a thread slowed down by
    // a busy machine does not hold the others back; pass 2: the buckets, likewise. No
    // compare-and-swap and no cache line written by two threads (the stamps of the cells near
    // the camera, which most beams cross, were both).
    const int chunk = 256;
    const int n_chunks = (n_tof + chunk - 1) / chunk;
    for (auto& m : miss_scratch_) {
      m.filter.assign(std::size_t(1) << MissScratch::kFilterBits, ~std::uint64_t(0));
      for (auto& b : m.bucket) b.clear();
    }
#pragma omp parallel num_threads(threads) reduction(+ : spatial_delta, misses)
    {
      MissScratch& mine = miss_scratch_[static_cast<std::size_t>(omp_get_thread_num())];
#pragma omp for schedule(dynamic, 1)
      for (int q = 0; q < n_chunks; ++q)
        kernel.gather(o_world, ends, clears, q * chunk, std::min(n_tof, (q + 1) * chunk), mine);
#pragma omp for schedule(dynamic, 1)
      for (int b = 0; b < MissScratch::kBuckets; ++b)
        kernel.apply(miss_scratch_, b, mine.changed, spatial_delta, misses);
    }
  } else {
    kernel.run(o_world, ends, clears, 0, n_tof, miss_scratch_[0].claimed, miss_scratch_[0].changed,
               spatial_delta, misses);
  }
  for (int k = 0; k < n_tof; ++k)
    if (hit_changed_[static_cast<std::size_t>(k)])
      changed_.push_back(tof_hit_cell_[static_cast<std::size_t>(k)]);
  for (const auto& m : miss_scratch_)
    changed_.insert(changed_.end(), m.changed.begin(), m.changed.end());
  stats.miss_cells = misses;
  spatial_entropy_q_ += spatial_delta;

  // The naive association (MI+MI, Sect. IV-A): every pixel updates the first cell occupied
  // after this frame's depth update along its beam, whether or not depth saw it now.
  if (thermal != nullptr && first_occupied) {
    const int n_th = thermal->model.numPixels();
    for (int j = 0; j < n_th; ++j)
      if (CameraFrame::isReturn(thermal->values[static_cast<std::size_t>(j)]) &&
          associateFirstOccupied(*thermal, j))
        ++stats.thermal_case2;
  }

  // Temperature: group the observations by cell (deterministic order: cell, case, pixel)
  // and apply one Kalman update per cell.
  if (!thermal_obs_.empty()) {
    std::sort(thermal_obs_.begin(), thermal_obs_.end(),
              [](const ThermalObservation& a, const ThermalObservation& b) {
                if (a.cell != b.cell) return a.cell < b.cell;
                if (a.kind != b.kind) return a.kind < b.kind;
                return a.pixel < b.pixel;
              });
    std::size_t begin = 0;
    while (begin < thermal_obs_.size()) {
      std::size_t end = begin + 1;
      while (end < thermal_obs_.size() && thermal_obs_[end].cell == thermal_obs_[begin].cell) ++end;
      updateThermal(&thermal_obs_[begin], end - begin);
      changed_.push_back(thermal_obs_[begin].cell);
      ++stats.thermal_cells;
      begin = end;
    }
  }
  // One order whatever the threads (the per-thread lists depend on the partition).
  std::sort(changed_.begin(), changed_.end());
  changed_.erase(std::unique(changed_.begin(), changed_.end()), changed_.end());
  checkBudget();
  return stats;
}

bool VoxelMap::associateFirstOccupied(const CameraFrame& thermal, int j) {
  // Trace pixel j's beam to the thermal camera's max range; the first cell known and above the
  // occupied threshold takes the reading with its p(o) of now.
  const Vec3 o_th = thermal.T_world_cam.translation();
  const Vec3 ray = thermal.T_world_cam.linear() * thermal_rays_cam_[static_cast<std::size_t>(j)];
  const Vec3 end = o_th + thermal.max_range * ray;
  std::int64_t found = -1;
  float found_log_odds = 0.0f;
  Vec3i found_cell = Vec3i::Zero();
  const double min_range = thermal.min_range;
  const CellBlocks& bl = blocks_;
  traverseCursor(
      geometry_, o_th, end,
      [&bl](const Vec3i& c, const int unit[3]) { return bl.stepper(c, unit); },
      [&](const BlockCell& c, double, double t1) {
        if (t1 < min_range) return true;
        const CellBlock* blk = bl.block(c.block);
        const int o = c.offset();
        if (!(blk->flags[o] & kKnown) || !(blk->log_odds[o] > occupied_log_odds_)) return true;
        // Known: the block is allocated, its origin set.
        found_cell = blk->cellAt(o);
        found = geometry_.index(found_cell);
        found_log_odds = blk->log_odds[o];
        return false;
      });
  if (found < 0) return false;
  const double r = (geometry_.center(found_cell) - o_th).norm();
  thermal_obs_.push_back({found, j, 2, thermal.values[static_cast<std::size_t>(j)],
                          static_cast<float>(r),
                          static_cast<float>(probabilityFromLogOdds(found_log_odds))});
  return true;
}

void VoxelMap::updateThermal(const ThermalObservation* obs, std::size_t n) {
  // Case 1 observations come first after sorting; when a cell has both, only case 1 (the
  // same-frame depth association) is used. Several pixels on one cell are averaged into one
  // observation with the mean of their sigma_r^2.
  const int kind = obs[0].kind;
  double s_sum = 0.0, r2_sum = 0.0;
  std::size_t m = 0;
  const std::int64_t i = obs[0].cell;
  for (std::size_t q = 0; q < n && obs[q].kind == kind; ++q, ++m) {
    // Case 1 uses p(o|z) after this frame's update, case 2 p(o) of frames up to t-1.
    const double p = kind == 1 ? probability(i) : obs[q].p_occupied;
    s_sum += obs[q].value;
    r2_sum += thermalMeasurementVariance(p, obs[q].range_m);
  }
  const double s = s_sum / static_cast<double>(m);
  const double sigma_r2 = r2_sum / static_cast<double>(m);

  const Vec3i c = blocks_.coords(i);
  CellBlock* const blk = blocks_.touch(blocks_.blockOf(c.x(), c.y(), c.z()));
  const int o = CellBlock::offset(c.x(), c.y(), c.z());
  float& mean = blk->thermal_mean[o];
  float& var = blk->thermal_var[o];
  const std::int64_t before = thermalQuanta(var);
  const double var_pred = static_cast<double>(var) + config_.thermal_process_noise;
  const double g = var_pred / (var_pred + sigma_r2);  // eq. (4)
  if (blk->flags[o] & kTemperature) {
    mean = static_cast<float>(mean + g * (s - mean));  // eq. (5)
  } else {
    mean = static_cast<float>(s);  // s_hat initialised by the first observation (Sect. II-C)
    blk->flags[o] |= kTemperature;
  }
  var = static_cast<float>((1.0 - g) * var_pred);  // eq. (6)
  thermal_entropy_q_ += thermalQuanta(var) - before;
}

std::int64_t VoxelMap::markFree(const Vec3& center, const Vec3& semi_axes, FreeCells which) {
  const Vec3i lo = geometry_.cellOf(center - semi_axes).cwiseMax(Vec3i::Zero());
  const Vec3i hi = geometry_.cellOf(center + semi_axes).cwiseMin(geometry_.dims - Vec3i::Ones());
  const double half = 0.5 * geometry_.resolution;
  std::int64_t marked = 0, spatial_delta = 0;
  changed_.clear();
  ++change_sets_;
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const std::int64_t b = blocks_.blockOf(x, y, z);
        const int o = CellBlock::offset(x, y, z);
        if (blocks_.block(b)->flags[o] & kKnown) continue;
        // Overlapping: the cell's closest point to the centre is inside the ellipsoid;
        // contained: its farthest point (a corner) is.
        const Vec3 c = geometry_.center(Vec3i(x, y, z));
        const Vec3 off = (c - center).cwiseAbs();
        const Vec3 q = which == FreeCells::kOverlapping
                           ? Vec3((off - Vec3::Constant(half)).cwiseMax(Vec3::Zero()))
                           : Vec3(off + Vec3::Constant(half));
        const double s = q.cwiseQuotient(semi_axes).squaredNorm();
        if (which == FreeCells::kOverlapping ? s >= 1.0 : s > 1.0) continue;
        CellBlock* const blk = blocks_.touch(b);
        blk->flags[o] |= kKnown;
        float& l = blk->log_odds[o];
        const std::int64_t before = spatialQuantaMemo(l);
        l = std::clamp(l + (miss_ - l0_), lmin_, lmax_);
        spatial_delta += spatialQuantaMemo(l) - before;
        changed_.push_back(geometry_.index(x, y, z));  // became known (z, y, x order: sorted)
        ++marked;
      }
    }
  }
  spatial_entropy_q_ += spatial_delta;
  checkBudget();
  return marked;
}

}  // namespace mmx
