//! The ROS 2 nodes of the suite: sim, optimiser and repertoire.
