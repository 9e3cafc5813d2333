//! Lock-step lanes: one `f64` per robot of a pack, operated on together.
//!
//! Every robot of a batch has the same topology (bodies, springs, ropes), so the robots of a pack
//! are stepped in lock-step with one value per robot in a [`Lanes`] value: [`F64x8`] for a pack of
//! up to [`LANES`], plain `f64` for a robot alone (the scalar engine, with no lane overhead). The
//! operations are lane-wise IEEE-754 `+ − × ÷ √` and selects, which round exactly as the scalar
//! operations do: a robot's outcome does not depend on the lane it lands in, on its neighbours or on
//! the width. The compiler turns the fixed-size loops of [`F64x8`] into SIMD instructions (SSE2,
//! AVX2 or AVX-512, see [`super::world`]); no fused multiply–add is ever formed (Rust does not
//! contract).

// Indexed loops over the lanes are the form the vectoriser reads best; keep them.
#![allow(clippy::needless_range_loop, clippy::assign_op_pattern)]

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// Robots of a full pack: 8 × f64 is one AVX-512 register, two AVX2 ones.
pub const LANES: usize = 8;

/// One `f64` per robot of a pack, with the lane-wise operations the solver needs. Arithmetic with
/// a scalar keeps the lanes on the left (`lanes * 2.0`), so every expression has the scalar
/// engine's operand order.
pub trait Lanes:
    Copy
    + Debug
    + Default
    + PartialEq
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + Add<f64, Output = Self>
    + Sub<f64, Output = Self>
    + Mul<f64, Output = Self>
    + Div<f64, Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// Number of lanes.
    const N: usize;
    /// Per-lane flags (a comparison's result).
    type Mask: Copy + Debug + Default;

    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// Lane `l`.
    fn get(&self, l: usize) -> f64;
    /// Sets lane `l`.
    fn set(&mut self, l: usize, x: f64);
    /// Lane-wise `f`.
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// Lane-wise `f(a, b)`.
    fn zip(self, o: Self, f: impl Fn(f64, f64) -> f64) -> Self;
    /// Lane-wise `self < o`.
    fn lt(self, o: Self) -> Self::Mask;
    /// Lane-wise `self != 0`.
    fn ne_zero(self) -> Self::Mask;
    /// Bit `i` set where lane `i` is ≤ 0.
    fn le_zero_bits(self) -> u32;
    /// Bit `i` set where lane `i` is finite.
    fn finite_bits(self) -> u32;
    /// `a` where `m` is set, `b` elsewhere.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Lane-wise `a && b`.
    fn and(a: Self::Mask, b: Self::Mask) -> Self::Mask;
    /// A mask as bits (bit `i` for lane `i`).
    fn bits(m: Self::Mask) -> u32;
    /// The mask of `bits`.
    fn from_bits(bits: u32) -> Self::Mask;

    /// Lane-wise √ (exactly rounded, as `f64::sqrt`).
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map(f64::sqrt)
    }
    /// Lane-wise |x|.
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    /// Lane-wise `f64::max(x, 0.0)` (NaN gives 0).
    #[inline(always)]
    fn max0(self) -> Self {
        self.map(|x| x.max(0.0))
    }
    /// Lane-wise larger of two finite values (`vmaxpd`; no NaN handling).
    #[inline(always)]
    fn max_finite(self, o: Self) -> Self {
        self.zip(o, |a, b| if a > b { a } else { b })
    }
    /// Lane-wise `self > o`.
    #[inline(always)]
    fn gt(self, o: Self) -> Self::Mask {
        o.lt(self)
    }
    /// Whether any lane of `m` is set.
    #[inline(always)]
    fn any(m: Self::Mask) -> bool {
        Self::bits(m) != 0
    }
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

/// One lane: the scalar engine.
impl Lanes for f64 {
    const N: usize = 1;
    type Mask = bool;

    #[inline(always)]
    fn splat(x: f64) -> f64 {
        x
    }
    #[inline(always)]
    fn get(&self, _: usize) -> f64 {
        *self
    }
    #[inline(always)]
    fn set(&mut self, _: usize, x: f64) {
        *self = x;
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> f64 {
        f(self)
    }
    #[inline(always)]
    fn zip(self, o: f64, f: impl Fn(f64, f64) -> f64) -> f64 {
        f(self, o)
    }
    #[inline(always)]
    fn lt(self, o: f64) -> bool {
        self < o
    }
    #[inline(always)]
    fn ne_zero(self) -> bool {
        self != 0.0
    }
    #[inline(always)]
    fn le_zero_bits(self) -> u32 {
        u32::from(self <= 0.0)
    }
    #[inline(always)]
    fn finite_bits(self) -> u32 {
        u32::from(self.is_finite())
    }
    #[inline(always)]
    fn select(m: bool, a: f64, b: f64) -> f64 {
        if m {
            a
        } else {
            b
        }
    }
    #[inline(always)]
    fn and(a: bool, b: bool) -> bool {
        a && b
    }
    #[inline(always)]
    fn bits(m: bool) -> u32 {
        u32::from(m)
    }
    #[inline(always)]
    fn from_bits(bits: u32) -> bool {
        bits & 1 != 0
    }
}

/// Eight lanes, aligned to a cache line (an AVX-512 register).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[repr(C, align(64))]
pub struct F64x8(pub [f64; LANES]);

impl Lanes for F64x8 {
    const N: usize = LANES;
    type Mask = [bool; LANES];

    #[inline(always)]
    fn splat(x: f64) -> F64x8 {
        F64x8([x; LANES])
    }
    #[inline(always)]
    fn get(&self, l: usize) -> f64 {
        self.0[l]
    }
    #[inline(always)]
    fn set(&mut self, l: usize, x: f64) {
        self.0[l] = x;
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> F64x8 {
        let mut r = self.0;
        for x in &mut r {
            *x = f(*x);
        }
        F64x8(r)
    }
    #[inline(always)]
    fn zip(self, o: F64x8, f: impl Fn(f64, f64) -> f64) -> F64x8 {
        let mut r = self.0;
        for (x, y) in r.iter_mut().zip(o.0) {
            *x = f(*x, y);
        }
        F64x8(r)
    }
    #[inline(always)]
    fn lt(self, o: F64x8) -> [bool; LANES] {
        let mut m = [false; LANES];
        for i in 0..LANES {
            m[i] = self.0[i] < o.0[i];
        }
        m
    }
    #[inline(always)]
    fn ne_zero(self) -> [bool; LANES] {
        let mut m = [false; LANES];
        for i in 0..LANES {
            m[i] = self.0[i] != 0.0;
        }
        m
    }
    #[inline(always)]
    fn le_zero_bits(self) -> u32 {
        let mut bits = 0u32;
        for i in 0..LANES {
            bits |= u32::from(self.0[i] <= 0.0) << i;
        }
        bits
    }
    #[inline(always)]
    fn finite_bits(self) -> u32 {
        let mut bits = 0u32;
        for i in 0..LANES {
            bits |= u32::from(self.0[i].is_finite()) << i;
        }
        bits
    }
    #[inline(always)]
    fn select(m: [bool; LANES], a: F64x8, b: F64x8) -> F64x8 {
        let mut r = b.0;
        for i in 0..LANES {
            if m[i] {
                r[i] = a.0[i];
            }
        }
        F64x8(r)
    }
    #[inline(always)]
    fn and(a: [bool; LANES], b: [bool; LANES]) -> [bool; LANES] {
        let mut m = a;
        for i in 0..LANES {
            m[i] &= b[i];
        }
        m
    }
    #[inline(always)]
    fn bits(m: [bool; LANES]) -> u32 {
        let mut b = 0u32;
        for (i, &x) in m.iter().enumerate() {
            b |= u32::from(x) << i;
        }
        b
    }
    #[inline(always)]
    fn from_bits(bits: u32) -> [bool; LANES] {
        std::array::from_fn(|i| bits >> i & 1 != 0)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $op:tt, $tra:ident, $fa:ident) => {
        impl $tr for F64x8 {
            type Output = F64x8;
            #[inline(always)]
            fn $f(self, o: F64x8) -> F64x8 {
                let mut r = self.0;
                for i in 0..LANES {
                    r[i] = r[i] $op o.0[i];
                }
                F64x8(r)
            }
        }
        impl $tr<f64> for F64x8 {
            type Output = F64x8;
            #[inline(always)]
            fn $f(self, o: f64) -> F64x8 {
                let mut r = self.0;
                for x in &mut r {
                    *x = *x $op o;
                }
                F64x8(r)
            }
        }
        impl $tra for F64x8 {
            #[inline(always)]
            fn $fa(&mut self, o: F64x8) {
                *self = *self $op o;
            }
        }
    };
}

lane_op!(Add, add, +, AddAssign, add_assign);
lane_op!(Sub, sub, -, SubAssign, sub_assign);
lane_op!(Mul, mul, *, MulAssign, mul_assign);

impl Div for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn div(self, o: F64x8) -> F64x8 {
        self.zip(o, |a, b| a / b)
    }
}

impl Div<f64> for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn div(self, o: f64) -> F64x8 {
        self.map(|a| a / o)
    }
}

impl Neg for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn neg(self) -> F64x8 {
        self.map(|x| -x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_ops_round_as_scalars() {
        let a = F64x8(std::array::from_fn(|i| 0.1 + i as f64 * 0.37));
        let b = F64x8(std::array::from_fn(|i| 1.3 - i as f64 * 0.11));
        let r = (a * b + a / b - (-a).sqrt().abs()) * 0.7;
        for i in 0..LANES {
            let (x, y) = (a.0[i], b.0[i]);
            let s = (x * y + x / y - (-x).sqrt().abs()) * 0.7;
            assert_eq!(r.0[i].to_bits(), s.to_bits());
        }
        let m = a.lt(b);
        let s = F64x8::select(m, a, b);
        for i in 0..LANES {
            assert_eq!(s.0[i], if a.0[i] < b.0[i] { a.0[i] } else { b.0[i] });
        }
        assert_eq!(F64x8::from_bits(F64x8::bits(m)), m);
    }
}
