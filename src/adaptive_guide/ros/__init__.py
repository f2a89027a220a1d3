"""ROS glue shared by the nodes: parameter loading, message conversion. The only part of the
library that imports rospy; the cores never do."""
