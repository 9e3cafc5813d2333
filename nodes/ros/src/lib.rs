//! ROS 2 plumbing (under construction)
