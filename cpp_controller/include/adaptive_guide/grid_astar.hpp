// A* on the 8-connected costmap grid of the global planner (src/adaptive_guide/navigation/
// global_planner.py), exact: the same graph and edge weights as its scipy Dijkstra oracle.
//
// ROS-free (the Expander of ros-planning/navigation's global_planner without planner_core.cpp).
// Nodes are cells; an edge joins 8-neighbours u, v and weighs
//
//   w(u, v) = (c(u) + c(v)) * (0.5 * step_cells * resolution_m),  step_cells = 1 or sqrt(2),
//   c = neutral_cost + cost_factor * cost / 252   for costmap_2d costs 0..252,
//   c = neutral_cost + unknown_cost               for 255 (unknown) when allow_unknown,
//   c = inf (not traversable)                     for 253, 254, and 255 without allow_unknown,
//
// the very expression order of the Python graph, so every edge weight is bit-identical to it.
// The heuristic is the octile distance [m] to the goal times the smallest finite c [1/m] (times
// 1 - 1e-9, see grid_astar.cpp): every edge weighs at least its length times that, so it is
// admissible and consistent. The open list is a ring of f buckets (Dial) a fraction of the
// lightest step wide: O(1) per push and pop. Within a bucket the order is not exact, so a node
// can be expanded before its cheapest predecessor; it is then reopened, and the search stops
// only when no open entry can have an f below the goal's cost: an exact shortest path.
//
// Buffers (one record per cell: cost-to-come, predecessor, a per-plan stamp; the open list's
// buckets) are allocated on the first plan of a grid size and reused by the next plans of that
// size: a plan allocates nothing but the returned path (and a bucket when it outgrows its
// largest size so far).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace adaptive_guide {

/// The global planner's weights (GlobalPlannerParams in global_planner.py).
struct GridAStarParams {
  double neutral_cost = 1.0;  ///< per metre of free space [1/m]
  double cost_factor = 3.0;   ///< extra per metre at cost 252 [1/m]
  double unknown_cost = 2.0;  ///< extra per metre in unknown cells [1/m], if allowed
  bool allow_unknown = true;  ///< false: unknown cells (255) are not traversable
};

/// Why a plan has no path (kOk: it has one).
enum class PlanStatus : std::uint8_t {
  kOk,
  kInvalidGrid,        ///< width or height < 1, or no data
  kInvalidResolution,  ///< resolution_m not finite or <= 0
  kInvalidParams,      ///< a weight not finite or negative, or neutral_cost <= 0
  kStartOffMap,
  kGoalOffMap,
  kStartBlocked,  ///< the start cell is not traversable (inscribed, lethal, or unknown)
  kGoalBlocked,
  kUnreachable,  ///< no path of traversable cells joins start and goal
};

/// A short snake_case name of the status ("ok", "start_off_map", ...), stable for callers.
const char* planStatusName(PlanStatus status);

/// The result of one plan.
struct GridPath {
  PlanStatus status = PlanStatus::kInvalidGrid;
  double cost = 0.0;  ///< sum of edge weights along the path [weighted m]
  /// Cells from start to goal as (col, row) pairs: 2 * number_of_cells entries.
  std::vector<std::int32_t> cells;
  std::size_t expanded = 0;  ///< nodes expanded (their neighbours relaxed): the work done
};

class GridAStar {
 public:
  /// Cheapest path on a row-major grid of costmap_2d costs (``cost[row * width + col]``), with
  /// cells ``resolution_m`` [m] wide, between the cells (start_col, start_row) and (goal_col,
  /// goal_row). start == goal is a path of one cell and cost 0.
  GridPath plan(const std::uint8_t* cost, int width, int height, double resolution_m, int start_col,
                int start_row, int goal_col, int goal_row, const GridAStarParams& params);

  /// The per-cell weight c of each costmap_2d cost [1/m] (inf: not traversable).
  static std::array<double, 256> cellWeights(const GridAStarParams& params);

 private:
  /// Per cell: cost-to-come and predecessor, valid while ``stamp`` is this plan's (no clearing
  /// of the whole grid per plan); one 16-byte record so that a relaxation touches one line.
  struct Node {
    double g;             ///< cost-to-come [weighted m]
    std::int32_t pred;    ///< predecessor cell (flat index)
    std::uint32_t stamp;  ///< 2 * plan number: reached (open); + 1: expanded (closed)
  };
  /// The open list: buckets of f of width ``quantum`` in a ring (Dial's buckets). Entries of
  /// one bucket come out last in, first out, i.e. up to one quantum out of f order; the search
  /// then corrects labels by reopening and stops only when no bucket left can hold an f below
  /// the goal's cost, which keeps it exact.
  class OpenList {
   public:
    /// Empty, for f values [weighted m] that never spread more than ``span`` above the lowest
    /// one in the list, in buckets ``quantum`` wide.
    void reset(double quantum, double span);
    bool empty() const { return size_ == 0; }
    /// Insert ``node`` with ``f`` >= 0; an f below the current bucket goes into it.
    void push(double f, std::int32_t node);
    /// Remove and return a node of the lowest non-empty bucket.
    std::int32_t pop();
    /// The lowest f [weighted m] an entry of the list can have.
    double lowerBound() const { return (static_cast<double>(cursor_) - 1.0) * quantum_; }

   private:
    std::vector<std::vector<std::int32_t>> ring_;
    std::size_t mask_ = 0;
    double quantum_ = 1.0;
    double inv_quantum_ = 1.0;
    std::int64_t cursor_ = 0;  ///< absolute index of the lowest bucket that may be non-empty
    std::size_t size_ = 0;
  };
  void resize(std::size_t n);

  std::size_t n_ = 0;
  std::vector<Node> nodes_;
  std::uint32_t epoch_ = 0;  ///< 2 * the current plan's number
  OpenList open_;
};

}  // namespace adaptive_guide
