//! The residue sum of W(s) Z_0(s) e^{st}, group by group, in a generic
//! working precision (see `docs/analytic.md` for the derivation).
//!
//! Around a group centre c, with h = s - c = r eta (r a power of two),
//!
//! ```text
//! W(s) Z_0(s) = prod_{p in group} (s - p)^{-ord p} F(s),   F analytic for |h| < R
//! (s - p)^{-1} = h^{-1} sum_j (delta_p / h)^j,            delta_p = p - c, |delta_p| < |h|
//! prod_p (s - p)^{-ord p} = h^{-m} sum_j eta_j (r / h)^j   (eta_j: complete symmetric
//!                                                        sums of delta_p / r)
//! F(s) e^{st} = e^{ct} sum_l phi_l(t) eta^l,  phi_l = sum_i e_{l-i} (r t)^i / i!
//! sum of the group's residues = e^{ct} r^{1-m} sum_j eta_j phi_{m-1+j}
//!                             = e^{ct} r^{1-m} sum_i (r t)^i / i! Q_i,
//! Q_i = sum_j eta_j e_{m-1+j-i}.
//! ```
//!
//! For an exactly confluent group (all poles at c, e.g. constant-speed
//! traffic) eta = (1, 0, 0, ...) and this is the derivative formula of a
//! pole of order m. The Taylor coefficients e_l of F are built by truncated
//! power-series products of the factors of every pass (O(L) per linear
//! factor, O(L^2) per product), each series coefficient carrying a running
//! first-order bound on its round-off.

use super::poles::{AtomKind, Group, ModeData, UnitProfile};
use super::precision::{Cx, Real};
use crate::error::{Error, Result};

/// The problem in double precision: what every precision starts from.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    pub contact_stiffness: f64,
    pub wear_gain: f64,
    pub modes: Vec<ModeData>,
    /// Distinct speed ratios and their multiplicities.
    pub speeds: Vec<(f64, usize)>,
    pub unit: UnitProfile,
    pub atoms: Vec<super::poles::Atom>,
}

/// The problem's constants in precision T.
pub(crate) struct Consts<T> {
    alpha: T,
    /// q_k, two per mode (same order as `poles::roots_f64`).
    roots: Vec<Cx<T>>,
    /// K_b K_ci per mode.
    kb_force_gain: Vec<T>,
    speeds: Vec<T>,
    /// The profile's poles and, for a sine, b.
    profile_poles: Vec<Cx<T>>,
    sine_b: Option<T>,
}

impl<T: Real> Consts<T> {
    pub fn new(p: &Problem) -> Self {
        let one = T::of(1.0);
        let kb = T::of(p.wear_gain);
        let mut roots = Vec::with_capacity(2 * p.modes.len());
        let mut kbk = Vec::with_capacity(p.modes.len());
        for m in &p.modes {
            let w = T::tau() * T::of(m.frequency_hz);
            let z = T::of(m.damping_ratio);
            if m.damping_ratio < 1.0 {
                let s = (one - z * z).sqrt();
                roots.push(Cx::new(-(z * w), -(s * w)));
                roots.push(Cx::new(-(z * w), s * w));
            } else {
                let s = (z * z - one).sqrt();
                roots.push(Cx::real(-((z + s) * w)));
                roots.push(Cx::real(-((z - s) * w)));
            }
            let q = one - T::of(m.wheel_participation);
            kbk.push(kb * (T::of(p.contact_stiffness) / T::of(m.modal_mass)) * q * q);
        }
        let (profile_poles, sine_b) = match p.unit {
            UnitProfile::Impulse => (vec![], None),
            UnitProfile::Step => (vec![Cx::zero()], None),
            UnitProfile::Sine {
                wavelength,
                mean_speed,
            } => {
                let b = T::tau() * T::of(mean_speed) / T::of(wavelength);
                let zero = T::of(0.0);
                (vec![Cx::new(zero, b), Cx::new(zero, -b)], Some(b))
            }
        };
        Consts {
            alpha: one + kb,
            roots,
            kb_force_gain: kbk,
            speeds: p.speeds.iter().map(|&(u, _)| T::of(u)).collect(),
            profile_poles,
            sine_b,
        }
    }
}

/// A truncated power series 2^e2 sum_k c_k eta^k with a running
/// (first-order) bound `err` on the absolute error of each coefficient.
#[derive(Clone)]
struct Series<T> {
    c: Vec<Cx<T>>,
    err: Vec<f64>,
    e2: i64,
}

impl<T: Real> Series<T> {
    fn constant(len: usize, v: Cx<T>) -> Self {
        let mut c = vec![Cx::zero(); len];
        let mut err = vec![0.0; len];
        c[0] = v;
        err[0] = T::UNIT_ROUNDOFF * v.abs_f64();
        Series { c, err, e2: 0 }
    }

    /// self *= (a0 + a1 eta); `rel` bounds the relative error of a0 and a1.
    fn mul_linear(&mut self, a0: Cx<T>, a1: Cx<T>, rel: f64) {
        let u = T::UNIT_ROUNDOFF;
        let (m0, m1) = (a0.abs_f64(), a1.abs_f64());
        for k in (0..self.c.len()).rev() {
            let (prev, prev_e) = if k > 0 {
                (self.c[k - 1], self.err[k - 1])
            } else {
                (Cx::zero(), 0.0)
            };
            let mag = m0 * self.c[k].abs_f64() + m1 * prev.abs_f64();
            self.c[k] = a0 * self.c[k] + a1 * prev;
            self.err[k] = m0 * self.err[k] + m1 * prev_e + (rel + 4.0 * u) * mag;
        }
    }

    /// self /= (a0 + a1 eta), |a1| < |a0|; `rel` as for `mul_linear`.
    fn div_linear(&mut self, a0: Cx<T>, a1: Cx<T>, rel: f64) {
        let u = T::UNIT_ROUNDOFF;
        let inv = a0.recip();
        let ratio = a1 * inv;
        let (mi, mr) = (inv.abs_f64(), ratio.abs_f64());
        for k in 0..self.c.len() {
            let (prev, prev_e) = if k > 0 {
                (self.c[k - 1], self.err[k - 1])
            } else {
                (Cx::zero(), 0.0)
            };
            let mag = self.c[k].abs_f64() * mi + mr * prev.abs_f64();
            self.c[k] = self.c[k] * inv - ratio * prev;
            self.err[k] = self.err[k] * mi + mr * prev_e + (2.0 * rel + 8.0 * u) * mag;
        }
    }

    /// self += other (same e2 = 0 on both: used before normalising).
    fn add(&mut self, other: &Series<T>) {
        let u = T::UNIT_ROUNDOFF;
        for i in 0..self.c.len() {
            self.c[i] += other.c[i];
            self.err[i] += other.err[i] + u * self.c[i].abs_f64();
        }
    }

    /// self *= k, `rel` bounding k's relative error.
    fn scale(&mut self, k: Cx<T>, rel: f64) {
        let u = T::UNIT_ROUNDOFF;
        let mk = k.abs_f64();
        for i in 0..self.c.len() {
            self.c[i] = self.c[i] * k;
            self.err[i] = self.err[i] * mk + (rel + 2.0 * u) * self.c[i].abs_f64();
        }
    }

    /// Rescales by a power of two so that the largest |c| + err is in [1, 2).
    fn normalise(&mut self) -> Result<()> {
        let max = self
            .c
            .iter()
            .zip(&self.err)
            .fold(0.0f64, |a, (c, e)| a.max(c.abs_f64() + e));
        if !max.is_finite() {
            return Err(Error::Accuracy {
                reason: "a residue series overflowed".into(),
            });
        }
        if max == 0.0 {
            return Ok(());
        }
        let e = exponent_of(max);
        if e != 0 {
            for i in 0..self.c.len() {
                self.c[i] = self.c[i].ldexp(-e);
                self.err[i] = self.err[i].ldexp(-e);
            }
            self.e2 += e;
        }
        Ok(())
    }

    /// The truncated product self * other, with
    /// err = |a| * (err_b + g |b|) + err_a * |b|, g the convolution's round-off.
    fn mul(&self, other: &Series<T>) -> Series<T> {
        let n = self.c.len();
        let g = T::UNIT_ROUNDOFF * (4.0 + 2.0 * (n as f64).sqrt());
        let mut c = vec![Cx::zero(); n];
        let mut err = vec![0.0; n];
        let babs: Vec<f64> = other.c.iter().map(|z| z.abs_f64()).collect();
        let bmix: Vec<f64> = babs
            .iter()
            .zip(&other.err)
            .map(|(b, e)| e + g * b)
            .collect();
        for i in 0..n {
            let a = self.c[i];
            let aa = a.abs_f64();
            let ea = self.err[i];
            if aa == 0.0 && ea == 0.0 {
                continue;
            }
            let m = n - i;
            for (((cj, ej), bj), (bm, ba)) in c[i..]
                .iter_mut()
                .zip(err[i..].iter_mut())
                .zip(&other.c[..m])
                .zip(bmix[..m].iter().zip(&babs[..m]))
            {
                *cj += a * *bj;
                *ej += aa * bm + ea * ba;
            }
        }
        Series {
            c,
            err,
            e2: self.e2 + other.e2,
        }
    }

    /// self^m by binary powering (m >= 1), normalising as it goes.
    fn pow(&self, m: usize) -> Result<Series<T>> {
        let mut base = self.clone();
        let mut acc: Option<Series<T>> = None;
        let mut e = m;
        loop {
            if e & 1 == 1 {
                acc = Some(match acc {
                    None => base.clone(),
                    Some(a) => {
                        let mut p = a.mul(&base);
                        p.normalise()?;
                        p
                    }
                });
            }
            e >>= 1;
            if e == 0 {
                break;
            }
            base = base.mul(&base);
            base.normalise()?;
        }
        Ok(acc.expect("m >= 1"))
    }
}

/// One group, ready to be evaluated at any t >= 0.
pub(crate) struct GroupPoly<T> {
    centre: Cx<T>,
    /// r = 2^r_log2.
    r: T,
    q: Vec<Cx<T>>,
    /// Error bound of each Q_i (same scale).
    q_err: Vec<f64>,
    /// |Q_i|.
    q_abs: Vec<f64>,
    tail: Vec<f64>,
    /// Overall power-of-two scale (F's, and r^(1-m)).
    e2: i64,
    /// Round-off multiplier of the t-sum (grows with its length).
    kappa: f64,
    centre_abs: f64,
    weight: f64,
}

/// The largest number of extra terms of the nearly-confluent expansion.
pub(crate) const MAX_EXTRA_TERMS: usize = 400;

/// Builds the group's polynomial in t.
pub(crate) fn build_group<T: Real>(p: &Problem, k: &Consts<T>, g: &Group) -> Result<GroupPoly<T>> {
    let one = T::of(1.0);
    // Representative root and mean speed.
    let rep = g
        .atoms
        .iter()
        .filter_map(|&i| match p.atoms[i].kind {
            AtomKind::Pass { root, .. } => Some((p.atoms[i].order, root)),
            _ => None,
        })
        .max_by_key(|&(o, _)| o)
        .map(|(_, root)| root);
    let (centre, mean_speed) = match rep {
        Some(rho) => {
            let mut num = T::of(0.0);
            let mut den = T::of(0.0);
            for &i in &g.atoms {
                if let AtomKind::Pass { speed, root } = p.atoms[i].kind
                    && root == rho
                {
                    let o = T::of(p.atoms[i].order as f64);
                    num = num + o * k.speeds[speed];
                    den = den + o;
                }
            }
            let ubar = num / den;
            (k.roots[rho].scale(one / ubar), ubar)
        }
        None => {
            let AtomKind::Profile { index } = p.atoms[g.atoms[0]].kind else {
                unreachable!("a group without pass atoms holds a profile pole")
            };
            (k.profile_poles[index], one)
        }
    };
    // X(root, speed) = u c - q_root, accurate when the root is the centre's.
    let x_of = |root: usize, u: T| -> Cx<T> {
        if Some(root) == rep {
            k.roots[root].scale((u - mean_speed) / mean_speed)
        } else {
            centre.scale(u) - k.roots[root]
        }
    };
    // Relative error of X(root, speed) in units of the round-off: 3 when
    // the root is the centre's; otherwise the cancellation in u c - q.
    let centre_abs = centre.abs_f64();
    let root_abs: Vec<f64> = k.roots.iter().map(|q| q.abs_f64()).collect();
    let x_err = |root: usize, u: T, x: Cx<T>| -> f64 {
        if Some(root) == rep {
            3.0
        } else {
            (centre_abs * u.to_f64() + root_abs[root]) / x.abs_f64() + 2.0
        }
    };
    // Scale radius: a power of two near half the distance to the outside.
    let r_f = if g.outer_distance.is_finite() {
        g.outer_distance / 2.0
    } else {
        centre.abs_f64().max(1.0)
    };
    let r_log2 = r_f.log2().floor() as i64;
    let r = one.ldexp(r_log2);
    // In-group deltas (scaled) and orders; which roots of which speed are in.
    let n_roots = k.roots.len();
    let mut in_group: Vec<Vec<usize>> = vec![Vec::new(); p.speeds.len()];
    let mut profile_in = [false, false];
    let mut deltas: Vec<(Cx<T>, usize)> = Vec::with_capacity(g.atoms.len());
    for &i in &g.atoms {
        let a = &p.atoms[i];
        match a.kind {
            AtomKind::Pass { speed, root } => {
                in_group[speed].push(root);
                let u = k.speeds[speed];
                let d = -(x_of(root, u).scale(one / u));
                deltas.push((d.scale(one / r), a.order));
            }
            AtomKind::Profile { index } => {
                profile_in[index] = true;
                deltas.push(((k.profile_poles[index] - centre).scale(one / r), 1));
            }
        }
    }
    let m: usize = deltas.iter().map(|d| d.1).sum();
    let dmax = deltas.iter().map(|d| d.0.abs_f64()).fold(0.0, f64::max);
    // Extra terms J: smallest j with C(m+j-1, j) d^j <= 1e-3 u.
    let mut extra = 0usize;
    if dmax > 0.0 {
        let target = 1e-3 * T::UNIT_ROUNDOFF;
        let mut b = 1.0f64;
        loop {
            extra += 1;
            b *= (m + extra - 1) as f64 / extra as f64 * dmax;
            if b <= target {
                break;
            }
            if extra >= MAX_EXTRA_TERMS || !b.is_finite() {
                return Err(Error::Accuracy {
                    reason: format!(
                        "{m} nearly coincident poles near s = {:.6e}: their spread ({:.3e} 1/s) \
                         is too large for the confluent expansion",
                        centre.to_c64(),
                        dmax * r_f
                    ),
                });
            }
        }
    }
    let len = m + extra;
    let u_r = T::UNIT_ROUNDOFF;
    // F: every pass's factor, with the group's own poles removed.
    let mut f = Series::constant(len, Cx::one());
    f.err[0] = 0.0;
    let nmodes = k.kb_force_gain.len();
    if len == 1 {
        let (v, rel, e2) = scalar_product(p, k, &in_group, &x_of, &x_err)?;
        f.c[0] = v;
        f.err[0] = rel * v.abs_f64();
        f.e2 = e2;
    } else {
        for (j, &(_, mult)) in p.speeds.iter().enumerate() {
            let u = k.speeds[j];
            let ur = Cx::real(u * r);
            let pset = &in_group[j];
            let xs: Vec<Cx<T>> = (0..n_roots).map(|q| x_of(q, u)).collect();
            let xe: Vec<f64> = (0..n_roots).map(|q| u_r * x_err(q, u, xs[q])).collect();
            // alpha prod_{P} (X + u r eta)
            let mut fac = Series::constant(len, Cx::real(k.alpha));
            for &q in pset {
                fac.mul_linear(xs[q], ur, xe[q]);
            }
            for i in 0..nmodes {
                let mut term = Series::constant(len, Cx::real(-k.kb_force_gain[i]));
                term.err[0] *= 4.0;
                for &q in pset {
                    if q / 2 != i {
                        term.mul_linear(xs[q], ur, xe[q]);
                    }
                }
                for q in [2 * i, 2 * i + 1] {
                    if !pset.contains(&q) {
                        term.div_linear(xs[q], ur, xe[q]);
                    }
                }
                fac.add(&term);
            }
            if !pset.is_empty() {
                let mut upow = one;
                for _ in 0..pset.len() {
                    upow = upow * u;
                }
                fac.scale(Cx::real(one / upow), u_r * (pset.len() as f64 + 1.0));
            }
            fac.normalise()?;
            let fm = if mult == 1 { fac } else { fac.pow(mult)? };
            f = f.mul(&fm);
            f.normalise()?;
        }
    }
    // The profile's factor.
    let rr = Cx::real(r);
    match p.unit {
        UnitProfile::Impulse => {}
        UnitProfile::Step => {
            if !profile_in[0] {
                f.div_linear(centre, rr, 2.0 * u_r);
            }
        }
        UnitProfile::Sine { .. } => {
            f.scale(Cx::real(k.sine_b.expect("sine")), 4.0 * u_r);
            for (idx, &inside) in profile_in.iter().enumerate() {
                if !inside {
                    let d = centre - k.profile_poles[idx];
                    let rel = u_r
                        * (2.0 + (centre.abs_f64() + k.profile_poles[idx].abs_f64()) / d.abs_f64());
                    f.div_linear(d, rr, rel);
                }
            }
        }
    }
    f.normalise()?;
    // eta_j: complete symmetric sums of the scaled deltas, via power sums;
    // |eta_j| is bounded by the same sums of |delta|, and so is its error
    // (times a few round-offs per operation).
    let mut eta = vec![Cx::<T>::zero(); extra + 1];
    let mut eta_abs = vec![0.0f64; extra + 1];
    eta[0] = Cx::one();
    eta_abs[0] = 1.0;
    if extra > 0 {
        let mut ps = vec![Cx::<T>::zero(); extra + 1];
        let mut ps_abs = vec![0.0f64; extra + 1];
        for &(d, o) in &deltas {
            let mut pw = Cx::one();
            let mut pw_abs = 1.0;
            let da = d.abs_f64();
            for kk in 1..=extra {
                pw = pw * d;
                pw_abs *= da;
                ps[kk] += pw.scale(T::of(o as f64));
                ps_abs[kk] += pw_abs * o as f64;
            }
        }
        for kk in 1..=extra {
            let mut s = Cx::zero();
            let mut s_abs = 0.0;
            for i in 1..=kk {
                s += ps[i] * eta[kk - i];
                s_abs += ps_abs[i] * eta_abs[kk - i];
            }
            eta[kk] = s.scale(one / T::of(kk as f64));
            eta_abs[kk] = s_abs / kk as f64;
        }
    }
    // Q_i = sum_j eta_j e_{m-1+j-i}, i = 0..len-1.
    let mut q = vec![Cx::<T>::zero(); len];
    let mut q_err = vec![0.0f64; len];
    let mut q_abs = vec![0.0f64; len];
    let mut tail = vec![0.0f64; len];
    // delta_p carries the relative error of X (a few round-offs); eta_j's
    // relative error grows like j of those.
    let eta_rel = |j: usize| u_r * (8.0 + 6.0 * j as f64);
    for i in 0..len {
        let mut mag = 0.0;
        for j in 0..=extra {
            let l = (m - 1 + j) as isize - i as isize;
            if l < 0 || l as usize >= len {
                continue;
            }
            let l = l as usize;
            q[i] += eta[j] * f.c[l];
            let fa = f.c[l].abs_f64();
            q_err[i] += eta_abs[j] * (f.err[l] + eta_rel(j) * fa);
            mag += eta_abs[j] * fa;
            if j == extra && extra > 0 {
                tail[i] += eta_abs[j] * (fa + f.err[l]);
            }
        }
        q_err[i] += u_r * (2.0 + extra as f64) * mag;
        q_abs[i] = q[i].abs_f64();
    }
    let kappa = 8.0 + 4.0 * (len as f64).sqrt();
    let mut e2 = f.e2 + r_log2 * (1 - m as i64);
    // Fold the scale into the coefficients where they stay well inside the
    // range (exact: a power of two), so evaluation needs no rescaling.
    let qmax = q_abs
        .iter()
        .zip(&q_err)
        .fold(0.0f64, |a, (x, y)| a.max(x + y));
    if qmax > 0.0 && (-800..=800).contains(&(e2 + exponent_of(qmax))) && e2.abs() < 1000 {
        for i in 0..len {
            q[i] = q[i].ldexp(e2);
            q_err[i] = q_err[i].ldexp(e2);
            q_abs[i] = q_abs[i].ldexp(e2);
            tail[i] = tail[i].ldexp(e2);
        }
        e2 = 0;
    }
    Ok(GroupPoly {
        centre,
        r,
        q,
        q_err,
        q_abs,
        tail,
        e2,
        kappa,
        centre_abs: centre.abs_f64(),
        weight: g.weight,
    })
}

/// The exponent e with 2^e <= x < 2^(e+1) (x > 0 finite), from the bits.
fn exponent_of(x: f64) -> i64 {
    if x >= f64::MIN_POSITIVE {
        ((x.to_bits() >> 52) & 0x7ff) as i64 - 1023
    } else {
        x.log2().floor() as i64
    }
}

/// Renormalises the scalar 2^e2 v by a power of two.
fn renorm<T: Real>(v: &mut Cx<T>, e2: &mut i64) -> Result<()> {
    let m = v.abs_f64();
    if !m.is_finite() {
        return Err(Error::Accuracy {
            reason: "a residue product overflowed".into(),
        });
    }
    if m > 0.0 {
        let e = exponent_of(m);
        if e != 0 {
            *v = v.ldexp(-e);
            *e2 += e;
        }
    }
    Ok(())
}

/// F(c) for a simple, isolated pole (the series of length 1): the product
/// over all speeds of their factors, each to its multiplicity. Returns
/// (value, relative error estimate, power-of-two scale). Each factor's
/// relative error is (round-offs) x (sum of |terms|) / |factor|; a power
/// multiplies it by the multiplicity; distinct factors' errors are
/// independent and add in quadrature (safety factor 2).
fn scalar_product<T: Real>(
    p: &Problem,
    k: &Consts<T>,
    in_group: &[Vec<usize>],
    x_of: &impl Fn(usize, T) -> Cx<T>,
    x_err: &impl Fn(usize, T, Cx<T>) -> f64,
) -> Result<(Cx<T>, f64, i64)> {
    let u_r = T::UNIT_ROUNDOFF;
    let one = T::of(1.0);
    let nmodes = k.kb_force_gain.len();
    let mut v = Cx::<T>::one();
    let mut e2 = 0i64;
    let mut rel_sq = 0.0f64;
    let alpha_abs = k.alpha.abs().to_f64();
    for (j, &(_, mult)) in p.speeds.iter().enumerate() {
        let u = k.speeds[j];
        let pset = &in_group[j];
        let mut fac;
        // Error bound of fac, absolute.
        let mut ferr;
        if pset.is_empty() {
            fac = Cx::real(k.alpha);
            ferr = u_r * alpha_abs;
            for i in 0..nmodes {
                let (x0, x1) = (x_of(2 * i, u), x_of(2 * i + 1, u));
                let t = (x0 * x1).recip().scale(k.kb_force_gain[i]);
                let rel = u_r * (x_err(2 * i, u, x0) + x_err(2 * i + 1, u, x1) + 8.0);
                fac = fac - t;
                ferr += rel * t.abs_f64() + u_r * fac.abs_f64();
            }
        } else {
            let xs: Vec<Cx<T>> = (0..2 * nmodes).map(|q| x_of(q, u)).collect();
            let xe: Vec<f64> = (0..2 * nmodes).map(|q| x_err(q, u, xs[q])).collect();
            let mut a = Cx::real(k.alpha);
            let mut arel = u_r;
            for &q in pset {
                a = a * xs[q];
                arel += u_r * (4.0 + xe[q]);
            }
            fac = a;
            ferr = arel * a.abs_f64();
            for i in 0..nmodes {
                let mut t = Cx::real(k.kb_force_gain[i]);
                let mut trel = 4.0 * u_r;
                for &q in pset {
                    if q / 2 != i {
                        t = t * xs[q];
                        trel += u_r * (4.0 + xe[q]);
                    }
                }
                for q in [2 * i, 2 * i + 1] {
                    if !pset.contains(&q) {
                        t = t / xs[q];
                        trel += u_r * (8.0 + xe[q]);
                    }
                }
                fac = fac - t;
                ferr += trel * t.abs_f64() + u_r * fac.abs_f64();
            }
            let mut upow = one;
            for _ in 0..pset.len() {
                upow = upow * u;
            }
            fac = fac.scale(one / upow);
            ferr = ferr / upow.to_f64().abs() + u_r * (pset.len() as f64 + 2.0) * fac.abs_f64();
        }
        let fa = fac.abs_f64();
        if fa == 0.0 {
            if ferr == 0.0 {
                // A removable pole (e.g. a mode with K_ci = 0): residue 0.
                return Ok((Cx::zero(), 0.0, 0));
            }
            return Err(Error::Accuracy {
                reason: "a pass factor rounds to zero exactly at a pole".into(),
            });
        }
        let steps = 2.0 * (usize::BITS - mult.leading_zeros()) as f64;
        let r = mult as f64 * (ferr / fa) + u_r * (steps + 1.0) * 4.0;
        rel_sq += r * r;
        // fac^mult by binary powering.
        let mut e = mult;
        let (mut bv, mut be) = (fac, 0i64);
        renorm(&mut bv, &mut be)?;
        loop {
            if e & 1 == 1 {
                v = v * bv;
                e2 += be;
                renorm(&mut v, &mut e2)?;
            }
            e >>= 1;
            if e == 0 {
                break;
            }
            bv = bv * bv;
            be *= 2;
            renorm(&mut bv, &mut be)?;
        }
    }
    Ok((v, 2.0 * rel_sq.sqrt(), e2))
}

const RESCALE: f64 = 3.273390607896142e150; // 2^500

impl<T: Real> GroupPoly<T> {
    /// The group's (weighted) contribution to z(t), t >= 0, and its error
    /// bound: (value, round-off estimate + truncation estimate).
    pub fn eval(&self, tt: T) -> (T, f64) {
        let t = tt.to_f64();
        if self.q.len() == 1 && self.e2 == 0 {
            // A simple pole: Res = Q_0 e^{ct}.
            let base = Cx::new(self.centre.re * tt, self.centre.im * tt).exp();
            let val = (base * self.q[0]).re * T::of(self.weight);
            let round = self.q_err[0]
                + T::UNIT_ROUNDOFF * (self.kappa + 4.0 * self.centre_abs * t) * self.q_abs[0];
            return (val, (round + self.tail[0]) * base.abs_f64() * self.weight);
        }
        let rt = self.r * tt;
        let rtf = rt.to_f64();
        let mut s = Cx::<T>::zero();
        let mut s_err = 0.0f64;
        let mut s_abs = 0.0f64;
        let mut s_tail = 0.0f64;
        let mut w = T::of(1.0);
        let mut wf = 1.0f64;
        let mut e: i64 = 0;
        for i in 0..self.q.len() {
            if i > 0 {
                let inv = T::of(i as f64);
                w = w * rt / inv;
                wf = wf * rtf / i as f64;
                if wf > RESCALE {
                    w = w.ldexp(-500);
                    wf /= RESCALE;
                    s = s.ldexp(-500);
                    s_err /= RESCALE;
                    s_abs /= RESCALE;
                    s_tail /= RESCALE;
                    e += 500;
                }
            }
            s += self.q[i].scale(w);
            s_err += self.q_err[i] * wf;
            s_abs += self.q_abs[i] * wf;
            s_tail += self.tail[i] * wf;
        }
        let base = Cx::new(self.centre.re * tt, self.centre.im * tt).exp();
        let val = (base * s).ldexp(self.e2 + e).re * T::of(self.weight);
        let mag = base.abs_f64();
        // Coefficient errors, then the t-sum's round-off and the error of
        // e^{ct} (|c| t round-offs), then the truncation of the expansion.
        let round = s_err + T::UNIT_ROUNDOFF * (self.kappa + 4.0 * self.centre_abs * t) * s_abs;
        let err = super::precision::Real::ldexp((round + s_tail) * mag, self.e2 + e) * self.weight;
        (val, err)
    }
}
