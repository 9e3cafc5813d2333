//! vsr_msgs (under construction)
