# The goal region (outcome "reached") of both lanes: base_link within a base radius of X_B_goal
# and Σ_H (ground truth) within radius_person_m of it. The one judge of both lanes
# (adaptive_guide.evaluation.judge.GoalJudge, load_goal_region) reads this file: scripts/bringup,
# the in-process lane (scripts/experiment) and the lanes-agreement twin (experiments/compare.py).
radius_person_m: 1.6            # Σ_H walks D2 + D3 = 1.2 m behind the base
radius_base_m: 0.35             # scripts/bringup (without the planner: with it, the planner's
                                # SUCCEEDED is the base's arrival) and its in-process twin
validation_radius_base_m: 0.15  # the validation study's trials (Sec. III-B) stop the base
                                # closer to the last target
