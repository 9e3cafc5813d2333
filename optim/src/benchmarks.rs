//! Benchmark functions exactly as OPTIM-REFERENCE §4 / qdbench.py (IEEE-754 f64, same
//! summation order): Sphere, Rosenbrock, Rastrigin (minimise), ARM-n and SPHERE-proj-n (QD,
//! maximise).

use std::f64::consts::PI;

/// Sphere `Σ xᵢ²` (minimise; optimum 0 at 0).
pub fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum()
}

/// Rosenbrock `Σᵢ₌₁ⁿ⁻¹ [100 (xᵢ₊₁ − xᵢ²)² + (1 − xᵢ)²]` (minimise; optimum 0 at 1).
pub fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| {
            let a = w[1] - w[0] * w[0];
            let b = 1.0 - w[0];
            100.0 * a * a + b * b
        })
        .sum()
}

/// Rastrigin `10n + Σ [xᵢ² − 10 cos(2π xᵢ)]` (minimise; optimum 0 at 0).
pub fn rastrigin(x: &[f64]) -> f64 {
    10.0 * x.len() as f64
        + x.iter()
            .map(|v| v * v - 10.0 * (2.0 * PI * v).cos())
            .sum::<f64>()
}

/// Descriptor bounds of ARM-n: `[0,1] × [0,1]`.
pub const ARM_BOUNDS: [(f64, f64); 2] = [(0.0, 1.0), (0.0, 1.0)];

/// ARM-n (§4.1): genome `g ∈ [0,1]ⁿ`, joint angles `θᵢ = 2π(gᵢ − 0.5)`, link length `1/n`,
/// cumulative angles `φᵢ`, end effector `(x, y) = Σ (cos φᵢ, sin φᵢ)/n`; descriptor
/// `((x+1)/2, (y+1)/2)`; fitness `1 − Var(θ)/π²` (population variance; maximise; QD offset 0).
/// Returns `(fitness, descriptor)`.
pub fn arm(g: &[f64]) -> (f64, [f64; 2]) {
    let n = g.len();
    let l = 1.0 / n as f64;
    let (mut phi, mut x, mut y, mut sum) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for &gi in g {
        let t = 2.0 * PI * (gi - 0.5);
        phi += t;
        x += l * phi.cos();
        y += l * phi.sin();
        sum += t;
    }
    let m = sum / n as f64;
    let var = g
        .iter()
        .map(|&gi| {
            let t = 2.0 * PI * (gi - 0.5) - m;
            t * t
        })
        .sum::<f64>()
        / n as f64;
    (1.0 - var / (PI * PI), [(x + 1.0) / 2.0, (y + 1.0) / 2.0])
}

/// Descriptor bounds of SPHERE-proj-n: `[−5.12·n/2, 5.12·n/2]²`.
pub fn sphere_proj_bounds(n: usize) -> [(f64, f64); 2] {
    let b = 5.12 * (n as f64 / 2.0);
    [(-b, b), (-b, b)]
}

/// SPHERE-proj-n (§4.2, Fontaine et al. 2020 / pyribs): shift `s = 2.048`,
/// `f = 100·(raw − worst)/(0 − worst)` with `raw = Σ(xᵢ − s)²`, `worst = n·(−5.12 − s)²`;
/// descriptor = sums of `clip(xᵢ)` over the two halves, `clip(x) = x` inside ±5.12 else
/// `5.12/x`. Returns `(fitness, descriptor)`.
pub fn sphere_proj(x: &[f64]) -> (f64, [f64; 2]) {
    let n = x.len();
    let s = 5.12 * 0.4;
    let w = -5.12 - s;
    let worst = w * w * n as f64;
    let raw: f64 = x.iter().map(|v| (v - s) * (v - s)).sum();
    let f = (raw - worst) / (0.0 - worst) * 100.0;
    let clip = |v: f64| {
        if (-5.12..=5.12).contains(&v) {
            v
        } else {
            5.12 / v
        }
    };
    let d1: f64 = x[..n / 2].iter().map(|&v| clip(v)).sum();
    let d2: f64 = x[n / 2..].iter().map(|&v| clip(v)).sum();
    (f, [d1, d2])
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn arm_vectors() {
        let (f, d) = arm(&[0.1, 0.2, 0.3, 0.4, 0.5]);
        assert_eq!(f, 0.92);
        assert_eq!(d, [0.6690983005625053, 0.5951056516295155]);
        let (f, d) = arm(&[0.9, 0.1, 0.9, 0.1, 0.9]);
        assert_eq!(f, 0.38559999999999994);
        assert_eq!(d, [0.4572949016875158, 0.676335575687742]);
        let (f, d) = arm(&[0.0; 5]);
        assert_eq!(f, 1.0);
        assert_eq!(d, [0.4, 0.49999999999999994]);
    }
    #[test]
    fn sphere_proj_vectors() {
        let (f, d) = sphere_proj(&[0.0; 20]);
        assert_eq!(f, 91.83673469387756);
        assert_eq!(d, [0.0, 0.0]);
        let (f, _) = sphere_proj(&[5.12; 20]);
        assert_eq!(f, 81.63265306122449);
    }
}
