//! The two working precisions of the residue sums: IEEE double and
//! double-double (the `twofloat` crate, about 104 significant bits), behind
//! one small real-number trait, plus a minimal complex type over it.
//!
//! `twofloat`'s own `exp`/`sin`/`cos` are documented to ~1e-16 and 1e-10
//! only, so the double-double versions here are written out: argument
//! reduction in double-double, then Taylor series to 1e-33.

use std::fmt::Debug;
use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};

use twofloat::TwoFloat;

/// Which arithmetic produced a result.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Precision {
    /// IEEE 754 binary64, unit round-off 2^-53.
    Double,
    /// Double-double (about 104 bits), unit round-off taken as 2^-100.
    DoubleDouble,
}

impl Precision {
    /// The name used in outputs: `double` or `double-double`.
    pub fn name(self) -> &'static str {
        match self {
            Precision::Double => "double",
            Precision::DoubleDouble => "double-double",
        }
    }
}

/// A real working type of the residue sums.
pub trait Real:
    Copy
    + Send
    + Sync
    + Debug
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + PartialOrd
    + 'static
{
    /// Unit round-off used in the error estimates (a bound on the relative
    /// error of one operation, elementary functions included).
    const UNIT_ROUNDOFF: f64;
    /// The precision's name.
    const PRECISION: Precision;
    /// Exact conversion from a double.
    fn of(x: f64) -> Self;
    /// Rounding to the nearest double.
    fn to_f64(self) -> f64;
    /// e^x.
    fn exp(self) -> Self;
    /// (sin x, cos x).
    fn sin_cos(self) -> (Self, Self);
    /// Square root (x >= 0).
    fn sqrt(self) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// 2 pi.
    fn tau() -> Self;
    /// x 2^e, exact unless the result leaves the range.
    fn ldexp(self, e: i64) -> Self;
}

fn pow2(e: i64) -> f64 {
    // e within the normal exponent range.
    f64::from_bits(((e + 1023) as u64) << 52)
}

fn ldexp_f64(mut x: f64, mut e: i64) -> f64 {
    while e > 1000 {
        x *= pow2(1000);
        e -= 1000;
        if x.is_infinite() {
            return x;
        }
    }
    while e < -1000 {
        x *= pow2(-1000);
        e += 1000;
        if x == 0.0 {
            return x;
        }
    }
    x * pow2(e)
}

impl Real for f64 {
    const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;
    const PRECISION: Precision = Precision::Double;
    fn of(x: f64) -> Self {
        x
    }
    fn to_f64(self) -> f64 {
        self
    }
    fn exp(self) -> Self {
        f64::exp(self)
    }
    fn sin_cos(self) -> (Self, Self) {
        f64::sin_cos(self)
    }
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    fn abs(self) -> Self {
        f64::abs(self)
    }
    fn tau() -> Self {
        std::f64::consts::TAU
    }
    fn ldexp(self, e: i64) -> Self {
        ldexp_f64(self, e)
    }
}

/// Double-double: a newtype over `twofloat`'s `TwoFloat` (kept private, so
/// no other crate's type is part of ours) with accurate division, `exp` and
/// `sin_cos`. Made with [`Real::of`], read with [`Real::to_f64`].
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct DoubleDouble(TwoFloat);

macro_rules! dd_op {
    ($tr:ident, $f:ident, $op:tt) => {
        impl $tr for DoubleDouble {
            type Output = DoubleDouble;
            #[inline]
            fn $f(self, o: DoubleDouble) -> DoubleDouble {
                DoubleDouble(self.0 $op o.0)
            }
        }
    };
}
dd_op!(Add, add, +);
dd_op!(Sub, sub, -);
dd_op!(Mul, mul, *);

/// Double-double division by long division (three quotient digits), as in
/// the QD library. `twofloat` 0.8's own TwoFloat / TwoFloat forms
/// 1 - b.hi / b.hi without a fused multiply-add and is only accurate to
/// about 1e-17 relative.
impl Div for DoubleDouble {
    type Output = DoubleDouble;
    #[inline]
    fn div(self, o: DoubleDouble) -> DoubleDouble {
        let (a, b) = (self.0, o.0);
        let q1 = a.hi() / b.hi();
        let r = a - b * q1;
        let q2 = r.hi() / b.hi();
        let r = r - b * q2;
        let q3 = r.hi() / b.hi();
        DoubleDouble(TwoFloat::new_add(q1, q2) + q3)
    }
}

impl Neg for DoubleDouble {
    type Output = DoubleDouble;
    fn neg(self) -> DoubleDouble {
        DoubleDouble(-self.0)
    }
}

const DD_EXP_TERMS: usize = 16;
const DD_TRIG_TERMS: usize = 30;

impl DoubleDouble {
    fn round_to_int(self) -> f64 {
        // Nearest integer of the double-double value (|x| < 2^52).
        let r = self.0.hi().round();
        let rem = (self.0 - TwoFloat::from(r)).hi();
        if rem > 0.5 {
            r + 1.0
        } else if rem < -0.5 {
            r - 1.0
        } else {
            r
        }
    }
}

impl Real for DoubleDouble {
    const UNIT_ROUNDOFF: f64 = 7.888609052210118e-31; // 2^-100
    const PRECISION: Precision = Precision::DoubleDouble;
    fn of(x: f64) -> Self {
        DoubleDouble(TwoFloat::from(x))
    }
    fn to_f64(self) -> f64 {
        self.0.hi() + self.0.lo()
    }
    fn exp(self) -> Self {
        let hi = self.0.hi();
        if hi.is_nan() {
            return self;
        }
        if hi > 709.0 {
            return DoubleDouble::of(f64::INFINITY);
        }
        if hi < -745.0 {
            return DoubleDouble::of(0.0);
        }
        // x = k ln 2 + r, |r| <= ln2/2; e^r = (e^(r/32))^32.
        let ln2 = DoubleDouble(twofloat::consts::LN_2);
        let k = (self / ln2).round_to_int();
        let r = self - ln2 * DoubleDouble::of(k);
        let y = r * DoubleDouble::of(1.0 / 32.0);
        // Taylor series of e^y - 1, |y| < 0.011: 16 terms reach 1e-40.
        let mut term = y;
        let mut sum = y;
        for n in 2..=DD_EXP_TERMS {
            term = term * y / DoubleDouble::of(n as f64);
            sum = sum + term;
        }
        // (1 + s)^2 - 1 = s (2 + s), kept as an expm1 to avoid round-off.
        for _ in 0..5 {
            sum = sum * (DoubleDouble::of(2.0) + sum);
        }
        (DoubleDouble::of(1.0) + sum).ldexp(k as i64)
    }
    fn sin_cos(self) -> (Self, Self) {
        let half_pi = DoubleDouble(twofloat::consts::FRAC_PI_2);
        let k = (self / half_pi).round_to_int();
        let y = self - half_pi * DoubleDouble::of(k);
        let y2 = y * y;
        // Horner for sin y / y and cos y, |y| <= pi/4: 30 terms reach 1e-40.
        let mut s = DoubleDouble::of(1.0);
        let mut c = DoubleDouble::of(1.0);
        for n in (1..DD_TRIG_TERMS / 2).rev() {
            let ns = (2 * n) as f64 * (2 * n + 1) as f64;
            let nc = (2 * n - 1) as f64 * (2 * n) as f64;
            s = DoubleDouble::of(1.0) - y2 * s / DoubleDouble::of(ns);
            c = DoubleDouble::of(1.0) - y2 * c / DoubleDouble::of(nc);
        }
        let s = y * s;
        match (k.rem_euclid(4.0)) as i64 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }
    fn sqrt(self) -> Self {
        // One Newton step from the double root: y = y0 + (x - y0^2) / (2 y0).
        let x = self.0;
        if x.hi() <= 0.0 {
            return DoubleDouble::of(if x.hi() == 0.0 { 0.0 } else { f64::NAN });
        }
        let y0 = x.hi().sqrt();
        let r = x - TwoFloat::new_mul(y0, y0);
        DoubleDouble(TwoFloat::from(y0) + r / (2.0 * y0))
    }
    fn abs(self) -> Self {
        DoubleDouble(self.0.abs())
    }
    fn tau() -> Self {
        DoubleDouble(twofloat::consts::TAU)
    }
    fn ldexp(self, e: i64) -> Self {
        let mut x = self.0;
        let mut e = e;
        while e > 1000 {
            x *= pow2(1000);
            e -= 1000;
        }
        while e < -1000 {
            x *= pow2(-1000);
            e += 1000;
        }
        DoubleDouble(x * pow2(e))
    }
}

/// A complex number over a [`Real`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cx<T> {
    /// Real part.
    pub re: T,
    /// Imaginary part.
    pub im: T,
}

impl<T: Real> Cx<T> {
    /// re + i im.
    pub fn new(re: T, im: T) -> Self {
        Cx { re, im }
    }
    /// A real number.
    pub fn real(re: T) -> Self {
        Cx { re, im: T::of(0.0) }
    }
    /// Zero.
    pub fn zero() -> Self {
        Cx::real(T::of(0.0))
    }
    /// One.
    pub fn one() -> Self {
        Cx::real(T::of(1.0))
    }
    /// To a double-precision complex.
    pub fn to_c64(self) -> num_complex::Complex64 {
        num_complex::Complex64::new(self.re.to_f64(), self.im.to_f64())
    }
    /// |z| as a double (cheap, for magnitudes and error bounds).
    pub fn abs_f64(self) -> f64 {
        let (a, b) = (self.re.to_f64(), self.im.to_f64());
        let r = (a * a + b * b).sqrt();
        if r.is_finite() && r > 1e-150 {
            r
        } else {
            a.hypot(b)
        }
    }
    /// z times a real.
    pub fn scale(self, k: T) -> Self {
        Cx::new(self.re * k, self.im * k)
    }
    /// z 2^e exactly.
    pub fn ldexp(self, e: i64) -> Self {
        Cx::new(self.re.ldexp(e), self.im.ldexp(e))
    }
    /// 1 / z.
    pub fn recip(self) -> Self {
        // Smith's algorithm avoids overflow in |z|^2.
        let (a, b) = (self.re, self.im);
        if a.abs() >= b.abs() {
            let r = b / a;
            let d = a + b * r;
            Cx::new(T::of(1.0) / d, -r / d)
        } else {
            let r = a / b;
            let d = a * r + b;
            Cx::new(r / d, -T::of(1.0) / d)
        }
    }
    /// e^z.
    pub fn exp(self) -> Self {
        let m = self.re.exp();
        let (s, c) = self.im.sin_cos();
        Cx::new(m * c, m * s)
    }
}

impl<T: Real> Add for Cx<T> {
    type Output = Cx<T>;
    #[inline]
    fn add(self, o: Cx<T>) -> Cx<T> {
        Cx::new(self.re + o.re, self.im + o.im)
    }
}
impl<T: Real> AddAssign for Cx<T> {
    #[inline]
    fn add_assign(&mut self, o: Cx<T>) {
        *self = *self + o;
    }
}
impl<T: Real> Sub for Cx<T> {
    type Output = Cx<T>;
    #[inline]
    fn sub(self, o: Cx<T>) -> Cx<T> {
        Cx::new(self.re - o.re, self.im - o.im)
    }
}
impl<T: Real> Mul for Cx<T> {
    type Output = Cx<T>;
    #[inline]
    fn mul(self, o: Cx<T>) -> Cx<T> {
        Cx::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}
impl<T: Real> Div for Cx<T> {
    type Output = Cx<T>;
    #[inline]
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn div(self, o: Cx<T>) -> Cx<T> {
        self * o.recip()
    }
}
impl<T: Real> Neg for Cx<T> {
    type Output = Cx<T>;
    #[inline]
    fn neg(self) -> Cx<T> {
        Cx::new(-self.re, -self.im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn double_double_exp_and_trig_agree_with_identities() {
        // Independent checks: e^a e^-a = 1, e^(a+b) = e^a e^b, sin^2 + cos^2 = 1,
        // and the double parts agree with libm to a few ulps. Tolerance 1e-29:
        // ~10 ulps of the 2^-100 unit round-off used in the estimates.
        for &x in &[0.3, -2.7, 15.0, 123.456, -600.0, 1e-7] {
            let a = DoubleDouble::of(x);
            let e = a.exp();
            let p = e * (-a).exp();
            assert!((p - DoubleDouble::of(1.0)).abs().to_f64() < 1e-29, "{x}");
            assert!((e.to_f64() - x.exp()).abs() <= 4e-16 * x.exp());
            let b = DoubleDouble::of(0.1);
            let lhs = (a + b).exp();
            let rhs = e * b.exp();
            assert!(((lhs - rhs) / rhs).abs().to_f64() < 1e-29);
        }
        for &x in &[0.1, 1.0, 2.5, -4.0, 1000.5, 31_415.9, -98_765.4] {
            let (s, c) = DoubleDouble::of(x).sin_cos();
            let one = s * s + c * c;
            assert!((one - DoubleDouble::of(1.0)).abs().to_f64() < 1e-29, "{x}");
            assert!((s.to_f64() - x.sin()).abs() < 1e-15 * x.abs().max(1.0));
            assert!((c.to_f64() - x.cos()).abs() < 1e-15 * x.abs().max(1.0));
            // sin(2x) = 2 sin x cos x
            let (s2, _) = (DoubleDouble::of(x) * DoubleDouble::of(2.0)).sin_cos();
            let d = s2 - DoubleDouble::of(2.0) * s * c;
            assert!(d.abs().to_f64() < 1e-28 * x.abs().max(1.0), "{x}");
        }
    }

    /// Against constants known to 40 digits (the identities above would
    /// also hold for a consistently perturbed argument reduction).
    #[test]
    fn double_double_matches_known_constants() {
        let tol = 1e-30;
        let third = DoubleDouble::of(1.0) / DoubleDouble::of(3.0);
        let back = third * DoubleDouble::of(3.0) - DoubleDouble::of(1.0);
        assert!(back.abs().to_f64() < 1e-32, "{back:?}");
        let e = DoubleDouble::of(1.0).exp();
        let e_ref = DoubleDouble(twofloat::consts::E);
        assert!(
            ((e - e_ref) / e_ref).abs().to_f64() < tol,
            "{:e}",
            (e - e_ref).to_f64()
        );
        // e^10 = 22026.465794806716516957900645284244366354 = hi + tail.
        let e10 = DoubleDouble::of(10.0).exp();
        let e10_ref =
            DoubleDouble::of(22026.465794806718) + DoubleDouble::of(-1.378_013_470_051_737_2e-12);
        assert!(((e10 - e10_ref) / e10).abs().to_f64() < tol);
        // sqrt 2
        let r2 = DoubleDouble::of(2.0).sqrt();
        let r2_ref = DoubleDouble(twofloat::consts::SQRT_2);
        assert!(((r2 - r2_ref) / r2_ref).abs().to_f64() < tol);
        // sin(pi/6) = 1/2, cos(pi/3) = 1/2, sin(pi/4)^2 = 1/2 with DD pi.
        let pi = DoubleDouble(twofloat::consts::PI);
        let (s6, _) = (pi / DoubleDouble::of(6.0)).sin_cos();
        assert!((s6 - DoubleDouble::of(0.5)).abs().to_f64() < tol);
        let (_, c3) = (pi / DoubleDouble::of(3.0)).sin_cos();
        assert!((c3 - DoubleDouble::of(0.5)).abs().to_f64() < tol);
        let (s4, c4) = (pi / DoubleDouble::of(4.0)).sin_cos();
        assert!((s4 * s4 - DoubleDouble::of(0.5)).abs().to_f64() < tol);
        assert!((c4 - s4).abs().to_f64() < tol);
        // A large argument: sin(1000 pi + pi/6) = 1/2.
        let (sl, _) = (pi * DoubleDouble::of(1000.0) + pi / DoubleDouble::of(6.0)).sin_cos();
        assert!((sl - DoubleDouble::of(0.5)).abs().to_f64() < 1e-28);
        // e^(ln 2) = 2, e^(-10.25 ln 2) = e^(-0.25 ln 2) 2^-10.
        let ln2 = DoubleDouble(twofloat::consts::LN_2);
        assert!((ln2.exp() - DoubleDouble::of(2.0)).abs().to_f64() < 2.0 * tol);
        let v = (ln2 * DoubleDouble::of(-10.25)).exp();
        let w = (ln2 * DoubleDouble::of(-0.25)).exp().ldexp(-10);
        assert!(
            ((v - w) / v).abs().to_f64() < tol,
            "{:e}",
            ((v - w) / v).to_f64()
        );
    }

    #[test]
    fn ldexp_is_exact_and_handles_large_exponents() {
        assert_eq!(3.0f64.ldexp(-1000).ldexp(1000), 3.0);
        assert_eq!(3.0f64.ldexp(1100).ldexp(-1100), f64::INFINITY);
        assert_eq!(1.5f64.ldexp(3), 12.0);
        let d = DoubleDouble::of(1.0) / DoubleDouble::of(3.0);
        assert_eq!((d.ldexp(700).ldexp(-700) - d).to_f64(), 0.0);
    }
}
