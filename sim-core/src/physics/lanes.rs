//! Lock-step lanes: one `f64` per robot of a pack, operated on together.
//!
//! Every robot of a batch has the same topology (bodies, springs, ropes), so [`LANES`] robots are
//! stepped in lock-step with one value per robot in each [`F64s`]. The operations are lane-wise
//! IEEE-754 `+ − × ÷ √` and selects, which round exactly as the scalar operations do: a robot's
//! outcome does not depend on the lane it lands in nor on its neighbours, and a pack of one is the
//! scalar case. The compiler turns the fixed-size loops into SIMD instructions (SSE2, AVX2 or
//! AVX-512, see [`super::world`]); no fused multiply–add is ever formed (Rust does not contract).

// Indexed loops over the lanes are the form the vectoriser reads best; keep them.
#![allow(clippy::needless_range_loop, clippy::assign_op_pattern)]

use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// Robots stepped together: 8 × f64 is one AVX-512 register, two AVX2 ones.
pub const LANES: usize = 8;

/// Per-lane flags (a comparison's result).
pub type Mask = [bool; LANES];

/// One `f64` per lane.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C, align(64))]
pub struct F64s(pub [f64; LANES]);

impl F64s {
    /// All lanes zero.
    pub const ZERO: F64s = F64s([0.0; LANES]);

    /// `x` in every lane.
    #[inline(always)]
    pub fn splat(x: f64) -> F64s {
        F64s([x; LANES])
    }

    /// Lane-wise `f`.
    #[inline(always)]
    pub fn map(self, f: impl Fn(f64) -> f64) -> F64s {
        let mut r = self.0;
        for x in &mut r {
            *x = f(*x);
        }
        F64s(r)
    }

    /// Lane-wise `f(a, b)`.
    #[inline(always)]
    pub fn zip(self, o: F64s, f: impl Fn(f64, f64) -> f64) -> F64s {
        let mut r = self.0;
        for (x, y) in r.iter_mut().zip(o.0) {
            *x = f(*x, y);
        }
        F64s(r)
    }

    /// Lane-wise √ (exactly rounded, as `f64::sqrt`).
    #[inline(always)]
    pub fn sqrt(self) -> F64s {
        self.map(f64::sqrt)
    }

    /// Lane-wise |x|.
    #[inline(always)]
    pub fn abs(self) -> F64s {
        self.map(f64::abs)
    }

    /// Lane-wise `self < o`.
    #[inline(always)]
    pub fn lt(self, o: F64s) -> Mask {
        let mut m = [false; LANES];
        for i in 0..LANES {
            m[i] = self.0[i] < o.0[i];
        }
        m
    }

    /// Lane-wise `self > o`.
    #[inline(always)]
    pub fn gt(self, o: F64s) -> Mask {
        o.lt(self)
    }

    /// Lane-wise `self != 0`.
    #[inline(always)]
    pub fn ne_zero(self) -> Mask {
        let mut m = [false; LANES];
        for i in 0..LANES {
            m[i] = self.0[i] != 0.0;
        }
        m
    }

    /// Lane-wise larger of two finite values (`vmaxpd`; no NaN handling).
    #[inline(always)]
    pub fn max_finite(self, o: F64s) -> F64s {
        self.zip(o, |a, b| if a > b { a } else { b })
    }

    /// Bit `i` set where lane `i` is ≤ 0.
    #[inline(always)]
    pub fn le_zero_bits(self) -> u32 {
        let mut bits = 0u32;
        for i in 0..LANES {
            bits |= u32::from(self.0[i] <= 0.0) << i;
        }
        bits
    }

    /// `a` where `m` is set, `b` elsewhere.
    #[inline(always)]
    pub fn select(m: Mask, a: F64s, b: F64s) -> F64s {
        let mut r = b.0;
        for i in 0..LANES {
            if m[i] {
                r[i] = a.0[i];
            }
        }
        F64s(r)
    }

    /// Lane-wise `max(x, 0)` as `f64::max(x, 0.0)` (NaN gives 0).
    #[inline(always)]
    pub fn max0(self) -> F64s {
        self.map(|x| x.max(0.0))
    }
}

/// Lane-wise `a && b`.
#[inline(always)]
pub fn and(a: Mask, b: Mask) -> Mask {
    let mut m = a;
    for i in 0..LANES {
        m[i] &= b[i];
    }
    m
}

/// A mask as bits (bit `i` for lane `i`).
#[inline(always)]
pub fn bits(m: Mask) -> u32 {
    let mut b = 0u32;
    for (i, &x) in m.iter().enumerate() {
        b |= u32::from(x) << i;
    }
    b
}

/// The lanes whose bit is set in `bits`, in increasing order.
#[inline(always)]
pub fn set_lanes(mut bits: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        if bits == 0 {
            return None;
        }
        let l = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        Some(l)
    })
}

/// Whether any lane is set.
#[inline(always)]
pub fn any(m: Mask) -> bool {
    m.iter().any(|&b| b)
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt, $tra:ident, $fa:ident) => {
        impl $tr for F64s {
            type Output = F64s;
            #[inline(always)]
            fn $f(self, o: F64s) -> F64s {
                let mut r = self.0;
                for i in 0..LANES {
                    r[i] = r[i] $op o.0[i];
                }
                F64s(r)
            }
        }
        impl $tr<f64> for F64s {
            type Output = F64s;
            #[inline(always)]
            fn $f(self, o: f64) -> F64s {
                let mut r = self.0;
                for x in &mut r {
                    *x = *x $op o;
                }
                F64s(r)
            }
        }
        impl $tr<F64s> for f64 {
            type Output = F64s;
            #[inline(always)]
            fn $f(self, o: F64s) -> F64s {
                let mut r = o.0;
                for x in &mut r {
                    *x = self $op *x;
                }
                F64s(r)
            }
        }
        impl $tra for F64s {
            #[inline(always)]
            fn $fa(&mut self, o: F64s) {
                *self = *self $op o;
            }
        }
    };
}

lane_op!(Add, add, +, AddAssign, add_assign);
lane_op!(Sub, sub, -, SubAssign, sub_assign);
lane_op!(Mul, mul, *, MulAssign, mul_assign);

impl Div for F64s {
    type Output = F64s;
    #[inline(always)]
    fn div(self, o: F64s) -> F64s {
        self.zip(o, |a, b| a / b)
    }
}

impl Div<f64> for F64s {
    type Output = F64s;
    #[inline(always)]
    fn div(self, o: f64) -> F64s {
        self.map(|a| a / o)
    }
}

impl Div<F64s> for f64 {
    type Output = F64s;
    #[inline(always)]
    fn div(self, o: F64s) -> F64s {
        o.map(|b| self / b)
    }
}

impl Neg for F64s {
    type Output = F64s;
    #[inline(always)]
    fn neg(self) -> F64s {
        self.map(|x| -x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_ops_round_as_scalars() {
        let a = F64s(std::array::from_fn(|i| 0.1 + i as f64 * 0.37));
        let b = F64s(std::array::from_fn(|i| 1.3 - i as f64 * 0.11));
        let r = (a * b + a / b - (-a).sqrt().abs()) * 0.7;
        for i in 0..LANES {
            let (x, y) = (a.0[i], b.0[i]);
            let s = (x * y + x / y - (-x).sqrt().abs()) * 0.7;
            assert_eq!(r.0[i].to_bits(), s.to_bits());
        }
        let m = a.lt(b);
        let s = F64s::select(m, a, b);
        for i in 0..LANES {
            assert_eq!(s.0[i], if a.0[i] < b.0[i] { a.0[i] } else { b.0[i] });
        }
    }
}
