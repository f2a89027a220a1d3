// gtest suite of the grid A* (grid_astar.hpp): the path cost equals a brute-force shortest path
// (Bellman-Ford relaxation to a fixed point, edge weights written from the formula here, not
// from the library) on random small grids; the path is a valid 8-connected path of traversable
// cells whose weights sum to that cost; unreachable goals, start == goal, blocked and off-map
// cells and invalid inputs give their status.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <random>
#include <vector>

#include "adaptive_guide/grid_astar.hpp"

using adaptive_guide::GridAStar;
using adaptive_guide::GridAStarParams;
using adaptive_guide::GridPath;
using adaptive_guide::PlanStatus;

namespace {

constexpr double kRes = 0.05;  // [m]
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Grid {
  int w = 0, h = 0;
  std::vector<std::uint8_t> cost;
  std::uint8_t at(int c, int r) const { return cost[static_cast<std::size_t>(r * w + c)]; }
};

// The global planner's per-cell weight [1/m], written out from its docstring.
double cellWeight(std::uint8_t cost, const GridAStarParams& p) {
  if (cost == 255) return p.allow_unknown ? p.neutral_cost + p.unknown_cost : kInf;
  if (cost >= 253) return kInf;
  return p.neutral_cost + p.cost_factor * cost / 252.0;
}

// Brute force: relax every edge until nothing changes (no heap, no heuristic).
double bruteForce(const Grid& g, int sc, int sr, int gc, int gr, const GridAStarParams& p) {
  std::vector<double> d(static_cast<std::size_t>(g.w * g.h), kInf);
  d[static_cast<std::size_t>(sr * g.w + sc)] = 0.0;
  bool changed = true;
  while (changed) {
    changed = false;
    for (int r = 0; r < g.h; ++r) {
      for (int c = 0; c < g.w; ++c) {
        const double du = d[static_cast<std::size_t>(r * g.w + c)];
        const double cu = cellWeight(g.at(c, r), p);
        if (!std::isfinite(du) || !std::isfinite(cu)) continue;
        for (int dr = -1; dr <= 1; ++dr) {
          for (int dc = -1; dc <= 1; ++dc) {
            const int vc = c + dc, vr = r + dr;
            if ((dr == 0 && dc == 0) || vc < 0 || vr < 0 || vc >= g.w || vr >= g.h) continue;
            const double cv = cellWeight(g.at(vc, vr), p);
            if (!std::isfinite(cv)) continue;
            const double wt = std::hypot(dr, dc) * kRes * 0.5 * (cu + cv);
            double& dv = d[static_cast<std::size_t>(vr * g.w + vc)];
            if (du + wt < dv * (1.0 - 1e-15)) {  // a real improvement, not a rounding wobble
              dv = du + wt;
              changed = true;
            }
          }
        }
      }
    }
  }
  return d[static_cast<std::size_t>(gr * g.w + gc)];
}

// Random costmap_2d-like grid: free cells, inflated costs 1..252, boxes of 253/254, unknown.
Grid randomGrid(std::mt19937& rng, int w, int h, bool with_unknown) {
  Grid g{w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h), 0)};
  std::uniform_int_distribution<int> cost(0, 252), pc(0, w - 1), pr(0, h - 1), size(1, 5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (auto& c : g.cost) c = u(rng) < 0.5 ? 0 : static_cast<std::uint8_t>(cost(rng));
  for (int b = 0; b < (w * h) / 40; ++b) {
    const int c0 = pc(rng), r0 = pr(rng), bw = size(rng), bh = size(rng);
    const std::uint8_t v = u(rng) < 0.5 ? 254 : 253;
    for (int r = r0; r < std::min(h, r0 + bh); ++r)
      for (int c = c0; c < std::min(w, c0 + bw); ++c)
        g.cost[static_cast<std::size_t>(r * w + c)] = v;
  }
  if (with_unknown) {
    for (auto& c : g.cost)
      if (c < 253 && u(rng) < 0.15) c = 255;
  }
  return g;
}

// Checks the path: ends, 8-connected unit moves, traversable cells, weights summing to cost.
void expectValidPath(const Grid& g, const GridPath& path, int sc, int sr, int gc, int gr,
                     const GridAStarParams& p) {
  ASSERT_GE(path.cells.size(), 2u);
  const std::size_t k = path.cells.size() / 2;
  EXPECT_EQ(path.cells[0], sc);
  EXPECT_EQ(path.cells[1], sr);
  EXPECT_EQ(path.cells[2 * k - 2], gc);
  EXPECT_EQ(path.cells[2 * k - 1], gr);
  double sum = 0.0;
  for (std::size_t i = 0; i < k; ++i) {
    const int c = path.cells[2 * i], r = path.cells[2 * i + 1];
    ASSERT_TRUE(std::isfinite(cellWeight(g.at(c, r), p))) << "blocked cell on the path";
    if (i == 0) continue;
    const int dc = c - path.cells[2 * i - 2], dr = r - path.cells[2 * i - 1];
    ASSERT_LE(std::abs(dc), 1);
    ASSERT_LE(std::abs(dr), 1);
    ASSERT_TRUE(dc != 0 || dr != 0);
    sum += std::hypot(dc, dr) * kRes * 0.5 *
           (cellWeight(g.at(c, r), p) +
            cellWeight(g.at(path.cells[2 * i - 2], path.cells[2 * i - 1]), p));
  }
  EXPECT_NEAR(sum, path.cost, 1e-12 * path.cost);
}

}  // namespace

TEST(GridAStar, CostEqualsBruteForceOnRandomGrids) {
  std::mt19937 rng(13);
  GridAStar astar;  // one planner for all: its buffers are reused across sizes and plans
  int found = 0, unreachable = 0;
  for (int trial = 0; trial < 120; ++trial) {
    const int w = 5 + trial % 23, h = 4 + (trial * 7) % 19;
    GridAStarParams p;
    p.allow_unknown = trial % 4 != 3;
    p.cost_factor = trial % 5 == 0 ? 0.0 : 3.0;
    p.neutral_cost = trial % 7 == 0 ? 0.2 : 1.0;
    if (trial % 11 == 5) {  // the params' extremes: wide buckets, many entries out of order
      p.neutral_cost = 0.01;
      p.cost_factor = 100.0;
      p.unknown_cost = 100.0;
    }
    const Grid g = randomGrid(rng, w, h, trial % 2 == 0);
    std::uniform_int_distribution<int> pc(0, w - 1), pr(0, h - 1);
    int sc, sr, gc, gr;
    do {
      sc = pc(rng), sr = pr(rng);
    } while (!std::isfinite(cellWeight(g.at(sc, sr), p)));
    do {
      gc = pc(rng), gr = pr(rng);
    } while (!std::isfinite(cellWeight(g.at(gc, gr), p)) || (gc == sc && gr == sr));
    const double ref = bruteForce(g, sc, sr, gc, gr, p);
    const GridPath path = astar.plan(g.cost.data(), w, h, kRes, sc, sr, gc, gr, p);
    if (!std::isfinite(ref)) {
      EXPECT_EQ(path.status, PlanStatus::kUnreachable) << "trial " << trial;
      ++unreachable;
      continue;
    }
    ASSERT_EQ(path.status, PlanStatus::kOk) << "trial " << trial;
    EXPECT_NEAR(path.cost, ref, 1e-9 * ref) << "trial " << trial;
    expectValidPath(g, path, sc, sr, gc, gr, p);
    ++found;
  }
  EXPECT_GE(found, 80);
  EXPECT_GE(unreachable, 1);
}

TEST(GridAStar, CostEqualsBruteForceOnLargerGrids) {
  // long searches: the open list's buckets are spread many times, equal f values abound
  std::mt19937 rng(29);
  GridAStar astar;
  for (int trial = 0; trial < 6; ++trial) {
    GridAStarParams p;
    const int w = 70 + 5 * trial, h = 50;
    Grid g = randomGrid(rng, w, h, trial % 2 == 1);
    if (trial == 0) std::fill(g.cost.begin(), g.cost.end(), 0);  // uniform: ties everywhere
    int sc = 1, sr = 1 + trial, gc = w - 2, gr = h - 2 - trial;
    g.cost[static_cast<std::size_t>(sr * w + sc)] = 0;
    g.cost[static_cast<std::size_t>(gr * w + gc)] = 0;
    const double ref = bruteForce(g, sc, sr, gc, gr, p);
    const GridPath path = astar.plan(g.cost.data(), w, h, kRes, sc, sr, gc, gr, p);
    if (!std::isfinite(ref)) {
      EXPECT_EQ(path.status, PlanStatus::kUnreachable);
      continue;
    }
    ASSERT_EQ(path.status, PlanStatus::kOk) << "trial " << trial;
    EXPECT_NEAR(path.cost, ref, 1e-9 * ref) << "trial " << trial;
    expectValidPath(g, path, sc, sr, gc, gr, p);
  }
}

TEST(GridAStar, StopsEarlyOnAnOpenGrid) {
  // 200 x 200 free cells, goal 10 cells away: A* expands a small fraction of the grid
  Grid g{200, 200, std::vector<std::uint8_t>(200 * 200, 0)};
  GridAStar astar;
  const GridPath path = astar.plan(g.cost.data(), g.w, g.h, kRes, 100, 100, 110, 100, {});
  ASSERT_EQ(path.status, PlanStatus::kOk);
  EXPECT_NEAR(path.cost, 10 * kRes, 1e-12);
  EXPECT_LT(path.expanded, 200u);
}

TEST(GridAStar, UnreachableGoal) {
  Grid g{40, 30, std::vector<std::uint8_t>(40 * 30, 0)};
  for (int r = 0; r < g.h; ++r) g.cost[static_cast<std::size_t>(r * g.w + 20)] = 253;
  GridAStar astar;
  const GridPath path = astar.plan(g.cost.data(), g.w, g.h, kRes, 5, 5, 35, 5, {});
  EXPECT_EQ(path.status, PlanStatus::kUnreachable);
  EXPECT_TRUE(path.cells.empty());
  // unknown cells block only without allow_unknown
  for (int r = 0; r < g.h; ++r) g.cost[static_cast<std::size_t>(r * g.w + 20)] = 255;
  EXPECT_EQ(astar.plan(g.cost.data(), g.w, g.h, kRes, 5, 5, 35, 5, {}).status, PlanStatus::kOk);
  GridAStarParams closed;
  closed.allow_unknown = false;
  EXPECT_EQ(astar.plan(g.cost.data(), g.w, g.h, kRes, 5, 5, 35, 5, closed).status,
            PlanStatus::kUnreachable);
}

TEST(GridAStar, StartEqualsGoal) {
  Grid g{10, 10, std::vector<std::uint8_t>(100, 7)};
  GridAStar astar;
  const GridPath path = astar.plan(g.cost.data(), g.w, g.h, kRes, 3, 4, 3, 4, {});
  ASSERT_EQ(path.status, PlanStatus::kOk);
  EXPECT_EQ(path.cost, 0.0);
  ASSERT_EQ(path.cells.size(), 2u);
  EXPECT_EQ(path.cells[0], 3);
  EXPECT_EQ(path.cells[1], 4);
}

TEST(GridAStar, StartOrGoalBlockedOrOffTheMap) {
  Grid g{20, 20, std::vector<std::uint8_t>(400, 0)};
  g.cost[5 * 20 + 5] = 254;  // lethal
  g.cost[6 * 20 + 6] = 253;  // inscribed
  g.cost[7 * 20 + 7] = 255;  // unknown
  GridAStar astar;
  const GridAStarParams p;
  auto status = [&](int sc, int sr, int gc, int gr, const GridAStarParams& q) {
    return astar.plan(g.cost.data(), g.w, g.h, kRes, sc, sr, gc, gr, q).status;
  };
  EXPECT_EQ(status(5, 5, 15, 15, p), PlanStatus::kStartBlocked);
  EXPECT_EQ(status(6, 6, 15, 15, p), PlanStatus::kStartBlocked);
  EXPECT_EQ(status(15, 15, 5, 5, p), PlanStatus::kGoalBlocked);
  EXPECT_EQ(status(15, 15, 6, 6, p), PlanStatus::kGoalBlocked);
  EXPECT_EQ(status(15, 15, 7, 7, p), PlanStatus::kOk);
  GridAStarParams closed;
  closed.allow_unknown = false;
  EXPECT_EQ(status(7, 7, 15, 15, closed), PlanStatus::kStartBlocked);
  EXPECT_EQ(status(15, 15, 7, 7, closed), PlanStatus::kGoalBlocked);
  EXPECT_EQ(status(-1, 0, 15, 15, p), PlanStatus::kStartOffMap);
  EXPECT_EQ(status(0, 20, 15, 15, p), PlanStatus::kStartOffMap);
  EXPECT_EQ(status(1, 1, 20, 0, p), PlanStatus::kGoalOffMap);
  EXPECT_EQ(status(1, 1, 0, -3, p), PlanStatus::kGoalOffMap);
}

TEST(GridAStar, InvalidInputs) {
  Grid g{8, 8, std::vector<std::uint8_t>(64, 0)};
  GridAStar astar;
  const GridAStarParams p;
  EXPECT_EQ(astar.plan(g.cost.data(), 8, 8, std::nan(""), 0, 0, 7, 7, p).status,
            PlanStatus::kInvalidResolution);
  EXPECT_EQ(astar.plan(g.cost.data(), 8, 8, 0.0, 0, 0, 7, 7, p).status,
            PlanStatus::kInvalidResolution);
  EXPECT_EQ(astar.plan(g.cost.data(), 0, 8, kRes, 0, 0, 7, 7, p).status, PlanStatus::kInvalidGrid);
  EXPECT_EQ(astar.plan(nullptr, 8, 8, kRes, 0, 0, 7, 7, p).status, PlanStatus::kInvalidGrid);
  GridAStarParams bad = p;
  bad.neutral_cost = std::nan("");
  EXPECT_EQ(astar.plan(g.cost.data(), 8, 8, kRes, 0, 0, 7, 7, bad).status,
            PlanStatus::kInvalidParams);
  bad = p;
  bad.cost_factor = -1.0;
  EXPECT_EQ(astar.plan(g.cost.data(), 8, 8, kRes, 0, 0, 7, 7, bad).status,
            PlanStatus::kInvalidParams);
  // after the failures the planner still plans
  EXPECT_EQ(astar.plan(g.cost.data(), 8, 8, kRes, 0, 0, 7, 7, p).status, PlanStatus::kOk);
  EXPECT_STREQ(adaptive_guide::planStatusName(PlanStatus::kUnreachable), "unreachable");
}

TEST(GridAStar, CellWeightsFollowTheFormula) {
  const auto w = GridAStar::cellWeights({});
  EXPECT_EQ(w[0], 1.0);
  EXPECT_EQ(w[252], 1.0 + 3.0 * 252 / 252.0);
  EXPECT_EQ(w[100], 1.0 + 3.0 * 100 / 252.0);
  EXPECT_TRUE(std::isinf(w[253]));
  EXPECT_TRUE(std::isinf(w[254]));
  EXPECT_EQ(w[255], 3.0);
}
