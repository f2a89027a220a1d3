// A* on the global planner's 8-connected costmap grid (see grid_astar.hpp).
#include "adaptive_guide/grid_astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace adaptive_guide {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.4142135623730951;  // == math.sqrt(2.0) in the Python graph
constexpr int kMaxNonObstacle = 252;           // costmap_2d's highest traversable cost
constexpr int kInscribed = 253;
constexpr int kUnknown = 255;

}  // namespace

const char* planStatusName(PlanStatus status) {
  switch (status) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kInvalidGrid:
      return "invalid_grid";
    case PlanStatus::kInvalidResolution:
      return "invalid_resolution";
    case PlanStatus::kInvalidParams:
      return "invalid_params";
    case PlanStatus::kStartOffMap:
      return "start_off_map";
    case PlanStatus::kGoalOffMap:
      return "goal_off_map";
    case PlanStatus::kStartBlocked:
      return "start_blocked";
    case PlanStatus::kGoalBlocked:
      return "goal_blocked";
    case PlanStatus::kUnreachable:
      return "unreachable";
  }
  return "unknown";
}

std::array<double, 256> GridAStar::cellWeights(const GridAStarParams& p) {
  std::array<double, 256> w{};
  for (int c = 0; c < 256; ++c) {
    if (c == kUnknown) {
      w[c] = p.allow_unknown ? p.neutral_cost + p.unknown_cost : kInf;
    } else if (c >= kInscribed) {
      w[c] = kInf;
    } else {
      // the order of global_planner.cell_weights: neutral + (factor * cost) / 252
      w[c] = p.neutral_cost + p.cost_factor * static_cast<double>(c) / kMaxNonObstacle;
    }
  }
  return w;
}

void GridAStar::resize(std::size_t n) {
  if (n == n_) return;
  n_ = n;
  nodes_.assign(n, Node{kInf, -1, 0u});
  epoch_ = 0;
}

void GridAStar::OpenList::reset(double quantum, double span) {
  quantum_ = quantum;
  inv_quantum_ = 1.0 / quantum;
  std::size_t need = static_cast<std::size_t>(std::ceil(span / quantum)) + 4;
  std::size_t n = 1;
  while (n < need) n <<= 1;
  if (ring_.size() < n) ring_.resize(n);
  for (auto& b : ring_) b.clear();
  mask_ = ring_.size() - 1;  // ring_.size() is a power of two
  cursor_ = -1;
  size_ = 0;
}

void GridAStar::OpenList::push(double f, std::int32_t node) {
  auto idx = static_cast<std::int64_t>(f * inv_quantum_);
  if (cursor_ < 0) cursor_ = idx;
  idx = std::max(idx, cursor_);
  ring_[static_cast<std::size_t>(idx) & mask_].push_back(node);
  ++size_;
}

std::int32_t GridAStar::OpenList::pop() {
  while (ring_[static_cast<std::size_t>(cursor_) & mask_].empty()) ++cursor_;
  std::vector<std::int32_t>& b = ring_[static_cast<std::size_t>(cursor_) & mask_];
  const std::int32_t node = b.back();
  b.pop_back();
  --size_;
  return node;
}

GridPath GridAStar::plan(const std::uint8_t* cost, int width, int height, double resolution_m,
                         int start_col, int start_row, int goal_col, int goal_row,
                         const GridAStarParams& params) {
  GridPath out;
  const auto n64 = static_cast<long long>(width) * static_cast<long long>(height);
  if (cost == nullptr || width < 1 || height < 1 ||
      n64 > static_cast<long long>(std::numeric_limits<std::int32_t>::max())) {
    out.status = PlanStatus::kInvalidGrid;
    return out;
  }
  if (!std::isfinite(resolution_m) || resolution_m <= 0.0) {
    out.status = PlanStatus::kInvalidResolution;
    return out;
  }
  const GridAStarParams& p = params;
  if (!(std::isfinite(p.neutral_cost) && p.neutral_cost > 0.0 && std::isfinite(p.cost_factor) &&
        p.cost_factor >= 0.0 && std::isfinite(p.unknown_cost) && p.unknown_cost >= 0.0)) {
    out.status = PlanStatus::kInvalidParams;
    return out;
  }
  const auto inside = [&](int c, int r) { return c >= 0 && c < width && r >= 0 && r < height; };
  if (!inside(start_col, start_row)) {
    out.status = PlanStatus::kStartOffMap;
    return out;
  }
  if (!inside(goal_col, goal_row)) {
    out.status = PlanStatus::kGoalOffMap;
    return out;
  }
  const std::array<double, 256> cw = cellWeights(p);
  const std::int32_t s = start_row * width + start_col;
  const std::int32_t goal = goal_row * width + goal_col;
  if (!std::isfinite(cw[cost[s]])) {
    out.status = PlanStatus::kStartBlocked;
    return out;
  }
  if (!std::isfinite(cw[cost[goal]])) {
    out.status = PlanStatus::kGoalBlocked;
    return out;
  }
  if (s == goal) {
    out.status = PlanStatus::kOk;
    out.cells = {start_col, start_row};
    return out;
  }

  // Every edge weighs at least min_c [1/m] times its length [m]: h = min_c * octile distance is
  // admissible and consistent.
  double min_c = kInf;
  for (double w : cw) min_c = std::min(min_c, w);
  // [weighted m per cell of octile distance]; 1e-9 below the bound, so that f cannot decrease
  // along an edge even through rounding (the margin, 1e-9 of a step's weight, is far above
  // the rounding of g): the open list's lower bound relies on it. Still admissible: exact.
  const double h_scale = min_c * resolution_m * (1.0 - 1e-9);
  const auto heuristic = [&](int c, int r) {
    const int dx = std::abs(c - goal_col);
    const int dy = std::abs(r - goal_row);
    const int lo = std::min(dx, dy);
    const int hi = std::max(dx, dy);
    return h_scale * (static_cast<double>(hi - lo) + kSqrt2 * static_cast<double>(lo));
  };
  // (c(u) + c(v)) times this per neighbour: global_planner._Structure.graph's 0.5 * step * res
  const double straight = 0.5 * 1.0 * resolution_m;
  const double diagonal = 0.5 * kSqrt2 * resolution_m;

  resize(static_cast<std::size_t>(n64));
  epoch_ += 2;
  if (epoch_ < 2) {  // the stamp wrapped after 2^31 plans: forget every old stamp once
    for (Node& nd : nodes_) nd.stamp = 0u;
    epoch_ = 2;
  }
  const std::uint32_t open = epoch_;
  const std::uint32_t closed = epoch_ + 1;
  // f of the open entries spreads at most one edge weight (plus the heuristic's change along
  // it) above the lowest, plus a quantum from the bucket order
  double max_c = 0.0;
  for (double w : cw) max_c = std::isfinite(w) ? std::max(max_c, w) : max_c;
  // buckets 1/256 of the lightest step wide (few entries out of order, so few reopened), but
  // at most 65536 of them for extreme weight ratios (wider buckets stay exact: more reopening)
  const double span = (max_c + min_c) * kSqrt2 * resolution_m;  // [weighted m]
  const double quantum = std::max(min_c * resolution_m / 256.0, span / 65536.0);
  open_.reset(quantum, span + 2.0 * quantum);
  Node* const nodes = nodes_.data();
  nodes[s] = Node{0.0, -1, open};
  open_.push(heuristic(start_col, start_row), s);

  static constexpr int kDc[8] = {-1, 0, 1, -1, 1, -1, 0, 1};
  static constexpr int kDr[8] = {-1, -1, -1, 0, 0, 1, 1, 1};
  const double kStep[8] = {diagonal, straight, diagonal, straight,
                           straight, diagonal, straight, diagonal};
  // Label-correcting A*: the buckets give the nodes up to a quantum out of f order, so a node
  // may be expanded before its cheapest predecessor and is then reopened when that one is.
  // Reaching the goal only bounds its cost; the search ends when no entry left can have an f
  // (a lower bound on any path through it: h is admissible) below that bound: exact.
  bool found = false;
  double best = kInf;  // the goal's cost so far [weighted m]
  while (!open_.empty() && open_.lowerBound() < best) {
    const std::int32_t u = open_.pop();
    Node& nu = nodes[u];
    if (nu.stamp == closed) continue;  // an older entry of a node already expanded
    nu.stamp = closed;
    if (u == goal) {
      found = true;
      best = nu.g;
      continue;
    }
    const int uc = u % width;
    const int ur = u / width;
    const double gu = nu.g;
    if (gu + heuristic(uc, ur) >= best) continue;  // cannot lead to a cheaper goal
    ++out.expanded;
    const double cu = cw[cost[u]];
    // an interior cell has all 8 neighbours on the grid: no bounds checks (the common case)
    const bool interior = uc > 0 && ur > 0 && uc < width - 1 && ur < height - 1;
    for (int k = 0; k < 8; ++k) {
      const int vc = uc + kDc[k];
      const int vr = ur + kDr[k];
      if (!interior && !inside(vc, vr)) continue;
      const std::int32_t v = u + kDr[k] * width + kDc[k];
      const double cv = cw[cost[v]];
      if (!std::isfinite(cv)) continue;  // not traversable: the edge weighs inf
      const double gv = gu + (cu + cv) * kStep[k];
      Node& nv = nodes[v];
      // (re)open v when this is the first or a cheaper way to it (stamp open or closed in this
      // plan: its g is valid); a closed node is reopened when the bucket order expanded it
      // before its cheapest predecessor
      if ((nv.stamp | 1u) == closed && gv >= nv.g) continue;
      nv = Node{gv, u, open};
      open_.push(gv + heuristic(vc, vr), v);
    }
  }
  if (!found) {
    out.status = PlanStatus::kUnreachable;
    return out;
  }
  out.status = PlanStatus::kOk;
  out.cost = nodes[goal].g;
  std::size_t len = 1;
  for (std::int32_t v = goal; v != s; v = nodes[v].pred) ++len;
  out.cells.resize(2 * len);
  std::size_t i = len;
  for (std::int32_t v = goal;; v = nodes[v].pred) {
    --i;
    out.cells[2 * i] = v % width;
    out.cells[2 * i + 1] = v / width;
    if (v == s) break;
  }
  return out;
}

}  // namespace adaptive_guide
