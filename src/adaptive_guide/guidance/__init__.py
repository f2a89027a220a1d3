"""The guidance chain of the paper, ROS-free: human guidance (Alg. 1), adaptive pulling,
virtual torques shaping and the base admittance controller. See docs/guidance.md."""
