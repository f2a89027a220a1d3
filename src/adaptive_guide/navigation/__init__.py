"""move_base-style obstacle avoidance (paper Sec. II-E) as ROS-free cores.

- :mod:`map_io` reads/writes map_server YAML+PGM maps;
- :mod:`costmap` static layer, obstacle layer (marking + ray-traced clearing), inflation;
- :mod:`footprint` the guided system's footprint: base, arm and the person behind the handle;
- :mod:`global_planner` Dijkstra on the costmap (scipy.sparse.csgraph);
- :mod:`teb` a timed elastic band local planner for the omnidirectional base;
- :mod:`people` people from laser points (legs paired, a constant-velocity Kalman filter each),
  predicted over the horizon with a growing uncertainty; static after a patience time;
- :mod:`ttc_guard` the time-to-collision guard on the predicted people (the last line: a hold);
- :mod:`planner` the move_base-like state machine whose output is X_B_targets (Algorithm 1 input).
"""
