"""Headless roscore bringup of the whole graph (scripts/bringup, docs/bringup.md).

ROS-free parts: parameters (:mod:`.config`), the process supervisor (:mod:`.supervisor`), the
run folder (:mod:`.run_folder`), clearance from the scenario geometry (:mod:`.clearance`), goal
and stop judgement (:mod:`.judge`), per-process CPU and memory (:mod:`.resources`), plots
(:mod:`.plots`) and the orchestration (:mod:`.runner`). The ROS client that watches the run is
:mod:`adaptive_guide.ros.run_monitor`.
"""
