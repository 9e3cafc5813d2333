//! Rigid bodies and the corner squares (fixtures) they carry.

use super::lanes::Lanes;

/// Solver velocity state of up to 256 bodies in every lane: (vx, vy, ω) each. The velocity
/// iterations run on this fixed-size array indexed by `u8`, so the hot loops need no bounds checks;
/// shapes are limited to 64 voxels, i.e. at most 131 bodies with the ground.
pub type Vels<V> = [[V; 3]; 256];

/// Index into [`Vels`] (the body index truncated to `u8`; body counts are checked ≤ 256).
#[inline(always)]
pub fn vi(i: usize) -> usize {
    i as u8 as usize
}

/// Rotates `v` by the rotation `r` = (cos θ, sin θ).
#[inline(always)]
pub fn rot(r: [f64; 2], v: [f64; 2]) -> [f64; 2] {
    [r[0] * v[0] - r[1] * v[1], r[1] * v[0] + r[0] * v[1]]
}

/// Rotates `v` by the inverse of `r`.
#[inline(always)]
pub fn rot_t(r: [f64; 2], v: [f64; 2]) -> [f64; 2] {
    [r[0] * v[0] + r[1] * v[1], -r[1] * v[0] + r[0] * v[1]]
}

/// 2-D cross product a × b (a scalar).
#[inline(always)]
pub fn cross(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[1] - a[1] * b[0]
}

/// [`rot`] of a body-frame vector by every lane's rotation.
#[inline(always)]
pub fn rot_lanes<V: Lanes>(r: [V; 2], v: [f64; 2]) -> [V; 2] {
    [r[0] * v[0] - r[1] * v[1], r[1] * v[0] + r[0] * v[1]]
}

/// [`cross`] in every lane.
#[inline(always)]
pub fn cross_lanes<V: Lanes>(a: [V; 2], b: [V; 2]) -> V {
    a[0] * b[1] - a[1] * b[0]
}

/// A rigid body: one corner square, or several squares merged because 2D-VSR-Sim welds them rigidly
/// (a dyn4j `WeldJoint` of frequency 0 between adjacent voxels' corner squares, `Robot.assemble`).
/// Merging is exact for a rigid weld and removes the weld constraints.
///
/// Aligned to 128 bytes so that indexing a body is a shift, not a multiplication (hot solver loop).
#[derive(Clone, Copy, Debug, Default)]
#[repr(align(128))]
pub struct Body {
    /// Centre of mass, world, m.
    pub pos: [f64; 2],
    /// Orientation θ, rad.
    pub angle: f64,
    /// (cos θ, sin θ).
    pub rot: [f64; 2],
    /// Linear velocity of the centre of mass, m/s.
    pub vel: [f64; 2],
    /// Angular velocity, rad/s.
    pub omega: f64,
    /// 1/mass (0 for the static ground), 1/kg.
    pub inv_mass: f64,
    /// 1/moment of inertia about the centre of mass (0 for the ground), 1/(kg·m²).
    pub inv_inertia: f64,
    /// Mass, kg (the sum of its squares' masses).
    pub mass: f64,
    /// Moment of inertia about the centre of mass, kg·m² (squares' own plus parallel-axis terms).
    pub inertia: f64,
}

impl Body {
    /// Rotates the body by a small angle `d` (position correction) without trigonometry: a 7th-order
    /// Taylor expansion of (cos d, sin d); the exact rotation is re-derived from `angle` at the start
    /// of each step.
    #[inline(always)]
    pub fn rotate_small(&mut self, d: f64) {
        if d == 0.0 {
            return;
        }
        self.angle += d;
        let d2 = d * d;
        let s = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
        let c = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0));
        let r = self.rot;
        self.rot = [r[0] * c - r[1] * s, r[1] * c + r[0] * s];
    }

    /// World position of a point given in body coordinates (relative to the centre of mass).
    #[inline(always)]
    pub fn world_point(&self, local: [f64; 2]) -> [f64; 2] {
        let r = rot(self.rot, local);
        [self.pos[0] + r[0], self.pos[1] + r[1]]
    }

    /// Body coordinates of a world point.
    #[inline(always)]
    pub fn local_point(&self, world: [f64; 2]) -> [f64; 2] {
        rot_t(self.rot, [world[0] - self.pos[0], world[1] - self.pos[1]])
    }
}

/// The pose and velocity of one body in every lane (structure of arrays); its mass and inertia are
/// the same in every lane and stay in [`Body`].
#[derive(Clone, Copy, Debug, Default)]
pub struct BodyLanes<V> {
    /// Centre of mass, world, m.
    pub pos: [V; 2],
    /// Orientation θ, rad.
    pub angle: V,
    /// (cos θ, sin θ).
    pub rot: [V; 2],
    /// Linear velocity, m/s.
    pub vel: [V; 2],
    /// Angular velocity, rad/s.
    pub omega: V,
}

impl<V: Lanes> BodyLanes<V> {
    /// `b`'s pose and velocity in every lane.
    pub fn splat(b: &Body) -> BodyLanes<V> {
        BodyLanes {
            pos: b.pos.map(V::splat),
            angle: V::splat(b.angle),
            rot: b.rot.map(V::splat),
            vel: b.vel.map(V::splat),
            omega: V::splat(b.omega),
        }
    }

    /// Lane `l` as a scalar body with the constant properties of `props`.
    #[inline]
    pub fn get(&self, l: usize, props: &Body) -> Body {
        Body {
            pos: [self.pos[0].get(l), self.pos[1].get(l)],
            angle: self.angle.get(l),
            rot: [self.rot[0].get(l), self.rot[1].get(l)],
            vel: [self.vel[0].get(l), self.vel[1].get(l)],
            omega: self.omega.get(l),
            ..*props
        }
    }

    /// Stores `b`'s pose (position, angle, rotation) in lane `l`.
    #[inline]
    pub fn set_pose(&mut self, l: usize, b: &Body) {
        self.pos[0].set(l, b.pos[0]);
        self.pos[1].set(l, b.pos[1]);
        self.angle.set(l, b.angle);
        self.rot[0].set(l, b.rot[0]);
        self.rot[1].set(l, b.rot[1]);
    }

    /// Stores `b`'s velocity in lane `l`.
    #[inline]
    pub fn set_vel(&mut self, l: usize, b: &Body) {
        self.vel[0].set(l, b.vel[0]);
        self.vel[1].set(l, b.vel[1]);
        self.omega.set(l, b.omega);
    }

    /// Lane `l` set to `b`'s pose and velocity.
    pub fn reset_lane(&mut self, l: usize, b: &Body) {
        self.set_pose(l, b);
        self.set_vel(l, b);
    }

    /// [`Body::rotate_small`] in the lanes of `m`.
    #[inline(always)]
    pub fn rotate_small(&mut self, d: V, m: V::Mask) {
        let m = V::and(m, d.ne_zero());
        let one = V::splat(1.0);
        let d2 = d * d;
        let s = d * (one - d2 / 6.0 * (one - d2 / 20.0 * (one - d2 / 42.0)));
        let c = one - d2 / 2.0 * (one - d2 / 12.0 * (one - d2 / 30.0));
        let r = self.rot;
        self.angle = V::select(m, self.angle + d, self.angle);
        self.rot = [
            V::select(m, r[0] * c - r[1] * s, r[0]),
            V::select(m, r[1] * c + r[0] * s, r[1]),
        ];
    }
}

/// A corner square (dyn4j `Rectangle` fixture, side ms = 0.9 m in v1.2.1) attached to a body.
#[derive(Clone, Copy, Debug, Default)]
pub struct Square {
    /// Index of the body carrying it.
    pub body: usize,
    /// Index of its voxel.
    pub voxel: usize,
    /// Square centre in body coordinates, m.
    pub offset: [f64; 2],
}

/// Corner of a square: top-left, top-right, bottom-right, bottom-left (in the body's frame), or its centre.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corner {
    /// Top-left.
    Tl,
    /// Top-right.
    Tr,
    /// Bottom-right.
    Br,
    /// Bottom-left.
    Bl,
    /// Centre.
    C,
}

impl Corner {
    /// Offset of the corner from the square's centre, for half-side `h`.
    pub fn offset(self, h: f64) -> [f64; 2] {
        match self {
            Corner::Tl => [-h, h],
            Corner::Tr => [h, h],
            Corner::Br => [h, -h],
            Corner::Bl => [-h, -h],
            Corner::C => [0.0, 0.0],
        }
    }
}
