//! Episodes and their outcome: fitness (absolute speed), ΔX, squish, wobble, and an optional trace.
//!
//! The loop is 2D-VSR-Sim v1.2.1 `Locomotion.apply`: `t = 0; while t < T { t += dt; step; act(t) }`
//! with `t` accumulated in f64, so T = 25 s gives **1501 steps** ending at t = 25.0167 s (T = 5 s:
//! 301 steps; T = 1 s: 60 — the rounding of the running sum decides the last step), and the
//! control computed at time t is applied in the next step (one-step lag; the first step runs at the
//! nominal rest lengths). Descriptors are sampled after every step (1501 samples).

use std::f64::consts::{PI, TAU};

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::controller::{Gait, GeneMapping, Genome};
use crate::physics::body::Corner;
use crate::physics::world::{World, NE, NW, SW};
use crate::preset::Preset;
use crate::robot::Shape;
use crate::terrain::Terrain;

/// Why an evaluation produced no outcome. An unstable simulation is an error, never a number.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimError {
    /// The preset has an unusable constant.
    #[error("invalid preset: {0}")]
    InvalidPreset(String),
    /// The evaluation settings are unusable.
    #[error("invalid evaluation config: {0}")]
    InvalidConfig(String),
    /// The genome does not fit the shape.
    #[error("genome has {got} genes but the shape needs {expected}")]
    GenomeMismatch {
        /// 2 + columns of the shape.
        expected: usize,
        /// Genes in the genome.
        got: usize,
    },
    /// A position or velocity became NaN or infinite: the solver blew up.
    #[error("simulation blew up at step {step}: non-finite state")]
    NonFinite {
        /// Step at which it was detected.
        step: usize,
    },
    /// A body moved faster than the preset's limit: the solver blew up.
    #[error("simulation blew up at step {step}: a body moved at {speed_mps:.2} m/s")]
    TooFast {
        /// Step at which it was detected.
        step: usize,
        /// The body's speed.
        speed_mps: f64,
    },
    /// A body sank into the ground deeper than the preset's limit.
    #[error("simulation blew up at step {step}: a body penetrated the ground by {depth_m:.3} m")]
    Penetration {
        /// Step at which it was detected.
        step: usize,
        /// Penetration depth.
        depth_m: f64,
    },
}

/// What to simulate and how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalConfig {
    /// Physical and numerical constants.
    pub preset: Preset,
    /// The robot.
    pub shape: Shape,
    /// How genes map to gait parameters.
    pub mapping: GeneMapping,
    /// Episode length T in s (fitness = |ΔX| / T). The step count is that of the reference loop
    /// (1501 for 25 s).
    pub duration_s: f64,
    /// Record a trace frame every this many steps (plus the initial state); `None`: no trace.
    pub trace_every: Option<usize>,
}

impl Default for EvalConfig {
    /// v1.2.1 preset, biped, lab mapping, 25 s, no trace.
    fn default() -> Self {
        EvalConfig {
            preset: Preset::vsr2d_v121(),
            shape: Shape::biped(),
            mapping: GeneMapping::Lab,
            duration_s: 25.0,
            trace_every: None,
        }
    }
}

/// The state of one voxel in a trace frame.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct VoxelState {
    /// Outer corners, m: NW's top-left, NE's top-right, SE's bottom-right, SW's bottom-left.
    pub corners: [[f64; 2]; 4],
    /// Centre (mean of its four square centres), m.
    pub centre: [f64; 2],
    /// Shoelace area of the corner polygon / s².
    pub area_ratio: f64,
    /// Control u ∈ [−1, 1] set for the next step.
    pub control: f64,
}

/// A snapshot of the robot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TraceFrame {
    /// Simulated time, s.
    pub t_s: f64,
    /// Voxels in shape order.
    pub voxels: Vec<VoxelState>,
    /// Robot centre (mean of voxel centres), m.
    pub centre: [f64; 2],
    /// Pitch: unwrapped angle of the top-left → top-right outer-corner vector, rad.
    pub pitch_rad: f64,
}

/// A recorded episode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trace {
    /// Steps between frames.
    pub every_steps: usize,
    /// Frames, the first at t = 0.
    pub frames: Vec<TraceFrame>,
}

/// The outcome of one evaluation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// |x_c(T) − x_c(0)| / T, m/s (x_c: mean of voxel centres; x_c(0) before the first step).
    pub fitness: f64,
    /// x_c(T) − x_c(0), m.
    pub delta_x: f64,
    /// Population variance over every step of the distance between the bottom-left outer corner
    /// (voxel (0,0) SW) and the top-right outer corner (voxel (2,1) NE), m².
    pub squish: f64,
    /// Population variance over every step of the unwrapped pitch (top-left (0,1) NW → top-right
    /// (2,1) NE outer corners), rad².
    pub wobble: f64,
    /// Steps simulated (1501 for 25 s).
    pub steps: usize,
    /// Simulated time at the end, s (25.0167 for 25 s).
    pub sim_time_s: f64,
    /// The trace, if requested.
    pub trace: Option<Trace>,
}

/// A live robot on a terrain, stepped one `dt` at a time (for the ROS simulation node and tests).
#[derive(Debug, Clone)]
pub struct Simulation {
    world: World,
    gait: Gait,
    mapping: GeneMapping,
    columns: Vec<usize>,
    controls: Vec<f64>,
    t: f64,
    dt: f64,
    area0: f64,
    desc: (usize, usize, usize),
    pitch: f64,
}

fn shoelace(c: &[[f64; 2]; 4]) -> f64 {
    let mut a = 0.0;
    for i in 0..4 {
        let p = c[i];
        let q = c[(i + 1) & 3];
        a += p[0] * q[1] - q[0] * p[1];
    }
    0.5 * a.abs()
}

impl Simulation {
    /// Builds and places the robot (nothing simulated yet; t = 0).
    pub fn new(
        genome: &Genome,
        terrain: &Terrain,
        cfg: &EvalConfig,
    ) -> Result<Simulation, SimError> {
        let expected = 2 + cfg.shape.columns();
        if genome.genes().len() != expected {
            return Err(SimError::GenomeMismatch {
                expected,
                got: genome.genes().len(),
            });
        }
        let world = World::new(&cfg.preset, &cfg.shape, terrain)?;
        let nv = cfg.shape.len();
        let mut s = Simulation {
            world,
            gait: Gait::from_genome(genome, cfg.mapping),
            mapping: cfg.mapping,
            columns: (0..nv).map(|v| cfg.shape.column_of(v)).collect(),
            controls: vec![0.0; nv],
            t: 0.0,
            dt: cfg.preset.dt_s,
            area0: cfg.preset.voxel_side_m * cfg.preset.voxel_side_m,
            desc: cfg.shape.descriptor_voxels(),
            pitch: 0.0,
        };
        s.pitch = s.raw_pitch();
        Ok(s)
    }

    /// One step of `dt`, then the controller sets u(t) for the next step.
    pub fn step(&mut self) -> Result<(), SimError> {
        self.world.step()?;
        self.t += self.dt;
        for v in 0..self.controls.len() {
            let u = self.gait.control(self.columns[v], self.t);
            self.controls[v] = u;
            self.world.actuate_voxel(v, u);
        }
        let p = self.raw_pitch();
        let mut d = p - self.pitch.rem_euclid(TAU);
        // unwrap: bring the increment into (−π, π]
        d = (d + PI).rem_euclid(TAU) - PI;
        self.pitch += d;
        Ok(())
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.t
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.world.step_index()
    }

    /// The terrain.
    pub fn terrain(&self) -> &Terrain {
        self.world.terrain()
    }

    /// The physics world (bodies, springs, contacts), read-only.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Switches to another gait at the current time (the ROS node's live gait change). The new
    /// controls take effect from the next step on.
    pub fn set_genome(&mut self, genome: &Genome) -> Result<(), SimError> {
        let expected = 2 + self.columns.iter().max().map_or(0, |m| m + 1);
        if genome.genes().len() != expected {
            return Err(SimError::GenomeMismatch {
                expected,
                got: genome.genes().len(),
            });
        }
        self.gait = Gait::from_genome(genome, self.mapping);
        Ok(())
    }

    /// The current gait.
    pub fn gait(&self) -> &Gait {
        &self.gait
    }

    /// Robot centre (mean of voxel centres), m.
    pub fn centre(&self) -> [f64; 2] {
        self.world.robot_centre()
    }

    /// Unwrapped pitch, rad.
    pub fn pitch_rad(&self) -> f64 {
        self.pitch
    }

    fn raw_pitch(&self) -> f64 {
        let (_, tl, tr) = self.desc;
        let a = self.world.square_corner(4 * tl + NW, Corner::Tl);
        let b = self.world.square_corner(4 * tr + NE, Corner::Tr);
        (b[1] - a[1]).atan2(b[0] - a[0])
    }

    /// Squish distance: bottom-left outer corner to top-right outer corner, m.
    pub fn squish_distance(&self) -> f64 {
        let (bl, _, tr) = self.desc;
        let a = self.world.square_corner(4 * bl + SW, Corner::Bl);
        let b = self.world.square_corner(4 * tr + NE, Corner::Tr);
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    }

    /// Deepest penetration of any square corner into the ground, m (0 when clear).
    pub fn max_penetration(&self) -> f64 {
        self.world.max_penetration()
    }

    /// A snapshot of the current state.
    pub fn frame(&self) -> TraceFrame {
        let voxels = (0..self.controls.len())
            .map(|v| {
                let corners = self.world.voxel_corners(v);
                VoxelState {
                    corners,
                    centre: self.world.voxel_centre(v),
                    area_ratio: shoelace(&corners) / self.area0,
                    control: self.controls[v],
                }
            })
            .collect();
        TraceFrame {
            t_s: self.t,
            voxels,
            centre: self.world.robot_centre(),
            pitch_rad: self.pitch,
        }
    }
}

/// Running population variance (shifted sums; the shift is the first sample).
#[derive(Default)]
struct Var {
    n: f64,
    shift: f64,
    s1: f64,
    s2: f64,
}

impl Var {
    #[inline]
    fn push(&mut self, x: f64) {
        if self.n == 0.0 {
            self.shift = x;
        }
        let d = x - self.shift;
        self.n += 1.0;
        self.s1 += d;
        self.s2 += d * d;
    }
    fn get(&self) -> f64 {
        if self.n == 0.0 {
            return 0.0;
        }
        let m = self.s1 / self.n;
        (self.s2 / self.n - m * m).max(0.0)
    }
}

/// Simulates one genome on one terrain for `cfg.duration_s` and returns its outcome.
pub fn evaluate(
    genome: &Genome,
    terrain: &Terrain,
    cfg: &EvalConfig,
) -> Result<Evaluation, SimError> {
    if !(cfg.duration_s.is_finite() && cfg.duration_s > 0.0 && cfg.duration_s <= 1.0e5) {
        return Err(SimError::InvalidConfig(format!(
            "duration_s must be in (0, 1e5], got {}",
            cfg.duration_s
        )));
    }
    if cfg.trace_every == Some(0) {
        return Err(SimError::InvalidConfig("trace_every must be >= 1".into()));
    }
    let mut sim = Simulation::new(genome, terrain, cfg)?;
    let x0 = sim.centre()[0];
    let mut trace = cfg.trace_every.map(|k| Trace {
        every_steps: k,
        frames: vec![sim.frame()],
    });
    let mut squish = Var::default();
    let mut wobble = Var::default();
    while sim.time_s() < cfg.duration_s {
        sim.step()?;
        squish.push(sim.squish_distance());
        wobble.push(sim.pitch_rad());
        if let Some(tr) = trace.as_mut() {
            if sim.steps() % tr.every_steps == 0 {
                tr.frames.push(sim.frame());
            }
        }
    }
    let delta_x = sim.centre()[0] - x0;
    Ok(Evaluation {
        fitness: delta_x.abs() / cfg.duration_s,
        delta_x,
        squish: squish.get(),
        wobble: wobble.get(),
        steps: sim.steps(),
        sim_time_s: sim.time_s(),
        trace,
    })
}
