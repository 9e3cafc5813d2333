//! The world: the robots' bodies, springs, ropes and contacts on a terrain, and the step.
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
//! No allocation happens in the step: every buffer is sized at construction (a lane's contact list
//! grows only when it holds more manifolds than ever before).
//!
//! A `World<V>` holds `V::N` copies of the robot stepped in lock-step (one per lane of
//! [`Lanes`] `V`: `f64` for one robot, [`super::lanes::F64x8`] for a pack; same shape and terrain,
//! each with its own controls): the joints, the integration and the bounding-box tests run on all
//! lanes at once ([`super::lanes`]); the narrow phase and the contacts run per lane on that lane's
//! scalar bodies. Each lane does exactly the scalar operations in the scalar order, so a robot's outcome
//! is bit-identical whatever lane it is in and whoever its neighbours are. A lane that fails a
//! stability check is retired (its error kept, its state reset, its contacts skipped).
//!
//! The step is compiled three times, for AVX-512, AVX2 and baseline x86-64 (or the target's
//! baseline elsewhere), and picked at run time; lane-wise IEEE arithmetic makes the three
//! bit-identical.

use crate::evaluation::SimError;
use crate::preset::Preset;
use crate::robot::Shape;
use crate::terrain::Terrain;

use super::body::{Body, BodyLanes, Corner, Square, Vels};
use super::collide::{collide, Poly4};
use super::contact::{ContactConstraint, ContactPoint};
use super::joint::{Rope, Spring};
use super::lanes::{set_lanes, Lanes, LANES};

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

/// The collidable square pairs (i < j) between two voxels.
#[derive(Clone, Debug)]
struct VoxelPairs {
    voxels: (usize, usize),
    squares: Vec<(u32, u32)>,
}

/// Bits of the lanes where boxes `a` and `b` (min x, min y, max x, max y) overlap or touch: apart
/// iff one ends before the other begins, and a > b ⟺ a − b > 0 for finite values.
#[inline(always)]
fn overlap_bits<V: Lanes>(a: &[V; 4], b: &[V; 4]) -> u32 {
    (a[0] - b[2])
        .max_finite(b[0] - a[2])
        .max_finite(a[1] - b[3])
        .max_finite(b[1] - a[3])
        .le_zero_bits()
}

/// Bits of the lanes where every vertex `v` lies strictly above the line n·x = o (a quad's top
/// edge: n its outward normal, o = n·(x1, y1)): the separating-axis test of that edge, computed
/// exactly as [`collide`] computes it, so that `collide` would find this axis separating and
/// return no contact (a square over a slope, inside the slope's box). One lane ([`f64`]) for the
/// narrow phase, all lanes at once for [`QuadLanes::clear_of`]: the same operations either way.
#[inline(always)]
fn above_edge_bits<V: Lanes>(n: [V; 2], o: V, v: &[[V; 2]; 4]) -> u32 {
    let mut above = u32::MAX;
    for w in v {
        let d = n[0] * w[0] + n[1] * w[1] - o;
        above &= V::bits(V::splat(0.0).lt(d));
    }
    above
}

/// `n·(x1, y1)` of a quad's top edge ([`above_edge_bits`]).
#[inline(always)]
fn edge_offset(q: &crate::terrain::Quad) -> f64 {
    let n = q.top_normal;
    n[0] * q.x1 + n[1] * q.y1
}

/// The vertices of a square with centre `c`, rotation `r` = (cos θ, sin θ) and half-side `h`, in
/// [`Poly4`] order; one lane for the narrow phase, all lanes for the valley's cull.
#[inline(always)]
fn square_vertices<V: Lanes>(c: [V; 2], r: [V; 2], h: f64) -> [[V; 2]; 4] {
    let ux = [r[0] * h, r[1] * h];
    let uy = [-r[1] * h, r[0] * h];
    [
        [c[0] - ux[0] - uy[0], c[1] - ux[1] - uy[1]],
        [c[0] + ux[0] - uy[0], c[1] + ux[1] - uy[1]],
        [c[0] + ux[0] + uy[0], c[1] + ux[1] + uy[1]],
        [c[0] - ux[0] + uy[0], c[1] - ux[1] + uy[1]],
    ]
}

/// One terrain quad per lane (each lane's own), for testing a square against it in all lanes at
/// once.
#[derive(Clone, Copy, Debug, Default)]
struct QuadLanes<V> {
    x0: V,
    x1: V,
    top: V,
    n: [V; 2],
    o: V,
}

impl<V: Lanes> QuadLanes<V> {
    /// Lane `l` holds `q`.
    #[inline]
    fn set(&mut self, l: usize, q: &crate::terrain::Quad) {
        self.x0.set(l, q.x0);
        self.x1.set(l, q.x1);
        self.top.set(l, q.y0.max(q.y1));
        self.n[0].set(l, q.top_normal[0]);
        self.n[1].set(l, q.top_normal[1]);
        self.o.set(l, edge_offset(q));
    }

    /// The lanes where the square `g` with vertices `v` ([`SquareGeom::vertices`]) gets no contact
    /// from this quad because the narrow phase would skip it: its box is beside or above the quad's
    /// box, or every vertex is above the quad's top edge ([`above_edge_bits`]).
    #[inline(always)]
    fn clear_of(&self, g: &SquareGeom<V>, v: &[[V; 2]; 4]) -> u32 {
        let beside = V::bits(self.x1.lt(g.aabb[0])) | V::bits(g.aabb[2].lt(self.x0));
        let over = V::bits(self.top.lt(g.aabb[1]));
        beside | over | above_edge_bits(self.n, self.o, v)
    }
}

/// A square's centre, rotation and bounding box in every lane (collision detection).
#[derive(Clone, Copy, Debug, Default)]
struct SquareGeom<V> {
    c: [V; 2],
    r: [V; 2],
    aabb: [V; 4], // min x, min y, max x, max y
}

impl<V: Lanes> SquareGeom<V> {
    /// Lane `l`'s polygon, for half-side `h`.
    #[inline]
    fn poly(&self, l: usize, h: f64) -> Poly4 {
        let c = [self.c[0].get(l), self.c[1].get(l)];
        let r = [self.r[0].get(l), self.r[1].get(l)];
        Poly4 {
            v: square_vertices(c, r, h),
            n: [[r[1], -r[0]], [r[0], r[1]], [-r[1], r[0]], [-r[0], -r[1]]],
        }
    }

    /// The polygon's vertices in every lane ([`square_vertices`], as [`SquareGeom::poly`]).
    #[inline(always)]
    fn vertices(&self, h: f64) -> [[V; 2]; 4] {
        square_vertices(self.c, self.r, h)
    }

    #[inline]
    fn aabb(&self, l: usize) -> [f64; 4] {
        self.aabb.map(|a| a.get(l))
    }
}

/// The instruction set the step was compiled for (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Isa {
    Baseline,
    #[cfg(target_arch = "x86_64")]
    Avx2,
    #[cfg(target_arch = "x86_64")]
    Avx512,
}

impl Isa {
    fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                return Isa::Avx2;
            }
        }
        Isa::Baseline
    }
}

/// `V::N` copies of the simulated robot on their ground, stepped in lock-step (`World<f64>`: one
/// robot, the scalar engine; `World<F64x8>`: a pack of up to [`LANES`]).
#[derive(Clone, Debug)]
pub struct World<V: Lanes> {
    /// Rigid bodies at their initial pose, with the mass properties every lane shares; the last one
    /// is the static ground.
    pub bodies: Vec<Body>,
    state: Vec<BodyLanes<V>>,
    /// (θ, cos θ, sin θ) of each body right after the last exact rotation: a lane whose pose still
    /// matches needs no new sin_cos at the start of the step.
    exact: Vec<[V; 3]>,
    /// Corner squares, 4 per voxel in voxel order (NW, NE, SE, SW).
    pub squares: Vec<Square>,
    /// Springs, 18 per voxel, in Gauss–Seidel sweep order: kind-major (spring k of voxel v before
    /// spring k of voxel v + 1, before spring k + 1 of voxel 0), then list-scheduled
    /// ([`schedule`]) so that springs sharing a body sit far apart and their dependency chains
    /// overlap in the CPU, without changing the order of any two springs that share a body.
    pub springs: Vec<Spring<V>>,
    /// The voxel of each spring (for actuation).
    spring_voxel: Vec<usize>,
    /// Control u of each voxel in every lane, applied to the springs at the start of the step.
    controls: Vec<V>,
    /// Ropes, 4 per voxel (empty when the preset disables them).
    pub ropes: Vec<Rope<V>>,
    vels: Box<Vels<V>>,
    /// Contact manifolds of the current step per lane, in increasing key order.
    contacts: Vec<Vec<ContactConstraint>>,
    prev: Vec<Vec<(u64, f64, f64)>>,
    /// Collidable square pairs (different voxels — a voxel's squares are all jointed — and
    /// different bodies — welded squares are one body), grouped by voxel pair.
    pairs: Vec<VoxelPairs>,
    voxel_boxes: Vec<[V; 4]>,
    geom: Vec<SquareGeom<V>>,
    /// Lane-scalar copies of the bodies for the per-lane contact work; only the bodies a lane's
    /// contacts touch are copied in and out (the ground's entry never changes).
    scratch: Vec<Body>,
    /// The dynamic bodies each lane's contacts touch.
    touched: Vec<Vec<usize>>,
    terrain: Terrain,
    ground: usize,
    half: f64,
    lanes: usize,
    /// Live lanes (bit l for lane l).
    live: u32,
    errors: Vec<Option<SimError>>,
    isa: Isa,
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
    /// Deepest contact penetration seen in the last collision pass per lane, m.
    last_max_depth: [f64; LANES],
    step_index: usize,
}

/// Appends the manifold `m` between bodies `ids` (poses `bodies`) to `contacts`; returns its depth.
#[allow(clippy::too_many_arguments)]
fn push_manifold(
    contacts: &mut Vec<ContactConstraint>,
    bodies: [&Body; 2],
    m: &super::collide::Manifold,
    ids: [usize; 2],
    key: u64,
    friction: f64,
    restitution: f64,
) -> f64 {
    let mut deepest = 0.0f64;
    let mut c = ContactConstraint {
        key,
        a: ids[0],
        b: ids[1],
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
            local_a: bodies[0].local_point(p.clip_point),
            local_b: bodies[1].local_point(p.clip_point),
            ..Default::default()
        };
    }
    contacts.push(c);
    deepest
}

/// Reorders a Gauss–Seidel sweep over constraints with the body pairs `ends` for instruction-level
/// parallelism, keeping the outcome bit for bit: two constraints that share a body keep their
/// relative order (they do not commute), constraints on disjoint bodies may swap (they commute
/// exactly). List scheduling on the dependency DAG, longest path to the end first, with an assumed
/// latency of [`SCHEDULE_LATENCY`] slots between dependent constraints. Returns the new order as
/// indices into `ends`.
pub fn schedule(ends: &[[usize; 2]], bodies: usize) -> Vec<usize> {
    let n = ends.len();
    let mut last = vec![usize::MAX; bodies];
    let mut preds: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut succs: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, e) in ends.iter().enumerate() {
        for &b in e {
            let p = last[b];
            if p != usize::MAX && p != i && !preds[i].contains(&p) {
                preds[i].push(p);
                succs[p].push(i);
            }
            last[b] = i;
        }
    }
    let mut height = vec![1usize; n];
    for i in (0..n).rev() {
        height[i] = 1 + succs[i].iter().map(|&j| height[j]).max().unwrap_or(0);
    }
    let mut missing: Vec<usize> = preds.iter().map(Vec::len).collect();
    let mut earliest = vec![0usize; n];
    let mut ready: Vec<usize> = (0..n).filter(|&i| missing[i] == 0).collect();
    let mut order = Vec::with_capacity(n);
    for t in 0..n {
        // the ready constraint that can start now with the longest path to the end; when none can
        // start yet, the one that can start first
        let pick = |&&a: &&usize, &&b: &&usize| {
            let (sa, sb) = (earliest[a] <= t, earliest[b] <= t);
            sa.cmp(&sb)
                .then(if sa {
                    height[a].cmp(&height[b])
                } else {
                    earliest[b].cmp(&earliest[a])
                })
                .then(b.cmp(&a))
        };
        // the graph is acyclic (edges point forwards), so something is always ready
        let Some(k) = ready.iter().max_by(pick).copied() else {
            unreachable!("constraint schedule: nothing ready at slot {t} of {n}");
        };
        ready.retain(|&x| x != k);
        order.push(k);
        for &j in &succs[k] {
            earliest[j] = earliest[j].max(t + SCHEDULE_LATENCY);
            missing[j] -= 1;
            if missing[j] == 0 {
                ready.push(j);
            }
        }
    }
    order
}

/// Slots assumed between two dependent constraints of a sweep (about a spring solve's latency over
/// its issue time).
pub const SCHEDULE_LATENCY: usize = 8;

fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

impl World<f64> {
    /// Builds the robot of `shape` with the preset's constants and places it on `terrain`: its
    /// bounding-box centre at x = 0 and its lowest point `start_clearance_m` above the highest
    /// terrain point under its footprint (SIM-MODEL.md).
    ///
    /// One robot, scalar ([`World::with_lanes`] for a pack).
    pub fn new(preset: &Preset, shape: &Shape, terrain: &Terrain) -> Result<World<f64>, SimError> {
        World::with_lanes(preset, shape, terrain, 1)
    }
}

impl<V: Lanes> World<V> {
    /// [`World::new`] with `lanes` identical robots (1 ≤ lanes ≤ `V::N`) in lanes 0..lanes, each
    /// actuated on its own ([`World::actuate_voxel`]); the other lanes are idle.
    pub fn with_lanes(
        preset: &Preset,
        shape: &Shape,
        terrain: &Terrain,
        lanes: usize,
    ) -> Result<World<V>, SimError> {
        if lanes == 0 || lanes > V::N {
            return Err(SimError::InvalidConfig(format!(
                "{lanes} lanes: this world steps 1 to {} robots",
                V::N
            )));
        }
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
        // the sweep order: kind-major (spring k of voxel v at k·voxels + v), then rescheduled
        let kind_major: Vec<usize> = (0..SPRINGS_PER_VOXEL * nv)
            .map(|i| (i % nv) * SPRINGS_PER_VOXEL + i / nv)
            .collect();
        let ends: Vec<[usize; 2]> = kind_major
            .iter()
            .map(|&i| [springs_vm[i].a, springs_vm[i].b])
            .collect();
        let order: Vec<usize> = schedule(&ends, ground)
            .into_iter()
            .map(|k| kind_major[k])
            .collect();
        let springs: Vec<Spring<V>> = order.iter().map(|&i| springs_vm[i]).collect();
        let spring_voxel: Vec<usize> = order.iter().map(|&i| i / SPRINGS_PER_VOXEL).collect();
        // collidable square pairs: different voxels (squares of one voxel are all jointed) and
        // different bodies (welded squares are one rigid body)
        // grouped by voxel pair, so that two voxels whose boxes are apart skip all their pairs
        let mut pairs: Vec<VoxelPairs> = Vec::new();
        for va in 0..nv {
            for vb in va + 1..nv {
                let squares_ab: Vec<(u32, u32)> = (4 * va..4 * va + 4)
                    .flat_map(|i| (4 * vb..4 * vb + 4).map(move |j| (i, j)))
                    .filter(|&(i, j)| squares[i].body != squares[j].body)
                    .map(|(i, j)| (i as u32, j as u32))
                    .collect();
                if !squares_ab.is_empty() {
                    pairs.push(VoxelPairs {
                        voxels: (va, vb),
                        squares: squares_ab,
                    });
                }
            }
        }
        let omega = std::f64::consts::TAU * preset.spring_frequency_hz;
        let zeta = preset.spring_damping_ratio;
        let dt = preset.dt_s;
        let live = (1u32 << lanes) - 1;
        let mut w = World {
            state: bodies.iter().map(BodyLanes::splat).collect(),
            exact: vec![[V::splat(f64::NAN); 3]; bodies.len()],
            scratch: bodies.clone(),
            touched: (0..V::N).map(|_| Vec::with_capacity(16)).collect(),
            bodies,
            squares,
            springs,
            spring_voxel,
            controls: vec![V::splat(0.0); nv],
            ropes,
            vels: Box::new([[V::splat(0.0); 3]; 256]),
            contacts: (0..V::N).map(|_| Vec::with_capacity(64)).collect(),
            prev: (0..V::N).map(|_| Vec::with_capacity(128)).collect(),
            pairs,
            voxel_boxes: vec![[V::splat(0.0); 4]; nv],
            geom: vec![SquareGeom::default(); 4 * nv],
            terrain: terrain.clone(),
            ground,
            half: h,
            lanes,
            live,
            errors: vec![None; V::N],
            isa: Isa::detect(),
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
            last_max_depth: [0.0; LANES],
            step_index: 0,
        };
        for l in lanes..V::N {
            w.retire(l);
        }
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

    /// Robots loaded (lanes 0..lanes).
    pub fn lanes(&self) -> usize {
        self.lanes
    }

    /// Why lane `l` stopped (it failed a stability check), if it did.
    pub fn error(&self, l: usize) -> Option<&SimError> {
        self.errors.get(l).and_then(Option::as_ref)
    }

    /// The robot in lane `l` (`l` < [`World::lanes`]).
    ///
    /// # Panics
    /// If `l` is not a loaded lane.
    pub fn robot(&self, l: usize) -> RobotView<'_, V> {
        assert!(l < self.lanes, "lane {l} of {}", self.lanes);
        RobotView {
            world: self,
            lane: l,
        }
    }

    /// Sets the control u of voxel `v` in lane `l`: the rest lengths of its 18 springs for the
    /// next step.
    #[inline]
    pub fn actuate_voxel(&mut self, l: usize, v: usize, u: f64) {
        self.controls[v].set(l, u);
    }

    /// Copies lane `l`'s touched bodies (those its contacts act on) into `scratch`.
    #[inline]
    fn load_touched(&self, l: usize, scratch: &mut [Body]) {
        for &b in &self.touched[l] {
            scratch[b] = self.state[b].get(l, &self.bodies[b]);
        }
    }

    /// Stops lane `l`: back to the initial state with no impulses, skipped by the per-lane work
    /// (so a blown-up lane holds no NaN or denormal values that could slow its neighbours).
    fn retire(&mut self, l: usize) {
        self.live &= !(1 << l);
        for (s, b) in self.state.iter_mut().zip(&self.bodies) {
            s.reset_lane(l, b);
        }
        for s in &mut self.springs {
            s.reset_lane(l);
        }
        for u in &mut self.controls {
            u.set(l, 0.0);
        }
        for r in &mut self.ropes {
            r.reset_lane(l);
        }
        self.contacts[l].clear();
        self.prev[l].clear();
    }

    /// Kinetic energy of lane `l`'s robot, J.
    fn kinetic_energy(&self, l: usize) -> f64 {
        self.bodies[..self.ground]
            .iter()
            .zip(&self.state)
            .map(|(p, s)| {
                let b = s.get(l, p);
                0.5 * b.mass * (b.vel[0] * b.vel[0] + b.vel[1] * b.vel[1])
                    + 0.5 * b.inertia * b.omega * b.omega
            })
            .sum()
    }

    #[inline]
    fn body(&self, l: usize, i: usize) -> Body {
        self.state[i].get(l, &self.bodies[i])
    }

    fn square_centre(&self, l: usize, i: usize) -> [f64; 2] {
        let sq = &self.squares[i];
        self.body(l, sq.body).world_point(sq.offset)
    }

    fn square_corner(&self, l: usize, i: usize, c: Corner) -> [f64; 2] {
        let sq = &self.squares[i];
        let o = c.offset(self.half);
        self.body(l, sq.body)
            .world_point([sq.offset[0] + o[0], sq.offset[1] + o[1]])
    }

    fn max_penetration(&self, l: usize) -> f64 {
        let mut worst = 0.0f64;
        for i in 0..self.squares.len() {
            for c in [Corner::Tl, Corner::Tr, Corner::Br, Corner::Bl] {
                worst = worst.max(self.terrain.penetration_depth(self.square_corner(l, i, c)));
            }
        }
        worst
    }

    #[inline(always)]
    fn update_geometry(&mut self) {
        let h = self.half;
        for (sq, g) in self.squares.iter().zip(self.geom.iter_mut()) {
            let b = &self.state[sq.body];
            let r = b.rot;
            let o = super::body::rot_lanes(r, sq.offset);
            let c = [b.pos[0] + o[0], b.pos[1] + o[1]];
            let e = (r[0].abs() + r[1].abs()) * h;
            *g = SquareGeom {
                c,
                r,
                aabb: [c[0] - e, c[1] - e, c[0] + e, c[1] + e],
            };
        }
    }

    /// Collision detection of every live lane: bounding boxes tested in all lanes at once (voxel
    /// pairs, then their square pairs; the robot's box against the ground), the narrow phase per
    /// lane. Each lane's manifolds are then sorted by key: the order of the scalar engine.
    #[inline(always)]
    fn detect(&mut self) {
        self.update_geometry();
        let live_bits = self.live;
        for l in 0..V::N {
            self.contacts[l].clear();
        }
        let mut deepest = [0.0f64; LANES];
        let h = self.half;
        // voxel boxes and the robot's box
        for (v, vb) in self.voxel_boxes.iter_mut().enumerate() {
            let g = &self.geom[4 * v..4 * v + 4];
            let mut b = g[0].aabb;
            for q in &g[1..] {
                b = [
                    b[0].zip(q.aabb[0], f64::min),
                    b[1].zip(q.aabb[1], f64::min),
                    b[2].zip(q.aabb[2], f64::max),
                    b[3].zip(q.aabb[3], f64::max),
                ];
            }
            *vb = b;
        }
        // square–square
        for group in &self.pairs {
            let (va, vb) = group.voxels;
            let groupwise = overlap_bits(&self.voxel_boxes[va], &self.voxel_boxes[vb]) & live_bits;
            if groupwise == 0 {
                continue;
            }
            for &(i, j) in &group.squares {
                let (i, j) = (i as usize, j as usize);
                let (gi, gj) = (&self.geom[i], &self.geom[j]);
                let near = overlap_bits(&gi.aabb, &gj.aabb) & groupwise;
                if near == 0 {
                    continue;
                }
                let (a, b) = (self.squares[i].body, self.squares[j].body);
                for l in set_lanes(near) {
                    let m = collide(&gi.poly(l, h), &gj.poly(l, h));
                    if m.count > 0 {
                        let key = ((i as u64) << 48) | ((j as u64) << 8);
                        let (ba, bb) = (self.body(l, a), self.body(l, b));
                        deepest[l] = deepest[l].max(push_manifold(
                            &mut self.contacts[l],
                            [&ba, &bb],
                            &m,
                            [a, b],
                            key,
                            self.mu_voxel,
                            self.e_voxel,
                        ));
                    }
                }
            }
        }
        // square–ground: per lane, the highest terrain under the robot; a square above it in every
        // lane is skipped
        let mut top = V::splat(f64::NEG_INFINITY);
        let quads = self.terrain.quads();
        // lanes whose robot spans at most two terrain quads (long slopes: the valley), with those
        // quads: there each square is tested against both in all lanes at once
        let mut few = 0u32;
        let mut near = [QuadLanes::<V>::default(); 2];
        for l in set_lanes(live_bits) {
            let mut x = [f64::INFINITY, f64::NEG_INFINITY];
            for vb in &self.voxel_boxes {
                x = [x[0].min(vb[0].get(l)), x[1].max(vb[2].get(l))];
            }
            top.set(l, self.terrain.top_in(x[0], x[1]));
            let (lo, hi) = self.terrain.quads_in(x[0], x[1]);
            if lo < hi && hi - lo <= 2 {
                few |= 1 << l;
                near[0].set(l, &quads[lo]);
                near[1].set(l, &quads[hi - 1]);
            }
        }
        for i in 0..self.squares.len() {
            let gi = &self.geom[i];
            let mut low = (gi.aabb[1] - top).le_zero_bits() & live_bits;
            if low & few != 0 {
                let v = gi.vertices(h);
                low &= !(near[0].clear_of(gi, &v) & near[1].clear_of(gi, &v) & few);
            }
            let a = self.squares[i].body;
            for l in set_lanes(low) {
                let ab = gi.aabb(l);
                let poly = gi.poly(l, h);
                let (lo, hi) = self.terrain.quads_in(ab[0], ab[2]);
                for (qi, q) in quads.iter().enumerate().take(hi).skip(lo) {
                    if q.x1 < ab[0] || q.x0 > ab[2] || ab[1] > q.y0.max(q.y1) {
                        continue;
                    }
                    if above_edge_bits(q.top_normal, edge_offset(q), &poly.v) != 0 {
                        continue;
                    }
                    let qp = Poly4 {
                        v: q.vertices(),
                        n: [[-1.0, 0.0], [0.0, -1.0], [1.0, 0.0], q.top_normal],
                    };
                    let m = collide(&poly, &qp);
                    if m.count > 0 {
                        let key = ((i as u64) << 48) | ((1u64 << 39) + ((qi as u64) << 8));
                        let (ba, bg) = (self.body(l, a), self.body(l, self.ground));
                        deepest[l] = deepest[l].max(push_manifold(
                            &mut self.contacts[l],
                            [&ba, &bg],
                            &m,
                            [a, self.ground],
                            key,
                            self.mu_ground,
                            self.e_ground,
                        ));
                    }
                }
            }
        }
        for c in &mut self.contacts {
            c.sort_unstable_by_key(|c| c.key);
        }
        self.last_max_depth = deepest;
    }

    fn warm_start_match(&mut self, l: usize) {
        if !self.warm {
            return;
        }
        // manifolds are generated in increasing key order; the cache holds (key | id) sorted
        let prev = &self.prev[l];
        let mut k = 0;
        for c in self.contacts[l].iter_mut() {
            while k < prev.len() && (prev[k].0 >> 8) < (c.key >> 8) {
                k += 1;
            }
            let mut j = k;
            while j < prev.len() && (prev[j].0 >> 8) == (c.key >> 8) {
                let id = (prev[j].0 & 0xff) as u8;
                for p in &mut c.points[..c.count] {
                    if p.id == id {
                        p.jn = prev[j].1;
                        p.jt = prev[j].2;
                    }
                }
                j += 1;
            }
        }
    }

    /// Advances every lane by one time step `dt` (see the module doc for the order). A lane that
    /// fails a stability check is retired: [`World::error`] says why.
    pub fn step(&mut self) {
        match self.isa {
            // SAFETY: the CPU was checked for the instruction set at construction.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => unsafe { self.step_avx512() },
            // SAFETY: as above.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { self.step_avx2() },
            Isa::Baseline => self.step_lanes(),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
    fn step_avx512(&mut self) {
        self.step_lanes()
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn step_avx2(&mut self) {
        self.step_lanes()
    }

    #[inline(always)]
    fn step_lanes(&mut self) {
        let live = self.live;
        for (s, &v) in self.springs.iter_mut().zip(&self.spring_voxel) {
            s.actuate(self.controls[v]);
        }
        let lanes = move || set_lanes(live);
        // exact rotations from the angles where position correction updated them approximately
        for (s, e) in self.state[..self.ground].iter_mut().zip(&self.exact) {
            for l in lanes() {
                let same = |a: f64, b: f64| a.to_bits() == b.to_bits();
                if same(s.angle.get(l), e[0].get(l))
                    && same(s.rot[0].get(l), e[1].get(l))
                    && same(s.rot[1].get(l), e[2].get(l))
                {
                    continue;
                }
                let (sn, cs) = s.angle.get(l).sin_cos();
                s.rot[0].set(l, cs);
                s.rot[1].set(l, sn);
            }
        }
        self.detect();
        for l in lanes() {
            self.warm_start_match(l);
            let t = &mut self.touched[l];
            t.clear();
            for c in &self.contacts[l] {
                for b in [c.a, c.b] {
                    if b != self.ground && !t.contains(&b) {
                        t.push(b);
                    }
                }
            }
        }
        let mut scratch = std::mem::take(&mut self.scratch);
        let dt = self.dt;
        // integrate velocities and damp
        for s in &mut self.state[..self.ground] {
            s.vel[1] += V::splat(self.gravity * dt);
            s.vel[0] *= V::splat(self.lin_damp);
            s.vel[1] *= V::splat(self.lin_damp);
            s.omega *= V::splat(self.ang_damp);
        }
        for l in lanes() {
            self.load_touched(l, &mut scratch);
            for c in &mut self.contacts[l] {
                c.init(&mut scratch, self.restitution_velocity, self.warm);
            }
            for &b in &self.touched[l] {
                self.state[b].set_vel(l, &scratch[b]);
            }
        }
        let (props, state) = (&self.bodies, &mut self.state);
        for s in &mut self.springs {
            s.init(
                props,
                state,
                self.inv_m_sq,
                self.inv_i_sq,
                self.spring_g,
                self.spring_beta,
                self.warm,
            );
        }
        for r in &mut self.ropes {
            r.init(props, state, self.warm, live);
        }
        let vels = &mut *self.vels;
        let ground = self.ground;
        for (v, s) in vels.iter_mut().zip(state.iter()) {
            *v = [s.vel[0], s.vel[1], s.omega];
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
                r.solve(props, vels);
            }
            for l in lanes() {
                for c in &mut self.contacts[l] {
                    if c.b == ground {
                        c.solve::<V, true>(vels, l);
                    } else {
                        c.solve::<V, false>(vels, l);
                    }
                }
            }
        }
        for (v, s) in vels.iter().zip(state.iter_mut()) {
            s.vel = [v[0], v[1]];
            s.omega = v[2];
        }
        // integrate positions (dyn4j caps translation and rotation per step)
        let max_t = self.max_translation;
        let max_r = V::splat(self.max_rotation);
        for (s, e) in state[..self.ground].iter_mut().zip(self.exact.iter_mut()) {
            let tx = s.vel[0] * dt;
            let ty = s.vel[1] * dt;
            let t2 = tx * tx + ty * ty;
            let cap = t2.gt(V::splat(max_t * max_t));
            let f = V::splat(max_t) / t2.sqrt();
            s.vel[0] = V::select(cap, s.vel[0] * f, s.vel[0]);
            s.vel[1] = V::select(cap, s.vel[1] * f, s.vel[1]);
            let r = (s.omega * dt).abs();
            s.omega = V::select(r.gt(max_r), s.omega * (max_r / r), s.omega);
            s.pos[0] += s.vel[0] * dt;
            s.pos[1] += s.vel[1] * dt;
            s.angle += s.omega * dt;
            for l in lanes() {
                let (sn, cs) = s.angle.get(l).sin_cos();
                s.rot[0].set(l, cs);
                s.rot[1].set(l, sn);
            }
            *e = [s.angle, s.rot[0], s.rot[1]];
        }
        // lanes still iterating (bit l for lane l)
        let mut todo = live;
        for _ in 0..self.pos_iters {
            let mut min_sep = [0.0f64; LANES];
            for l in set_lanes(todo) {
                if self.contacts[l].is_empty() {
                    continue;
                }
                self.load_touched(l, &mut scratch);
                for c in &mut self.contacts[l] {
                    min_sep[l] = min_sep[l].min(c.solve_position(
                        &mut scratch,
                        self.baumgarte,
                        self.slop,
                        self.max_corr,
                    ));
                }
                for &b in &self.touched[l] {
                    self.state[b].set_pose(l, &scratch[b]);
                }
            }
            let mut ropes_ok = u32::MAX;
            for r in &mut self.ropes {
                ropes_ok &= r.solve_position(
                    &self.bodies,
                    &mut self.state,
                    self.max_corr,
                    self.slop,
                    todo,
                );
            }
            for l in set_lanes(todo) {
                if min_sep[l] >= -3.0 * self.slop && ropes_ok >> l & 1 != 0 {
                    todo &= !(1 << l);
                }
            }
            if todo == 0 {
                break;
            }
        }
        self.scratch = scratch;
        // keep impulses for the next step's warm start
        for l in lanes() {
            let prev = &mut self.prev[l];
            prev.clear();
            for c in &self.contacts[l] {
                for p in &c.points[..c.count] {
                    prev.push((c.key | p.id as u64, p.jn, p.jt));
                }
            }
        }
        self.step_index += 1;
        // a first test in all lanes at once; a flagged lane gets the exact scalar check
        let finite = |x: V| x.finite_bits();
        let max2 = V::splat(self.max_speed * self.max_speed);
        let mut flagged = 0u32;
        for s in &self.state[..self.ground] {
            let v2 = s.vel[0] * s.vel[0] + s.vel[1] * s.vel[1];
            let ok = finite(s.pos[0])
                & finite(s.pos[1])
                & finite(s.angle)
                & finite(v2)
                & finite(s.omega);
            flagged |= !ok | V::bits(v2.gt(max2));
        }
        for l in lanes() {
            if flagged >> l & 1 == 0 && self.last_max_depth[l] <= self.max_penetration {
                continue;
            }
            if let Err(e) = self.check(l) {
                self.errors[l] = Some(e);
                self.retire(l);
            }
        }
    }

    fn check(&self, l: usize) -> Result<(), SimError> {
        let step = self.step_index;
        for i in 0..self.ground {
            let b = self.body(l, i);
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
        if self.last_max_depth[l] > self.max_penetration {
            let depth = self.max_penetration(l);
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

/// One robot of a [`World`]: the lane's bodies, contacts and derived quantities.
#[derive(Clone, Copy, Debug)]
pub struct RobotView<'a, V: Lanes> {
    world: &'a World<V>,
    lane: usize,
}

impl<V: Lanes> RobotView<'_, V> {
    /// Its lane.
    pub fn lane(&self) -> usize {
        self.lane
    }

    /// Body `i` (the ground last) as a scalar body.
    pub fn body(&self, i: usize) -> Body {
        self.world.body(self.lane, i)
    }

    /// Contact manifolds of the last step.
    pub fn contacts(&self) -> &[ContactConstraint] {
        &self.world.contacts[self.lane]
    }

    /// Whether rope `r` was active (its limit violated) in the last step.
    pub fn rope_active(&self, r: usize) -> bool {
        self.world.ropes[r].is_active(self.lane)
    }

    /// World centre of square `i`.
    pub fn square_centre(&self, i: usize) -> [f64; 2] {
        self.world.square_centre(self.lane, i)
    }

    /// World position of a corner of square `i`.
    pub fn square_corner(&self, i: usize, c: Corner) -> [f64; 2] {
        self.world.square_corner(self.lane, i, c)
    }

    /// Outer corners of voxel `v`: NW's top-left, NE's top-right, SE's bottom-right, SW's bottom-left.
    pub fn voxel_corners(&self, v: usize) -> [[f64; 2]; 4] {
        [
            self.square_corner(4 * v + NW, Corner::Tl),
            self.square_corner(4 * v + NE, Corner::Tr),
            self.square_corner(4 * v + SE, Corner::Br),
            self.square_corner(4 * v + SW, Corner::Bl),
        ]
    }

    /// Voxel centre: the mean of its four square centres (2D-VSR-Sim `Voxel.getCenter`).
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
    pub fn centre(&self) -> [f64; 2] {
        let mut c = [0.0, 0.0];
        let n = self.world.squares.len();
        for i in 0..n {
            let p = self.square_centre(i);
            c[0] += p[0];
            c[1] += p[1];
        }
        [c[0] / n as f64, c[1] / n as f64]
    }

    /// Deepest penetration of any square corner into the ground, m (0 when clear): the distance
    /// from the corner to the nearest point of the terrain profile ([`Terrain::penetration_depth`]).
    pub fn max_penetration(&self) -> f64 {
        self.world.max_penetration(self.lane)
    }

    /// Kinetic energy of the robot, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.world.kinetic_energy(self.lane)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::physics::lanes::F64x8;

    fn pack() -> World<F64x8> {
        let mut w = World::with_lanes(
            &Preset::vsr2d_v121(),
            &Shape::biped(),
            &Terrain::parse("spiky").expect("terrain"),
            LANES - 1,
        )
        .expect("world");
        for l in 0..LANES - 1 {
            for v in 0..5 {
                w.actuate_voxel(l, v, ((l * 5 + v) as f64 * 0.37).sin());
            }
        }
        w
    }

    fn state_bits(w: &World<F64x8>) -> Vec<u64> {
        w.state
            .iter()
            .flat_map(|s| {
                [
                    s.pos[0], s.pos[1], s.angle, s.rot[0], s.rot[1], s.vel[0], s.vel[1], s.omega,
                ]
            })
            .flat_map(|x| x.0)
            .map(f64::to_bits)
            .collect()
    }

    /// The AVX-512, AVX2 and baseline builds of the step give the same bits.
    #[test]
    fn every_instruction_set_steps_alike() {
        let mut isas = vec![Isa::Baseline];
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                isas.push(Isa::Avx2);
            }
            if std::arch::is_x86_feature_detected!("avx512f") {
                isas.push(Isa::Avx512);
            }
        }
        let runs: Vec<Vec<u64>> = isas
            .iter()
            .map(|&isa| {
                let mut w = pack();
                w.isa = isa;
                for _ in 0..240 {
                    w.step();
                }
                assert!((0..LANES - 1).all(|l| w.error(l).is_none()));
                state_bits(&w)
            })
            .collect();
        for (isa, r) in isas.iter().zip(&runs) {
            assert!(r == &runs[0], "{isa:?} differs from the baseline build");
        }
    }

    /// The schedule is a permutation that keeps every pair of constraints sharing a body in order,
    /// and spreads a chain of dependent constraints apart.
    #[test]
    fn schedule_keeps_the_order_of_constraints_that_share_a_body() {
        let ends: Vec<[usize; 2]> = (0..60).map(|i| [i % 7, (i * 3 + 1) % 11]).collect();
        let order = schedule(&ends, 11);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..60).collect::<Vec<_>>());
        let pos: Vec<usize> = {
            let mut p = vec![0; 60];
            for (k, &i) in order.iter().enumerate() {
                p[i] = k;
            }
            p
        };
        for i in 0..60 {
            for j in i + 1..60 {
                let share = ends[i].iter().any(|b| ends[j].contains(b));
                if share {
                    assert!(pos[i] < pos[j], "{i} and {j} share a body but were swapped");
                }
            }
        }
        // a plain sweep puts constraint i and i + 1 (often dependent) side by side; the schedule
        // moves some of them apart
        assert_ne!(order, (0..60).collect::<Vec<_>>());
    }
}
