//! Small dense symmetric eigendecomposition (cyclic Jacobi), enough for CMA-ES covariances of
//! a few dozen dimensions. Matrices are row-major `n × n` slices.

/// Eigen-decompose the symmetric matrix `a` (row-major, `n × n`; only its upper triangle is
/// read, so it is symmetrised). Returns `(eigenvalues, B)` with `B` row-major whose **columns**
/// are the orthonormal eigenvectors, so `a = B · diag(λ) · Bᵀ`. Cyclic Jacobi with the
/// classical threshold strategy; converges quadratically, exact to a few ulps.
pub fn sym_eigen(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>) {
    let (e, v, _) = sym_eigen_sweeps(a, n);
    (e, v)
}

/// [`sym_eigen`] that also returns the number of sweeps used.
fn sym_eigen_sweeps(a: &[f64], n: usize) -> (Vec<f64>, Vec<f64>, usize) {
    let mut m = vec![0.0; n * n];
    for i in 0..n {
        for j in i..n {
            let v = a[i * n + j];
            m[i * n + j] = v;
            m[j * n + i] = v;
        }
    }
    let mut v = vec![0.0; n * n];
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    let mut sweeps = 0;
    for sweep in 0..100 {
        sweeps = sweep;
        let mut off = 0.0;
        let mut diag = 0.0;
        for i in 0..n {
            diag += m[i * n + i] * m[i * n + i];
            for j in i + 1..n {
                off += m[i * n + j] * m[i * n + j];
            }
        }
        if off <= 1e-32 * diag || off == 0.0 {
            break;
        }
        let thresh = if sweep < 3 {
            0.2 * off.sqrt() / (n * n) as f64
        } else {
            0.0
        };
        for p in 0..n {
            for q in p + 1..n {
                let apq = m[p * n + q];
                if apq.abs() <= thresh {
                    continue;
                }
                let app = m[p * n + p];
                let aqq = m[q * n + q];
                // Numerical Recipes' rule: after a few sweeps an element negligible against
                // both diagonal entries is set to zero (rounding noise would otherwise keep
                // the loop going).
                let g = 100.0 * apq.abs();
                if sweep > 3 && app.abs() + g == app.abs() && aqq.abs() + g == aqq.abs() {
                    m[p * n + q] = 0.0;
                    m[q * n + p] = 0.0;
                    continue;
                }
                let theta = (aqq - app) / (2.0 * apq);
                let t = if theta == 0.0 {
                    1.0
                } else {
                    theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt())
                };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                let tau = s / (1.0 + c);
                // symmetric update (Numerical Recipes `jacobi`): only rows/columns p and q
                m[p * n + p] = app - t * apq;
                m[q * n + q] = aqq + t * apq;
                m[p * n + q] = 0.0;
                m[q * n + p] = 0.0;
                for k in 0..n {
                    if k == p || k == q {
                        continue;
                    }
                    let g = m[k * n + p];
                    let h = m[k * n + q];
                    let np = g - s * (h + g * tau);
                    let nq = h + s * (g - h * tau);
                    m[k * n + p] = np;
                    m[p * n + k] = np;
                    m[k * n + q] = nq;
                    m[q * n + k] = nq;
                }
                for k in 0..n {
                    let vkp = v[k * n + p];
                    let vkq = v[k * n + q];
                    v[k * n + p] = c * vkp - s * vkq;
                    v[k * n + q] = s * vkp + c * vkq;
                }
            }
        }
    }
    let eig = (0..n).map(|i| m[i * n + i]).collect();
    (eig, v, sweeps)
}

/// Eigen-decompose the symmetric `a` warm-started from a previous eigenbasis `b0` (row-major,
/// columns orthonormal): Jacobi on the nearly diagonal `b0ᵀ·a·b0`, then `B = b0·V`. Between
/// CMA-ES generations C changes little, so this needs one or two sweeps instead of six or more.
pub fn sym_eigen_warm(a: &[f64], n: usize, b0: &[f64]) -> (Vec<f64>, Vec<f64>) {
    // t = a · b0 (symmetrised a from its upper triangle)
    let mut t = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            let aik = if i <= k { a[i * n + k] } else { a[k * n + i] };
            if aik == 0.0 {
                continue;
            }
            for j in 0..n {
                t[i * n + j] += aik * b0[k * n + j];
            }
        }
    }
    // m = b0ᵀ · t
    let mut m = vec![0.0; n * n];
    for k in 0..n {
        for i in 0..n {
            let bki = b0[k * n + i];
            for j in i..n {
                m[i * n + j] += bki * t[k * n + j];
            }
        }
    }
    let (eig, v) = sym_eigen(&m, n);
    let mut b = vec![0.0; n * n];
    for i in 0..n {
        for k in 0..n {
            let bik = b0[i * n + k];
            for j in 0..n {
                b[i * n + j] += bik * v[k * n + j];
            }
        }
    }
    (eig, b)
}

#[cfg(test)]
mod tests {
    #[test]
    fn sweeps_needed() {
        let n = 10;
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] =
                    1.0 / (1.0 + (i as f64 - j as f64).abs()) + if i == j { i as f64 } else { 0.0 };
            }
        }
        let (_, b, s1) = super::sym_eigen_sweeps(&a, n);
        let mut a2 = a.clone();
        for i in 0..n {
            for j in 0..n {
                a2[i * n + j] *= 1.0 + 0.01 * ((i * 7 + j * 7) % 5) as f64;
            }
        }
        // warm: reproduce internals
        let (_, _, s0) = super::sym_eigen_sweeps(&a2, n);
        let mut t = vec![0.0; n * n];
        for i in 0..n {
            for k in 0..n {
                for j in 0..n {
                    t[i * n + j] += a2[i * n + k] * b[k * n + j];
                }
            }
        }
        let mut m = vec![0.0; n * n];
        for k in 0..n {
            for i in 0..n {
                for j in 0..n {
                    m[i * n + j] += b[k * n + i] * t[k * n + j];
                }
            }
        }
        let (_, _, s2) = super::sym_eigen_sweeps(&m, n);
        assert!(s2 <= s0 && s1 <= 8, "cold {s1} cold2 {s0} warm {s2}");
    }
    #[test]
    fn reconstructs() {
        let n = 4;
        let a = [
            4.0, 1.0, 0.5, 0.2, 1.0, 3.0, 0.3, 0.1, 0.5, 0.3, 2.0, 0.05, 0.2, 0.1, 0.05, 1.0,
        ];
        let (e, b) = super::sym_eigen(&a, n);
        for i in 0..n {
            for j in 0..n {
                let r: f64 = (0..n).map(|k| b[i * n + k] * e[k] * b[j * n + k]).sum();
                assert!((r - a[i * n + j]).abs() < 1e-12);
            }
        }
        // warm start from a rotated basis reproduces the same decomposition
        let (e2, b2) = super::sym_eigen_warm(&a, n, &b);
        for i in 0..n {
            for j in 0..n {
                let r: f64 = (0..n).map(|k| b2[i * n + k] * e2[k] * b2[j * n + k]).sum();
                assert!((r - a[i * n + j]).abs() < 1e-12);
            }
        }
    }
}
