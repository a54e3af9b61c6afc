#include "mmx/info/view_gain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace mmx {
namespace {

// Camera-frame unit rays of every stride-th pixel per axis, centred in each stride block.
std::vector<Vec3> stridedRays(const PinholeModel& m, int stride) {
  std::vector<Vec3> rays;
  const int off = (stride - 1) / 2;
  for (int v = std::min(off, m.height - 1); v < m.height; v += stride)
    for (int u = std::min(off, m.width - 1); u < m.width; u += stride) rays.push_back(m.ray(u, v));
  return rays;
}

// A cell as the gain prediction follows it through traverseCursor (grid.hpp): its block,
// its offset in the block, and its flat index only if kIndex (the count-once marks). A step
// moves the offset by 1, 8 or 64 and changes block only when it leaves the block's 8 cells on
// that axis, so the loop carries no block lookup per cell and few live variables (the beams
// of a plan cross ~10^6 cells).
struct ViewCell {
  const CellBlock* blk;
  int off;
  std::int64_t block_id;
  std::int64_t index;
};

template <bool kIndex>
struct ViewStepper {
  const CellBlocks* cells;
  ViewCell start;
  std::int64_t stride[3], block_stride[3];
  // Within the block the offset moves by off_step; from the last cell of the block on this
  // axis (local coordinate `edge`) to the first of the next block by off_wrap.
  int off_step[3], off_wrap[3], edge[3];

  ViewStepper(const GridGeometry& g, const CellBlocks& c, const Vec3i& cell, const int unit[3])
      : cells(&c) {
    start.block_id = c.blockOf(cell.x(), cell.y(), cell.z());
    start.blk = c.block(start.block_id);
    start.off = CellBlock::offset(cell.x(), cell.y(), cell.z());
    start.index = kIndex ? g.index(cell) : 0;
    const Vec3i& bd = c.blockDims();
    const std::int64_t axis_stride[3] = {1, g.dims.x(),
                                         static_cast<std::int64_t>(g.dims.x()) * g.dims.y()};
    const std::int64_t block_axis_stride[3] = {1, bd.x(),
                                               static_cast<std::int64_t>(bd.x()) * bd.y()};
    for (int i = 0; i < 3; ++i) {
      const int shift = i * CellBlock::kShift;
      stride[i] = unit[i] * axis_stride[i];
      block_stride[i] = unit[i] * block_axis_stride[i];
      off_step[i] = unit[i] * (1 << shift);
      off_wrap[i] = -unit[i] * (CellBlock::kMask << shift);
      edge[i] = unit[i] > 0 ? CellBlock::kMask : 0;
    }
  }
  ViewCell first() const { return start; }
  template <int A>
  void step(ViewCell& c) const {
    constexpr int kShiftA = A * CellBlock::kShift;
    if (((c.off >> kShiftA) & CellBlock::kMask) == edge[A]) {
      c.off += off_wrap[A];
      c.block_id += block_stride[A];
      c.blk = cells->block(c.block_id);
    } else {
      c.off += off_step[A];
    }
    if constexpr (kIndex) c.index += stride[A];
  }
};

// traverseCursor over ViewCells: fn(const ViewCell&, double t0, double t1).
template <bool kIndex, class Fn>
void traverseViewCells(const GridGeometry& g, const CellBlocks& cells, const Vec3& a, const Vec3& b,
                       Fn&& fn) {
  traverseCursor(
      g, a, b,
      [&](const Vec3i& c, const int unit[3]) { return ViewStepper<kIndex>(g, cells, c, unit); },
      std::forward<Fn>(fn));
}

}  // namespace

double predictedProbability(const MapView& map, std::int64_t i) {
  int o;
  const CellBlock* b = map.cells->cell(i, o);
  const float l = b->log_odds[o];
  if (l <= map.saturated_free_log_odds && (b->flags[o] & map.known_flag)) return 0.0;
  return 1.0 - 1.0 / (1.0 + std::exp(static_cast<double>(l)));  // eq. (2)
}

void CellSet::clear() {
  size_ = 0;
  if (++current_ == 0) {  // generations wrapped: forget every slot once
    std::fill(gen_.begin(), gen_.end(), 0u);
    current_ = 1;
  }
}

void CellSet::insert(std::int64_t i) {
  if (2 * (size_ + 1) > key_.size()) grow();
  for (std::size_t s = slot(i);; s = (s + 1) & mask_) {
    if (gen_[s] != current_) {
      gen_[s] = current_;
      key_[s] = i;
      ++size_;
      return;
    }
    if (key_[s] == i) return;
  }
}

void CellSet::grow() {
  std::vector<std::int64_t> live;
  live.reserve(size_);
  for (std::size_t s = 0; s < key_.size(); ++s)
    if (gen_[s] == current_) live.push_back(key_[s]);
  const std::size_t cap = std::max<std::size_t>(1024, 2 * key_.size());
  key_.assign(cap, 0);
  gen_.assign(cap, 0);
  current_ = 1;
  mask_ = cap - 1;
  shift_ = 64;
  for (std::size_t c = cap; c > 1; c >>= 1) --shift_;
  size_ = 0;
  for (const std::int64_t i : live) insert(i);
}

ViewGain::ViewGain(const ViewGainConfig& config, const CameraConfig& tof,
                   const CameraConfig& thermal)
    : config_(config),
      tof_(tof),
      thermal_(thermal),
      tof_model_(pinholeFromConfig(tof)),
      thermal_model_(pinholeFromConfig(thermal)),
      T_body_tof_(bodyToCamera(tof)),
      T_body_thermal_(bodyToCamera(thermal)) {
  const int stride = std::max(1, config.beam_stride);
  tof_rays_ = stridedRays(tof_model_, stride);
  thermal_rays_ = stridedRays(thermal_model_, stride);
  // A pinhole pixel at angle theta off the axis spans cos^3(theta) / (fx fy) steradians;
  // its angular size is the root of that.
  for (const Vec3& r : thermal_rays_)
    thermal_pixel_angle_.push_back(
        std::sqrt(r.z() * r.z() * r.z() / (thermal_model_.fx * thermal_model_.fy)));
  tof_scale_ = static_cast<double>(tof_model_.numPixels()) / tof_rays_.size();
  thermal_scale_ = static_cast<double>(thermal_model_.numPixels()) / thermal_rays_.size();
}

double ViewGain::tofBeam(const MapView& map, const Vec3& o, const Vec3& d, ViewScratch& s,
                         ViewMarks* marks) const {
  const double r0 = tof_.min_range;
  const double stop = config_.stop_probability;
  // At most 3 + sqrt(3) L / resolution cells on a segment of length L: size the scratch once
  // and write by index (no push_back in the hot loop).
  const std::size_t n_max = static_cast<std::size_t>(
      5.0 + 1.7320508075688772 * (tof_.max_range - r0) * map.geometry.inv_resolution);
  if (s.p.size() < n_max) {
    s.p.resize(n_max);
    s.mu.resize(n_max);
    s.sigma.resize(n_max);
  }
  int n = 0;
  double* p_out = s.p.data();
  double* mu_out = s.mu.data();
  double* sigma_out = s.sigma.data();
  // Gather the cells up to max range, stopping after the first near-certain one (the cells
  // behind it cancel out of the CSQMI ratio, MODEL.md sect. 2). One block lookup per block
  // crossed (traverseViewCells); p(o) through the memo (no per-plan pass over the map). The loop
  // is compiled twice, with and without count-once marks, so that the common path (sum) carries no
  // per-cell test of them and keeps its state in registers.
  const CellBlocks& cells = *map.cells;
  const float saturated = map.saturated_free_log_odds;
  const std::uint8_t known = map.known_flag;
  const Vec3 a = o + r0 * d, b = o + tof_.max_range * d;
  auto gather = [&](auto with_marks) {
    constexpr bool kMarks = decltype(with_marks)::value;
    traverseViewCells<kMarks>(
        map.geometry, cells, a, b, [&](const ViewCell& c, double t0, double t1) {
          const CellBlock* blk = c.blk;
          const int off = c.off;
          const std::int64_t index = c.index;
          const float l = blk->log_odds[off];
          double p = l <= saturated && (blk->flags[off] & known) ? 0.0 : s.probability(l);
          // Count-once: a cell seen by an earlier view of the candidate is predicted known:
          // free unless it was likely occupied.
          if constexpr (kMarks) {
            if (marks->occupancy.contains(index)) p = p > 0.5 ? 1.0 : 0.0;
          }
          // A certainly free cell is no event and leaves every product unchanged (q = 1,
          // (1 - p)^2 / q = 1): dropping it is exact and keeps explored space cheap.
          if (p == 0.0) return true;
          const double mu = r0 + 0.5 * (t0 + t1);
          p_out[n] = p;
          mu_out[n] = mu;
          sigma_out[n] = tof_.noise_sigma0 + tof_.noise_sigma_per_m * mu;
          ++n;
          if constexpr (kMarks) s.seen_occupancy.push_back(index);
          return p < stop;
        });
  };
  if (marks)
    gather(std::true_type{});
  else
    gather(std::false_type{});
  if (n == 0) return 0.0;
  CsqmiBeam beam;
  beam.p = p_out;
  beam.mu = mu_out;
  beam.sigma = sigma_out;
  beam.n = n;
  // The no-hit event (sensor reports max range) goes after the cells, read in place.
  mu_out[n] = std::max(tof_.max_range, mu_out[n - 1]);
  sigma_out[n] = tof_.noise_sigma0 + tof_.noise_sigma_per_m * mu_out[n];
  beam.nohit_in_arrays = true;
  return csqmiBeam(beam, config_.truncation_sigmas, s.csqmi);
}

void ViewGain::thermalBeam(const MapView& map, const Vec3& o, const Vec3& d, double pixel_angle,
                           const Isometry3& T_cam_world_tof, ViewScratch& s, ViewMarks* marks,
                           GainTerms& out) const {
  const double r0 = thermal_.min_range;
  // Sized once for the longest segment (as in tofBeam) and written by index.
  const std::size_t n_max = static_cast<std::size_t>(
      5.0 + 1.7320508075688772 * (thermal_.max_range - r0) * map.geometry.inv_resolution);
  if (s.p.size() < n_max) s.p.resize(n_max);
  if (s.var.size() < n_max) {
    s.var.resize(n_max);
    s.range.resize(n_max);
    s.weight.resize(n_max);
    s.flags.resize(n_max);
  }
  if (marks && s.cells.size() < n_max) s.cells.resize(n_max);
  double* p_out = s.p.data();
  double* var_out = s.var.data();
  double* range_out = s.range.data();
  double* weight_out = s.weight.data();
  std::uint8_t* flags_out = s.flags.data();
  std::int64_t* cells_out = s.cells.data();
  int n = 0;
  // Per cell: of the pixels this beam stands for, the share that sees a cell of its own at
  // range r. The map fuses all pixels on one cell into one update per frame. An image row of
  // W pixels of footprint l = r * angle on a surface meets about W l / res + 1 cells, so each
  // pixel min(1, l / res + 1 / W) of one; the same down a column.
  const bool per_cell = config_.thermal_pixels == ThermalPixels::kPerCell;
  const double len_per_r = pixel_angle * map.geometry.inv_resolution;
  const double edge_u = 1.0 / thermal_model_.width, edge_v = 1.0 / thermal_model_.height;
  const bool cmi = config_.strategy == Strategy::kCmiMi;
  const double stop = config_.stop_probability;
  const CellBlocks& cells = *map.cells;
  const Vec3 a = o + r0 * d, b = o + thermal_.max_range * d;
  // Compiled with and without count-once marks, as in tofBeam.
  auto gather = [&](auto with_marks) {
    constexpr bool kMarks = decltype(with_marks)::value;
    traverseViewCells<kMarks>(
        map.geometry, cells, a, b, [&](const ViewCell& c, double t0, double t1) {
          const CellBlock* blk = c.blk;
          const int off = c.off;
          const std::int64_t index = c.index;
          const float l = blk->log_odds[off];
          const bool is_known = blk->flags[off] & map.known_flag;
          double p = l <= map.saturated_free_log_odds && is_known ? 0.0 : s.probability(l);
          const bool known_occupied = is_known && l > map.occupied_log_odds;
          if constexpr (kMarks) {
            if (marks->occupancy.contains(index)) p = p > 0.5 ? 1.0 : 0.0;
          }
          if (p == 0.0) return true;  // no event, no factor: exact to drop (see tofBeam)
          double var = blk->thermal_var[off];
          if constexpr (kMarks) {
            if (marks->thermal.contains(index)) var = 0.0;  // already credited
          }
          const double range = r0 + 0.5 * (t0 + t1);
          std::uint8_t f = known_occupied ? kCellKnownOccupied : 0;
          if (cmi) {
            // Case 1 needs the ToF camera of the same view to see this point (Sect. III-B (1)).
            const Vec3 p_tof = T_cam_world_tof * (o + range * d);
            int u, v;
            const double r_tof = p_tof.norm();
            if (tof_model_.project(p_tof, u, v) && r_tof >= tof_.min_range &&
                r_tof <= tof_.max_range)
              f |= kCellTofCovered;
          }
          p_out[n] = p;
          var_out[n] = var;
          range_out[n] = range;
          weight_out[n] = per_cell ? std::min(1.0, range * len_per_r + edge_u) *
                                         std::min(1.0, range * len_per_r + edge_v)
                                   : 1.0;
          flags_out[n] = f;
          if constexpr (kMarks) cells_out[n] = index;
          ++n;
          // mi_mi only ever uses the first known-occupied cell.
          return cmi ? p < stop : !known_occupied;
        });
  };
  if (marks)
    gather(std::true_type{});
  else
    gather(std::false_type{});
  if (n == 0) return;
  ThermalBeam beam;
  beam.p = p_out;
  beam.var = var_out;
  beam.range = range_out;
  beam.flags = flags_out;
  beam.weight = weight_out;
  beam.n = n;
  if (cmi) {
    const CmiTerms t = cmiBeam(beam, config_.thermal);
    out.m_z_given_o += t.m_z_given_o;
    out.m_o_given_z += t.m_o_given_z;
  } else {
    out.thermal_mi += thermalMiBeam(beam, config_.thermal);
  }
  if (marks) {
    // Count-once, thermal: mi_mi credits the one cell it scores, cmi_mi every event's cell.
    if (cmi) {
      s.seen_thermal.insert(s.seen_thermal.end(), cells_out, cells_out + n);
    } else if (flags_out[n - 1] & kCellKnownOccupied) {
      s.seen_thermal.push_back(cells_out[n - 1]);
    }
  }
}

bool ViewGain::inView(const Isometry3& T_world_body, const Vec3& point, bool thermal) const {
  const CameraConfig& c = thermal ? thermal_ : tof_;
  const Vec3 p = (T_world_body * (thermal ? T_body_thermal_ : T_body_tof_)).inverse() * point;
  int u, v;
  const double r = p.norm();
  return (thermal ? thermal_model_ : tof_model_).project(p, u, v) && r >= c.min_range &&
         r <= c.max_range;
}

GainTerms ViewGain::score(const MapView& map, const Isometry3& T_world_body, ViewScratch& s,
                          ViewMarks* marks) const {
  GainTerms g;
  if (marks) {
    s.seen_occupancy.clear();
    s.seen_thermal.clear();
  }
  const Isometry3 T_world_tof = T_world_body * T_body_tof_;
  const Vec3 o_tof = T_world_tof.translation();
  const Mat3 R_tof = T_world_tof.linear();
  double occupancy = 0.0;
  for (const Vec3& ray : tof_rays_) occupancy += tofBeam(map, o_tof, R_tof * ray, s, marks);
  g.occupancy = occupancy * tof_scale_;

  if (config_.strategy != Strategy::kMi) {
    const Isometry3 T_world_thermal = T_world_body * T_body_thermal_;
    const Isometry3 T_cam_world_tof = T_world_tof.inverse();
    const Vec3 o_th = T_world_thermal.translation();
    const Mat3 R_th = T_world_thermal.linear();
    GainTerms th;
    for (std::size_t b = 0; b < thermal_rays_.size(); ++b)
      thermalBeam(map, o_th, R_th * thermal_rays_[b], thermal_pixel_angle_[b], T_cam_world_tof, s,
                  marks, th);
    g.thermal_mi = th.thermal_mi * thermal_scale_;
    g.m_z_given_o = th.m_z_given_o * thermal_scale_;
    g.m_o_given_z = th.m_o_given_z * thermal_scale_;
  }
  if (marks) {
    for (std::int64_t i : s.seen_occupancy) marks->occupancy.insert(i);
    for (std::int64_t i : s.seen_thermal) marks->thermal.insert(i);
  }
  return g;
}

}  // namespace mmx
