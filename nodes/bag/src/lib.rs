//! rosbag2 MCAP bags (under construction)
