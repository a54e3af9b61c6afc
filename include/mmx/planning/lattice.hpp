#pragma once
// State-space lattice of motion primitives (Sect. III-C, Table I, Fig. 1).
//
// Lattice states, in the level body frame of the state they start from: position (x, y, z),
// yaw psi, and a speed v along the heading; acceleration, jerk, vertical velocity, yaw rate
// and yaw acceleration are zero (Table I). A primitive (primitive.hpp) joins the state
// (0, 0, 0, psi = 0, speed v0) to an end state (x, y, z, psi, speed v1) with the velocity
// v1 (cos psi, sin psi, 0), for every start speed v0 and every end state of Table I.
//
// Graph (Fig. 1b): starting from the root, every primitive whose start speed matches is
// appended to every state reached so far, up to `depth` primitives. Pruning (Fig. 1d): of
// all paths of at most `depth` primitives that end in the same state (position, yaw mod
// 2 pi, speed), only the cheapest is kept (cost = time or energy). This is Dijkstra's
// single-source shortest-path problem on the graph whose nodes are (state, number of
// primitives so far); every edge adds one primitive, so the graph is acyclic and its layers
// are a topological order: the search relaxes layer by layer, which settles every node in
// one pass, exactly like Dijkstra's label-setting order, without a heap. Every prefix of a
// kept path is the cheapest path to its (state, depth) node, so the kept paths form a TREE.
//
// The tree is built once per start speed in the body frame (Lattice constructor), and
// expand() places it in the world at the current state. Candidates = one per distinct end
// state (its cheapest path) + the stop-and-hover candidate, which is always present.
//
// Thread-safety: a built Lattice is immutable; expand() is const and safe to call from
// several threads at once.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mmx/common/fields.hpp"
#include "mmx/planning/primitive.hpp"
#include "mmx/planning/trajectory.hpp"

namespace mmx {

enum class LatticeCost { kTime, kEnergy };

/// Config section `planning.lattice`. Defaults: Table I of the paper.
struct LatticeConfig {
  std::vector<double> x_values = {0.0, 0.75};         // end x in the body frame (m)
  std::vector<double> y_values = {-0.75, 0.0, 0.75};  // end y (m)
  std::vector<double> z_values = {-0.75, 0.0, 0.75};  // end z (m)
  std::vector<double> yaw_values = {-kPi / 2, -kPi / 4, 0.0, kPi / 4, kPi / 2};  // rad
  std::vector<double> speed_values = {0.0, 0.25};  // speeds along the heading (m/s)
  int depth = 1;                                   // primitives per candidate path (Fig. 1b)
  LatticeCost cost = LatticeCost::kTime;
  MotionLimits limits;
  EnergyModel energy;
  double hover_duration = 1.0;   // duration of the stop-and-hover candidate (s)
  double sample_spacing = 0.05;  // distance between collision-check samples of a path (m)
  double blind_speed = 0.0;      // m/s on primitives moving where the ToF camera does not look

  template <class V>
  void visit(V& v) {
    v.field("x_values", x_values, "end-state x values in the body frame (m), Table I");
    v.field("y_values", y_values, "end-state y values in the body frame (m), Table I");
    v.field("z_values", z_values, "end-state z values in the body frame (m), Table I");
    v.field("yaw_values", yaw_values, "end-state yaw values relative to the start (rad)");
    v.field("speed_values", speed_values,
            "speeds along the heading at lattice states (m/s), Table I");
    v.field("depth", depth, "primitives concatenated per candidate path", Range::closed(1, 4));
    v.choice("cost", cost, {{"time", LatticeCost::kTime}, {"energy", LatticeCost::kEnergy}},
             "edge cost of the Dijkstra pruning: duration (s) or rotor energy (J)");
    v.section("limits", limits, "kinematic limits of the primitives");
    v.section("energy", energy, "energy model of the `energy` cost");
    v.field("hover_duration", hover_duration, "duration of the stop-and-hover candidate (s)",
            Range::positive());
    v.field("sample_spacing", sample_spacing,
            "largest distance between the feasibility-check samples along a path (m)",
            Range::positive());
    v.field("blind_speed", blind_speed,
            "speed limit on primitives that move, faster than this, in a direction the ToF camera "
            "does not see (steep climbs and descents, sideways); 0: no such limit (m/s)",
            Range::nonNegative());
    bool blind_ok = true;
    for (double s : speed_values) blind_ok = blind_ok && s < 0.9 * blind_speed;
    v.check(blind_speed == 0.0 || (blind_speed < limits.max_speed && blind_ok), "blind_speed",
            "must be 0 or below limits.max_speed and above every speed_value / 0.9 (a start "
            "at a lattice speed must leave room within it)");
    v.check(!x_values.empty() && !y_values.empty() && !z_values.empty() && !yaw_values.empty(),
            "x_values", "every end-state list needs at least one value");
    v.check(!speed_values.empty(), "speed_values", "needs at least one value");
    bool speeds_ok = true;
    for (double s : speed_values) speeds_ok = speeds_ok && s >= 0.0 && s < limits.max_speed;
    v.check(speeds_ok, "speed_values", "speeds must be in [0, limits.max_speed)");
  }
};

/// One entry of the dictionary: from (0, psi = 0, start speed) to an end state.
struct Primitive {
  int start_speed = 0;  // index into LatticeConfig::speed_values
  int end_speed = 0;
  Vec3 end_p = Vec3::Zero();  // body frame of the start state (m)
  double end_yaw = 0.0;       // rad, relative to the start heading
  PolyPiece piece;            // body frame of the start state
  double duration = 0.0;      // s
  double cost = 0.0;          // s or J (LatticeConfig::cost)
  double length = 0.0;        // arc length (m)
  double max_speed = 0.0;     // largest speed along the piece (m/s)
  double speed_limit = 0.0;   // the limit it was solved for: limits.max_speed or blind_speed
};

/// Edge of a pruned tree: one primitive placed at the end of its parent edge.
/// `piece` is in the frame of the tree's root (body frame of the start in a LatticeTree,
/// world frame in a CandidateSet), local time 0..duration.
struct LatticeEdge {
  int parent = -1;         // parent edge, -1 = starts at the root; parent < own index always
  int primitive = -1;      // dictionary index, -1 = the stop-and-hover edge
  int depth = 1;           // number of edges from the root up to and including this one
  double t_start = 0.0;    // start time within its candidate (s) = parent t_start + duration
  double duration = 0.0;   // s
  double cost = 0.0;       // this edge's cost (s or J)
  double path_cost = 0.0;  // cost from the root to this edge's end
  double length = 0.0;     // arc length of this edge (m)
  // Feasibility samples of this edge: samples[sample_begin, sample_end) of its tree or set,
  // at uniform times, at most sample_spacing apart; t = 0 only on root edges (a child's
  // first point is its parent's last).
  int sample_begin = 0, sample_end = 0;
  // False only for a root edge refitted to an off-lattice start (Lattice::expand) that found
  // no duration within the limits; the feasibility check rejects it and its subtree.
  bool within_limits = true;
  Vec3 end_p = Vec3::Zero();  // end state in the root frame
  double end_yaw = 0.0;       // continuous (not wrapped)
  int end_speed = 0;
  PolyPiece piece;
  // Root edges of a CandidateSet only: the stop-and-hover piece from this edge's end (world
  // frame), which the vehicle flies if no later plan replaces it, and its feasibility samples
  // stop_samples[stop_begin, stop_end) (the end point itself excluded; empty for an end at
  // rest, whose stop is holding the end).
  PolyPiece stop;
  int stop_begin = 0, stop_end = 0;
};

/// Pruned tree for one start speed, in the body frame of the start state.
struct LatticeTree {
  int start_speed = 0;
  std::vector<LatticeEdge> edges;  // parents before children
  std::vector<int> candidates;     // end edge of the cheapest path per distinct end state
  std::vector<Vec3> samples;       // feasibility samples of all edges (root body frame)
  std::int64_t graph_nodes = 0;    // (state, depth) nodes before pruning
  std::int64_t graph_edges = 0;    // primitive applications before pruning (paths enumerated)
};

/// One candidate action: the chain of edges from the root to `end_edge`.
struct Candidate {
  int end_edge = -1;
  double duration = 0.0;  // s
  double cost = 0.0;      // path cost (s or J)
  bool hover = false;     // the stop-and-hover candidate
};

/// The candidates of one planning step, in the world frame, as a tree of edges.
/// The information-gain planner scores each edge once and sums along parent chains;
/// candidates[i].end_edge's chain (chain(i)) is candidate i's path.
struct CandidateSet {
  Vec3 origin = Vec3::Zero();      // start position (world)
  double yaw = 0.0;                // start yaw (world)
  int start_speed = 0;             // index of the lattice start speed used
  bool start_on_lattice = true;    // false: the root edges were refitted to the start state
  std::vector<LatticeEdge> edges;  // world frame; parents before children
  std::vector<Candidate> candidates;
  std::vector<Vec3> samples;       // feasibility samples of all edges (world frame)
  std::vector<Vec3> stop_samples;  // feasibility samples of the root edges' stops (world)
  int hover_candidate = -1;        // index in candidates (the last one)
  bool start_at_rest = false;      // the start is a lattice state of speed 0

  /// Edge indices from the root to the candidate's end edge.
  std::vector<int> chain(int candidate) const;
  /// The candidate's full trajectory (world frame).
  Trajectory trajectory(int candidate) const;
  /// What the vehicle commits to when it takes the candidate: its first edge followed by
  /// that edge's stop (the verified fallback until the next plan replaces it).
  Trajectory committed(int candidate) const;
  /// Whether the candidate's path moves the vehicle (some sample farther than `tol` m from
  /// the start); yaw-in-place and hover at rest do not.
  bool translates(int candidate, double tol = 0.02) const;
};

class Lattice {
 public:
  /// Builds the dictionary and the pruned tree of every start speed (the expensive part,
  /// once per run). Throws std::invalid_argument if a primitive has no feasible duration.
  /// `seen(d)`: the ToF camera sees the unit direction d of the body frame; with it and
  /// config.blind_speed > 0, a primitive that anywhere moves faster than blind_speed in a
  /// direction not seen is solved with blind_speed as its speed limit.
  explicit Lattice(const LatticeConfig& config,
                   const std::function<bool(const Vec3&)>& seen = nullptr);

  const LatticeConfig& config() const { return config_; }
  const std::vector<Primitive>& primitives() const { return primitives_; }
  const LatticeTree& tree(int start_speed) const {
    return trees_[static_cast<size_t>(start_speed)];
  }
  int numStartSpeeds() const { return static_cast<int>(trees_.size()); }

  /// Lattice speed index nearest to the start's speed along its heading.
  int startSpeedIndex(const FlatState& start_world) const;

  /// Candidates at a planning step, placed at the start's position and yaw (level frame).
  /// At a lattice state (the end of any edge: speed of the lattice along the heading, zero
  /// acceleration, jerk, yaw rate and yaw acceleration) this is a pure rigid transform of
  /// the precomputed tree. Anywhere else (a replan in the middle of an edge) the root edges
  /// are refitted: same end states, the exact start state, the lattice duration stretched
  /// until the limits hold; deeper edges are unchanged. Either way every candidate starts
  /// exactly in `start_world`, so the reference stays C3 across replans.
  CandidateSet expand(const FlatState& start_world) const;

  /// Key of a lattice state (position, wrapped yaw, speed) quantised to 1e-6 m / rad.
  struct StateKey {
    std::int64_t x = 0, y = 0, z = 0, yaw = 0;
    int speed = 0;
    bool operator==(const StateKey& o) const {
      return x == o.x && y == o.y && z == o.z && yaw == o.yaw && speed == o.speed;
    }
  };
  static StateKey keyOf(const Vec3& p, double yaw, int speed);

 private:
  LatticeTree buildTree(int start_speed) const;
  void refitRootEdges(const FlatState& start_world, CandidateSet& out) const;

  void addStops(CandidateSet& out) const;

  LatticeConfig config_;
  std::vector<Primitive> primitives_;
  std::vector<LatticeTree> trees_;
  // The stop-and-hover piece from the lattice state at each speed (body frame: from the
  // origin heading +x) and its feasibility samples without the start point.
  std::vector<PolyPiece> stops_;
  std::vector<std::vector<Vec3>> stop_samples_;
};

/// Stop-and-hover piece from a lattice state: decelerates along the heading to rest
/// and holds, at least `duration` s, within `limits` (world frame in, world frame out).
PolyPiece stopAndHoverPiece(const FlatState& start, const MotionLimits& limits, double duration);

/// The stop for an emergency (nothing feasible, the committed motion blocked): the shortest
/// stop to rest from `start` (end position and yaw free to follow from the state, or the end
/// at p + v T / 2) with speed, acceleration and yaw rate within `limits`, and jerk
/// (<= 40 m/s^3) and yaw acceleration (<= 4 rad/s^2) that the vehicle tracks within the
/// feasibility check's tracking_bound; the gentlest stop within `limits` when none is that
/// short, the one nearest the limits when none is within them.
PolyPiece emergencyStopPiece(const FlatState& start, const MotionLimits& limits);

/// Appends the feasibility samples of one edge piece to `out` (see LatticeEdge): uniform
/// times, n = max(1, ceil(max_speed duration / spacing)) intervals, t = 0 included only if
/// `include_start`.
void appendEdgeSamples(const PolyPiece& piece, double max_speed, double spacing, bool include_start,
                       std::vector<Vec3>& out);

/// Largest speed along a piece (m/s), from `n` uniform samples.
double pieceMaxSpeed(const PolyPiece& piece, int n = 128);

}  // namespace mmx
