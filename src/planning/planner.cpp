#include "mmx/planning/planner.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace mmx {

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
  return v;
}

Planner::Planner(const PlannerConfig& config, const CameraConfig& tof, const CameraConfig& thermal,
                 const ThermalModel& thermal_noise)
    : config_(config), view_gain_(viewGainConfig(config, thermal_noise), tof, thermal) {}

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

  const int n_threads = omp_get_max_threads();
  std::vector<ViewScratch> scratch(static_cast<std::size_t>(n_threads));
  const double weight = static_cast<double>(std::max(1, c.view_weight));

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
          view_gain_.score(map, c.views[static_cast<std::size_t>(v)],
                           scratch[static_cast<std::size_t>(omp_get_thread_num())]);
    }
    out.views_scored = n_jobs;
    std::vector<GainTerms> edge_gain(static_cast<std::size_t>(n_edges));
    for (int e = 0; e < n_edges; ++e) {
      GainTerms g;
      for (int v = c.view_begin[static_cast<std::size_t>(e)];
           v < c.view_begin[static_cast<std::size_t>(e) + 1]; ++v)
        g += view_gain[static_cast<std::size_t>(v)];
      edge_gain[static_cast<std::size_t>(e)] = g.scaled(weight);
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
      out.candidates[static_cast<std::size_t>(k)].gain = g;
    }
  } else {
    // Count-once: each candidate scored serially by one thread, its views in time order,
    // marking the cells each view credits; in parallel over candidates.
    std::vector<ViewMarks> marks(static_cast<std::size_t>(n_threads));
    const int n_feasible = static_cast<int>(feasible_ids.size());
    std::vector<std::int64_t> views_per_candidate(static_cast<std::size_t>(n_feasible), 0);
#pragma omp parallel for schedule(dynamic, 1)
    for (int f = 0; f < n_feasible; ++f) {
      const int k = feasible_ids[static_cast<std::size_t>(f)];
      const std::size_t t = static_cast<std::size_t>(omp_get_thread_num());
      ViewMarks& m = marks[t];
      m.reset(map.geometry.numCells());
      std::vector<int> chain;
      for (int e = c.candidate_end_edge[static_cast<std::size_t>(k)]; e >= 0;
           e = c.edge_parent[static_cast<std::size_t>(e)])
        chain.push_back(e);
      GainTerms g;
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        for (int v = c.view_begin[static_cast<std::size_t>(*it)];
             v < c.view_begin[static_cast<std::size_t>(*it) + 1]; ++v) {
          g += view_gain_.score(map, c.views[static_cast<std::size_t>(v)], scratch[t], &m);
          ++views_per_candidate[static_cast<std::size_t>(f)];
        }
      }
      out.candidates[static_cast<std::size_t>(k)].gain = g.scaled(weight);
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
