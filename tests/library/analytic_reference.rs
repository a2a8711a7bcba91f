//! Shared by the analytic tests: W(s) Z_0(s) straight from eq (8) and the
//! profile transforms, in double-double, as an independent reference.
//!
//! The double-double arithmetic is the tests' own (built on `twofloat`'s
//! sums and products), written apart from the library's
//! (`analytic::precision`): reciprocal by Newton's iteration, exp with a
//! finer argument reduction, sin/cos by double-angle steps. So an error in
//! the library's arithmetic cannot cancel out of the comparison.
#![allow(dead_code)]

use std::ops::{Add, AddAssign, Div, Mul, Neg, Sub};
use std::sync::LazyLock;

use corrugation::ModalModel;
use corrugation::analytic::InitialProfile;
use twofloat::TwoFloat;

/// Double-double (about 106 significant bits).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct D(TwoFloat);

/// 1 / n for n = 2..=11 (entry n - 2): the divisors of [`D::exp`]'s
/// Taylor terms, `x / D::of(n)` being `x * D::of(n).recip()`.
static EXP_RECIPROCALS: LazyLock<[D; 10]> =
    LazyLock::new(|| std::array::from_fn(|i| D::of((i + 2) as f64).recip()));

/// (1 / (2n (2n + 1)), 1 / ((2n + 1) (2n + 2))) for n = 1..12 (entry n - 1):
/// the divisors of [`D::sin_cos`]'s Taylor terms.
static SIN_COS_RECIPROCALS: LazyLock<[(D, D); 11]> = LazyLock::new(|| {
    std::array::from_fn(|i| {
        let n = i + 1;
        let (a, b) = ((2 * n) as f64, (2 * n + 1) as f64);
        let sin = D::of(a * b).recip();
        let (a, b) = ((2 * n + 1) as f64, (2 * n + 2) as f64);
        (sin, D::of(a * b).recip())
    })
});

/// A double as double-double.
pub fn d(x: f64) -> D {
    D::of(x)
}

impl D {
    /// Exact conversion from a double.
    pub fn of(x: f64) -> D {
        D(TwoFloat::from(x))
    }

    /// 2 pi.
    pub fn tau() -> D {
        D(twofloat::consts::TAU)
    }

    /// Rounding to the nearest double.
    pub fn to_f64(self) -> f64 {
        self.0.hi() + self.0.lo()
    }

    /// 1 / x: two Newton steps y <- y + y (1 - x y) from the double
    /// reciprocal (each doubles the correct bits: 53 -> 106).
    pub fn recip(self) -> D {
        let one = D::of(1.0);
        let mut y = D::of(1.0 / self.0.hi());
        for _ in 0..2 {
            y = y + y * (one - self * y);
        }
        y
    }

    /// x 2^e for a moderate e (exact).
    fn ldexp(self, e: i32) -> D {
        D(self.0 * 2f64.powi(e))
    }

    /// e^x: x = k ln 2 + r, then e^(r / 1024) - 1 by Taylor series, squared
    /// back ten times in the form s (2 + s) that keeps e^y - 1 accurate.
    pub fn exp(self) -> D {
        let ln2 = D(twofloat::consts::LN_2);
        let k = (self.0.hi() / std::f64::consts::LN_2).round();
        let r = (self - ln2 * D::of(k)).ldexp(-10);
        // |r| <= 0.35 / 1024: 11 terms reach 1e-40.
        let mut term = r;
        let mut sum = r;
        // term r / n, with 1 / n from the table.
        for inv in EXP_RECIPROCALS.iter() {
            term = term * r * *inv;
            sum = sum + term;
        }
        for _ in 0..10 {
            sum = sum * (D::of(2.0) + sum);
        }
        (D::of(1.0) + sum).ldexp(k as i32)
    }

    /// (sin x, cos x): x = k pi/2 + y, then sin and cos - 1 of y / 16 by
    /// Taylor series, doubled back four times (sin 2y = 2 s (1 + c1),
    /// cos 2y - 1 = 2 c1 (c1 + 2) with c1 = cos y - 1).
    pub fn sin_cos(self) -> (D, D) {
        let half_pi = D(twofloat::consts::FRAC_PI_2);
        let k = (self.0.hi() / std::f64::consts::FRAC_PI_2).round();
        let y = (self - half_pi * D::of(k)).ldexp(-4);
        let y2 = y * y;
        // |y| <= 0.05: terms to y^25 / 25! reach 1e-58.
        let (mut s, mut c1) = (y, -(y2 * D::of(0.5)));
        let (mut ts, mut tc) = (y, -(y2 * D::of(0.5)));
        // n = 1..12: ts y^2 / (2n (2n + 1)), tc y^2 / ((2n + 1) (2n + 2)),
        // with the reciprocals from the table.
        for &(inv_s, inv_c) in SIN_COS_RECIPROCALS.iter() {
            ts = -(ts * y2 * inv_s);
            s = s + ts;
            tc = -(tc * y2 * inv_c);
            c1 = c1 + tc;
        }
        for _ in 0..4 {
            let s2 = D::of(2.0) * s * (D::of(1.0) + c1);
            c1 = D::of(2.0) * c1 * (c1 + D::of(2.0));
            s = s2;
        }
        let c = D::of(1.0) + c1;
        match (k.rem_euclid(4.0)) as i64 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }
}

impl Add for D {
    type Output = D;
    fn add(self, o: D) -> D {
        D(self.0 + o.0)
    }
}
impl Sub for D {
    type Output = D;
    fn sub(self, o: D) -> D {
        D(self.0 - o.0)
    }
}
impl Mul for D {
    type Output = D;
    fn mul(self, o: D) -> D {
        D(self.0 * o.0)
    }
}
impl Div for D {
    type Output = D;
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn div(self, o: D) -> D {
        self * o.recip()
    }
}
impl Neg for D {
    type Output = D;
    fn neg(self) -> D {
        D(-self.0)
    }
}

/// Complex double-double.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct C {
    /// Real part.
    pub re: D,
    /// Imaginary part.
    pub im: D,
}

impl C {
    /// re + i im.
    pub fn new(re: D, im: D) -> C {
        C { re, im }
    }
    /// A real number.
    pub fn real(re: D) -> C {
        C::new(re, d(0.0))
    }
    /// 0.
    pub fn zero() -> C {
        C::real(d(0.0))
    }
    /// 1.
    pub fn one() -> C {
        C::real(d(1.0))
    }
    /// z times a real.
    pub fn scale(self, k: D) -> C {
        C::new(self.re * k, self.im * k)
    }
    /// e^z.
    pub fn exp(self) -> C {
        let m = self.re.exp();
        let (s, c) = self.im.sin_cos();
        C::new(m * c, m * s)
    }
}

impl Add for C {
    type Output = C;
    fn add(self, o: C) -> C {
        C::new(self.re + o.re, self.im + o.im)
    }
}
impl AddAssign for C {
    fn add_assign(&mut self, o: C) {
        *self = *self + o;
    }
}
impl Sub for C {
    type Output = C;
    fn sub(self, o: C) -> C {
        C::new(self.re - o.re, self.im - o.im)
    }
}
impl Mul for C {
    type Output = C;
    fn mul(self, o: C) -> C {
        C::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
}
impl Div for C {
    type Output = C;
    #[allow(clippy::suspicious_arithmetic_impl)]
    fn div(self, o: C) -> C {
        // z / w = z conj(w) / |w|^2 (the magnitudes here are far from
        // overflow).
        let inv = (o.re * o.re + o.im * o.im).recip();
        (self * C::new(o.re, -o.im)).scale(inv)
    }
}

/// W(s) Z_0(s) for a unit profile, straight from eq (8).
pub fn transform(model: &ModalModel, speeds: &[f64], prof: &InitialProfile, s: C) -> C {
    let kb = d(model.wear_gain());
    let alpha = d(1.0) + kb;
    // Per mode, the same for every speed: (kc, 2 zeta om, om^2).
    let modes: Vec<(D, D, D)> = model
        .modes()
        .iter()
        .map(|m| {
            let om = D::tau() * d(m.frequency_hz);
            let q = d(1.0) - d(m.wheel_participation);
            let kc = d(model.contact_stiffness()) / d(m.modal_mass) * q * q;
            (kc, d(2.0) * d(m.damping_ratio) * om, om * om)
        })
        .collect();
    let s2 = s * s;
    let mut w = C::one();
    for &a in speeds {
        let a = d(a);
        let mut sum = C::zero();
        for &(kc, damping, om2) in &modes {
            let den = s2.scale(a * a) + s.scale(damping * a) + C::real(om2);
            sum += C::real(kc) / den;
        }
        w = w * (C::real(alpha) - sum.scale(kb));
    }
    let v = d(model.mean_speed());
    match *prof {
        InitialProfile::Impulse { area } => w.scale(d(area) / v),
        InitialProfile::Step { height } => w.scale(d(height)) / s,
        InitialProfile::Sine {
            amplitude,
            wavelength,
        } => {
            let b = D::tau() * v / d(wavelength);
            w.scale(d(amplitude) * b) / (s * s + C::real(b * b))
        }
        InitialProfile::Bump { .. } => unreachable!(),
    }
}

/// The tables hold exactly the reciprocals the division would compute.
#[test]
fn reciprocal_tables_are_the_divisions() {
    let x = d(0.3) + d(1e-20);
    for (n, inv) in (2..=11).zip(EXP_RECIPROCALS.iter()) {
        assert_eq!(x * *inv, x / D::of(n as f64), "exp n = {n}");
    }
    for (n, &(inv_s, inv_c)) in (1..12).zip(SIN_COS_RECIPROCALS.iter()) {
        let (a, b, c) = ((2 * n) as f64, (2 * n + 1) as f64, (2 * n + 2) as f64);
        assert_eq!(x * inv_s, x / D::of(a * b), "sin n = {n}");
        assert_eq!(x * inv_c, x / D::of(b * c), "cos n = {n}");
        // And each is 1 / (its integer) to double-double accuracy.
        assert!((inv_s * D::of(a * b) - d(1.0)).to_f64().abs() < 1e-30);
    }
}

/// The reference arithmetic itself, against identities and known digits.
#[test]
fn reference_arithmetic_is_double_double_accurate() {
    let tol = 1e-30;
    for x in [0.1, 1.0, 3.0, -7.5, 40.0, 300.0] {
        let one = D::of(x).exp() * (-D::of(x)).exp();
        assert!((one - d(1.0)).to_f64().abs() < tol, "exp {x}");
    }
    // e^1 and e^10 against their correctly rounded double-double digits.
    let e = D::of(1.0).exp() - D(twofloat::consts::E);
    assert!(e.to_f64().abs() < 2.0 * tol);
    let e10 = D::of(10.0).exp() - (d(22026.465794806718) + d(-1.378_013_470_051_737_2e-12));
    assert!(e10.to_f64().abs() < 22026.0 * 2.0 * tol);
    for x in [0.3, 1.0, 2.5, -4.0, 100.0, 12345.6] {
        let (s, c) = D::of(x).sin_cos();
        assert!((s * s + c * c - d(1.0)).to_f64().abs() < tol, "sin_cos {x}");
        assert!((s.to_f64() - x.sin()).abs() < 1e-15 * (1.0 + x.abs() * 1e-3));
    }
    let pi = D(twofloat::consts::PI);
    let (s6, _) = (pi / d(6.0)).sin_cos();
    assert!((s6 - d(0.5)).to_f64().abs() < tol);
    let (_, c3) = (pi / d(3.0)).sin_cos();
    assert!((c3 - d(0.5)).to_f64().abs() < tol);
    let third = d(1.0) / d(3.0);
    assert!((third * d(3.0) - d(1.0)).to_f64().abs() < tol);
    let z = C::new(d(3.0), d(-4.0));
    let q = (C::one() / z) * z - C::one();
    assert!(q.re.to_f64().abs() < tol && q.im.to_f64().abs() < tol);
}
