//! Contact constraints solved by sequential impulses, as dyn4j 3.3.0 `SequentialImpulses`:
//! warm-started accumulated impulses; per velocity iteration the friction impulse of every point
//! (clamped to |λt| ≤ μ·λn), then the normal impulses — one point alone, or two points together by
//! the Catto–Gregorius block solver (a 2×2 mixed LCP; an ill-conditioned pair, cond > 1000, keeps
//! only its deeper point); restitution −e·v_n only above an approach speed; and a position
//! correction along the fixed contact normal with unit-mass weighting, slop, Baumgarte factor, a
//! maximum correction and an accumulated non-negative position impulse.

use super::body::{cross, vi, Body, Vels};
use super::lanes::Lanes;

/// One point of a contact manifold.
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactPoint {
    /// Feature id (reference edge, incident edge, clipping) for warm starting.
    pub id: u8,
    /// World contact point at detection (the incident vertex, as dyn4j), m.
    pub point: [f64; 2],
    /// Penetration depth at detection (≥ 0), m.
    pub depth: f64,
    /// The contact point in body `a` coordinates.
    pub local_a: [f64; 2],
    /// The contact point in body `b` coordinates.
    pub local_b: [f64; 2],
    /// Accumulated normal impulse (≥ 0), N·s.
    pub jn: f64,
    /// Accumulated tangent impulse, N·s.
    pub jt: f64,
    pub(crate) jp: f64,
    pub(crate) ra: [f64; 2],
    pub(crate) rb: [f64; 2],
    pub(crate) mass_n: f64,
    pub(crate) mass_t: f64,
    pub(crate) vb: f64,
    pub(crate) rna: f64,
    pub(crate) rnb: f64,
    pub(crate) rta: f64,
    pub(crate) rtb: f64,
}

/// A contact manifold (1 or 2 points) between body `a` (a robot body) and body `b` (another robot
/// body or the ground). The normal points from `a` to `b`.
#[derive(Clone, Copy, Debug, Default)]
pub struct ContactConstraint {
    /// Key of the fixture pair (squares / terrain quad), shifted left by 8 bits.
    pub key: u64,
    /// First body.
    pub a: usize,
    /// Second body.
    pub b: usize,
    /// Friction coefficient √(μa·μb).
    pub friction: f64,
    /// Restitution max(ea, eb).
    pub restitution: f64,
    /// Unit normal from `a` to `b`, world.
    pub normal: [f64; 2],
    /// Number of points (1 or 2).
    pub count: usize,
    /// The points.
    pub points: [ContactPoint; 2],
    pub(crate) k: [f64; 3],     // K11, K12, K22
    pub(crate) inv_k: [f64; 3], // inverse of K (symmetric)
    pub(crate) inv: [f64; 4],   // 1/m_a, 1/I_a, 1/m_b, 1/I_b
}

impl ContactConstraint {
    /// Per-step set-up (after velocities are integrated): effective masses, restitution bias, the
    /// block-solver matrix, and the warm start.
    pub fn init(&mut self, bodies: &mut [Body], restitution_velocity: f64, warm: bool) {
        let (ba, bb) = (&bodies[self.a], &bodies[self.b]);
        let (ima, iia, imb, iib) = (ba.inv_mass, ba.inv_inertia, bb.inv_mass, bb.inv_inertia);
        self.inv = [ima, iia, imb, iib];
        let n = self.normal;
        let t = [n[1], -n[0]];
        for p in &mut self.points[..self.count] {
            let ra = [p.point[0] - ba.pos[0], p.point[1] - ba.pos[1]];
            let rb = [p.point[0] - bb.pos[0], p.point[1] - bb.pos[1]];
            p.ra = ra;
            p.rb = rb;
            p.rna = cross(ra, n);
            p.rnb = cross(rb, n);
            p.rta = cross(ra, t);
            p.rtb = cross(rb, t);
            let kn = ima + imb + iia * p.rna * p.rna + iib * p.rnb * p.rnb;
            let kt = ima + imb + iia * p.rta * p.rta + iib * p.rtb * p.rtb;
            p.mass_n = if kn > 0.0 { 1.0 / kn } else { 0.0 };
            p.mass_t = if kt > 0.0 { 1.0 / kt } else { 0.0 };
            let dv = [
                bb.vel[0] - bb.omega * rb[1] - ba.vel[0] + ba.omega * ra[1],
                bb.vel[1] + bb.omega * rb[0] - ba.vel[1] - ba.omega * ra[0],
            ];
            let vn = dv[0] * n[0] + dv[1] * n[1];
            p.vb = if vn < -restitution_velocity {
                -self.restitution * vn
            } else {
                0.0
            };
            p.jp = 0.0;
        }
        if self.count == 2 {
            let (p1, p2) = (&self.points[0], &self.points[1]);
            let k11 = ima + imb + iia * p1.rna * p1.rna + iib * p1.rnb * p1.rnb;
            let k22 = ima + imb + iia * p2.rna * p2.rna + iib * p2.rnb * p2.rnb;
            let k12 = ima + imb + iia * p1.rna * p2.rna + iib * p1.rnb * p2.rnb;
            let det = k11 * k22 - k12 * k12;
            if k11 * k11 < 1000.0 * det {
                self.k = [k11, k12, k22];
                let id = 1.0 / det;
                self.inv_k = [k22 * id, -k12 * id, k11 * id];
            } else {
                // ill-conditioned: keep the deeper point only (dyn4j)
                if self.points[1].depth > self.points[0].depth {
                    self.points[0] = self.points[1];
                }
                self.count = 1;
            }
        }
        if warm {
            for i in 0..self.count {
                let p = self.points[i];
                let j = [p.jn * n[0] + p.jt * t[0], p.jn * n[1] + p.jt * t[1]];
                apply(bodies, self.a, self.b, p.ra, p.rb, j, self.inv);
            }
        } else {
            for p in &mut self.points[..self.count] {
                p.jn = 0.0;
                p.jt = 0.0;
            }
        }
    }

    /// One velocity iteration in lane `lane` of `vels`: friction of every point, then the normal
    /// impulses. `GROUND`: body `b` is the static ground, whose velocity is +0 and stays +0 (its
    /// inverse mass and inertia are 0, so each update adds ±0 to +0): its terms are formed from
    /// the constant +0 (same operations, same bits) and its update is skipped.
    #[inline(always)]
    pub fn solve<V: Lanes, const GROUND: bool>(&mut self, vels: &mut Vels<V>, lane: usize) {
        let n = self.normal;
        let t = [n[1], -n[0]];
        let [ima, iia, imb, iib] = self.inv;
        let (ia, ib) = (vi(self.a), vi(self.b));
        let (mut va, mut wa) = (
            [vels[ia][0].get(lane), vels[ia][1].get(lane)],
            vels[ia][2].get(lane),
        );
        let (mut vb, mut wb) = if GROUND {
            ([0.0, 0.0], 0.0)
        } else {
            (
                [vels[ib][0].get(lane), vels[ib][1].get(lane)],
                vels[ib][2].get(lane),
            )
        };
        macro_rules! push {
            ($l:expr, $d:expr, $ca:expr, $cb:expr) => {{
                let l = $l;
                va = [va[0] - ima * l * $d[0], va[1] - ima * l * $d[1]];
                wa -= iia * $ca * l;
                if !GROUND {
                    vb = [vb[0] + imb * l * $d[0], vb[1] + imb * l * $d[1]];
                    wb += iib * $cb * l;
                }
            }};
        }
        for p in &mut self.points[..self.count] {
            let vt = t[0] * (vb[0] - va[0]) + t[1] * (vb[1] - va[1]) + wb * p.rtb - wa * p.rta;
            let max_f = self.friction * p.jn;
            let old = p.jt;
            p.jt = (old - p.mass_t * vt).clamp(-max_f, max_f);
            push!(p.jt - old, t, p.rta, p.rtb);
        }
        if self.count == 1 {
            let p = &mut self.points[0];
            let vn = n[0] * (vb[0] - va[0]) + n[1] * (vb[1] - va[1]) + wb * p.rnb - wa * p.rna;
            let old = p.jn;
            p.jn = (old - p.mass_n * (vn - p.vb)).max(0.0);
            push!(p.jn - old, n, p.rna, p.rnb);
        } else {
            let [p1, p2] = &mut self.points;
            let a1 = p1.jn;
            let a2 = p2.jn;
            let vn1 = n[0] * (vb[0] - va[0]) + n[1] * (vb[1] - va[1]) + wb * p1.rnb - wa * p1.rna;
            let vn2 = n[0] * (vb[0] - va[0]) + n[1] * (vb[1] - va[1]) + wb * p2.rnb - wa * p2.rna;
            let [k11, k12, k22] = self.k;
            let b1 = vn1 - p1.vb - (k11 * a1 + k12 * a2);
            let b2 = vn2 - p2.vb - (k12 * a1 + k22 * a2);
            let [i11, i12, i22] = self.inv_k;
            // case 1: both points active
            let mut x = [-(i11 * b1 + i12 * b2), -(i12 * b1 + i22 * b2)];
            let ok = if x[0] >= 0.0 && x[1] >= 0.0 {
                true
            } else {
                // case 2: point 1 only
                x = [-p1.mass_n * b1, 0.0];
                if x[0] >= 0.0 && k12 * x[0] + b2 >= 0.0 {
                    true
                } else {
                    // case 3: point 2 only
                    x = [0.0, -p2.mass_n * b2];
                    if x[1] >= 0.0 && k12 * x[1] + b1 >= 0.0 {
                        true
                    } else {
                        // case 4: none
                        x = [0.0, 0.0];
                        b1 >= 0.0 && b2 >= 0.0
                    }
                }
            };
            if ok {
                let d1 = x[0] - a1;
                let d2 = x[1] - a2;
                push!(d1, n, p1.rna, p1.rnb);
                push!(d2, n, p2.rna, p2.rnb);
                p1.jn = x[0];
                p2.jn = x[1];
            }
        }
        vels[ia][0].set(lane, va[0]);
        vels[ia][1].set(lane, va[1]);
        vels[ia][2].set(lane, wa);
        if !GROUND {
            vels[ib][0].set(lane, vb[0]);
            vels[ib][1].set(lane, vb[1]);
            vels[ib][2].set(lane, wb);
        }
    }

    /// One position iteration (dyn4j `SequentialImpulses.solvePositionContraints`): the separation
    /// along the fixed normal, sep = (p_b − p_a)·n − depth with p the material contact points;
    /// correction C = β·clamp(sep + slop, −max_corr, 0) with unit masses (1 per dynamic body,
    /// m/I for rotation), accumulated position impulse kept ≥ 0. Returns the smallest separation.
    #[inline]
    pub fn solve_position(
        &mut self,
        bodies: &mut [Body],
        baumgarte: f64,
        slop: f64,
        max_corr: f64,
    ) -> f64 {
        let n = self.normal;
        let mut min_sep = 0.0f64;
        let (ma, ia) = unit_weights(&bodies[self.a]);
        let (mb, ib) = unit_weights(&bodies[self.b]);
        for p in &mut self.points[..self.count] {
            let (ba, bb) = (&bodies[self.a], &bodies[self.b]);
            let pa = ba.world_point(p.local_a);
            let pb = bb.world_point(p.local_b);
            let ra = [pa[0] - ba.pos[0], pa[1] - ba.pos[1]];
            let rb = [pb[0] - bb.pos[0], pb[1] - bb.pos[1]];
            let sep = (pb[0] - pa[0]) * n[0] + (pb[1] - pa[1]) * n[1] - p.depth;
            min_sep = min_sep.min(sep);
            let c = baumgarte * (sep + slop).clamp(-max_corr, 0.0);
            let rna = cross(ra, n);
            let rnb = cross(rb, n);
            let k = ma + mb + ia * rna * rna + ib * rnb * rnb;
            let mut jp = if k > 1e-12 { -c / k } else { 0.0 };
            let old = p.jp;
            p.jp = (old + jp).max(0.0);
            jp = p.jp - old;
            if jp == 0.0 {
                continue;
            }
            let j = [n[0] * jp, n[1] * jp];
            let ba = &mut bodies[self.a];
            ba.pos[0] -= ma * j[0];
            ba.pos[1] -= ma * j[1];
            ba.rotate_small(-ia * cross(ra, j));
            let bb = &mut bodies[self.b];
            bb.pos[0] += mb * j[0];
            bb.pos[1] += mb * j[1];
            bb.rotate_small(ib * cross(rb, j));
        }
        min_sep
    }
}

/// dyn4j's position-correction weights: 1/m·m = 1 (0 for the static ground), and m/I for rotation.
#[inline(always)]
fn unit_weights(b: &Body) -> (f64, f64) {
    if b.inv_mass > 0.0 {
        (1.0, b.mass * b.inv_inertia)
    } else {
        (0.0, 0.0)
    }
}

#[inline(always)]
fn apply(
    bodies: &mut [Body],
    a: usize,
    b: usize,
    ra: [f64; 2],
    rb: [f64; 2],
    p: [f64; 2],
    inv: [f64; 4],
) {
    let [ima, iia, imb, iib] = inv;
    let ba = &mut bodies[a];
    ba.vel[0] -= ima * p[0];
    ba.vel[1] -= ima * p[1];
    ba.omega -= iia * cross(ra, p);
    let bb = &mut bodies[b];
    bb.vel[0] += imb * p[0];
    bb.vel[1] += imb * p[1];
    bb.omega += iib * cross(rb, p);
}
