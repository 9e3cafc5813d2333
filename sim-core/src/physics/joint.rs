//! Joints: soft distance springs (dyn4j 3.3.0 `DistanceJoint` with frequency and damping ratio) and
//! rope minimum-distance constraints (dyn4j `RopeJoint` with only the lower limit enabled).

use super::body::{cross, rot, vi, Body, Vels};

/// Applies impulse `j` (world) at offsets `ra` (on `a`, +) and `rb` (on `b`, −).
#[inline(always)]
pub(crate) fn apply_pair(
    bodies: &mut [Body],
    a: usize,
    b: usize,
    ra: [f64; 2],
    rb: [f64; 2],
    j: [f64; 2],
) {
    let ba = &mut bodies[a];
    ba.vel[0] += ba.inv_mass * j[0];
    ba.vel[1] += ba.inv_mass * j[1];
    ba.omega += ba.inv_inertia * cross(ra, j);
    let bb = &mut bodies[b];
    bb.vel[0] -= bb.inv_mass * j[0];
    bb.vel[1] -= bb.inv_mass * j[1];
    bb.omega -= bb.inv_inertia * cross(rb, j);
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
pub struct Spring {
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
    /// Current rest length, m (set by the controller).
    pub rest: f64,
    /// Accumulated impulse, N·s (warm-started).
    pub impulse: f64,
    n: [f64; 2],
    cra: f64,
    crb: f64,
    // velocity change per unit impulse: body a (n/m_a, (r_a×n)/I_a), body b likewise
    da: [f64; 3],
    db: [f64; 3],
    mass: f64,
    gamma: f64,
    bias: f64,
}

impl Spring {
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
    ) -> Spring {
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
            rest: triple[1],
            ..Default::default()
        }
    }

    /// Sets the rest length from control u ∈ [−1, 1] (2D-VSR-Sim `ControllableVoxel.applyForce`):
    /// u ≥ 0 contracts towards `min_len`, u < 0 expands towards `max_len`.
    #[inline]
    pub fn actuate(&mut self, u: f64) {
        self.rest = if u >= 0.0 {
            self.rest0 - (self.rest0 - self.min_len) * u
        } else {
            self.rest0 + (self.max_len - self.rest0) * (-u)
        };
    }

    /// Per-step set-up and warm start. `inv_m_sq`, `inv_i_sq`: one square's inverse mass and inertia;
    /// `g`, `beta`: the constants G and β above.
    #[inline]
    pub fn init(
        &mut self,
        bodies: &mut [Body],
        inv_m_sq: f64,
        inv_i_sq: f64,
        g: f64,
        beta: f64,
        warm: bool,
    ) {
        let (ba, bb) = (&bodies[self.a], &bodies[self.b]);
        let ra = rot(ba.rot, self.la);
        let rb = rot(bb.rot, self.lb);
        let d = [
            ba.pos[0] + ra[0] - bb.pos[0] - rb[0],
            ba.pos[1] + ra[1] - bb.pos[1] - rb[1],
        ];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let n = if len > 1e-9 {
            [d[0] / len, d[1] / len]
        } else {
            [0.0, 0.0]
        };
        let cra = cross(ra, n);
        let crb = cross(rb, n);
        let inv_act =
            ba.inv_mass + bb.inv_mass + ba.inv_inertia * cra * cra + bb.inv_inertia * crb * crb;
        let csa = cross(rot(ba.rot, self.sa), n);
        let csb = cross(rot(bb.rot, self.sb), n);
        let inv_ref = 2.0 * inv_m_sq + inv_i_sq * (csa * csa + csb * csb);
        self.gamma = g * inv_ref;
        self.bias = (len - self.rest) * beta;
        self.mass = 1.0 / (inv_act + self.gamma);
        self.n = n;
        self.cra = cra;
        self.crb = crb;
        self.da = [ba.inv_mass * n[0], ba.inv_mass * n[1], ba.inv_inertia * cra];
        self.db = [bb.inv_mass * n[0], bb.inv_mass * n[1], bb.inv_inertia * crb];
        if warm {
            let j = [n[0] * self.impulse, n[1] * self.impulse];
            apply_pair(bodies, self.a, self.b, ra, rb, j);
        } else {
            self.impulse = 0.0;
        }
    }

    /// One velocity iteration: J·v = n·(v_a − v_b) + ω_a·(r_a × n) − ω_b·(r_b × n).
    #[inline(always)]
    pub fn solve(&mut self, vels: &mut Vels) {
        let n = self.n;
        let (ia, ib) = (vi(self.a), vi(self.b));
        let [vax, vay, wa, _] = vels[ia];
        let [vbx, vby, wb, _] = vels[ib];
        let jv = n[0] * (vax - vbx) + n[1] * (vay - vby) + wa * self.cra - wb * self.crb;
        let l = -self.mass * (jv + self.bias + self.gamma * self.impulse);
        self.impulse += l;
        vels[ia] = [
            vax + self.da[0] * l,
            vay + self.da[1] * l,
            wa + self.da[2] * l,
            0.0,
        ];
        vels[ib] = [
            vbx - self.db[0] * l,
            vby - self.db[1] * l,
            wb - self.db[2] * l,
            0.0,
        ];
    }
}

/// A rope: keeps the distance between two square centres ≥ `min_len` (dyn4j `RopeJoint`, lower limit
/// only, 2D-VSR-Sim `LIMIT_CONTRACTION_FLAG`). Active only while the limit is violated; its
/// accumulated impulse can only push the anchors apart.
#[derive(Clone, Copy, Debug, Default)]
pub struct Rope {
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
    /// Accumulated impulse (≥ 0).
    pub impulse: f64,
    active: bool,
    n: [f64; 2],
    ra: [f64; 2],
    rb: [f64; 2],
    mass: f64,
    inv: [f64; 4],
}

impl Rope {
    /// A rope between two anchors.
    pub fn new(a: usize, b: usize, la: [f64; 2], lb: [f64; 2], min_len: f64) -> Rope {
        Rope {
            a,
            b,
            la,
            lb,
            min_len,
            ..Default::default()
        }
    }

    #[inline]
    fn geometry(&self, bodies: &[Body]) -> ([f64; 2], [f64; 2], [f64; 2], f64, f64) {
        let (ba, bb) = (&bodies[self.a], &bodies[self.b]);
        let ra = rot(ba.rot, self.la);
        let rb = rot(bb.rot, self.lb);
        let d = [
            ba.pos[0] + ra[0] - bb.pos[0] - rb[0],
            ba.pos[1] + ra[1] - bb.pos[1] - rb[1],
        ];
        let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
        let n = if len > 1e-9 {
            [d[0] / len, d[1] / len]
        } else {
            [1.0, 0.0]
        };
        let cra = cross(ra, n);
        let crb = cross(rb, n);
        let inv =
            ba.inv_mass + bb.inv_mass + ba.inv_inertia * cra * cra + bb.inv_inertia * crb * crb;
        let mass = if inv > 0.0 { 1.0 / inv } else { 0.0 };
        (n, ra, rb, len, mass)
    }

    /// Per-step set-up and warm start.
    #[inline]
    pub fn init(&mut self, bodies: &mut [Body], warm: bool) {
        let (n, ra, rb, len, mass) = self.geometry(bodies);
        self.active = len < self.min_len;
        if !self.active {
            self.impulse = 0.0;
            return;
        }
        self.n = n;
        self.ra = ra;
        self.rb = rb;
        self.mass = mass;
        let (ba, bb) = (&bodies[self.a], &bodies[self.b]);
        self.inv = [ba.inv_mass, ba.inv_inertia, bb.inv_mass, bb.inv_inertia];
        if warm {
            apply_pair(
                bodies,
                self.a,
                self.b,
                ra,
                rb,
                [n[0] * self.impulse, n[1] * self.impulse],
            );
        } else {
            self.impulse = 0.0;
        }
    }

    /// One velocity iteration.
    #[inline]
    pub fn solve(&mut self, vels: &mut Vels) {
        if !self.active {
            return;
        }
        let (ia, ib) = (vi(self.a), vi(self.b));
        let (ra, rb) = (self.ra, self.rb);
        let [vax, vay, wa, _] = vels[ia];
        let [vbx, vby, wb, _] = vels[ib];
        let dv = [
            vax - wa * ra[1] - (vbx - wb * rb[1]),
            vay + wa * ra[0] - (vby + wb * rb[0]),
        ];
        let jv = self.n[0] * dv[0] + self.n[1] * dv[1];
        let l = -self.mass * jv;
        let old = self.impulse;
        self.impulse = (old + l).max(0.0);
        let l = self.impulse - old;
        let j = [self.n[0] * l, self.n[1] * l];
        let (ima, iia, imb, iib) = (self.inv[0], self.inv[1], self.inv[2], self.inv[3]);
        vels[ia] = [
            vax + ima * j[0],
            vay + ima * j[1],
            wa + iia * cross(ra, j),
            0.0,
        ];
        vels[ib] = [
            vbx - imb * j[0],
            vby - imb * j[1],
            wb - iib * cross(rb, j),
            0.0,
        ];
    }

    /// One position iteration: pushes the anchors apart by the Baumgarte-free correction
    /// C = clamp(len − min, −max_corr, 0) (dyn4j `RopeJoint.solvePositionConstraints`).
    /// Returns true when the violation is within `tol`.
    #[inline]
    pub fn solve_position(&mut self, bodies: &mut [Body], max_corr: f64, tol: f64) -> bool {
        if !self.active {
            return true;
        }
        let (n, ra, rb, len, mass) = self.geometry(bodies);
        let c = (len - self.min_len).clamp(-max_corr, 0.0);
        let imp = -mass * c;
        let j = [n[0] * imp, n[1] * imp];
        {
            let ba = &mut bodies[self.a];
            ba.pos[0] += ba.inv_mass * j[0];
            ba.pos[1] += ba.inv_mass * j[1];
            let d = ba.inv_inertia * cross(ra, j);
            ba.rotate_small(d);
        }
        {
            let bb = &mut bodies[self.b];
            bb.pos[0] -= bb.inv_mass * j[0];
            bb.pos[1] -= bb.inv_mass * j[1];
            let d = -bb.inv_inertia * cross(rb, j);
            bb.rotate_small(d);
        }
        -c <= tol
    }
}
