// Python binding of the grid A* (grid_astar.hpp): `adaptive_guide.grid_astar`.
// Used by adaptive_guide.navigation.global_planner.GridPlanner; the search runs without the GIL
// (the obstacle-avoidance node's callbacks keep running while it plans).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cstdint>

#include "adaptive_guide/grid_astar.hpp"

namespace py = pybind11;
using adaptive_guide::GridAStar;
using adaptive_guide::GridAStarParams;
using adaptive_guide::GridPath;
using adaptive_guide::PlanStatus;

namespace {

using CostArray = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

// (status name, cells (K, 2) int32 (col, row), cost [weighted m], expanded nodes)
py::tuple plan(GridAStar& astar, const CostArray& cost, int start_col, int start_row, int goal_col,
               int goal_row, double resolution_m, double neutral_cost, double cost_factor,
               double unknown_cost, bool allow_unknown) {
  if (cost.ndim() != 2) throw py::value_error("cost must be a 2-D (height, width) array");
  const auto height = static_cast<int>(cost.shape(0));
  const auto width = static_cast<int>(cost.shape(1));
  const GridAStarParams params{neutral_cost, cost_factor, unknown_cost, allow_unknown};
  GridPath path;
  {
    py::gil_scoped_release release;
    path = astar.plan(cost.data(), width, height, resolution_m, start_col, start_row, goal_col,
                      goal_row, params);
  }
  const auto k = static_cast<py::ssize_t>(path.cells.size() / 2);
  py::array_t<std::int32_t> cells({k, static_cast<py::ssize_t>(2)});
  std::copy(path.cells.begin(), path.cells.end(), cells.mutable_data());
  return py::make_tuple(adaptive_guide::planStatusName(path.status), cells, path.cost,
                        path.expanded);
}

}  // namespace

PYBIND11_MODULE(grid_astar, m) {
  m.doc() = "Exact A* on the global planner's 8-connected costmap grid (costmap_2d costs), C++.";
  py::class_<GridAStar>(m, "GridAStar",
                        "A* whose buffers are kept for the next plan of the same grid size.")
      .def(py::init<>())
      .def("plan", &plan, py::arg("cost"), py::arg("start_col"), py::arg("start_row"),
           py::arg("goal_col"), py::arg("goal_row"), py::arg("resolution_m"),
           py::arg("neutral_cost"), py::arg("cost_factor"), py::arg("unknown_cost"),
           py::arg("allow_unknown"),
           "plan(cost uint8 (h, w), start_col, start_row, goal_col, goal_row, resolution_m, "
           "neutral_cost, cost_factor, unknown_cost, allow_unknown) -> (status, cells (K, 2) "
           "int32 (col, row), cost [weighted m], expanded). status: 'ok', 'invalid_grid', "
           "'invalid_resolution', 'invalid_params', 'start_off_map', 'goal_off_map', "
           "'start_blocked', 'goal_blocked', 'unreachable'.");
  m.def(
      "cell_weights",
      [](double neutral_cost, double cost_factor, double unknown_cost, bool allow_unknown) {
        const auto w =
            GridAStar::cellWeights({neutral_cost, cost_factor, unknown_cost, allow_unknown});
        py::array_t<double> out(static_cast<py::ssize_t>(w.size()));
        std::copy(w.begin(), w.end(), out.mutable_data());
        return out;
      },
      py::arg("neutral_cost"), py::arg("cost_factor"), py::arg("unknown_cost"),
      py::arg("allow_unknown"), "The per-cell weight [1/m] of each cost 0..255 (inf: blocked).");
}
