"""Headless roscore bringup of the whole graph (scripts/bringup, docs/bringup.md).

ROS-free parts: parameters (:mod:`.config`), which nodes with which parameters and the goal
(:mod:`.planning`), the process orchestration (:mod:`.running`), report.json, trace.csv, plots
and summary (:mod:`.reporting`, :mod:`.plots`), the process supervisor (:mod:`.supervisor`),
the run folder (:mod:`.run_folder`) and per-process CPU and memory (:mod:`.resources`). The
clearance model, the goal judge and the metrics are :mod:`adaptive_guide.evaluation`'s (shared
with the in-process lane). The ROS client that watches the run is
:mod:`adaptive_guide.ros.run_monitor`; this package never imports it (scripts/bringup hands the
runner a factory).
"""
