//! # sim-core
//!
//! A fast, deterministic 2-D voxel soft-robot simulator, equivalent to 2D-VSR-Sim v1.2.1 (Medvet,
//! Bartoli, De Lorenzo, Seriani, SoftwareX 2020) on dyn4j 3.3.0, as used by "Robustness for Free:
//! Quality-Diversity Driven Discovery of Agile Soft Robotic Gaits" (Daly … Rieffel, RoboSoft 2024).
//!
//! * [`preset`]: every constant, in one named preset ([`Preset::vsr2d_v121`]);
//! * [`terrain`]: the six paper terrains, parametric specs and point lists;
//! * [`robot`]: voxel shapes on a grid ([`Shape::biped`]);
//! * [`controller`]: genome → sinusoidal column gait;
//! * [`physics`]: bodies, springs, ropes, contacts, the sequential-impulse solver and the step;
//! * [`evaluation`]: episodes, outcomes (fitness, ΔX, squish, wobble) and traces;
//! * [`batch`]: parallel evaluation (rayon) in lock-step packs of [`LANES`], bit-identical to
//!   serial.
//!
//! Pure library: no I/O, no global state, no threads of its own besides rayon in [`batch`].
//!
//! **Speed.** Robots of a batch share their topology, so [`LANES`] of them are stepped in lock-step,
//! one per SIMD lane ([`physics::lanes`], [`evaluate_pack`]); contacts and the narrow phase run per
//! lane. Every lane does the scalar engine's operations in the scalar order, so an outcome is
//! bit-identical whatever pack, lane or neighbours it gets, and identical to the scalar engine this
//! crate had before the packs (`examples/fingerprint.rs` prints the same checksum).
//!
//! ```
//! use sim_core::{evaluate, EvalConfig, Genome, Shape, Terrain};
//! let cfg = EvalConfig { duration_s: 1.0, ..EvalConfig::default() };
//! let g = Genome::new(vec![0.87, 0.77, 0.18, 0.10, 0.41], &Shape::biped()).unwrap();
//! let e = evaluate(&g, &Terrain::parse("flat").unwrap(), &cfg).unwrap();
//! // f64 accumulation of dt = 1/60, as the reference: 1 s takes 60 steps, 5 s 301, 25 s 1501
//! assert_eq!(e.steps, 60);
//! ```

#![deny(missing_docs)]

pub mod batch;
pub mod controller;
pub mod evaluation;
pub mod physics;
pub mod preset;
pub mod robot;
pub mod terrain;

pub use batch::evaluate_batch;
pub use controller::{Gait, GeneMapping, Genome, GenomeError};
pub use evaluation::{
    evaluate, evaluate_pack, EvalConfig, Evaluation, SimError, Simulation, Trace, TraceFrame,
    VoxelState,
};
pub use physics::lanes::LANES;
pub use preset::Preset;
pub use robot::{Shape, ShapeError};
pub use terrain::{Terrain, TerrainError, TerrainInfo, PAPER_TERRAINS};
