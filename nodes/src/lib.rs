//! The vsr command-line tool and ROS 2 nodes: a thin shell around sim-core, optim and experiment.

pub mod cli;
pub mod launch;
pub mod node;
pub mod record;
