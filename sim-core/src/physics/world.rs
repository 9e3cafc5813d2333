//! The world: a robot's bodies, springs, ropes and contacts on a terrain, and the step.
//!
//! Step order (dyn4j 3.3.0 `World.step` → `Island.solve`, SIM-REFERENCE §3.2):
//! 1. collision detection from the current poses (dyn4j detects at the end of the previous step:
//!    the same poses), warm-start impulses matched by feature key;
//! 2. velocities: v += g·dt, then v *= clamp(1 − dt·d, 0, 1) (and ω alike);
//! 3. joint and contact set-up with warm starting;
//! 4. `velocity_iterations` × (all springs, all ropes, all contacts); the spring sweep alternates
//!    direction (forward on even iterations, backward on odd ones — symmetric Gauss–Seidel), which
//!    removes the left/right bias of a fixed sweep: the passive biped then drifts 0.3 mm on flat
//!    ground in 25 s (2D-VSR-Sim: 0.9 mm; with a fixed sweep we measured −19.5 mm);
//! 5. positions: x += v·dt, θ += ω·dt with per-step caps;
//! 6. up to `position_iterations` × (contacts, ropes), stopping when all are solved (soft springs
//!    have no position correction);
//! 7. stability checks.
//!
//! No allocation happens in the step: every buffer is sized at construction.

use crate::evaluation::SimError;
use crate::preset::Preset;
use crate::robot::Shape;
use crate::terrain::Terrain;

use super::body::{rot, Body, Corner, Square, Vels};
use super::collide::{collide, Poly4};
use super::contact::{ContactConstraint, ContactPoint};
use super::joint::{Rope, Spring};

/// Voxel corner squares: 0 = NW, 1 = NE, 2 = SE, 3 = SW (2D-VSR-Sim `Voxel` body order).
pub const NW: usize = 0;
/// North-east square.
pub const NE: usize = 1;
/// South-east square.
pub const SE: usize = 2;
/// South-west square.
pub const SW: usize = 3;

/// Springs per voxel (4 side-internal, 4 side-external, 8 side-cross, 2 central-cross).
pub const SPRINGS_PER_VOXEL: usize = 18;

#[derive(Clone, Copy, Debug, Default)]
struct SquareGeom {
    poly: Poly4,
    aabb: [f64; 4], // min x, min y, max x, max y
}

/// The simulated robot and its ground.
#[derive(Clone, Debug)]
pub struct World {
    /// Rigid bodies; the last one is the static ground.
    pub bodies: Vec<Body>,
    /// Corner squares, 4 per voxel in voxel order (NW, NE, SE, SW).
    pub squares: Vec<Square>,
    /// Springs, 18 per voxel, stored kind-major (spring k of voxel v at index k·voxels + v) so that
    /// consecutive springs in the Gauss–Seidel sweep act on different bodies: their dependency chains
    /// overlap in the CPU.
    pub springs: Vec<Spring>,
    nv: usize,
    /// Ropes, 4 per voxel (empty when the preset disables them).
    pub ropes: Vec<Rope>,
    vels: Box<Vels>,
    /// Contact manifolds of the current step, in increasing key order.
    pub contacts: Vec<ContactConstraint>,
    prev: Vec<(u64, f64, f64)>,
    pairs: Vec<(u32, u32)>,
    geom: Vec<SquareGeom>,
    terrain: Terrain,
    ground: usize,
    half: f64,
    // constants
    dt: f64,
    gravity: f64,
    lin_damp: f64,
    ang_damp: f64,
    inv_m_sq: f64,
    inv_i_sq: f64,
    spring_g: f64,
    spring_beta: f64,
    mu_ground: f64,
    mu_voxel: f64,
    e_ground: f64,
    e_voxel: f64,
    restitution_velocity: f64,
    vel_iters: usize,
    pos_iters: usize,
    warm: bool,
    baumgarte: f64,
    slop: f64,
    max_corr: f64,
    max_translation: f64,
    max_rotation: f64,
    max_speed: f64,
    max_penetration: f64,
    /// Deepest contact penetration seen in the last collision pass, m.
    pub last_max_depth: f64,
    step_index: usize,
}

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

impl World {
    /// Builds the robot of `shape` with the preset's constants and places it on `terrain`: its
    /// bounding-box centre at x = 0 and its lowest point `start_clearance_m` above the highest
    /// terrain point under its footprint (SIM-MODEL.md).
    pub fn new(preset: &Preset, shape: &Shape, terrain: &Terrain) -> Result<World, SimError> {
        preset.validate().map_err(SimError::InvalidPreset)?;
        let s = preset.voxel_side_m;
        let ms = preset.square_side_m();
        let h = ms / 2.0;
        let d = s / 2.0 - ms / 2.0;
        let nv = shape.len();
        let cells = shape.cells();
        let w_cells = cells.iter().map(|c| c.0).max().unwrap_or(0) + 1;
        let width = w_cells as f64 * s;
        let x_off = -width / 2.0;
        let pts = terrain.points();
        if pts[0].0 > x_off || pts[pts.len() - 1].0 < x_off + width {
            return Err(SimError::InvalidConfig(format!(
                "terrain '{}' spans x ∈ [{}, {}] but the robot starts centred at x = 0 over [{x_off}, {}]",
                terrain.name(),
                pts[0].0,
                pts[pts.len() - 1].0,
                x_off + width
            )));
        }
        let ground_h = terrain.max_height_in(x_off, x_off + width);
        let y_off = ground_h + preset.start_clearance_m;
        // square centres
        let mut centres = Vec::with_capacity(4 * nv);
        for &(gx, gy) in cells {
            let cx = x_off + gx as f64 * s + s / 2.0;
            let cy = y_off + gy as f64 * s + s / 2.0;
            centres.push([cx - d, cy + d]); // NW
            centres.push([cx + d, cy + d]); // NE
            centres.push([cx + d, cy - d]); // SE
            centres.push([cx - d, cy - d]); // SW
        }
        // welds (Robot.assemble): left neighbour NW–NE', SW–SE'; neighbour below SW–NW', SE–NE'
        let mut parent: Vec<usize> = (0..4 * nv).collect();
        for (v, &(gx, gy)) in cells.iter().enumerate() {
            if let Some(l) = shape.index_of(gx - 1, gy) {
                for (p, q) in [(4 * v + NW, 4 * l + NE), (4 * v + SW, 4 * l + SE)] {
                    let (rp, rq) = (find(&mut parent, p), find(&mut parent, q));
                    parent[rp.max(rq)] = rp.min(rq);
                }
            }
            if let Some(b) = shape.index_of(gx, gy - 1) {
                for (p, q) in [(4 * v + SW, 4 * b + NW), (4 * v + SE, 4 * b + NE)] {
                    let (rp, rq) = (find(&mut parent, p), find(&mut parent, q));
                    parent[rp.max(rq)] = rp.min(rq);
                }
            }
        }
        let mut body_of_root = vec![usize::MAX; 4 * nv];
        let mut members: Vec<Vec<usize>> = Vec::new();
        let mut sq_body = vec![0usize; 4 * nv];
        for (i, sb) in sq_body.iter_mut().enumerate() {
            let r = find(&mut parent, i);
            if body_of_root[r] == usize::MAX {
                body_of_root[r] = members.len();
                members.push(Vec::new());
            }
            *sb = body_of_root[r];
            members[body_of_root[r]].push(i);
        }
        let m_sq = preset.square_mass_kg;
        let i_sq = preset.square_inertia();
        let mut bodies = Vec::with_capacity(members.len() + 1);
        for mem in &members {
            let n = mem.len() as f64;
            let mut c = [0.0, 0.0];
            for &i in mem {
                c[0] += centres[i][0];
                c[1] += centres[i][1];
            }
            c = [c[0] / n, c[1] / n];
            let mass = m_sq * n;
            let mut inertia = 0.0;
            for &i in mem {
                let dx = centres[i][0] - c[0];
                let dy = centres[i][1] - c[1];
                inertia += i_sq + m_sq * (dx * dx + dy * dy);
            }
            bodies.push(Body {
                pos: c,
                angle: 0.0,
                rot: [1.0, 0.0],
                vel: [0.0, 0.0],
                omega: 0.0,
                inv_mass: 1.0 / mass,
                inv_inertia: 1.0 / inertia,
                mass,
                inertia,
            });
        }
        let ground = bodies.len();
        if ground + 1 > 256 {
            return Err(SimError::InvalidConfig(format!(
                "{} bodies: at most 256 supported",
                ground + 1
            )));
        }
        bodies.push(Body {
            rot: [1.0, 0.0],
            ..Default::default()
        });
        let squares: Vec<Square> = (0..4 * nv)
            .map(|i| {
                let b = &bodies[sq_body[i]];
                Square {
                    body: sq_body[i],
                    voxel: i / 4,
                    offset: [centres[i][0] - b.pos[0], centres[i][1] - b.pos[1]],
                }
            })
            .collect();
        // springs
        let lm = s * (1.0 - preset.area_delta).sqrt();
        let lp = s * (1.0 + preset.area_delta).sqrt();
        let side = [lm - 2.0 * ms, s - 2.0 * ms, lp - 2.0 * ms];
        let cross_t = side.map(|x| (ms * ms + x * x).sqrt());
        let central = [
            (lm - ms) * 2f64.sqrt(),
            (s - ms) * 2f64.sqrt(),
            (lp - ms) * 2f64.sqrt(),
        ];
        use Corner::*;
        // (square a, square b, outer corner of a, inner corner of a, outer of b, inner of b)
        let sides = [
            (NW, NE, Tr, Br, Tl, Bl),
            (NE, SE, Br, Bl, Tr, Tl),
            (SE, SW, Bl, Tl, Br, Tr),
            (SW, NW, Tl, Tr, Bl, Br),
        ];
        let mut springs_vm = Vec::with_capacity(SPRINGS_PER_VOXEL * nv);
        let mut ropes = Vec::with_capacity(4 * nv);
        for v in 0..nv {
            let mk = |qa: usize, ca: Corner, qb: usize, cb: Corner, triple: [f64; 3]| {
                let (ia, ib) = (4 * v + qa, 4 * v + qb);
                let (sa, sb) = (ca.offset(h), cb.offset(h));
                let (oa, ob) = (squares[ia].offset, squares[ib].offset);
                Spring::new(
                    squares[ia].body,
                    squares[ib].body,
                    [oa[0] + sa[0], oa[1] + sa[1]],
                    [ob[0] + sb[0], ob[1] + sb[1]],
                    sa,
                    sb,
                    triple,
                )
            };
            for &(qa, qb, oa, ia, ob, ib) in &sides {
                springs_vm.push(mk(qa, ia, qb, ib, side)); // internal
                springs_vm.push(mk(qa, oa, qb, ob, side)); // external
                springs_vm.push(mk(qa, oa, qb, ib, cross_t)); // cross
                springs_vm.push(mk(qa, ia, qb, ob, cross_t)); // cross
            }
            springs_vm.push(mk(NW, C, SE, C, central));
            springs_vm.push(mk(NE, C, SW, C, central));
            if preset.ropes {
                for &(qa, qb, ..) in &sides {
                    let (ia, ib) = (4 * v + qa, 4 * v + qb);
                    ropes.push(Rope::new(
                        squares[ia].body,
                        squares[ib].body,
                        squares[ia].offset,
                        squares[ib].offset,
                        preset.rope_min_ratio * ms,
                    ));
                }
            }
        }
        let springs: Vec<Spring> = (0..SPRINGS_PER_VOXEL * nv)
            .map(|i| springs_vm[(i % nv) * SPRINGS_PER_VOXEL + i / nv])
            .collect();
        // collidable square pairs: different voxels (squares of one voxel are all jointed) and
        // different bodies (welded squares are one rigid body)
        let mut pairs = Vec::new();
        for i in 0..4 * nv {
            for j in i + 1..4 * nv {
                if squares[i].voxel != squares[j].voxel && squares[i].body != squares[j].body {
                    pairs.push((i as u32, j as u32));
                }
            }
        }
        let omega = std::f64::consts::TAU * preset.spring_frequency_hz;
        let zeta = preset.spring_damping_ratio;
        let dt = preset.dt_s;
        let mut w = World {
            bodies,
            squares,
            springs,
            nv,
            ropes,
            vels: Box::new([[0.0; 4]; 256]),
            contacts: Vec::with_capacity(1024),
            prev: Vec::with_capacity(1024),
            pairs,
            geom: vec![SquareGeom::default(); 4 * nv],
            terrain: terrain.clone(),
            ground,
            half: h,
            dt,
            gravity: preset.gravity_mps2,
            lin_damp: (1.0 - dt * preset.linear_damping).clamp(0.0, 1.0),
            ang_damp: (1.0 - dt * preset.angular_damping).clamp(0.0, 1.0),
            inv_m_sq: 1.0 / m_sq,
            inv_i_sq: 1.0 / i_sq,
            spring_g: 1.0 / (dt * omega * (2.0 * zeta + dt * omega)),
            spring_beta: omega / (2.0 * zeta + dt * omega),
            mu_ground: preset.friction_voxel_ground(),
            mu_voxel: preset.friction_voxel_voxel(),
            e_ground: preset.restitution_voxel_ground(),
            e_voxel: preset.restitution_voxel,
            restitution_velocity: preset.restitution_velocity_mps,
            vel_iters: preset.velocity_iterations,
            pos_iters: preset.position_iterations,
            warm: preset.warm_starting,
            baumgarte: preset.baumgarte,
            slop: preset.linear_slop_m,
            max_corr: preset.max_linear_correction_m,
            max_translation: preset.max_translation_m,
            max_rotation: preset.max_rotation_rad,
            max_speed: preset.max_body_speed_mps,
            max_penetration: preset.max_penetration_m,
            last_max_depth: 0.0,
            step_index: 0,
        };
        w.update_geometry();
        Ok(w)
    }

    /// The terrain.
    pub fn terrain(&self) -> &Terrain {
        &self.terrain
    }

    /// Number of dynamic bodies (the ground excluded).
    pub fn dynamic_body_count(&self) -> usize {
        self.ground
    }

    /// Steps taken so far.
    pub fn step_index(&self) -> usize {
        self.step_index
    }

    /// Sets the control u of voxel `v` (rest lengths of its 18 springs).
    #[inline]
    pub fn actuate_voxel(&mut self, v: usize, u: f64) {
        for k in 0..SPRINGS_PER_VOXEL {
            self.springs[k * self.nv + v].actuate(u);
        }
    }

    /// World centre of square `i`.
    #[inline]
    pub fn square_centre(&self, i: usize) -> [f64; 2] {
        let sq = &self.squares[i];
        self.bodies[sq.body].world_point(sq.offset)
    }

    /// World position of a corner of square `i`.
    #[inline]
    pub fn square_corner(&self, i: usize, c: Corner) -> [f64; 2] {
        let sq = &self.squares[i];
        let o = c.offset(self.half);
        self.bodies[sq.body].world_point([sq.offset[0] + o[0], sq.offset[1] + o[1]])
    }

    /// Outer corners of voxel `v`: NW's top-left, NE's top-right, SE's bottom-right, SW's bottom-left.
    #[inline]
    pub fn voxel_corners(&self, v: usize) -> [[f64; 2]; 4] {
        [
            self.square_corner(4 * v + NW, Corner::Tl),
            self.square_corner(4 * v + NE, Corner::Tr),
            self.square_corner(4 * v + SE, Corner::Br),
            self.square_corner(4 * v + SW, Corner::Bl),
        ]
    }

    /// Voxel centre: the mean of its four square centres (2D-VSR-Sim `Voxel.getCenter`).
    #[inline]
    pub fn voxel_centre(&self, v: usize) -> [f64; 2] {
        let mut c = [0.0, 0.0];
        for k in 0..4 {
            let p = self.square_centre(4 * v + k);
            c[0] += p[0];
            c[1] += p[1];
        }
        [c[0] / 4.0, c[1] / 4.0]
    }

    /// Robot centre: the mean of all voxel centres (= mean of all square centres).
    #[inline]
    pub fn robot_centre(&self) -> [f64; 2] {
        let mut c = [0.0, 0.0];
        for i in 0..self.squares.len() {
            let p = self.square_centre(i);
            c[0] += p[0];
            c[1] += p[1];
        }
        let n = self.squares.len() as f64;
        [c[0] / n, c[1] / n]
    }

    /// Deepest penetration of any square corner into the ground, m (0 when clear): the distance
    /// from the corner to the nearest point of the terrain profile ([`Terrain::penetration_depth`]).
    pub fn max_penetration(&self) -> f64 {
        let mut worst = 0.0f64;
        for i in 0..self.squares.len() {
            for c in [Corner::Tl, Corner::Tr, Corner::Br, Corner::Bl] {
                worst = worst.max(self.terrain.penetration_depth(self.square_corner(i, c)));
            }
        }
        worst
    }

    /// Kinetic energy of the robot, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.bodies[..self.ground]
            .iter()
            .map(|b| {
                0.5 * b.mass * (b.vel[0] * b.vel[0] + b.vel[1] * b.vel[1])
                    + 0.5 * b.inertia * b.omega * b.omega
            })
            .sum()
    }

    fn update_geometry(&mut self) {
        let h = self.half;
        for (i, sq) in self.squares.iter().enumerate() {
            let b = &self.bodies[sq.body];
            let r = b.rot;
            let o = rot(r, sq.offset);
            let c = [b.pos[0] + o[0], b.pos[1] + o[1]];
            let ux = [r[0] * h, r[1] * h];
            let uy = [-r[1] * h, r[0] * h];
            let g = &mut self.geom[i];
            g.poly.v = [
                [c[0] - ux[0] - uy[0], c[1] - ux[1] - uy[1]],
                [c[0] + ux[0] - uy[0], c[1] + ux[1] - uy[1]],
                [c[0] + ux[0] + uy[0], c[1] + ux[1] + uy[1]],
                [c[0] - ux[0] + uy[0], c[1] - ux[1] + uy[1]],
            ];
            g.poly.n = [[r[1], -r[0]], [r[0], r[1]], [-r[1], r[0]], [-r[0], -r[1]]];
            let e = h * (r[0].abs() + r[1].abs());
            g.aabb = [c[0] - e, c[1] - e, c[0] + e, c[1] + e];
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn push_manifold(
        contacts: &mut Vec<ContactConstraint>,
        bodies: &[Body],
        m: &super::collide::Manifold,
        a: usize,
        b: usize,
        key: u64,
        friction: f64,
        restitution: f64,
    ) -> f64 {
        let mut deepest = 0.0f64;
        let mut c = ContactConstraint {
            key,
            a,
            b,
            friction,
            restitution,
            normal: m.normal,
            count: m.count,
            ..Default::default()
        };
        for (k, p) in m.points[..m.count].iter().enumerate() {
            deepest = deepest.max(-p.separation);
            c.points[k] = ContactPoint {
                id: p.id,
                point: p.clip_point,
                depth: -p.separation,
                local_a: bodies[a].local_point(p.clip_point),
                local_b: bodies[b].local_point(p.clip_point),
                ..Default::default()
            };
        }
        contacts.push(c);
        deepest
    }

    fn detect(&mut self) {
        self.update_geometry();
        self.contacts.clear();
        let mut deepest = 0.0f64;
        let mut pi = 0;
        let nsq = self.squares.len();
        let quads = self.terrain.quads();
        for i in 0..nsq {
            let gi = self.geom[i];
            // square–square
            while pi < self.pairs.len() && self.pairs[pi].0 as usize == i {
                let j = self.pairs[pi].1 as usize;
                pi += 1;
                let gj = &self.geom[j];
                if gi.aabb[0] > gj.aabb[2]
                    || gj.aabb[0] > gi.aabb[2]
                    || gi.aabb[1] > gj.aabb[3]
                    || gj.aabb[1] > gi.aabb[3]
                {
                    continue;
                }
                let m = collide(&gi.poly, &gj.poly);
                if m.count > 0 {
                    let key = ((i as u64) << 48) | ((j as u64) << 8);
                    deepest = deepest.max(Self::push_manifold(
                        &mut self.contacts,
                        &self.bodies,
                        &m,
                        self.squares[i].body,
                        self.squares[j].body,
                        key,
                        self.mu_voxel,
                        self.e_voxel,
                    ));
                }
            }
            // square–ground
            let (lo, hi) = self.terrain.quads_in(gi.aabb[0], gi.aabb[2]);
            for (qi, q) in quads.iter().enumerate().take(hi).skip(lo) {
                if q.x1 < gi.aabb[0] || q.x0 > gi.aabb[2] || gi.aabb[1] > q.y0.max(q.y1) {
                    continue;
                }
                let qp = Poly4 {
                    v: q.vertices(),
                    n: [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], q.top_normal],
                };
                let m = collide(&gi.poly, &qp);
                if m.count > 0 {
                    let key = ((i as u64) << 48) | ((1u64 << 39) + ((qi as u64) << 8));
                    deepest = deepest.max(Self::push_manifold(
                        &mut self.contacts,
                        &self.bodies,
                        &m,
                        self.squares[i].body,
                        self.ground,
                        key,
                        self.mu_ground,
                        self.e_ground,
                    ));
                }
            }
        }
        self.last_max_depth = deepest;
    }

    fn warm_start_match(&mut self) {
        if !self.warm {
            return;
        }
        // manifolds are generated in increasing key order; the cache holds (key | id) sorted
        let mut k = 0;
        for c in self.contacts.iter_mut() {
            while k < self.prev.len() && (self.prev[k].0 >> 8) < (c.key >> 8) {
                k += 1;
            }
            let mut j = k;
            while j < self.prev.len() && (self.prev[j].0 >> 8) == (c.key >> 8) {
                let id = (self.prev[j].0 & 0xff) as u8;
                for p in &mut c.points[..c.count] {
                    if p.id == id {
                        p.jn = self.prev[j].1;
                        p.jt = self.prev[j].2;
                    }
                }
                j += 1;
            }
        }
    }

    /// Advances the world by one time step `dt` (see the module doc for the order).
    pub fn step(&mut self) -> Result<(), SimError> {
        // exact rotations from the angles (position correction updated them approximately)
        for b in &mut self.bodies[..self.ground] {
            let (s, c) = b.angle.sin_cos();
            b.rot = [c, s];
        }
        self.detect();
        self.warm_start_match();
        let dt = self.dt;
        // integrate velocities and damp
        for b in &mut self.bodies[..self.ground] {
            b.vel[1] += self.gravity * dt;
            b.vel[0] *= self.lin_damp;
            b.vel[1] *= self.lin_damp;
            b.omega *= self.ang_damp;
        }
        let bodies = &mut self.bodies;
        for c in &mut self.contacts {
            c.init(bodies, self.restitution_velocity, self.warm);
        }
        for s in &mut self.springs {
            s.init(
                bodies,
                self.inv_m_sq,
                self.inv_i_sq,
                self.spring_g,
                self.spring_beta,
                self.warm,
            );
        }
        for r in &mut self.ropes {
            r.init(bodies, self.warm);
        }
        let vels = &mut *self.vels;
        for (v, b) in vels.iter_mut().zip(bodies.iter()) {
            *v = [b.vel[0], b.vel[1], b.omega, 0.0];
        }
        for it in 0..self.vel_iters {
            if it % 2 == 0 {
                for s in self.springs.iter_mut() {
                    s.solve(vels);
                }
            } else {
                for s in self.springs.iter_mut().rev() {
                    s.solve(vels);
                }
            }
            for r in &mut self.ropes {
                r.solve(vels);
            }
            for c in &mut self.contacts {
                c.solve(vels);
            }
        }
        for (v, b) in vels.iter().zip(bodies.iter_mut()) {
            b.vel = [v[0], v[1]];
            b.omega = v[2];
        }
        // integrate positions (dyn4j caps translation and rotation per step)
        for b in &mut bodies[..self.ground] {
            let tx = b.vel[0] * dt;
            let ty = b.vel[1] * dt;
            let t2 = tx * tx + ty * ty;
            if t2 > self.max_translation * self.max_translation {
                let f = self.max_translation / t2.sqrt();
                b.vel[0] *= f;
                b.vel[1] *= f;
            }
            let r = b.omega * dt;
            if r.abs() > self.max_rotation {
                b.omega *= self.max_rotation / r.abs();
            }
            b.pos[0] += b.vel[0] * dt;
            b.pos[1] += b.vel[1] * dt;
            b.angle += b.omega * dt;
            let (s, c) = b.angle.sin_cos();
            b.rot = [c, s];
        }
        for _ in 0..self.pos_iters {
            let mut min_sep = 0.0f64;
            for c in &mut self.contacts {
                min_sep =
                    min_sep.min(c.solve_position(bodies, self.baumgarte, self.slop, self.max_corr));
            }
            let mut ropes_ok = true;
            for r in &mut self.ropes {
                ropes_ok &= r.solve_position(bodies, self.max_corr, self.slop);
            }
            if min_sep >= -3.0 * self.slop && ropes_ok {
                break;
            }
        }
        // keep impulses for the next step's warm start
        self.prev.clear();
        for c in &self.contacts {
            for p in &c.points[..c.count] {
                self.prev.push((c.key | p.id as u64, p.jn, p.jt));
            }
        }
        self.step_index += 1;
        self.check()
    }

    fn check(&self) -> Result<(), SimError> {
        let step = self.step_index;
        for b in &self.bodies[..self.ground] {
            let ok = b.pos[0].is_finite() && b.pos[1].is_finite() && b.angle.is_finite();
            let v2 = b.vel[0] * b.vel[0] + b.vel[1] * b.vel[1];
            if !ok || !v2.is_finite() || !b.omega.is_finite() {
                return Err(SimError::NonFinite { step });
            }
            if v2 > self.max_speed * self.max_speed {
                return Err(SimError::TooFast {
                    step,
                    speed_mps: v2.sqrt(),
                });
            }
        }
        // The contact depth (SAT, cheap, known every step) is a conservative first test; when it
        // exceeds the limit, the exact measure decides: the corners' distance into the terrain
        // profile (a thin sliver such as the sawtooth's drop can give a large SAT depth for a
        // square that is barely inside the ground).
        if self.last_max_depth > self.max_penetration {
            let depth = self.max_penetration();
            if depth > self.max_penetration {
                return Err(SimError::Penetration {
                    step,
                    depth_m: depth,
                });
            }
        }
        Ok(())
    }
}
