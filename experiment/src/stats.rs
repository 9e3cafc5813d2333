//! Non-parametric tests for the paper's claims: Mann–Whitney U, Wilcoxon signed-rank, Holm.
//!
//! Conventions follow SciPy (`scipy.stats.mannwhitneyu` with the asymptotic method and continuity
//! correction; `scipy.stats.wilcoxon` with zero_method "wilcox", exact for n ≤ 50 without ties or
//! zeros, else the normal approximation without continuity correction), so a reader can check any
//! number in `report.md` with SciPy; the unit tests hold SciPy's own outputs.

use serde::Serialize;

/// Which difference a test looks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Alternative {
    /// The first sample differs from the second, in either direction.
    TwoSided,
    /// The first sample tends to be larger than the second.
    Greater,
    /// The first sample tends to be smaller than the second.
    Less,
}

/// The outcome of one test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TestResult {
    /// U of the first sample (Mann–Whitney), or W⁺, the sum of positive ranks (Wilcoxon).
    pub statistic: f64,
    /// The p-value for the requested alternative.
    pub p_value: f64,
    /// Rank-biserial correlation in [−1, 1]: positive when the first sample tends to be larger
    /// (Kerby 2014; for Mann–Whitney 2·U/(n₁n₂) − 1, for Wilcoxon (W⁺ − W⁻)/(W⁺ + W⁻)).
    pub effect_size: f64,
    /// Sample sizes (n₁, n₂); for Wilcoxon n₂ is the number of non-zero differences.
    pub n: (usize, usize),
}

/// Mid-ranks (1-based) of `values`, ties sharing their mean rank, and Σ(t³ − t) over tie groups.
fn ranks(values: &[f64]) -> (Vec<f64>, f64) {
    let mut idx: Vec<usize> = (0..values.len()).collect();
    idx.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut r = vec![0.0; values.len()];
    let mut tie_term = 0.0;
    let mut i = 0;
    while i < idx.len() {
        let mut j = i + 1;
        while j < idx.len() && values[idx[j]] == values[idx[i]] {
            j += 1;
        }
        let mid = (i + j + 1) as f64 / 2.0;
        for &k in &idx[i..j] {
            r[k] = mid;
        }
        let t = (j - i) as f64;
        tie_term += t * t * t - t;
        i = j;
    }
    (r, tie_term)
}

/// Mann–Whitney U test of `x` against `y` (asymptotic, tie- and continuity-corrected).
///
/// Returns `None` when either sample is empty or holds a non-finite value.
pub fn mann_whitney_u(x: &[f64], y: &[f64], alt: Alternative) -> Option<TestResult> {
    if x.is_empty() || y.is_empty() || x.iter().chain(y).any(|v| !v.is_finite()) {
        return None;
    }
    let (n1, n2) = (x.len() as f64, y.len() as f64);
    let all: Vec<f64> = x.iter().chain(y).copied().collect();
    let (r, tie_term) = ranks(&all);
    let r1: f64 = r[..x.len()].iter().sum();
    let u1 = r1 - n1 * (n1 + 1.0) / 2.0;
    let n = n1 + n2;
    let mu = n1 * n2 / 2.0;
    let var = n1 * n2 / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)));
    let p = if var <= 0.0 {
        1.0
    } else {
        let sd = var.sqrt();
        match alt {
            Alternative::Greater => normal_sf((u1 - mu - 0.5) / sd),
            Alternative::Less => normal_sf((mu - u1 - 0.5) / sd),
            Alternative::TwoSided => {
                let u = u1.max(n1 * n2 - u1);
                (2.0 * normal_sf((u - mu - 0.5) / sd)).min(1.0)
            }
        }
    };
    Some(TestResult {
        statistic: u1,
        p_value: p.clamp(0.0, 1.0),
        effect_size: 2.0 * u1 / (n1 * n2) - 1.0,
        n: (x.len(), y.len()),
    })
}

/// Wilcoxon signed-rank test of the paired differences `x − y` (zeros dropped).
///
/// Exact null distribution when there are at most 50 non-zero differences and no ties among their
/// magnitudes; otherwise the normal approximation with the tie correction. `None` when the inputs
/// differ in length, hold a non-finite value, or every difference is zero.
pub fn wilcoxon_signed_rank(x: &[f64], y: &[f64], alt: Alternative) -> Option<TestResult> {
    if x.len() != y.len() || x.iter().chain(y).any(|v| !v.is_finite()) {
        return None;
    }
    let d: Vec<f64> = x
        .iter()
        .zip(y)
        .map(|(a, b)| a - b)
        .filter(|d| *d != 0.0)
        .collect();
    if d.is_empty() {
        return None;
    }
    let mags: Vec<f64> = d.iter().map(|v| v.abs()).collect();
    let (r, tie_term) = ranks(&mags);
    let w_plus: f64 = d
        .iter()
        .zip(&r)
        .filter(|(v, _)| **v > 0.0)
        .map(|(_, r)| r)
        .sum();
    let n = d.len();
    let total = (n * (n + 1)) as f64 / 2.0;
    let w_minus = total - w_plus;
    let p = if n <= 50 && tie_term == 0.0 {
        wilcoxon_exact_p(n, w_plus, alt)
    } else {
        let nf = n as f64;
        let mu = total / 2.0;
        let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie_term / 48.0;
        let z = (w_plus - mu) / var.sqrt();
        match alt {
            Alternative::Greater => normal_sf(z),
            Alternative::Less => normal_sf(-z),
            Alternative::TwoSided => (2.0 * normal_sf(z.abs())).min(1.0),
        }
    };
    Some(TestResult {
        statistic: w_plus,
        p_value: p.clamp(0.0, 1.0),
        effect_size: (w_plus - w_minus) / total,
        n: (x.len(), n),
    })
}

/// Exact p-value of W⁺ under the null: the count of sign assignments of ranks 1..n by rank sum.
fn wilcoxon_exact_p(n: usize, w_plus: f64, alt: Alternative) -> f64 {
    let max = n * (n + 1) / 2;
    let mut counts = vec![0.0f64; max + 1];
    counts[0] = 1.0;
    for k in 1..=n {
        for s in (k..=max).rev() {
            counts[s] += counts[s - k];
        }
    }
    let total: f64 = counts.iter().sum();
    let w = w_plus.round() as usize;
    let upper: f64 = counts[w.min(max)..].iter().sum::<f64>() / total; // P(W ≥ w)
    let lower: f64 = counts[..=w.min(max)].iter().sum::<f64>() / total; // P(W ≤ w)
    match alt {
        Alternative::Greater => upper,
        Alternative::Less => lower,
        Alternative::TwoSided => (2.0 * upper.min(lower)).min(1.0),
    }
}

/// Holm–Bonferroni adjusted p-values, in the input order (Holm 1979): controls the family-wise
/// error rate of a claim's tests without assuming independence.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut idx: Vec<usize> = (0..m).collect();
    idx.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adj = vec![0.0; m];
    let mut running: f64 = 0.0;
    for (rank, &i) in idx.iter().enumerate() {
        let v = ((m - rank) as f64 * p[i]).min(1.0);
        running = running.max(v);
        adj[i] = running;
    }
    adj
}

/// Upper tail of the standard normal, Φ̄(z) = erfc(z/√2)/2.
pub fn normal_sf(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Complementary error function, Chebyshev fit of Numerical Recipes (3rd ed., §6.2.2,
/// relative error below 1.2e-16 after its correction).
fn erfc(x: f64) -> f64 {
    if x >= 0.0 {
        erfc_cheb(x)
    } else {
        2.0 - erfc_cheb(-x)
    }
}

fn erfc_cheb(z: f64) -> f64 {
    // The published coefficients, digit for digit.
    #[allow(clippy::excessive_precision)]
    const COF: [f64; 28] = [
        -1.3026537197817094,
        6.419_697_923_564_902e-1,
        1.9476473204185836e-2,
        -9.561514786808631e-3,
        -9.46595344482036e-4,
        3.66839497852761e-4,
        4.2523324806907e-5,
        -2.0278578112534e-5,
        -1.624290004647e-6,
        1.303655835580e-6,
        1.5626441722e-8,
        -8.5238095915e-8,
        6.529054439e-9,
        5.059343495e-9,
        -9.91364156e-10,
        -2.27365122e-10,
        9.6467911e-11,
        2.394038e-12,
        -6.886027e-12,
        8.94487e-13,
        3.13092e-13,
        -1.12708e-13,
        3.81e-16,
        7.106e-15,
        -1.523e-15,
        -9.4e-17,
        1.21e-16,
        -2.8e-17,
    ];
    let t = 2.0 / (2.0 + z);
    let ty = 4.0 * t - 2.0;
    let (mut d, mut dd) = (0.0, 0.0);
    for &c in COF[1..].iter().rev() {
        let tmp = d;
        d = ty * d - dd + c;
        dd = tmp;
    }
    t * (-z * z + 0.5 * (COF[0] + ty * d) - dd).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    // Test vectors computed with SciPy 1.17.1 (see the module docs for the settings).
    const A: [f64; 12] = [
        1.612, 0.233, 1.125, 0.83, 0.864, 0.935, 0.394, 0.93, 0.74, 1.997, 1.068, 0.894,
    ];
    const B: [f64; 15] = [
        0.716, 0.6, 0.483, 0.683, 0.945, 0.728, 1.087, 0.74, 0.807, 1.264, 0.964, 0.648, 0.745,
        0.962, 1.381,
    ];
    const X: [f64; 20] = [
        -0.07, -0.044, 1.202, -0.686, -0.092, 1.083, 0.78, 0.292, 0.87, -2.628, 1.221, -0.76,
        -1.469, 0.476, 0.901, -0.245, -0.876, 0.226, 0.147, 1.606,
    ];
    const Y: [f64; 20] = [
        0.747, 0.194, 1.112, -0.206, -0.926, 0.584, 0.583, -0.215, -0.783, 0.229, -2.494, 0.69,
        0.491, -1.639, 0.061, -0.964, 0.757, -2.034, -0.914, 0.71,
    ];

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }

    #[test]
    fn mann_whitney_matches_scipy() {
        let r = mann_whitney_u(&A, &B, Alternative::TwoSided).unwrap();
        close(r.statistic, 106.5);
        close(r.p_value, 0.43489704991001676);
        close(
            mann_whitney_u(&A, &B, Alternative::Greater)
                .unwrap()
                .p_value,
            0.21744852495500838,
        );
        close(
            mann_whitney_u(&A, &B, Alternative::Less).unwrap().p_value,
            0.796629302508141,
        );
        let c = [1., 2., 2., 3., 3., 3., 4., 5., 5., 6.];
        let d = [2., 3., 3., 4., 4., 5., 6., 6., 7., 8., 8.];
        let r = mann_whitney_u(&c, &d, Alternative::TwoSided).unwrap();
        close(r.statistic, 29.0);
        close(r.p_value, 0.06912165793359207);
        assert!(r.effect_size < 0.0);
    }

    #[test]
    fn wilcoxon_matches_scipy() {
        let r = wilcoxon_signed_rank(&X, &Y, Alternative::Greater).unwrap();
        close(r.statistic, 133.0);
        close(r.p_value, 0.1558971405029297);
        let r = wilcoxon_signed_rank(&X, &Y, Alternative::TwoSided).unwrap();
        close(r.p_value, 0.3117942810058594);
    }

    #[test]
    fn normal_tail() {
        close(normal_sf(1.2345), 0.10850832336267019);
        close(normal_sf(0.0), 0.5);
    }

    #[test]
    fn holm_adjusts_in_order() {
        let adj = holm(&[0.01, 0.04, 0.03, 0.2]);
        let want = [0.04, 0.09, 0.09, 0.2];
        for (a, w) in adj.iter().zip(want) {
            close(*a, w);
        }
    }

    #[test]
    fn degenerate_inputs_give_none() {
        assert!(mann_whitney_u(&[], &[1.0], Alternative::TwoSided).is_none());
        assert!(mann_whitney_u(&[f64::NAN], &[1.0], Alternative::TwoSided).is_none());
        assert!(wilcoxon_signed_rank(&[1.0], &[1.0], Alternative::TwoSided).is_none());
        assert!(wilcoxon_signed_rank(&[1.0, 2.0], &[1.0], Alternative::TwoSided).is_none());
    }
}
