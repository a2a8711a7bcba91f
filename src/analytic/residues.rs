//! The residue sum of W(s) Z_0(s) e^{st}, group by group, in a generic
//! working precision (the derivation is docs/model.md, "Analytic solutions",
//! sections 2.1-2.2 and, for the error bounds, 3).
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

use super::dynamics::{Term, TermConsts};
use super::poles::{AtomKind, Group, UnitProfile};
use super::precision::{Cx, Real};
use crate::error::{Error, Result};

/// The problem in double precision: what every precision starts from.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    /// k_c, N/m (used by the modal terms only).
    pub contact_stiffness: f64,
    pub wear_gain: f64,
    /// The terms of D (modes or sections).
    pub terms: Vec<Term>,
    /// Distinct speed ratios and their multiplicities.
    pub speeds: Vec<(f64, usize)>,
    pub unit: UnitProfile,
    pub atoms: Vec<super::poles::Atom>,
}

/// The problem's constants in precision T.
pub(crate) struct Consts<T> {
    alpha: T,
    /// q_k, every term's roots (numbered as in `dynamics::RootTable`).
    roots: Vec<Cx<T>>,
    /// The term of each root.
    term_of: Vec<usize>,
    /// The roots of each term.
    term_roots: Vec<Vec<usize>>,
    /// K_b N_i(sigma) = g0 + g1 sigma per term (g1 = 0 for a mode).
    numerator: Vec<(T, T)>,
    speeds: Vec<T>,
    /// The profile's poles and, for a sine, b.
    profile_poles: Vec<Cx<T>>,
    sine_b: Option<T>,
}

impl<T: Real> Consts<T> {
    pub fn new(p: &Problem) -> Self {
        let one = T::of(1.0);
        let kb = T::of(p.wear_gain);
        let TermConsts {
            roots,
            term_of,
            term_roots,
            numerator,
        } = TermConsts::new(&p.terms, p.wear_gain, p.contact_stiffness);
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
            term_of,
            term_roots,
            numerator,
            speeds: p.speeds.iter().map(|&(u, _)| T::of(u)).collect(),
            profile_poles,
            sine_b,
        }
    }
}

impl<T: Real> Consts<T> {
    /// K_b N_i(u c) = g1 u c + g0 at the centre c (N_i = g0 + g1 sigma),
    /// and the bound of its absolute error.
    fn numerator_at(&self, i: usize, centre: Cx<T>, u: T) -> (Cx<T>, f64) {
        let u_r = T::UNIT_ROUNDOFF;
        let (g0, g1) = self.numerator[i];
        let g1uc = centre.scale(u * g1);
        let n0 = g1uc + Cx::real(g0);
        // c carries a few round-offs (q / u_c), u c and g1 one each, the sum one.
        let e0 = u_r * (8.0 * g1uc.abs_f64() + 2.0 * g0.abs().to_f64() + n0.abs_f64());
        (n0, e0)
    }

    /// -K_b N_i(u s) as a series in eta of length `len` (s = c + r eta): the
    /// constant -K_b K_ci (error 4 round-offs) where g1 = 0, as for a mode,
    /// otherwise -(n0 + n1 eta), n0 = K_b N_i(u c) of
    /// [`Consts::numerator_at`], n1 = g1 u r (`ur` = u r).
    fn numerator_series(&self, i: usize, centre: Cx<T>, u: T, ur: Cx<T>, len: usize) -> Series<T> {
        let (g0, g1) = self.numerator[i];
        if g1 == T::of(0.0) {
            let mut term = Series::constant(len, Cx::real(-g0));
            term.err[0] *= 4.0;
            return term;
        }
        let (n0, e0) = self.numerator_at(i, centre, u);
        let n1 = Cx::real(g1 * ur.re);
        let e1 = 4.0 * T::UNIT_ROUNDOFF * n1.abs_f64();
        let mut term = Series::constant(len, Cx::real(T::of(-1.0)));
        term.err[0] = 0.0;
        term.mul_linear_abs(n0, n1, e0, e1);
        term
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

    /// self *= (a0 + a1 eta), with absolute error bounds `e0`, `e1` of a0
    /// and a1 (for a factor that may vanish: a numerator near its zero).
    fn mul_linear_abs(&mut self, a0: Cx<T>, a1: Cx<T>, e0: f64, e1: f64) {
        let u = T::UNIT_ROUNDOFF;
        let (m0, m1) = (a0.abs_f64(), a1.abs_f64());
        for k in (0..self.c.len()).rev() {
            let (prev, prev_e) = if k > 0 {
                (self.c[k - 1], self.err[k - 1])
            } else {
                (Cx::zero(), 0.0)
            };
            let (ck, pk) = (self.c[k].abs_f64(), prev.abs_f64());
            self.c[k] = a0 * self.c[k] + a1 * prev;
            self.err[k] = m0 * self.err[k]
                + m1 * prev_e
                + (e0 + 4.0 * u * m0) * ck
                + (e1 + 4.0 * u * m1) * pk;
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

/// A simple pole's term Q_0 e^{ct} w by its constants
/// ([`GroupPoly::simple_term`]): the centre c (1/s), Q_0, the error
/// bound, modulus and truncation tail of Q_0, the t-sum's round-off
/// multiplier, |c| (1/s) and the weight w.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SimpleTerm<T> {
    pub centre: Cx<T>,
    pub q: Cx<T>,
    pub q_err: f64,
    pub q_abs: f64,
    pub tail: f64,
    pub kappa: f64,
    pub centre_abs: f64,
    pub weight: f64,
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

/// Where a group sits: its centre c, the order-weighted mean speed u_c of
/// its dominant root, and from them the difference X = u c - q of every
/// pass factor (u s - q) at s = c (docs/model.md, "Analytic solutions" 2.1).
struct Frame<'a, T> {
    /// The dominant root's index (the root of the group's highest-order
    /// pass pole); `None` for a group of profile poles only.
    rep: Option<usize>,
    /// c, the group's centre, 1/s.
    centre: Cx<T>,
    /// u_c: c = q_rep / u_c (1 for a profile group).
    mean_speed: T,
    /// |c|.
    centre_abs: f64,
    /// The roots q of every mode at speed 1.
    roots: &'a [Cx<T>],
    /// |q| of each root.
    root_abs: Vec<f64>,
}

impl<'a, T: Real> Frame<'a, T> {
    /// The centre of group `g`: q_rep / u_c with u_c the order-weighted mean
    /// of the speeds of the dominant root's poles in the group, or the
    /// profile's pole for a group without pass poles.
    fn new(p: &Problem, k: &'a Consts<T>, g: &Group) -> Self {
        let one = T::of(1.0);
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
        Frame {
            rep,
            centre,
            mean_speed,
            centre_abs: centre.abs_f64(),
            roots: &k.roots,
            root_abs: k.roots.iter().map(|q| q.abs_f64()).collect(),
        }
    }

    /// X(root, u) = u c - q_root; for the centre's own root formed as
    /// q (u - u_c) / u_c, from the exact difference of the speeds, so it
    /// keeps full relative accuracy when speeds are close.
    fn x(&self, root: usize, u: T) -> Cx<T> {
        if Some(root) == self.rep {
            self.roots[root].scale((u - self.mean_speed) / self.mean_speed)
        } else {
            self.centre.scale(u) - self.roots[root]
        }
    }

    /// Relative error of X(root, u) = `x` in units of the round-off: 3 for
    /// the centre's root; otherwise the cancellation in u c - q.
    fn x_err(&self, root: usize, u: T, x: Cx<T>) -> f64 {
        if Some(root) == self.rep {
            3.0
        } else {
            (self.centre_abs * u.to_f64() + self.root_abs[root]) / x.abs_f64() + 2.0
        }
    }
}

/// The scale radius of a group: r = 2^r_log2, the power of two at or below
/// r_f = R / 2, R the distance from the centre to the nearest pole outside
/// the group (|c|, at least 1, for a group alone). Returns (r_f, r_log2).
fn scale_radius<T: Real>(g: &Group, centre: Cx<T>) -> (f64, i64) {
    let r_f = if g.outer_distance.is_finite() {
        g.outer_distance / 2.0
    } else {
        centre.abs_f64().max(1.0)
    };
    (r_f, r_f.log2().floor() as i64)
}

/// The group's own poles: for each distinct speed the roots whose poles are
/// in the group, which of the profile's poles are, and every pole's
/// scaled offset delta_p / r = (p - c) / r with its order.
struct Members<T> {
    in_group: Vec<Vec<usize>>,
    profile_in: [bool; 2],
    deltas: Vec<(Cx<T>, usize)>,
}

impl<T: Real> Members<T> {
    fn new(p: &Problem, k: &Consts<T>, frame: &Frame<'_, T>, g: &Group, r: T) -> Self {
        let one = T::of(1.0);
        let mut in_group: Vec<Vec<usize>> = vec![Vec::new(); p.speeds.len()];
        let mut profile_in = [false, false];
        let mut deltas: Vec<(Cx<T>, usize)> = Vec::with_capacity(g.atoms.len());
        for &i in &g.atoms {
            let a = &p.atoms[i];
            match a.kind {
                AtomKind::Pass { speed, root } => {
                    in_group[speed].push(root);
                    let u = k.speeds[speed];
                    // p - c = q / u - c = -X / u.
                    let d = -(frame.x(root, u).scale(one / u));
                    deltas.push((d.scale(one / r), a.order));
                }
                AtomKind::Profile { index } => {
                    profile_in[index] = true;
                    deltas.push(((k.profile_poles[index] - frame.centre).scale(one / r), 1));
                }
            }
        }
        Members {
            in_group,
            profile_in,
            deltas,
        }
    }

    /// m = sum of the orders: the group's total pole order.
    fn order(&self) -> usize {
        self.deltas.iter().map(|d| d.1).sum()
    }

    /// max_p |delta_p / r|.
    fn spread(&self) -> f64 {
        self.deltas
            .iter()
            .map(|d| d.0.abs_f64())
            .fold(0.0, f64::max)
    }
}

/// J, the extra terms of the nearly-confluent expansion: the smallest j
/// with C(m + j - 1, j) d^j <= 1e-3 u (d = max |delta_p / r|, u the unit
/// round-off), the bound on the j-th term of the eta-series
/// (docs/model.md, "Analytic solutions" 2.2); 0 for an exactly confluent
/// group. Refused beyond [`MAX_EXTRA_TERMS`].
fn extra_terms<T: Real>(m: usize, dmax: f64, centre: Cx<T>, r_f: f64) -> Result<usize> {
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
    Ok(extra)
}

/// One distinct speed u's factor A(s; u) with the group's own factors
/// (u s - q) divided out, as a series in eta (s = c + r eta) of length
/// `len`, raised to the speed's multiplicity `mult`:
///
/// ```text
/// A(s; u) prod_{q in P} (u s - q) / u^|P|
///   = [alpha prod_P (X_q + u r eta)
///      - sum_i K_b N_i(u s) prod_{q in P, not of term i} (X_q + u r eta)
///                         / prod_{q of term i, not in P} (X_q + u r eta)] / u^|P|
/// ```
///
/// (A of eq (8) as A(s; u) = alpha - K_b sum_i N_i(u s) / P_i(u s), P_i =
/// prod_{q of term i} (u s - q), N_i = K_ci for a mode; P the roots of
/// speed u in the group; docs/model.md, "Analytic solutions" 2.4.)
fn pass_factor<T: Real>(
    k: &Consts<T>,
    frame: &Frame<'_, T>,
    pset: &[usize],
    speed: usize,
    mult: usize,
    len: usize,
    r: T,
) -> Result<Series<T>> {
    let one = T::of(1.0);
    let u_r = T::UNIT_ROUNDOFF;
    let n_roots = k.roots.len();
    let u = k.speeds[speed];
    let ur = Cx::real(u * r);
    let xs: Vec<Cx<T>> = (0..n_roots).map(|q| frame.x(q, u)).collect();
    let xe: Vec<f64> = (0..n_roots)
        .map(|q| u_r * frame.x_err(q, u, xs[q]))
        .collect();
    // alpha prod_{P} (X + u r eta)
    let mut fac = Series::constant(len, Cx::real(k.alpha));
    for &q in pset {
        fac.mul_linear(xs[q], ur, xe[q]);
    }
    for (i, own) in k.term_roots.iter().enumerate() {
        let mut term = k.numerator_series(i, frame.centre, u, ur, len);
        for &q in pset {
            if k.term_of[q] != i {
                term.mul_linear(xs[q], ur, xe[q]);
            }
        }
        for &q in own {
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
    if mult == 1 { Ok(fac) } else { fac.pow(mult) }
}

/// F(s) of the group (docs/model.md, "Analytic solutions" 2.2): W(s) Z_0(s)
/// times prod_{p in group} (s - p)^{ord p}, analytic near the centre, as
/// its Taylor series in eta of length `len` (the product of every speed's
/// [`pass_factor`], then the profile's factor). For a simple, isolated
/// pole (`len` 1) the scalar product of [`scalar_product`] (docs/model.md,
/// "Analytic solutions" 2.1).
fn analytic_factor<T: Real>(
    p: &Problem,
    k: &Consts<T>,
    frame: &Frame<'_, T>,
    members: &Members<T>,
    len: usize,
    r: T,
) -> Result<Series<T>> {
    let mut f = Series::constant(len, Cx::one());
    f.err[0] = 0.0;
    if len == 1 {
        let (v, rel, e2) = scalar_product(p, k, &members.in_group, frame)?;
        f.c[0] = v;
        f.err[0] = rel * v.abs_f64();
        f.e2 = e2;
    } else {
        for (j, &(_, mult)) in p.speeds.iter().enumerate() {
            let fm = pass_factor(k, frame, &members.in_group[j], j, mult, len, r)?;
            f = f.mul(&fm);
            f.normalise()?;
        }
    }
    profile_factor(&mut f, p, k, frame.centre, r, members.profile_in);
    f.normalise()?;
    Ok(f)
}

/// Multiplies `f` by the unit profile's Z_0(s) (1, 1/s or b / (s^2 + b^2))
/// with its in-group poles divided out.
fn profile_factor<T: Real>(
    f: &mut Series<T>,
    p: &Problem,
    k: &Consts<T>,
    centre: Cx<T>,
    r: T,
    profile_in: [bool; 2],
) {
    let u_r = T::UNIT_ROUNDOFF;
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
}

/// eta_0..eta_extra, the complete homogeneous symmetric sums of the scaled
/// offsets delta_p / r (with multiplicity), from the power sums
/// S_k = sum_p ord_p (delta_p / r)^k: eta_0 = 1, eta_k = (1/k) sum_{i=1..k}
/// S_i eta_{k-i} (docs/model.md, "Analytic solutions" 2.2). Also returns
/// the same sums of |delta_p / r|, which bound |eta_j| and its error (times
/// a few round-offs per operation).
fn symmetric_sums<T: Real>(deltas: &[(Cx<T>, usize)], extra: usize) -> (Vec<Cx<T>>, Vec<f64>) {
    let one = T::of(1.0);
    let mut eta = vec![Cx::<T>::zero(); extra + 1];
    let mut eta_abs = vec![0.0f64; extra + 1];
    eta[0] = Cx::one();
    eta_abs[0] = 1.0;
    if extra > 0 {
        let mut ps = vec![Cx::<T>::zero(); extra + 1];
        let mut ps_abs = vec![0.0f64; extra + 1];
        for &(d, o) in deltas {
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
    (eta, eta_abs)
}

/// The coefficients of the group's polynomial in r t,
/// Q_i = sum_{j=0..J} eta_j e_{m-1+j-i} (i = 0..len-1, e_l the Taylor
/// coefficients of F), with their error bounds, |Q_i|, and the truncation
/// term (the last included j-term, J > 0 only).
struct Coefficients<T> {
    q: Vec<Cx<T>>,
    q_err: Vec<f64>,
    q_abs: Vec<f64>,
    tail: Vec<f64>,
}

impl<T: Real> Coefficients<T> {
    fn new(f: &Series<T>, eta: &[Cx<T>], eta_abs: &[f64], m: usize) -> Self {
        let u_r = T::UNIT_ROUNDOFF;
        let len = f.c.len();
        let extra = eta.len() - 1;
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
        Coefficients {
            q,
            q_err,
            q_abs,
            tail,
        }
    }

    /// Folds the overall scale 2^e2 into the coefficients where they stay
    /// well inside the range (exact: a power of two), so evaluation needs
    /// no rescaling. Returns the scale left over (0 when folded).
    fn fold_scale(&mut self, e2: i64) -> i64 {
        let qmax = self
            .q_abs
            .iter()
            .zip(&self.q_err)
            .fold(0.0f64, |a, (x, y)| a.max(x + y));
        if qmax > 0.0 && (-800..=800).contains(&(e2 + exponent_of(qmax))) && e2.abs() < 1000 {
            for i in 0..self.q.len() {
                self.q[i] = self.q[i].ldexp(e2);
                self.q_err[i] = self.q_err[i].ldexp(e2);
                self.q_abs[i] = self.q_abs[i].ldexp(e2);
                self.tail[i] = self.tail[i].ldexp(e2);
            }
            0
        } else {
            e2
        }
    }
}

/// Builds the group's polynomial in t: the sum of its residues of
/// W(s) Z_0(s) e^{st} (eq (14)-(29); docs/model.md, "Analytic solutions"
/// 2.2) as e^{ct} r^{1-m} sum_i (r t)^i / i! Q_i.
pub(crate) fn build_group<T: Real>(p: &Problem, k: &Consts<T>, g: &Group) -> Result<GroupPoly<T>> {
    let frame = Frame::new(p, k, g);
    let centre = frame.centre;
    let (r_f, r_log2) = scale_radius(g, centre);
    let r = T::of(1.0).ldexp(r_log2);
    let members = Members::new(p, k, &frame, g, r);
    let m = members.order();
    let extra = extra_terms(m, members.spread(), centre, r_f)?;
    let len = m + extra;
    let f = analytic_factor(p, k, &frame, &members, len, r)?;
    let (eta, eta_abs) = symmetric_sums(&members.deltas, extra);
    let mut coefficients = Coefficients::new(&f, &eta, &eta_abs, m);
    let e2 = coefficients.fold_scale(f.e2 + r_log2 * (1 - m as i64));
    let Coefficients {
        q,
        q_err,
        q_abs,
        tail,
    } = coefficients;
    Ok(GroupPoly {
        centre,
        r,
        q,
        q_err,
        q_abs,
        tail,
        e2,
        kappa: 8.0 + 4.0 * (len as f64).sqrt(),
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

/// A(c; u) = alpha - sum_i K_b N_i(u c) / prod_{q of term i} X_q at the
/// centre c, for a speed with no pole in the group, and the bound of its
/// absolute error (the round-offs of each term, relative, times its
/// modulus; the numerator's error where it has an s term).
fn factor_outside<T: Real>(k: &Consts<T>, frame: &Frame<'_, T>, u: T) -> (Cx<T>, f64) {
    let u_r = T::UNIT_ROUNDOFF;
    let mut fac = Cx::real(k.alpha);
    let mut ferr = u_r * k.alpha.abs().to_f64();
    for (i, own) in k.term_roots.iter().enumerate() {
        let x0 = frame.x(own[0], u);
        let mut d = x0;
        let mut xe = frame.x_err(own[0], u, x0);
        for &q in &own[1..] {
            let xq = frame.x(q, u);
            d = d * xq;
            xe += frame.x_err(q, u, xq);
        }
        let rel = u_r * (xe + 4.0 * own.len() as f64);
        let (g0, g1) = k.numerator[i];
        let (t, numerator_err) = if g1 == T::of(0.0) {
            (d.recip().scale(g0), 0.0)
        } else {
            let (n0, e0) = k.numerator_at(i, frame.centre, u);
            let inv = d.recip();
            (inv * n0, e0 * inv.abs_f64())
        };
        fac = fac - t;
        ferr += rel * t.abs_f64() + u_r * fac.abs_f64();
        if numerator_err > 0.0 {
            ferr += numerator_err;
        }
    }
    (fac, ferr)
}

/// A(s; u) prod_{q in P} (u s - q) / u^|P| at the centre (the scalar form
/// of [`pass_factor`]) for a speed whose roots `pset` have poles in the
/// group, and the bound of its absolute error.
fn factor_inside<T: Real>(
    k: &Consts<T>,
    frame: &Frame<'_, T>,
    pset: &[usize],
    u: T,
) -> (Cx<T>, f64) {
    let u_r = T::UNIT_ROUNDOFF;
    let one = T::of(1.0);
    let n_roots = k.roots.len();
    let xs: Vec<Cx<T>> = (0..n_roots).map(|q| frame.x(q, u)).collect();
    let xe: Vec<f64> = (0..n_roots).map(|q| frame.x_err(q, u, xs[q])).collect();
    let mut a = Cx::real(k.alpha);
    let mut arel = u_r;
    for &q in pset {
        a = a * xs[q];
        arel += u_r * (4.0 + xe[q]);
    }
    let mut fac = a;
    let mut ferr = arel * a.abs_f64();
    for (i, own) in k.term_roots.iter().enumerate() {
        let (g0, g1) = k.numerator[i];
        // t = K_b N_i(u c) times the other factors; `scale` is the modulus
        // of those factors, which multiplies the numerator's own error.
        let (mut t, mut scale, numerator_err) = if g1 == T::of(0.0) {
            (Cx::real(g0), 1.0, 0.0)
        } else {
            let (n0, e0) = k.numerator_at(i, frame.centre, u);
            (n0, 1.0, e0)
        };
        let mut trel = 4.0 * u_r;
        for &q in pset {
            if k.term_of[q] != i {
                t = t * xs[q];
                scale *= xs[q].abs_f64();
                trel += u_r * (4.0 + xe[q]);
            }
        }
        for &q in own {
            if !pset.contains(&q) {
                t = t / xs[q];
                scale /= xs[q].abs_f64();
                trel += u_r * (8.0 + xe[q]);
            }
        }
        fac = fac - t;
        ferr += trel * t.abs_f64() + u_r * fac.abs_f64();
        if numerator_err > 0.0 {
            ferr += numerator_err * scale;
        }
    }
    let mut upow = one;
    for _ in 0..pset.len() {
        upow = upow * u;
    }
    let fac = fac.scale(one / upow);
    let ferr = ferr / upow.to_f64().abs() + u_r * (pset.len() as f64 + 2.0) * fac.abs_f64();
    (fac, ferr)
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
    frame: &Frame<'_, T>,
) -> Result<(Cx<T>, f64, i64)> {
    let u_r = T::UNIT_ROUNDOFF;
    let mut v = Cx::<T>::one();
    let mut e2 = 0i64;
    let mut rel_sq = 0.0f64;
    for (j, &(_, mult)) in p.speeds.iter().enumerate() {
        let u = k.speeds[j];
        let pset = &in_group[j];
        // The factor and the bound of its absolute error.
        let (fac, ferr) = if pset.is_empty() {
            factor_outside(k, frame, u)
        } else {
            factor_inside(k, frame, pset, u)
        };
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

/// Round-offs (units of the working precision, relative to |Q_0 e^{ct}|)
/// that [`GroupPoly::eval_simple_from`] adds to [`GroupPoly::eval`]'s
/// bound: a second e^z (about 3: e^x, sin, cos and their product), the
/// product anchor x step (3, sqrt 5 rounded up) and the correction factor
/// and its product (4).
pub(crate) const CHAINED_ROUNDOFFS: f64 = 10.0;

impl<T: Real> GroupPoly<T> {
    /// Whether the group is one simple pole (its value Q_0 e^{ct} w).
    pub fn is_simple(&self) -> bool {
        self.q.len() == 1 && self.e2 == 0
    }

    /// The constants of a simple pole's term, as
    /// [`GroupPoly::eval_simple_from`] uses them (`None` for a group that
    /// is not one simple pole): for the chunked sums, which evaluate the
    /// same operations many points at a time.
    pub fn simple_term(&self) -> Option<SimpleTerm<T>> {
        self.is_simple().then(|| SimpleTerm {
            centre: self.centre,
            q: self.q[0],
            q_err: self.q_err[0],
            q_abs: self.q_abs[0],
            tail: self.tail[0],
            kappa: self.kappa,
            centre_abs: self.centre_abs,
            weight: self.weight,
        })
    }

    /// e^{ct} (t in the working precision, 1/s x s) and its modulus, as
    /// [`GroupPoly::eval`] forms it.
    pub fn exponential(&self, tt: T) -> (Cx<T>, f64) {
        let base = Cx::new(self.centre.re * tt, self.centre.im * tt).exp();
        (base, base.abs_f64())
    }

    /// A simple pole's contribution at t = t_a + tau + d (`tt`, s) from
    /// `anchor` = e^{c t_a} and `step` = e^{c tau} (each with its modulus,
    /// [`GroupPoly::exponential`]) and the small remainder `d` (s):
    /// e^{ct} = e^{c t_a} e^{c tau} (1 + w + w^2 / 2), w = c d, with
    /// [`GroupPoly::eval`]'s bound at t plus [`CHAINED_ROUNDOFFS`] and the
    /// truncation |w|^3 (|w| <= 1: |w|^3 / 6 e^{|w|} < |w|^3).
    ///
    /// The arguments' round-offs add: c t_a and c tau round by u |c| t_a
    /// and u |c| tau, t_a by 2 u t_a, so together as the 4 u |c| t of
    /// `eval` (t_a + tau = t to the rounding of the tiny d).
    #[cfg_attr(not(test), allow(dead_code))]
    pub fn eval_simple_from(
        &self,
        anchor: (Cx<T>, f64),
        step: (Cx<T>, f64),
        d: T,
        tt: T,
    ) -> (T, f64) {
        let t = tt.to_f64();
        let w = Cx::new(self.centre.re * d, self.centre.im * d);
        let correction = Cx::real(T::of(1.0)) + w + (w * w).scale(T::of(0.5));
        let base = anchor.0 * step.0 * correction;
        let val = (base * self.q[0]).re * T::of(self.weight);
        // |w| <= |c| |d| (no root).
        let wa = self.centre_abs * d.abs().to_f64();
        let mag = anchor.1 * step.1 * (1.0 + wa + wa * wa);
        let round = self.q_err[0]
            + T::UNIT_ROUNDOFF
                * (self.kappa + 4.0 * self.centre_abs * t + CHAINED_ROUNDOFFS)
                * self.q_abs[0];
        let truncation = wa * wa * wa * self.q_abs[0];
        (val, (round + self.tail[0] + truncation) * mag * self.weight)
    }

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
