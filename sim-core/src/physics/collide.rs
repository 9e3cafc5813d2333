//! Narrow phase: convex quadrilateral vs convex quadrilateral, by the separating-axis test and
//! reference-face clipping (the method of dyn4j's `Sat` + `ClippingManifoldSolver` and Box2D's
//! `b2CollidePolygons`; written from the published algorithm, no skin radius as in dyn4j).
//!
//! The manifold has at most two points; each carries the data the position solver needs to
//! recompute its separation from the bodies' current poses (Box2D's `b2PositionSolverManifold`).

/// A convex quadrilateral in world coordinates, vertices counter-clockwise, `normals[i]` the outward
/// unit normal of edge `vertices[i] → vertices[i+1]`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Poly4 {
    /// Vertices, CCW.
    pub v: [[f64; 2]; 4],
    /// Outward unit edge normals.
    pub n: [[f64; 2]; 4],
}

/// One manifold point.
#[derive(Clone, Copy, Debug, Default)]
pub struct ManifoldPoint {
    /// World contact point (midway between the incident point and its projection on the reference face).
    pub point: [f64; 2],
    /// Separation (negative when penetrating), m.
    pub separation: f64,
    /// The incident (clipped) point in world coordinates.
    pub clip_point: [f64; 2],
    /// Feature id: reference edge, incident edge and clip index (for warm starting).
    pub id: u8,
}

/// A contact manifold between polygon A and polygon B.
#[derive(Clone, Copy, Debug, Default)]
pub struct Manifold {
    /// Number of valid points (0, 1 or 2).
    pub count: usize,
    /// Points.
    pub points: [ManifoldPoint; 2],
    /// Unit normal from A towards B, world.
    pub normal: [f64; 2],
    /// True when the reference face belongs to B (then `ref_normal` = −normal lies on B).
    pub flip: bool,
    /// The reference face's outward normal, world.
    pub ref_normal: [f64; 2],
    /// A point on the reference face (its first vertex), world.
    pub ref_point: [f64; 2],
}

#[inline(always)]
fn dot(a: [f64; 2], b: [f64; 2]) -> f64 {
    a[0] * b[0] + a[1] * b[1]
}

/// Largest separation of `b` from `a` along `a`'s edge normals: (separation, edge).
#[inline(always)]
fn max_separation(a: &Poly4, b: &Poly4) -> (f64, usize) {
    let mut best = f64::NEG_INFINITY;
    let mut edge = 0;
    for i in 0..4 {
        let n = a.n[i];
        let o = dot(n, a.v[i]);
        let mut s = f64::INFINITY;
        for w in &b.v {
            let d = dot(n, *w) - o;
            if d < s {
                s = d;
            }
        }
        if s > best {
            best = s;
            edge = i;
        }
    }
    (best, edge)
}

/// Clips segment (p[0], p[1]) to the half-plane dot(normal, x) ≤ offset.
#[inline(always)]
fn clip(
    p: [([f64; 2], u8); 2],
    normal: [f64; 2],
    offset: f64,
    out: &mut [([f64; 2], u8); 2],
) -> usize {
    let mut k = 0;
    let d0 = dot(normal, p[0].0) - offset;
    let d1 = dot(normal, p[1].0) - offset;
    if d0 <= 0.0 {
        out[k] = p[0];
        k += 1;
    }
    if d1 <= 0.0 {
        out[k] = p[1];
        k += 1;
    }
    if d0 * d1 < 0.0 && k < 2 {
        let t = d0 / (d0 - d1);
        let a = p[0].0;
        let b = p[1].0;
        out[k] = (
            [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])],
            p[0].1 | 0x80,
        );
        k += 1;
    }
    k
}

/// Collides two convex quadrilaterals. Returns a manifold with `count` = 0 when they do not overlap
/// (dyn4j generates contacts only for overlapping shapes; there is no speculative margin).
pub fn collide(a: &Poly4, b: &Poly4) -> Manifold {
    let mut m = Manifold::default();
    let (sa, ea) = max_separation(a, b);
    if sa > 0.0 {
        return m;
    }
    let (sb, eb) = max_separation(b, a);
    if sb > 0.0 {
        return m;
    }
    // Prefer A's face unless B's is clearly better (Box2D's tolerance 0.1 · linear slop).
    const TOL: f64 = 0.0005;
    let (p1, p2, e1, flip) = if sb > sa + TOL {
        (b, a, eb, true)
    } else {
        (a, b, ea, false)
    };
    let n1 = p1.n[e1];
    // incident edge: the edge of p2 most anti-parallel to n1
    let mut i1 = 0;
    let mut dmin = f64::INFINITY;
    for i in 0..4 {
        let d = dot(n1, p2.n[i]);
        if d < dmin {
            dmin = d;
            i1 = i;
        }
    }
    let i2 = (i1 + 1) & 3;
    let base_id = ((flip as u8) << 6) | ((e1 as u8) << 4) | ((i1 as u8) << 2);
    let inc = [(p2.v[i1], base_id), (p2.v[i2], base_id | 1)];
    let v11 = p1.v[e1];
    let v12 = p1.v[(e1 + 1) & 3];
    // tangent along the reference edge: n1 rotated by +90° (CCW polygon: edge direction = (−n.y, n.x))
    let t = [-n1[1], n1[0]];
    let front = dot(n1, v11);
    let side1 = -dot(t, v11);
    let side2 = dot(t, v12);
    let mut c1 = [([0.0; 2], 0u8); 2];
    if clip(inc, [-t[0], -t[1]], side1, &mut c1) < 2 {
        return m;
    }
    let mut c2 = [([0.0; 2], 0u8); 2];
    if clip(c1, t, side2, &mut c2) < 2 {
        return m;
    }
    let mut k = 0;
    for (cp, id) in c2 {
        let sep = dot(n1, cp) - front;
        if sep <= 0.0 {
            m.points[k] = ManifoldPoint {
                point: [cp[0] - 0.5 * sep * n1[0], cp[1] - 0.5 * sep * n1[1]],
                separation: sep,
                clip_point: cp,
                id: (id & 0x7f) | ((id & 0x80) >> 6),
            };
            k += 1;
        }
    }
    m.count = k;
    m.flip = flip;
    m.ref_normal = n1;
    m.ref_point = v11;
    m.normal = if flip { [-n1[0], -n1[1]] } else { n1 };
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(cx: f64, cy: f64, h: f64) -> Poly4 {
        Poly4 {
            v: [
                [cx - h, cy - h],
                [cx + h, cy - h],
                [cx + h, cy + h],
                [cx - h, cy + h],
            ],
            n: [[0.0, -1.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]],
        }
    }

    #[test]
    fn box_on_box() {
        let ground = square(0.0, -5.0, 5.0);
        let b = square(0.3, 0.4, 0.45);
        let m = collide(&b, &ground);
        assert_eq!(m.count, 2);
        assert!((m.normal[1] + 1.0).abs() < 1e-12, "{:?}", m.normal);
        for p in &m.points[..2] {
            assert!((p.separation + 0.05).abs() < 1e-12);
        }
        let far = square(0.3, 1.0, 0.45);
        assert_eq!(collide(&far, &ground).count, 0);
    }
}
