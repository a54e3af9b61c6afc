#include "mmx/planning/planner.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace mmx {

namespace {

// Scratch of the gain prediction, one per OS thread and kept across plans: no allocation per
// plan, no lock, and no shared mutable state in a const member (a thread scores one view at a
// time). Its contents never change a result (buffers and a memo of a pure function).
ViewScratch& threadScratch() {
  thread_local ViewScratch scratch;
  return scratch;
}

ViewMarks& threadMarks() {
  thread_local ViewMarks marks;
  return marks;
}

}  // namespace

ViewGainConfig viewGainConfig(const PlannerConfig& c, const ThermalModel& thermal_noise) {
  ViewGainConfig v;
  v.strategy = c.strategy;
  v.beam_stride = c.beam_stride;
  v.truncation_sigmas = c.truncation_sigmas;
  v.stop_probability = c.stop_probability;
  v.thermal = thermal_noise;
  v.thermal.reading = c.cmi_reading;
  v.thermal.clamp_negative = c.clamp_negative;
  v.thermal.mi_form = c.thermal_mi;
  v.thermal_pixels = c.thermal_pixels;
  return v;
}

ThermalModel thermalModelFromMap(const MapConfig& mc) {
  ThermalModel m;
  m.noise = mc.thermal_noise;
  m.noise_sigma0 = mc.thermal_noise_sigma0;
  m.noise_sigma_per_m = mc.thermal_noise_sigma_per_m;
  m.min_noise_variance = mc.thermal_min_variance;
  // The map's hit update l + hit - l0 is eq. (8) with delta_o = sigmoid(hit - l0).
  m.delta_occupied = 1.0 / (1.0 + std::exp(-(mc.log_odds_hit - mc.log_odds_prior)));
  m.p_max = probabilityFromLogOdds(mc.log_odds_max);
  return m;
}

Planner::Planner(const PlannerConfig& config, const CameraConfig& tof, const CameraConfig& thermal,
                 const ThermalModel& thermal_noise)
    : config_(config),
      view_gain_(viewGainConfig(config, thermal_noise), tof, thermal),
      frame_rate_hz_(tof.rate_hz) {}

Planner::Planner(const PlannerConfig& config, const CameraConfig& tof, const CameraConfig& thermal,
                 const MapConfig& map_config)
    : Planner(config, tof, thermal, thermalModelFromMap(map_config)) {}

MapView Planner::mapView(const VoxelMap& map) const {
  MapView v;
  v.geometry = map.geometry();
  v.cells = &map.blocks();
  v.known_flag = VoxelMap::kKnown;
  v.occupied_log_odds = map.occupiedLogOdds();
  if (config_.saturated_free_certain)
    v.saturated_free_log_odds = static_cast<float>(map.config().log_odds_min) + 1e-4f;
  return v;
}

CandidateViews Planner::candidateViews(const CandidateSet& set,
                                       const std::vector<std::uint8_t>& candidate_ok) const {
  CandidateViews c;
  const int stride = std::max(1, config_.view_stride);
  c.view_begin.push_back(0);
  for (const LatticeEdge& e : set.edges) {
    c.edge_parent.push_back(e.parent);
    // The edge's frames k in [k0, k1] (times k / rate in (t_start, t_start + duration]) are
    // the same for every path through it (its t_start is fixed by the tree). Scoring m of its
    // n frames, each weighted n / m, keeps the frame count exact, so a stride never favours
    // durations that happen to be multiples of it.
    const long k0 = static_cast<long>(std::floor(e.t_start * frame_rate_hz_ + 1e-9)) + 1;
    const long k1 = static_cast<long>(std::floor((e.t_start + e.duration) * frame_rate_hz_ + 1e-9));
    const long n = k1 - k0 + 1;
    if (n > 0) {
      const long m = (n + stride - 1) / stride;
      for (long j = 0; j < m; ++j) {
        const long k = k0 + (2 * j + 1) * n / (2 * m);
        const FlatState s = e.piece.sample(k / frame_rate_hz_ - e.t_start);
        c.views.push_back(poseFromXyzYaw(s.p, s.yaw));
        c.view_weight.push_back(static_cast<double>(n) / static_cast<double>(m));
        c.view_time.push_back(k / frame_rate_hz_);
      }
    }
    c.view_begin.push_back(static_cast<int>(c.views.size()));
  }
  for (std::size_t k = 0; k < set.candidates.size(); ++k) {
    c.candidate_end_edge.push_back(set.candidates[k].end_edge);
    c.candidate_duration.push_back(set.candidates[k].duration);
    c.feasible.push_back(k < candidate_ok.size() ? candidate_ok[k] : 0);
  }
  return c;
}

PlanResult Planner::plan(const VoxelMap& map, const CandidateSet& set,
                         const std::vector<std::uint8_t>& candidate_ok) const {
  PlanResult r;
  r.selection = select(mapView(map), candidateViews(set, candidate_ok));
  if (r.selection.chosen >= 0) {
    r.trajectory = set.trajectory(r.selection.chosen);
    r.hover = set.candidates[static_cast<std::size_t>(r.selection.chosen)].hover;
  }
  return r;
}

Selection Planner::select(const MapView& map, const CandidateViews& c) const {
  Selection out;
  const int n_edges = c.numEdges();
  const int n_cand = c.numCandidates();
  out.num_candidates = n_cand;
  out.candidates.resize(static_cast<std::size_t>(n_cand));

  // Edges some feasible candidate runs through: only their views are scored.
  std::vector<std::uint8_t> needed(static_cast<std::size_t>(n_edges), 0);
  std::vector<int> feasible_ids;
  for (int k = 0; k < n_cand; ++k) {
    if (!c.feasible[static_cast<std::size_t>(k)]) continue;
    feasible_ids.push_back(k);
    for (int e = c.candidate_end_edge[static_cast<std::size_t>(k)]; e >= 0;
         e = c.edge_parent[static_cast<std::size_t>(e)])
      needed[static_cast<std::size_t>(e)] = 1;
  }
  out.num_feasible = static_cast<int>(feasible_ids.size());
  if (feasible_ids.empty()) return out;

  const bool weighted = !c.view_weight.empty();
  auto weight = [&](int v) { return weighted ? c.view_weight[static_cast<std::size_t>(v)] : 1.0; };
  const bool timed = !c.view_time.empty();
  auto viewTime = [&](int v) { return c.view_time[static_cast<std::size_t>(v)]; };

  if (config_.overlap == OverlapPolicy::kSum) {
    // Every needed view scored once, in parallel; then summed per edge and along chains in
    // index order, so the sums do not depend on the thread count.
    std::vector<int> jobs;
    for (int e = 0; e < n_edges; ++e)
      if (needed[static_cast<std::size_t>(e)])
        for (int v = c.view_begin[static_cast<std::size_t>(e)];
             v < c.view_begin[static_cast<std::size_t>(e) + 1]; ++v)
          jobs.push_back(v);
    std::vector<GainTerms> view_gain(c.views.size());
    const int n_jobs = static_cast<int>(jobs.size());
#pragma omp parallel for schedule(dynamic, 1)
    for (int j = 0; j < n_jobs; ++j) {
      const int v = jobs[static_cast<std::size_t>(j)];
      view_gain[static_cast<std::size_t>(v)] =
          view_gain_.score(map, c.views[static_cast<std::size_t>(v)], threadScratch());
    }
    out.views_scored = n_jobs;
    std::vector<GainTerms> edge_gain(static_cast<std::size_t>(n_edges));
    for (int e = 0; e < n_edges; ++e) {
      GainTerms g;
      for (int v = c.view_begin[static_cast<std::size_t>(e)];
           v < c.view_begin[static_cast<std::size_t>(e) + 1]; ++v)
        g += view_gain[static_cast<std::size_t>(v)].scaled(weight(v));
      edge_gain[static_cast<std::size_t>(e)] = g;
    }
    std::vector<int> chain;
    for (int k : feasible_ids) {
      chain.clear();
      for (int e = c.candidate_end_edge[static_cast<std::size_t>(k)]; e >= 0;
           e = c.edge_parent[static_cast<std::size_t>(e)])
        chain.push_back(e);
      GainTerms g;
      for (auto it = chain.rbegin(); it != chain.rend(); ++it)
        g += edge_gain[static_cast<std::size_t>(*it)];
      CandidateScore& score = out.candidates[static_cast<std::size_t>(k)];
      score.gain = g;
      if (!timed) continue;
      for (auto it = chain.rbegin(); it != chain.rend(); ++it)
        for (int v = c.view_begin[static_cast<std::size_t>(*it)];
             v < c.view_begin[static_cast<std::size_t>(*it) + 1]; ++v)
          score.views.push_back(
              {viewTime(v), view_gain[static_cast<std::size_t>(v)].scaled(weight(v))});
    }
  } else {
    // Count-once: each candidate scored serially by one thread, its views in time order,
    // marking the cells each view credits; in parallel over candidates.
    const int n_feasible = static_cast<int>(feasible_ids.size());
    std::vector<std::int64_t> views_per_candidate(static_cast<std::size_t>(n_feasible), 0);
#pragma omp parallel for schedule(dynamic, 1)
    for (int f = 0; f < n_feasible; ++f) {
      const int k = feasible_ids[static_cast<std::size_t>(f)];
      ViewScratch& scratch = threadScratch();
      ViewMarks& m = threadMarks();
      m.reset();
      std::vector<int> chain;
      for (int e = c.candidate_end_edge[static_cast<std::size_t>(k)]; e >= 0;
           e = c.edge_parent[static_cast<std::size_t>(e)])
        chain.push_back(e);
      CandidateScore& score = out.candidates[static_cast<std::size_t>(k)];
      GainTerms g;
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        for (int v = c.view_begin[static_cast<std::size_t>(*it)];
             v < c.view_begin[static_cast<std::size_t>(*it) + 1]; ++v) {
          const GainTerms view =
              view_gain_.score(map, c.views[static_cast<std::size_t>(v)], scratch, &m)
                  .scaled(weight(v));
          g += view;
          if (timed) score.views.push_back({viewTime(v), view});
          ++views_per_candidate[static_cast<std::size_t>(f)];
        }
      }
      score.gain = g;
    }
    for (std::int64_t n : views_per_candidate) out.views_scored += n;
  }

  // Sect. III-D: argmax_u gain(u) / D(u) over U_feasible; strict '>' keeps the lowest index.
  for (int k : feasible_ids) {
    CandidateScore& s = out.candidates[static_cast<std::size_t>(k)];
    s.feasible = true;
    const double d = c.candidate_duration[static_cast<std::size_t>(k)];
    s.rate = d > 0.0 ? s.gain.total(config_.strategy) / d : 0.0;
    if (out.chosen < 0 || s.rate > out.rate) {
      out.chosen = k;
      out.rate = s.rate;
    }
  }
  out.gain = out.candidates[static_cast<std::size_t>(out.chosen)].gain;
  out.duration = c.candidate_duration[static_cast<std::size_t>(out.chosen)];
  return out;
}

}  // namespace mmx
