"""Evaluation of a guided walk, shared by both lanes (the ROS bringup and the in-process
experiments), ROS-free: it imports neither rospy nor ``bringup``, ``ros`` or ``experiments``.

- :mod:`.polygons`: plan-view distances (point, segment, convex polygon; penetration depth).
- :mod:`.clearance`: the clearance and contact model of base, arm and person against the
  scenario's obstacles (:class:`~.clearance.ClearanceModel`, :func:`~.clearance.ee_in_odom`).
- :mod:`.judge`: the goal region (config/goal_region.yaml), the one goal / abort judge of both
  lanes (:class:`~.judge.GoalJudge`), the outcomes and the safe-stop check (StopWatch).
- :mod:`.footprint`: the base's swept footprint and the person's time outside it.
- :mod:`.trace`: the run trace (:class:`~.trace.RunTrace`) and its array form, the lateral
  deviation |p_y|.
- :mod:`.report`: the report's figures (:func:`~.report.compute_report`).
"""
