#include "mmx/planning/lattice.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "mmx/common/random.hpp"

namespace mmx {
namespace {

constexpr double kKeyQuantum = 1e-6;  // m and rad

struct KeyHash {
  std::size_t operator()(const Lattice::StateKey& k) const {
    std::uint64_t h = mix64(static_cast<std::uint64_t>(k.x));
    h = mix64(h ^ static_cast<std::uint64_t>(k.y));
    h = mix64(h ^ static_cast<std::uint64_t>(k.z));
    h = mix64(h ^ static_cast<std::uint64_t>(k.yaw));
    return static_cast<std::size_t>(mix64(h ^ static_cast<std::uint64_t>(k.speed)));
  }
};

// Yaw wrapped to [-pi, pi), with values within 1e-9 of +pi mapped to -pi so that the two
// ends of the circle give one key.
double wrapYaw(double yaw) {
  double w = yaw - 2.0 * kPi * std::floor((yaw + kPi) / (2.0 * kPi));
  if (w >= kPi - 1e-9) w -= 2.0 * kPi;
  return w;
}

FlatState latticeState(const Vec3& p, double yaw, double speed) {
  FlatState s;
  s.p = p;
  s.yaw = yaw;
  s.v = speed * Vec3(std::cos(yaw), std::sin(yaw), 0.0);
  return s;
}

// A (state, depth) node of the unpruned graph.
struct GraphNode {
  Vec3 p;
  double yaw;
  double cos_yaw, sin_yaw;
  int speed;
  int depth;
  double cost;
  int parent;     // node index, -1 = root
  int primitive;  // primitive that reaches this node from its parent
};

}  // namespace

Lattice::StateKey Lattice::keyOf(const Vec3& p, double yaw, int speed) {
  StateKey k;
  k.x = std::llround(p.x() / kKeyQuantum);
  k.y = std::llround(p.y() / kKeyQuantum);
  k.z = std::llround(p.z() / kKeyQuantum);
  k.yaw = std::llround(wrapYaw(yaw) / kKeyQuantum);
  k.speed = speed;
  return k;
}

Lattice::Lattice(const LatticeConfig& config, const std::function<bool(const Vec3&)>& seen)
    : config_(config) {
  const auto& speeds = config_.speed_values;
  const int num_speeds = static_cast<int>(speeds.size());
  // Dictionary: every start speed to every end state of Table I, except the start itself.
  for (int s0 = 0; s0 < num_speeds; ++s0) {
    for (double x : config_.x_values)
      for (double y : config_.y_values)
        for (double z : config_.z_values)
          for (double yaw : config_.yaw_values)
            for (int s1 = 0; s1 < num_speeds; ++s1) {
              const Vec3 p(x, y, z);
              if (keyOf(p, yaw, s1) == keyOf(Vec3::Zero(), 0.0, s0)) continue;
              BoundaryConditions bc;
              bc.start = latticeState(Vec3::Zero(), 0.0, speeds[static_cast<size_t>(s0)]);
              bc.end = latticeState(p, yaw, speeds[static_cast<size_t>(s1)]);
              Primitive prim;
              prim.start_speed = s0;
              prim.end_speed = s1;
              prim.end_p = p;
              prim.end_yaw = yaw;
              if (!solveMinimumDuration(bc, config_.limits, prim.piece))
                throw std::invalid_argument("lattice: no feasible duration for a primitive");
              prim.speed_limit = config_.limits.max_speed;
              // Where the ToF camera does not look (a steep descent, a sideways step), the
              // vehicle moves slowly enough to stop in a few centimetres.
              if (config_.blind_speed > 0.0 && seen &&
                  movesBlind(prim.piece, config_.blind_speed, seen)) {
                // A primitive that starts at a lattice speed in another direction may have no
                // smooth piece within blind_speed: the lowest limit above it (25 % steps) that
                // has one.
                MotionLimits slow = config_.limits;
                PolyPiece piece;
                for (slow.max_speed = config_.blind_speed;
                     slow.max_speed < config_.limits.max_speed; slow.max_speed *= 1.25)
                  if (solveMinimumDuration(bc, slow, piece)) {
                    prim.piece = piece;
                    prim.speed_limit = slow.max_speed;
                    break;
                  }
              }
              prim.duration = prim.piece.duration;
              prim.length = pieceLength(prim.piece);
              prim.max_speed = pieceMaxSpeed(prim.piece);
              prim.cost = config_.cost == LatticeCost::kTime
                              ? prim.duration
                              : pieceEnergy(prim.piece, config_.energy);
              primitives_.push_back(prim);
            }
  }
  for (int s0 = 0; s0 < num_speeds; ++s0) trees_.push_back(buildTree(s0));
  // The stop from a lattice state depends only on its speed: built once per speed.
  for (int s = 0; s < num_speeds; ++s) {
    const FlatState from = latticeState(Vec3::Zero(), 0.0, speeds[static_cast<size_t>(s)]);
    stops_.push_back(stopAndHoverPiece(from, config_.limits, config_.hover_duration));
    std::vector<Vec3> samples;
    if (speeds[static_cast<size_t>(s)] > 0.0)
      appendEdgeSamples(stops_.back(), pieceMaxSpeed(stops_.back()), config_.sample_spacing, false,
                        samples);
    stop_samples_.push_back(std::move(samples));
  }
}

void Lattice::addStops(CandidateSet& out) const {
  out.stop_samples.clear();
  for (LatticeEdge& e : out.edges) {
    e.stop_begin = e.stop_end = static_cast<int>(out.stop_samples.size());
    if (e.parent >= 0) continue;
    const auto s = static_cast<size_t>(e.end_speed);
    e.stop = stops_[s].transformed(e.end_p, e.end_yaw);
    const double c = std::cos(e.end_yaw), sn = std::sin(e.end_yaw);
    for (const Vec3& b : stop_samples_[s])
      out.stop_samples.push_back(e.end_p +
                                 Vec3(c * b.x() - sn * b.y(), sn * b.x() + c * b.y(), b.z()));
    e.stop_end = static_cast<int>(out.stop_samples.size());
  }
}

LatticeTree Lattice::buildTree(int start_speed) const {
  LatticeTree tree;
  tree.start_speed = start_speed;
  const StateKey root_key = keyOf(Vec3::Zero(), 0.0, start_speed);

  // Primitives grouped by start speed, in dictionary order.
  std::vector<std::vector<int>> by_speed(config_.speed_values.size());
  for (size_t i = 0; i < primitives_.size(); ++i)
    by_speed[static_cast<size_t>(primitives_[i].start_speed)].push_back(static_cast<int>(i));

  // Layered relaxation over (state, depth) nodes: layer k holds the cheapest path of
  // exactly k primitives to each state. Ties keep the first path found (dictionary order),
  // so the result is deterministic.
  std::vector<GraphNode> nodes;
  nodes.push_back({Vec3::Zero(), 0.0, 1.0, 0.0, start_speed, 0, 0.0, -1, -1});
  size_t layer_begin = 0, layer_end = 1;
  for (int k = 1; k <= config_.depth; ++k) {
    std::unordered_map<StateKey, int, KeyHash> layer;
    for (size_t n = layer_begin; n < layer_end; ++n) {
      const GraphNode parent = nodes[n];
      for (int pi : by_speed[static_cast<size_t>(parent.speed)]) {
        const Primitive& prim = primitives_[static_cast<size_t>(pi)];
        ++tree.graph_edges;
        // Compose: child = parent (+) primitive end, in the root frame.
        const Vec3 p(
            parent.p.x() + parent.cos_yaw * prim.end_p.x() - parent.sin_yaw * prim.end_p.y(),
            parent.p.y() + parent.sin_yaw * prim.end_p.x() + parent.cos_yaw * prim.end_p.y(),
            parent.p.z() + prim.end_p.z());
        const double yaw = parent.yaw + prim.end_yaw;
        const StateKey key = keyOf(p, yaw, prim.end_speed);
        if (key == root_key) continue;  // back at the start: never a candidate, never useful
        const double cost = parent.cost + prim.cost;
        auto it = layer.find(key);
        if (it == layer.end()) {
          layer.emplace(key, static_cast<int>(nodes.size()));
          nodes.push_back({p, yaw, std::cos(yaw), std::sin(yaw), prim.end_speed, k, cost,
                           static_cast<int>(n), pi});
        } else if (cost < nodes[static_cast<size_t>(it->second)].cost) {
          GraphNode& node = nodes[static_cast<size_t>(it->second)];
          node.p = p;
          node.yaw = yaw;
          node.cos_yaw = std::cos(yaw);
          node.sin_yaw = std::sin(yaw);
          node.cost = cost;
          node.parent = static_cast<int>(n);
          node.primitive = pi;
        }
      }
    }
    layer_begin = layer_end;
    layer_end = nodes.size();
  }
  tree.graph_nodes = static_cast<std::int64_t>(nodes.size()) - 1;

  // Cheapest node per distinct state over all depths (ties: the shallower path).
  std::unordered_map<StateKey, int, KeyHash> best;
  std::vector<int> best_order;  // first-seen order of the states, deterministic
  for (size_t n = 1; n < nodes.size(); ++n) {
    const GraphNode& node = nodes[n];
    const StateKey key = keyOf(node.p, node.yaw, node.speed);
    auto it = best.find(key);
    if (it == best.end()) {
      best.emplace(key, static_cast<int>(n));
      best_order.push_back(static_cast<int>(n));
    } else if (node.cost < nodes[static_cast<size_t>(it->second)].cost) {
      it->second = static_cast<int>(n);
    }
  }

  // Keep the kept nodes and their ancestors: these are the tree's edges.
  std::vector<char> needed(nodes.size(), 0);
  std::vector<char> is_end(nodes.size(), 0);
  for (int s : best_order) {
    const int n = best.at(keyOf(nodes[static_cast<size_t>(s)].p, nodes[static_cast<size_t>(s)].yaw,
                                nodes[static_cast<size_t>(s)].speed));
    is_end[static_cast<size_t>(n)] = 1;
    for (int a = n; a > 0 && !needed[static_cast<size_t>(a)];
         a = nodes[static_cast<size_t>(a)].parent)
      needed[static_cast<size_t>(a)] = 1;
  }
  // Nodes are stored layer by layer, so parents come first.
  std::vector<int> edge_of(nodes.size(), -1);
  for (size_t n = 1; n < nodes.size(); ++n) {
    if (!needed[n]) continue;
    const GraphNode& node = nodes[n];
    const Primitive& prim = primitives_[static_cast<size_t>(node.primitive)];
    LatticeEdge e;
    e.primitive = node.primitive;
    e.depth = node.depth;
    e.duration = prim.duration;
    e.cost = prim.cost;
    e.path_cost = node.cost;
    e.length = prim.length;
    e.end_p = node.p;
    e.end_yaw = node.yaw;
    e.end_speed = node.speed;
    if (node.parent > 0) {
      const GraphNode& parent = nodes[static_cast<size_t>(node.parent)];
      e.parent = edge_of[static_cast<size_t>(node.parent)];
      const LatticeEdge& pe = tree.edges[static_cast<size_t>(e.parent)];
      e.t_start = pe.t_start + pe.duration;
      e.piece = prim.piece.transformed(parent.p, parent.yaw);
    } else {
      e.piece = prim.piece;
    }
    e.sample_begin = static_cast<int>(tree.samples.size());
    appendEdgeSamples(e.piece, prim.max_speed, config_.sample_spacing, e.parent < 0, tree.samples);
    e.sample_end = static_cast<int>(tree.samples.size());
    edge_of[n] = static_cast<int>(tree.edges.size());
    tree.edges.push_back(e);
    if (is_end[n]) tree.candidates.push_back(edge_of[n]);
  }
  return tree;
}

int Lattice::startSpeedIndex(const FlatState& start_world) const {
  const double forward =
      start_world.v.x() * std::cos(start_world.yaw) + start_world.v.y() * std::sin(start_world.yaw);
  int best = 0;
  for (size_t i = 1; i < config_.speed_values.size(); ++i) {
    if (std::abs(config_.speed_values[i] - forward) <
        std::abs(config_.speed_values[static_cast<size_t>(best)] - forward))
      best = static_cast<int>(i);
  }
  return best;
}

CandidateSet Lattice::expand(const FlatState& start_world) const {
  CandidateSet out;
  out.origin = start_world.p;
  out.yaw = start_world.yaw;
  out.start_speed = startSpeedIndex(start_world);
  const LatticeTree& tree = trees_[static_cast<size_t>(out.start_speed)];

  // Body-to-world: rotate the root-frame pieces by the start yaw, shift by the start.
  out.edges.reserve(tree.edges.size() + 1);
  const double c = std::cos(out.yaw), s = std::sin(out.yaw);
  for (const LatticeEdge& e : tree.edges) {
    LatticeEdge w = e;
    w.piece = e.piece.transformed(out.origin, out.yaw);
    w.end_p = out.origin + Vec3(c * e.end_p.x() - s * e.end_p.y(),
                                s * e.end_p.x() + c * e.end_p.y(), e.end_p.z());
    w.end_yaw = e.end_yaw + out.yaw;
    out.edges.push_back(w);
  }
  out.samples.resize(tree.samples.size());
  for (size_t i = 0; i < tree.samples.size(); ++i) {
    const Vec3& b = tree.samples[i];
    out.samples[i] = out.origin + Vec3(c * b.x() - s * b.y(), s * b.x() + c * b.y(), b.z());
  }
  // Off the lattice (e.g. a replan in the middle of an edge): refit the root edges from the
  // actual start so that every candidate starts exactly in the current reference state.
  const FlatState lattice_start = latticeState(
      start_world.p, start_world.yaw, config_.speed_values[static_cast<size_t>(out.start_speed)]);
  constexpr double kTol = 1e-6;
  out.start_on_lattice = (start_world.v - lattice_start.v).norm() < kTol &&
                         start_world.a.norm() < kTol && start_world.j.norm() < kTol &&
                         std::abs(start_world.yaw_rate) < kTol &&
                         std::abs(start_world.yaw_acc) < kTol;
  if (!out.start_on_lattice) refitRootEdges(start_world, out);

  out.candidates.reserve(tree.candidates.size() + 1);
  for (int end : tree.candidates) {
    const LatticeEdge& e = out.edges[static_cast<size_t>(end)];
    out.candidates.push_back({end, e.t_start + e.duration, e.path_cost, false});
  }

  // Stop-and-hover: its own root edge, the last edge and the last candidate.
  const FlatState& start = out.start_on_lattice ? lattice_start : start_world;
  LatticeEdge hover;
  hover.piece = stopAndHoverPiece(start, config_.limits, config_.hover_duration);
  hover.duration = hover.piece.duration;
  hover.cost = config_.cost == LatticeCost::kTime ? hover.duration
                                                  : pieceEnergy(hover.piece, config_.energy);
  hover.path_cost = hover.cost;
  hover.length = pieceLength(hover.piece);
  const FlatState end = hover.piece.sample(hover.duration);
  hover.end_p = end.p;
  hover.end_yaw = end.yaw;
  hover.end_speed = 0;
  hover.sample_begin = static_cast<int>(out.samples.size());
  appendEdgeSamples(hover.piece, pieceMaxSpeed(hover.piece), config_.sample_spacing, true,
                    out.samples);
  hover.sample_end = static_cast<int>(out.samples.size());
  out.edges.push_back(hover);
  out.hover_candidate = static_cast<int>(out.candidates.size());
  out.candidates.push_back(
      {static_cast<int>(out.edges.size()) - 1, hover.duration, hover.cost, true});
  out.start_at_rest =
      out.start_on_lattice && config_.speed_values[static_cast<size_t>(out.start_speed)] == 0.0;
  addStops(out);
  return out;
}

void Lattice::refitRootEdges(const FlatState& start_world, CandidateSet& out) const {
  // Root edges: same end state, the actual start, and the shortest duration of a geometric
  // scan (0.4 to 4 times the lattice duration, 20 % steps) that keeps the limits on 64
  // samples; if none does, the edge is marked outside the limits (infeasible with its
  // subtree). Deeper edges keep their pieces (they start in lattice states) and get their
  // start times and path costs again, parents first.
  const double ok_ratio = 1.0 - DurationSearch{}.margin;
  // The root edges' scans are independent: in parallel, each edge's samples in a buffer of
  // its own, joined in edge order below (the same result for any number of threads).
  const int n_edges = static_cast<int>(out.edges.size());
  std::vector<std::vector<Vec3>> root_samples(out.edges.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (int k = 0; k < n_edges; ++k) {
    LatticeEdge& e = out.edges[static_cast<size_t>(k)];
    if (e.parent < 0) {
      BoundaryConditions bc;
      bc.start = start_world;
      bc.end =
          latticeState(e.end_p, e.end_yaw, config_.speed_values[static_cast<size_t>(e.end_speed)]);
      const double T_lattice = e.duration;
      double T = 0.4 * T_lattice;
      PolyPiece piece;
      e.within_limits = false;
      MotionLimits limits = config_.limits;
      if (e.primitive >= 0)
        limits.max_speed = primitives_[static_cast<size_t>(e.primitive)].speed_limit;
      while (T <= 4.0 * T_lattice) {
        piece = solvePiece(bc, T);
        if (withinLimits(piece, limits, 64, ok_ratio)) {
          e.within_limits = true;
          break;
        }
        T *= 1.2;
      }
      if (!e.within_limits) piece = solvePiece(bc, T_lattice);
      T = piece.duration;
      e.piece = piece;
      e.duration = T;
      e.length = pieceLength(piece, 32);
      e.cost = config_.cost == LatticeCost::kTime ? T : pieceEnergy(piece, config_.energy, 32);
      e.path_cost = e.cost;
      appendEdgeSamples(piece, pieceMaxSpeed(piece, 64), config_.sample_spacing, true,
                        root_samples[static_cast<size_t>(k)]);
    }
  }
  std::vector<Vec3> samples;
  samples.reserve(out.samples.size());
  for (size_t k = 0; k < out.edges.size(); ++k) {
    LatticeEdge& e = out.edges[k];
    const int begin = static_cast<int>(samples.size());
    if (e.parent < 0) {
      samples.insert(samples.end(), root_samples[k].begin(), root_samples[k].end());
    } else {
      const LatticeEdge& parent = out.edges[static_cast<size_t>(e.parent)];
      e.t_start = parent.t_start + parent.duration;
      e.path_cost = parent.path_cost + e.cost;
      samples.insert(samples.end(), out.samples.begin() + e.sample_begin,
                     out.samples.begin() + e.sample_end);
    }
    e.sample_begin = begin;
    e.sample_end = static_cast<int>(samples.size());
  }
  out.samples.swap(samples);
}

std::vector<int> CandidateSet::chain(int candidate) const {
  std::vector<int> c;
  for (int e = candidates[static_cast<size_t>(candidate)].end_edge; e >= 0;
       e = edges[static_cast<size_t>(e)].parent)
    c.push_back(e);
  std::reverse(c.begin(), c.end());
  return c;
}

Trajectory CandidateSet::trajectory(int candidate) const {
  Trajectory t;
  for (int e : chain(candidate)) t.append(edges[static_cast<size_t>(e)].piece);
  return t;
}

Trajectory CandidateSet::committed(int candidate) const {
  const LatticeEdge& first = edges[static_cast<size_t>(chain(candidate).front())];
  return Trajectory({first.piece, first.stop});
}

bool CandidateSet::translates(int candidate, double tol) const {
  for (int e : chain(candidate)) {
    const LatticeEdge& edge = edges[static_cast<size_t>(e)];
    for (int s = edge.sample_begin; s < edge.sample_end; ++s)
      if ((samples[static_cast<size_t>(s)] - origin).norm() > tol) return true;
  }
  return false;
}

PolyPiece stopAndHoverPiece(const FlatState& start, const MotionLimits& limits, double duration) {
  // Decelerate to rest along the velocity, with the end placed where a smooth stop of the
  // given duration lands (v0 T / 2), lengthening T until the limits hold.
  BoundaryConditions bc;
  bc.start = start;
  bc.end = FlatState{};
  bc.end.yaw = start.yaw;
  // A start on a limit (a minimum-duration primitive runs at its limits) can never get
  // strictly inside them, so the limits may be touched; and T is bounded: past ~20 s the
  // stop only gets longer, never gentler at its start. Keep the best piece seen.
  double T = duration;
  PolyPiece best;
  double best_ratio = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < 60 && T <= std::max(20.0, duration); ++iter) {
    bc.end.p = start.p + 0.5 * T * start.v;
    PolyPiece piece = solvePiece(bc, T);
    const double ratio = limitRatio(piece, limits, 256);
    if (ratio <= 1.0 - 2e-3) return piece;
    if (ratio < best_ratio - 1e-9) {
      best_ratio = ratio;
      best = piece;
    }
    if (ratio <= 1.0 + 1e-6) return piece;
    T *= 1.25;
  }
  return best;
}

namespace {

// How far a stop is from the limits: `hard` the largest of speed, acceleration and yaw rate
// over their limits (limitRatio); `soft` the largest of jerk and yaw acceleration over what
// the vehicle tracks well (kStopMaxJerk, kStopMaxYawAcc).
struct StopRatios {
  double hard = std::numeric_limits<double>::infinity();
  double soft = std::numeric_limits<double>::infinity();
};

constexpr double kStopMaxJerk = 40.0;   // m/s^3 (the lattice's primitives: <= 9.4)
constexpr double kStopMaxYawAcc = 4.0;  // rad/s^2 (the lattice's primitives: <= 2.0)

StopRatios stopRatios(const PolyPiece& piece, const MotionLimits& limits) {
  constexpr int kSamples = 256;
  StopRatios r;
  r.hard = limitRatio(piece, limits, kSamples);
  double jerk = 0.0, yaw_acc = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const double tau = piece.duration * k / (kSamples - 1);
    Vec3 j;
    double o[4];
    for (int i = 0; i < 3; ++i) {
      piece.evalAxis(i, tau, o);
      j[i] = o[3];
    }
    piece.evalAxis(3, tau, o);
    jerk = std::max(jerk, j.norm());
    yaw_acc = std::max(yaw_acc, std::abs(o[2]));
  }
  r.soft = std::max(jerk / kStopMaxJerk, yaw_acc / kStopMaxYawAcc);
  return r;
}

}  // namespace

PolyPiece emergencyStopPiece(const FlatState& start, const MotionLimits& limits) {
  // Two families of stops to rest, each over durations T growing by 10 % from 0.05 s:
  //   free end: the least-snap stop, which comes to rest where the state takes it;
  //   v T / 2:  the end placed where a stop from constant speed lands (braking harder from
  //             some accelerating states, where the free end overshoots the speed limit).
  // Both leave the yaw free to come to rest: a stop back to the start yaw reverses a turn at
  // the yaw-rate limit within a fraction of a second, which the vehicle tracked with 0.11 m
  // of position error. Speed, acceleration and yaw rate must stay within the limits; jerk
  // and yaw acceleration within what the vehicle tracks well, unless no stop does that.
  // Taken: the shortest stop meeting both (free end first), else the stop within the limits
  // that is gentlest, else the one nearest the limits (a start already past them). A start on
  // a limit (a minimum-duration primitive runs at its limits) cannot get strictly inside
  // them, so there a stop is within the limits when it never exceeds the start's own ratio,
  // and the tracking bounds still choose among such stops.
  const double start_ratio =
      std::max({start.v.norm() / limits.max_speed, start.a.norm() / limits.max_accel,
                std::abs(start.yaw_rate) / limits.max_yaw_rate});
  const double ok_ratio = std::max(1.0 - 2e-3, start_ratio + 1e-9);
  PolyPiece best_hard, best_soft;
  StopRatios hard_of_best, soft_of_best;
  for (int family = 0; family < 2; ++family) {
    for (double T = 0.05; T <= 20.0; T *= 1.1) {
      PolyPiece piece = solveFreeEndStop(start, T);
      if (family == 1) {
        BoundaryConditions bc;
        bc.start = start;
        bc.end.p = start.p + 0.5 * T * start.v;
        const auto yaw = piece.coeffs[3];
        piece = solvePiece(bc, T);
        piece.coeffs[3] = yaw;
      }
      const StopRatios r = stopRatios(piece, limits);
      if (r.hard <= ok_ratio && r.soft <= 1.0) return piece;
      if (r.hard <= ok_ratio && r.soft < soft_of_best.soft) {
        soft_of_best = r;
        best_soft = piece;
      }
      if (r.hard < hard_of_best.hard) {
        hard_of_best = r;
        best_hard = piece;
      }
    }
  }
  return soft_of_best.hard <= ok_ratio ? best_soft : best_hard;
}

void appendEdgeSamples(const PolyPiece& piece, double max_speed, double spacing, bool include_start,
                       std::vector<Vec3>& out) {
  const int n = std::max(1, static_cast<int>(std::ceil(max_speed * piece.duration / spacing)));
  for (int k = include_start ? 0 : 1; k <= n; ++k) {
    const double tau = piece.duration * k / n;
    Vec3 p;
    double o[4];
    for (int i = 0; i < 3; ++i) {
      piece.evalAxis(i, tau, o);
      p[i] = o[0];
    }
    out.push_back(p);
  }
}

double pieceMaxSpeed(const PolyPiece& piece, int n) {
  double best = 0.0;
  for (int k = 0; k < n; ++k) {
    const double tau = piece.duration * k / (n - 1);
    Vec3 v;
    double o[4];
    for (int i = 0; i < 3; ++i) {
      piece.evalAxis(i, tau, o);
      v[i] = o[1];
    }
    best = std::max(best, v.norm());
  }
  return best;
}

}  // namespace mmx
