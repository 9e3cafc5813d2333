//! The physics engine: a re-implementation of the parts of dyn4j 3.3.0 that 2D-VSR-Sim v1.2.1 uses.
//!
//! * [`body`]: rigid bodies (welded corner squares merged into one body) and their square fixtures;
//! * [`joint`]: soft distance springs (frequency / damping-ratio soft constraint) and ropes;
//! * [`collide`]: convex-polygon contact manifolds (SAT + clipping);
//! * [`contact`]: sequential-impulse contact constraints with friction, restitution and position
//!   correction;
//! * [`lanes`]: one value per robot of a lock-step pack (SIMD);
//! * [`world`]: the robots on a terrain and the step.

pub mod body;
pub mod collide;
pub mod contact;
pub mod joint;
pub mod lanes;
pub mod world;

pub use world::{RobotView, World};
