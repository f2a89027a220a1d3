"""The person's interface (issue 14), ROS-free: place names matched to the places file
(matching.py), the destination node's body (destination.py), scripts/guide's keys (keys.py)."""
