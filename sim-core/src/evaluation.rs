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
use crate::physics::lanes::{F64x8, Lanes, LANES};
use crate::physics::world::{RobotView, World, NE, NW, SW};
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

/// Robots of one [`World`] and their controllers: the driver shared by [`Simulation`] (one lane)
/// and [`evaluate_pack`] (up to [`LANES`]).
#[derive(Debug, Clone)]
struct Pack<V: Lanes> {
    world: World<V>,
    gaits: Vec<Gait>,
    mapping: GeneMapping,
    columns: Vec<usize>,
    controls: Vec<Vec<f64>>,
    column_u: Vec<f64>,
    t: f64,
    dt: f64,
    area0: f64,
    desc: (usize, usize, usize),
    pitch: Vec<f64>,
}

/// `x.rem_euclid(2π)`, skipping the `fmod` when x is already in [0, 2π) (where it returns x).
#[inline]
fn rem_tau(x: f64) -> f64 {
    if (0.0..TAU).contains(&x) {
        x
    } else {
        x.rem_euclid(TAU)
    }
}

fn check_genome(genome: &Genome, shape: &Shape) -> Result<(), SimError> {
    let expected = 2 + shape.columns();
    if genome.genes().len() != expected {
        return Err(SimError::GenomeMismatch {
            expected,
            got: genome.genes().len(),
        });
    }
    Ok(())
}

impl<V: Lanes> Pack<V> {
    /// Builds and places one robot per genome (each checked to fit the shape; at most `V::N`).
    fn new(genomes: &[&Genome], terrain: &Terrain, cfg: &EvalConfig) -> Result<Pack<V>, SimError> {
        let world = World::with_lanes(&cfg.preset, &cfg.shape, terrain, genomes.len())?;
        let nv = cfg.shape.len();
        let mut p = Pack {
            world,
            gaits: genomes
                .iter()
                .map(|g| Gait::from_genome(g, cfg.mapping))
                .collect(),
            mapping: cfg.mapping,
            columns: (0..nv).map(|v| cfg.shape.column_of(v)).collect(),
            controls: vec![vec![0.0; nv]; genomes.len()],
            column_u: vec![0.0; cfg.shape.columns()],
            t: 0.0,
            dt: cfg.preset.dt_s,
            area0: cfg.preset.voxel_side_m * cfg.preset.voxel_side_m,
            desc: cfg.shape.descriptor_voxels(),
            pitch: vec![0.0; genomes.len()],
        };
        for l in 0..genomes.len() {
            p.pitch[l] = p.raw_pitch(l);
        }
        Ok(p)
    }

    /// One step of `dt` for every lane, then each controller sets u(t) for the next step.
    fn step(&mut self) {
        self.world.step();
        self.t += self.dt;
        for l in 0..self.gaits.len() {
            if self.world.error(l).is_some() {
                continue;
            }
            for (c, u) in self.column_u.iter_mut().enumerate() {
                *u = self.gaits[l].control(c, self.t);
            }
            for v in 0..self.columns.len() {
                let u = self.column_u[self.columns[v]];
                self.controls[l][v] = u;
                self.world.actuate_voxel(l, v, u);
            }
            let p = self.raw_pitch(l);
            let mut d = p - rem_tau(self.pitch[l]);
            // unwrap: bring the increment into (−π, π]
            d = rem_tau(d + PI) - PI;
            self.pitch[l] += d;
        }
    }

    fn raw_pitch(&self, l: usize) -> f64 {
        let (_, tl, tr) = self.desc;
        let r = self.world.robot(l);
        let a = r.square_corner(4 * tl + NW, Corner::Tl);
        let b = r.square_corner(4 * tr + NE, Corner::Tr);
        (b[1] - a[1]).atan2(b[0] - a[0])
    }

    fn squish_distance(&self, l: usize) -> f64 {
        let (bl, _, tr) = self.desc;
        let r = self.world.robot(l);
        let a = r.square_corner(4 * bl + SW, Corner::Bl);
        let b = r.square_corner(4 * tr + NE, Corner::Tr);
        ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
    }

    fn frame(&self, l: usize) -> TraceFrame {
        let r = self.world.robot(l);
        let voxels = (0..self.columns.len())
            .map(|v| {
                let corners = r.voxel_corners(v);
                VoxelState {
                    corners,
                    centre: r.voxel_centre(v),
                    area_ratio: shoelace(&corners) / self.area0,
                    control: self.controls[l][v],
                }
            })
            .collect();
        TraceFrame {
            t_s: self.t,
            voxels,
            centre: r.centre(),
            pitch_rad: self.pitch[l],
        }
    }
}

/// A live robot on a terrain, stepped one `dt` at a time (for the ROS simulation node and tests).
#[derive(Debug, Clone)]
pub struct Simulation {
    pack: Pack<f64>,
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
        check_genome(genome, &cfg.shape)?;
        Ok(Simulation {
            pack: Pack::new(&[genome], terrain, cfg)?,
        })
    }

    /// One step of `dt`, then the controller sets u(t) for the next step. After an error every
    /// further call returns the same error.
    pub fn step(&mut self) -> Result<(), SimError> {
        if let Some(e) = self.pack.world.error(0) {
            return Err(e.clone());
        }
        self.pack.step();
        match self.pack.world.error(0) {
            Some(e) => Err(e.clone()),
            None => Ok(()),
        }
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.pack.t
    }

    /// Steps taken.
    pub fn steps(&self) -> usize {
        self.pack.world.step_index()
    }

    /// The terrain.
    pub fn terrain(&self) -> &Terrain {
        self.pack.world.terrain()
    }

    /// The robot's physics (bodies, contacts, energy), read-only.
    pub fn world(&self) -> RobotView<'_, f64> {
        self.pack.world.robot(0)
    }

    /// Switches to another gait at the current time (the ROS node's live gait change). The new
    /// controls take effect from the next step on.
    pub fn set_genome(&mut self, genome: &Genome) -> Result<(), SimError> {
        let expected = 2 + self.pack.columns.iter().max().map_or(0, |m| m + 1);
        if genome.genes().len() != expected {
            return Err(SimError::GenomeMismatch {
                expected,
                got: genome.genes().len(),
            });
        }
        self.pack.gaits[0] = Gait::from_genome(genome, self.pack.mapping);
        Ok(())
    }

    /// The current gait.
    pub fn gait(&self) -> &Gait {
        &self.pack.gaits[0]
    }

    /// Robot centre (mean of voxel centres), m.
    pub fn centre(&self) -> [f64; 2] {
        self.world().centre()
    }

    /// Unwrapped pitch, rad.
    pub fn pitch_rad(&self) -> f64 {
        self.pack.pitch[0]
    }

    /// Squish distance: bottom-left outer corner to top-right outer corner, m.
    pub fn squish_distance(&self) -> f64 {
        self.pack.squish_distance(0)
    }

    /// Deepest penetration of any square corner into the ground, m (0 when clear).
    pub fn max_penetration(&self) -> f64 {
        self.world().max_penetration()
    }

    /// A snapshot of the current state.
    pub fn frame(&self) -> TraceFrame {
        self.pack.frame(0)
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

fn check_config(cfg: &EvalConfig) -> Result<(), SimError> {
    if !(cfg.duration_s.is_finite() && cfg.duration_s > 0.0 && cfg.duration_s <= 1.0e5) {
        return Err(SimError::InvalidConfig(format!(
            "duration_s must be in (0, 1e5], got {}",
            cfg.duration_s
        )));
    }
    if cfg.trace_every == Some(0) {
        return Err(SimError::InvalidConfig("trace_every must be >= 1".into()));
    }
    Ok(())
}

/// Simulates one genome on one terrain for `cfg.duration_s` and returns its outcome (a pack of
/// one: [`evaluate_pack`]).
pub fn evaluate(
    genome: &Genome,
    terrain: &Terrain,
    cfg: &EvalConfig,
) -> Result<Evaluation, SimError> {
    let mut r = evaluate_pack(std::slice::from_ref(genome), terrain, cfg);
    r.pop()
        .unwrap_or_else(|| Err(SimError::InvalidConfig("no genome".into())))
}

/// Evaluates `genomes` on the calling thread, [`LANES`] at a time in lock-step, in input order.
/// Each outcome is bit-identical to [`evaluate`] of that genome alone: the lanes never mix.
pub fn evaluate_pack(
    genomes: &[Genome],
    terrain: &Terrain,
    cfg: &EvalConfig,
) -> Vec<Result<Evaluation, SimError>> {
    if let Err(e) = check_config(cfg) {
        return vec![Err(e); genomes.len()];
    }
    genomes
        .chunks(LANES)
        .flat_map(|chunk| run_pack(chunk, terrain, cfg))
        .collect()
}

/// Per-lane bookkeeping of an episode.
struct Episode {
    x0: f64,
    squish: Var,
    wobble: Var,
    trace: Option<Trace>,
}

fn run_pack(
    genomes: &[Genome],
    terrain: &Terrain,
    cfg: &EvalConfig,
) -> Vec<Result<Evaluation, SimError>> {
    let mut out: Vec<Option<Result<Evaluation, SimError>>> = genomes
        .iter()
        .map(|g| check_genome(g, &cfg.shape).err().map(Err))
        .collect();
    let slots: Vec<usize> = (0..genomes.len()).filter(|&i| out[i].is_none()).collect();
    if !slots.is_empty() {
        let loaded: Vec<&Genome> = slots.iter().map(|&i| &genomes[i]).collect();
        // one robot alone runs scalar; more share the lanes of a pack
        let results = if loaded.len() == 1 {
            Pack::<f64>::new(&loaded, terrain, cfg).map(|p| run_episodes(p, cfg))
        } else {
            Pack::<F64x8>::new(&loaded, terrain, cfg).map(|p| run_episodes(p, cfg))
        }
        .unwrap_or_else(|e| vec![Err(e); loaded.len()]);
        for (&i, r) in slots.iter().zip(results) {
            out[i] = Some(r);
        }
    }
    out.into_iter()
        .map(|r| r.unwrap_or_else(|| Err(SimError::InvalidConfig("not evaluated".into()))))
        .collect()
}

fn run_episodes<V: Lanes>(
    mut pack: Pack<V>,
    cfg: &EvalConfig,
) -> Vec<Result<Evaluation, SimError>> {
    let n = pack.gaits.len();
    let mut eps: Vec<Episode> = (0..n)
        .map(|l| Episode {
            x0: pack.world.robot(l).centre()[0],
            squish: Var::default(),
            wobble: Var::default(),
            trace: cfg.trace_every.map(|k| Trace {
                every_steps: k,
                frames: vec![pack.frame(l)],
            }),
        })
        .collect();
    while pack.t < cfg.duration_s {
        pack.step();
        let steps = pack.world.step_index();
        for (l, ep) in eps.iter_mut().enumerate() {
            if pack.world.error(l).is_some() {
                continue;
            }
            ep.squish.push(pack.squish_distance(l));
            ep.wobble.push(pack.pitch[l]);
            if let Some(tr) = ep.trace.as_mut() {
                if steps.is_multiple_of(tr.every_steps) {
                    tr.frames.push(pack.frame(l));
                }
            }
        }
        if (0..n).all(|l| pack.world.error(l).is_some()) {
            break;
        }
    }
    eps.into_iter()
        .enumerate()
        .map(|(l, ep)| {
            if let Some(e) = pack.world.error(l) {
                return Err(e.clone());
            }
            let delta_x = pack.world.robot(l).centre()[0] - ep.x0;
            Ok(Evaluation {
                fitness: delta_x.abs() / cfg.duration_s,
                delta_x,
                squish: ep.squish.get(),
                wobble: ep.wobble.get(),
                steps: pack.world.step_index(),
                sim_time_s: pack.t,
                trace: ep.trace,
            })
        })
        .collect()
}
