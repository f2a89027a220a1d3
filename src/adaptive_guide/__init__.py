"""adaptive_guide: a mobile manipulator that guides a blind person holding its end-effector.

Re-implements Balatti, Ozdamar, Sirintuna et al., "Robot-Assisted Navigation for Visually
Impaired through Adaptive Impedance and Path Planning". The modules here are ROS-free cores;
`nodes/` holds the thin rospy shells. `adaptive_guide.impedance` is the C++ Cartesian impedance
controller (KDL) compiled by the package build.
"""

__version__ = "0.1.0"
