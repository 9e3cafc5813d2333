//! Joints: soft distance springs (dyn4j 3.3.0 `DistanceJoint` with frequency and damping ratio) and
//! rope minimum-distance constraints (dyn4j `RopeJoint` with only the lower limit enabled).

//!
//! Both are stored for every lane of a pack ([`super::lanes`]): the anchors are the same in every
//! lane, the state (rest length, impulses, per-step set-up) is one value per lane.

use super::body::{cross_lanes, rot_lanes, vi, Body, BodyLanes, Vels};
use super::lanes::Lanes;

/// Applies impulse `j` (world) at offsets `ra` (on `a`, +) and `rb` (on `b`, −), in the lanes of
/// `m` (all lanes when `m` is `None`).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn apply_pair<V: Lanes>(
    props: &[Body],
    state: &mut [BodyLanes<V>],
    a: usize,
    b: usize,
    ra: [V; 2],
    rb: [V; 2],
    j: [V; 2],
    m: Option<V::Mask>,
) {
    let pick = |new: V, old: V| match m {
        None => new,
        Some(m) => V::select(m, new, old),
    };
    let (pa, pb) = (&props[a], &props[b]);
    let sa = &mut state[a];
    sa.vel[0] = pick(sa.vel[0] + j[0] * pa.inv_mass, sa.vel[0]);
    sa.vel[1] = pick(sa.vel[1] + j[1] * pa.inv_mass, sa.vel[1]);
    sa.omega = pick(sa.omega + cross_lanes(ra, j) * pa.inv_inertia, sa.omega);
    let sb = &mut state[b];
    sb.vel[0] = pick(sb.vel[0] - j[0] * pb.inv_mass, sb.vel[0]);
    sb.vel[1] = pick(sb.vel[1] - j[1] * pb.inv_mass, sb.vel[1]);
    sb.omega = pick(sb.omega - cross_lanes(rb, j) * pb.inv_inertia, sb.omega);
}

/// A soft distance spring between two corner-square anchors.
///
/// dyn4j's frequency-based soft constraint: with m_eff the constraint's effective mass,
/// ω = 2π·f, k = m_eff·ω², c = 2·m_eff·ζ·ω, γ = 1/(dt·(c + dt·k)), bias = (length − rest)·dt·k·γ, and
/// each velocity iteration applies λ = −m'·(J·v + bias + γ·λ_acc) with m' = 1/(1/m_eff + γ).
/// Because 2D-VSR-Sim's springs join single squares while we merge welded squares, k and c are
/// computed with the *squares'* effective mass (what the reference's spring would have), and m' with
/// the actual bodies: the same spring law, solved on the merged bodies. Algebraically
/// bias = (length − rest)·β with β = ω/(2ζ + dt·ω), γ = G/m_eff,sq with G = 1/(dt·ω·(2ζ + dt·ω)).
#[derive(Clone, Copy, Debug, Default)]
pub struct Spring<V> {
    /// Body of the first anchor.
    pub a: usize,
    /// Body of the second anchor.
    pub b: usize,
    /// First anchor in body `a` coordinates (relative to its centre of mass), m.
    pub la: [f64; 2],
    /// Second anchor in body `b` coordinates, m.
    pub lb: [f64; 2],
    /// First anchor relative to its own square's centre (body `a` frame), m.
    pub sa: [f64; 2],
    /// Second anchor relative to its own square's centre (body `b` frame), m.
    pub sb: [f64; 2],
    /// Length at full contraction (u = 1), m.
    pub min_len: f64,
    /// Nominal rest length (u = 0), m.
    pub rest0: f64,
    /// Length at full expansion (u = −1), m.
    pub max_len: f64,
    /// Current rest length per lane, m (from the voxel's control, applied at the start of a step).
    pub rest: V,
    /// Accumulated impulse per lane, N·s (warm-started).
    pub impulse: V,
    n: [V; 2],
    cra: V,
    crb: V,
    neg_mass: V, // −m'
    gamma: V,
    bias: V,
    // 1/m_a, 1/I_a, 1/m_b, 1/I_b: the velocity change per unit impulse, (n/m, (r×n)/I), is formed
    // in the solve (six products there cost less than six more lane vectors per spring in cache)
    inv: [f64; 4],
}

impl<V: Lanes> Spring<V> {
    /// A spring at its nominal rest length.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        a: usize,
        b: usize,
        la: [f64; 2],
        lb: [f64; 2],
        sa: [f64; 2],
        sb: [f64; 2],
        triple: [f64; 3],
    ) -> Spring<V> {
        Spring {
            a,
            b,
            la,
            lb,
            sa,
            sb,
            min_len: triple[0],
            rest0: triple[1],
            max_len: triple[2],
            rest: V::splat(triple[1]),
            ..Default::default()
        }
    }

    /// Sets the rest lengths from the controls u ∈ [−1, 1] of every lane (2D-VSR-Sim
    /// `ControllableVoxel.applyForce`): u ≥ 0 contracts towards `min_len`, u < 0 expands towards
    /// `max_len`.
    #[inline(always)]
    pub fn actuate(&mut self, u: V) {
        let contract = V::splat(self.rest0) - u * (self.rest0 - self.min_len);
        let expand = (-u) * (self.max_len - self.rest0) + self.rest0;
        let mut r = expand;
        for i in 0..V::N {
            if u.get(i) >= 0.0 {
                r.set(i, contract.get(i));
            }
        }
        self.rest = r;
    }

    /// Per-step set-up and warm start. `inv_m_sq`, `inv_i_sq`: one square's inverse mass and inertia;
    /// `g`, `beta`: the constants G and β above.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn init(
        &mut self,
        props: &[Body],
        state: &mut [BodyLanes<V>],
        inv_m_sq: f64,
        inv_i_sq: f64,
        g: f64,
        beta: f64,
        warm: bool,
    ) {
        let (pa, pb) = (&props[self.a], &props[self.b]);
        let (ba, bb) = (&state[self.a], &state[self.b]);
        let ra = rot_lanes(ba.rot, self.la);
        let rb = rot_lanes(bb.rot, self.lb);
        let d = [
            ba.pos[0] + ra[0] - bb.pos[0] - rb[0],
            ba.pos[1] + ra[1] - bb.pos[1] - rb[1],
        ];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let far = len.gt(V::splat(1e-9));
        let n = [
            V::select(far, d[0] / len, V::splat(0.0)),
            V::select(far, d[1] / len, V::splat(0.0)),
        ];
        let cra = cross_lanes(ra, n);
        let crb = cross_lanes(rb, n);
        // ((1/m_a + 1/m_b) + cra²/I_a) + crb²/I_b, in the scalar engine's order (the lanes on the left
        // of each product and sum, which commute exactly)
        let inv_act =
            cra * pa.inv_inertia * cra + (pa.inv_mass + pb.inv_mass) + crb * pb.inv_inertia * crb;
        let csa = cross_lanes(rot_lanes(ba.rot, self.sa), n);
        let csb = cross_lanes(rot_lanes(bb.rot, self.sb), n);
        let inv_ref = (csa * csa + csb * csb) * inv_i_sq + 2.0 * inv_m_sq;
        self.gamma = inv_ref * g;
        self.bias = (len - self.rest) * beta;
        self.neg_mass = -(V::splat(1.0) / (inv_act + self.gamma));
        self.n = n;
        self.cra = cra;
        self.crb = crb;
        self.inv = [pa.inv_mass, pa.inv_inertia, pb.inv_mass, pb.inv_inertia];
        if warm {
            let j = [n[0] * self.impulse, n[1] * self.impulse];
            apply_pair(props, state, self.a, self.b, ra, rb, j, None);
        } else {
            self.impulse = V::splat(0.0);
        }
    }

    /// One velocity iteration: J·v = n·(v_a − v_b) + ω_a·(r_a × n) − ω_b·(r_b × n).
    #[inline(always)]
    pub fn solve(&mut self, vels: &mut Vels<V>) {
        let n = self.n;
        let (ia, ib) = (vi(self.a), vi(self.b));
        let [vax, vay, wa] = vels[ia];
        let [vbx, vby, wb] = vels[ib];
        let jv = n[0] * (vax - vbx) + n[1] * (vay - vby) + wa * self.cra - wb * self.crb;
        let l = self.neg_mass * (jv + self.bias + self.gamma * self.impulse);
        self.impulse += l;
        let [ima, iia, imb, iib] = self.inv;
        vels[ia] = [
            vax + n[0] * ima * l,
            vay + n[1] * ima * l,
            wa + self.cra * iia * l,
        ];
        vels[ib] = [
            vbx - n[0] * imb * l,
            vby - n[1] * imb * l,
            wb - self.crb * iib * l,
        ];
    }

    /// Lane `l` back to its nominal rest length with no impulse (a retired lane).
    pub fn reset_lane(&mut self, l: usize) {
        self.rest.set(l, self.rest0);
        self.impulse.set(l, 0.0);
    }
}

/// A rope: keeps the distance between two square centres ≥ `min_len` (dyn4j `RopeJoint`, lower limit
/// only, 2D-VSR-Sim `LIMIT_CONTRACTION_FLAG`). Active only while the limit is violated; its
/// accumulated impulse can only push the anchors apart.
#[derive(Clone, Copy, Debug, Default)]
pub struct Rope<V: Lanes> {
    /// First body.
    pub a: usize,
    /// Second body.
    pub b: usize,
    /// First square centre, body `a` coordinates.
    pub la: [f64; 2],
    /// Second square centre, body `b` coordinates.
    pub lb: [f64; 2],
    /// Lower limit, m.
    pub min_len: f64,
    /// Accumulated impulse per lane (≥ 0).
    pub impulse: V,
    /// Lanes where the limit is violated this step (bit l for lane l).
    active: u32,
    n: [V; 2],
    ra: [V; 2],
    rb: [V; 2],
    mass: V,
}

/// The rope's geometry in every lane: normal, anchors, length and effective mass.
struct RopeGeometry<V> {
    n: [V; 2],
    ra: [V; 2],
    rb: [V; 2],
    len: V,
    mass: V,
}

impl<V: Lanes> Rope<V> {
    /// A rope between two anchors.
    pub fn new(a: usize, b: usize, la: [f64; 2], lb: [f64; 2], min_len: f64) -> Rope<V> {
        Rope {
            a,
            b,
            la,
            lb,
            min_len,
            ..Default::default()
        }
    }

    /// Whether the limit is violated in lane `l` this step.
    pub fn is_active(&self, l: usize) -> bool {
        self.active >> l & 1 != 0
    }

    /// Anchor offsets, separation vector and length in every lane.
    #[inline(always)]
    fn span(&self, state: &[BodyLanes<V>]) -> ([V; 2], [V; 2], [V; 2], V) {
        let (ba, bb) = (&state[self.a], &state[self.b]);
        let ra = rot_lanes(ba.rot, self.la);
        let rb = rot_lanes(bb.rot, self.lb);
        let d = [
            ba.pos[0] + ra[0] - bb.pos[0] - rb[0],
            ba.pos[1] + ra[1] - bb.pos[1] - rb[1],
        ];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        (ra, rb, d, len)
    }

    #[inline(always)]
    fn geometry(&self, props: &[Body], state: &[BodyLanes<V>]) -> RopeGeometry<V> {
        let (ra, rb, d, len) = self.span(state);
        self.geometry_of(props, ra, rb, d, len)
    }

    /// The normal and effective mass from [`Rope::span`] (divisions: only for active ropes).
    #[inline(always)]
    fn geometry_of(
        &self,
        props: &[Body],
        ra: [V; 2],
        rb: [V; 2],
        d: [V; 2],
        len: V,
    ) -> RopeGeometry<V> {
        let (pa, pb) = (&props[self.a], &props[self.b]);
        let far = len.gt(V::splat(1e-9));
        let n = [
            V::select(far, d[0] / len, V::splat(1.0)),
            V::select(far, d[1] / len, V::splat(0.0)),
        ];
        let cra = cross_lanes(ra, n);
        let crb = cross_lanes(rb, n);
        let inv =
            cra * pa.inv_inertia * cra + (pa.inv_mass + pb.inv_mass) + crb * pb.inv_inertia * crb;
        let mass = V::select(inv.gt(V::splat(0.0)), V::splat(1.0) / inv, V::splat(0.0));
        RopeGeometry {
            n,
            ra,
            rb,
            len,
            mass,
        }
    }

    /// Per-step set-up and warm start, in the lanes of `live` (bit l for lane l).
    #[inline(always)]
    pub fn init(&mut self, props: &[Body], state: &mut [BodyLanes<V>], warm: bool, live: u32) {
        let (ra, rb, d, len) = self.span(state);
        let active = V::and(len.lt(V::splat(self.min_len)), V::from_bits(live));
        self.active = V::bits(active);
        if !warm {
            self.impulse = V::splat(0.0);
        }
        self.impulse = V::select(active, self.impulse, V::splat(0.0));
        if self.active == 0 {
            return;
        }
        let g = self.geometry_of(props, ra, rb, d, len);
        self.n = g.n;
        self.ra = g.ra;
        self.rb = g.rb;
        self.mass = g.mass;
        if warm {
            let j = [g.n[0] * self.impulse, g.n[1] * self.impulse];
            apply_pair(props, state, self.a, self.b, g.ra, g.rb, j, Some(active));
        }
    }

    /// One velocity iteration, in the lanes where the rope is active.
    #[inline(always)]
    pub fn solve(&mut self, props: &[Body], vels: &mut Vels<V>) {
        if self.active == 0 {
            return;
        }
        let m = V::from_bits(self.active);
        let (ia, ib) = (vi(self.a), vi(self.b));
        let (ra, rb) = (self.ra, self.rb);
        let [vax, vay, wa] = vels[ia];
        let [vbx, vby, wb] = vels[ib];
        let dv = [
            vax - wa * ra[1] - (vbx - wb * rb[1]),
            vay + wa * ra[0] - (vby + wb * rb[0]),
        ];
        let jv = self.n[0] * dv[0] + self.n[1] * dv[1];
        let l = -self.mass * jv;
        let old = self.impulse;
        let imp = (old + l).max0();
        self.impulse = V::select(m, imp, old);
        let l = imp - old;
        let j = [self.n[0] * l, self.n[1] * l];
        let (pa, pb) = (&props[self.a], &props[self.b]);
        let (ima, iia, imb, iib) = (pa.inv_mass, pa.inv_inertia, pb.inv_mass, pb.inv_inertia);
        vels[ia] = [
            V::select(m, vax + j[0] * ima, vax),
            V::select(m, vay + j[1] * ima, vay),
            V::select(m, wa + cross_lanes(ra, j) * iia, wa),
        ];
        vels[ib] = [
            V::select(m, vbx - j[0] * imb, vbx),
            V::select(m, vby - j[1] * imb, vby),
            V::select(m, wb - cross_lanes(rb, j) * iib, wb),
        ];
    }

    /// One position iteration in the lanes of `m`: pushes the anchors apart by the Baumgarte-free
    /// correction C = clamp(len − min, −max_corr, 0) (dyn4j `RopeJoint.solvePositionConstraints`).
    /// Returns the lanes where the violation is within `tol` (every lane where it is inactive).
    #[inline(always)]
    pub fn solve_position(
        &mut self,
        props: &[Body],
        state: &mut [BodyLanes<V>],
        max_corr: f64,
        tol: f64,
        lanes: u32,
    ) -> u32 {
        let bits = lanes & self.active;
        if bits == 0 {
            return u32::MAX;
        }
        let m = V::from_bits(bits);
        let g = self.geometry(props, state);
        let c = (g.len - self.min_len).map(|x| x.clamp(-max_corr, 0.0));
        let imp = -g.mass * c;
        let j = [g.n[0] * imp, g.n[1] * imp];
        let (pa, pb) = (&props[self.a], &props[self.b]);
        {
            let ba = &mut state[self.a];
            ba.pos[0] = V::select(m, ba.pos[0] + j[0] * pa.inv_mass, ba.pos[0]);
            ba.pos[1] = V::select(m, ba.pos[1] + j[1] * pa.inv_mass, ba.pos[1]);
            let d = cross_lanes(g.ra, j) * pa.inv_inertia;
            ba.rotate_small(d, m);
        }
        {
            let bb = &mut state[self.b];
            bb.pos[0] = V::select(m, bb.pos[0] - j[0] * pb.inv_mass, bb.pos[0]);
            bb.pos[1] = V::select(m, bb.pos[1] - j[1] * pb.inv_mass, bb.pos[1]);
            let d = cross_lanes(g.rb, j) * (-pb.inv_inertia);
            bb.rotate_small(d, m);
        }
        // within tolerance: −c ≤ tol ⟺ −c − tol ≤ 0 (c is clamped, so finite or NaN)
        !bits | (-c - tol).le_zero_bits()
    }

    /// Lane `l` with no impulse and inactive (a retired lane).
    pub fn reset_lane(&mut self, l: usize) {
        self.impulse.set(l, 0.0);
        self.active &= !(1 << l);
    }
}
