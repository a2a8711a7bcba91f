//! The expected growth rate under a distribution of pass speeds,
//! eq (12)-(13) and (33)-(37), with the paper's transcription errors
//! corrected (docs/model.md, "Growth under speed distributions"):
//!
//! ```text
//! E[f(x)] = int f(x) p(x) dx                                            eq (12)
//! ln|Z_n / Z_0 (i w)| ~ n E[ ln|A(i w; x)| ]        (eq 13 with its factor n)
//! g(w) = exp( E[ ln|A(i w; x)| ] )               per-pass gain at frequency w
//! ||Z_n / Z_{n-1}||_inf = max_w g(w)                                    eq (33)
//! G_r = max_w g(w) - 1                                                  eq (34)
//! |Z_n / Z_0| grows like (1 + G_r)^n                                    eq (35)
//! ```
//!
//! A(i w; x) is the exact multi-mode pass transfer function of eq (8) (the
//! paper's independent-mode form, eq (11)/(13), is kept as
//! [`ModeCoupling::Independent`]). w is the angular frequency at mean
//! speed (rad/s); the wavelength is 2 pi V / w.
//!
//! * [`expected_log_gain`]: E[ln|A(i w; x)|] by a pole-aware adaptive
//!   Gauss-Kronrod quadrature with a stated error bound (docs/model.md,
//!   "Quadrature and its error").
//! * [`growth_rate`]: G_r, the peak frequency and wavelength, by a global
//!   search over w and Brent refinement (docs/model.md, "Global peak
//!   search").
//! * [`grind_interval_factor`]: f = ln(1 + G_r(constant)) / ln(1 + G_r) (fig 13).
//! * [`accelerated_wear_error`]: the paper's eq (36) and the exact error of
//!   the accelerated-wear shortcut.
//! * [`sweep()`]: G_r against std, variance or 95 % width (figs 9, 11-13).
//! * [`linear_limit_amplitude`]: the corrugation amplitude at which the
//!   linearised contact force touches zero, where the linear model ends.
//!
//! Accuracy: every G_r comes with `error_estimate`, an upper bound on the
//! quadrature error at the peak (the summed |K15 - G7| of the panels,
//! which bounds the Gauss rule and so, conservatively, the Kronrod value we
//! use). The quadrature targets an absolute error of [`GrowthOptions::tolerance`]
//! times the largest one-pass |ln|A|| near a resonance; with the default
//! 1e-11 this is at least 1e-8 relative to G_r for speed spreads up to
//! 100 times the smallest damping ratio. A result that cannot meet its
//! tolerance is refused with [`Error::Accuracy`].

pub mod build;
pub mod damping;
pub mod fitted;
pub mod limit;
pub(crate) mod peak;
pub(crate) mod quadrature;
pub mod receptance;
pub mod report;
pub mod request;
pub mod response;
pub mod source;
pub mod sweep;
pub mod track_report;
pub mod train;

use crate::numeric::par;
use num_complex::Complex64;

use crate::error::{Error, Result, require_finite, require_positive};
use crate::modal::ModalModel;
use crate::numeric::maximize::{Maximum, maximize};
use crate::pass::PassTransfer;
use crate::speed::SpeedDistribution;

pub use limit::{LinearLimit, linear_limit_amplitude, linear_limit_over};
pub use sweep::{SpreadMeasure, Sweep, damping_study, sweep, sweep_at};

use peak::SearchGeometry;
use quadrature::{Estimate, MeshHints, gauss7, initial_mesh, integrate, neumaier_sum};

/// A normal pdf is integrated over mean -+ this many standard deviations;
/// the mass left out is 2 Phi(-8.5) = 1.9e-17.
pub const NORMAL_TAIL_SIGMAS: f64 = 8.5;

/// Brent's tolerance on the peak location in nu = ln w. ln g is flat to
/// second order at its maximum, ln g'' ~ ln g / zeta^2, so a location error
/// of 1e-8 costs ~ (1e-8 / zeta)^2 / 2 ~ 1e-11 of G_r for zeta >= 0.002.
pub const BRENT_TOLERANCE: f64 = 1e-8;

/// Longest panel under a normal pdf, in standard deviations. On a panel of
/// half-length 0.75 sigma the Gaussian grows at most e^4.4 inside the
/// Bernstein ellipse rho = 8, so the 7-point Gauss rule errs by about
/// 77 (64/15) 8^-14 / 63 ~ 1e-12 of the panel's scale (and K15 far less).
pub const NORMAL_PANEL_SIGMAS: f64 = 1.5;

/// How the modes enter the one-pass gain ln|A(i w; x)|.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ModeCoupling {
    /// The exact multi-mode A of eq (8), all modes summed inside A.
    #[default]
    Exact,
    /// The paper's independent-mode approximation, eq (11) and (13):
    /// [`PassTransfer::log_gain_independent`]. Equal to the exact form for
    /// one mode and to first order in K_b.
    Independent,
}

/// Options of the growth analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrowthOptions {
    /// Exact or independent-mode gain.
    pub coupling: ModeCoupling,
    /// Target absolute error of E[ln|A|], relative to the largest one-pass
    /// |ln|A|| of the model near a resonance (a max-norm). Default 1e-11.
    pub tolerance: f64,
}

impl Default for GrowthOptions {
    fn default() -> Self {
        GrowthOptions {
            coupling: ModeCoupling::Exact,
            tolerance: 1e-11,
        }
    }
}

impl GrowthOptions {
    /// Checks the options.
    pub fn validate(&self) -> Result<()> {
        require_positive("tolerance", self.tolerance)?;
        if self.tolerance > 1e-3 {
            return Err(Error::invalid(
                "tolerance",
                self.tolerance,
                "must be <= 1e-3 (relative to the resonant one-pass gain)",
            ));
        }
        Ok(())
    }
}

/// E[ln|A(i w; x)|] with its error bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogGainEstimate {
    /// E[ln|A(i w; x)|] = ln g(w), per pass.
    pub value: f64,
    /// Upper bound on the absolute error of `value`.
    pub error: f64,
    /// Evaluations of ln|A| spent.
    pub evaluations: usize,
}

/// One mode's resonance as seen by the quadrature.
#[derive(Debug, Clone, Copy)]
struct Resonance {
    /// sqrt(|s1 s2|) = w_i, rad/s.
    omega: f64,
    /// zeta_i.
    zeta: f64,
}

/// The speed average of ln|A(i w; x)| for one transfer function and
/// distribution, with everything that does not depend on w precomputed.
struct Averager<'a> {
    tf: &'a PassTransfer,
    dist: &'a SpeedDistribution,
    coupling: ModeCoupling,
    /// The poles s_p of A(s; 1), 1/s.
    poles: Vec<Complex64>,
    resonances: Vec<Resonance>,
    /// Absolute tolerance of E[ln|A|].
    abs_tol: f64,
    /// Integration interval and mesh hints except the singularities.
    lo: f64,
    hi: f64,
    breakpoints: Vec<f64>,
    max_panel: f64,
    /// Bound on the contribution of the pdf's mass outside [lo, hi].
    tail_error: f64,
}

impl<'a> Averager<'a> {
    fn new(
        tf: &'a PassTransfer,
        dist: &'a SpeedDistribution,
        opts: &GrowthOptions,
    ) -> Result<Self> {
        opts.validate()?;
        dist.validate()?;
        let poles = tf.poles(1.0);
        let resonances: Vec<Resonance> = poles
            .chunks(2)
            .map(|p| {
                let omega = (p[0] * p[1]).norm().sqrt();
                let zeta = -(p[0] + p[1]).re / (2.0 * omega);
                Resonance { omega, zeta }
            })
            .collect();
        // Max-norm scale of the one-pass gain: |w| at each resonance.
        let scale = resonances
            .iter()
            .map(|r| tf.increment_at(r.omega, 1.0).norm())
            .fold(tf.wear_gain().abs(), f64::max);
        let abs_tol = opts.tolerance * scale.max(f64::MIN_POSITIVE);
        let (lo, hi, breakpoints, max_panel, tail_mass) = Self::interval(dist);
        // |ln|A|| is at most about the max-norm scale of |w| (|w| << 1);
        // bound the lost tail's contribution by mass x 2 scale.
        let tail_error = tail_mass * 2.0 * scale;
        Ok(Averager {
            tf,
            dist,
            coupling: opts.coupling,
            poles,
            resonances,
            abs_tol,
            lo,
            hi,
            breakpoints,
            max_panel,
            tail_error,
        })
    }

    /// The integration interval [lo, hi] of the speed ratio x, the mesh
    /// breakpoints, the largest panel width and the pdf's mass left outside
    /// [lo, hi] (the normal tails beyond `NORMAL_TAIL_SIGMAS` standard
    /// deviations; none for bounded supports).
    fn interval(dist: &SpeedDistribution) -> (f64, f64, Vec<f64>, f64, f64) {
        // Mass of the pdf left outside the integration interval.
        let normal_tails = 2.0 * crate::speed::phi_cdf(-NORMAL_TAIL_SIGMAS);
        match dist {
            SpeedDistribution::Normal { std } => {
                // ln|A(i w; x)| is even in x (D_i(-x) = conj D_i(x)), so the
                // tail below x = 0 is folded onto [0, ...] (see `continuous`).
                let t = NORMAL_TAIL_SIGMAS * std;
                (
                    (1.0 - t).max(0.0),
                    1.0 + t,
                    vec![1.0],
                    NORMAL_PANEL_SIGMAS * std,
                    normal_tails,
                )
            }
            SpeedDistribution::TruncatedNormal {
                center,
                std,
                lower,
                upper,
            } => {
                let t = NORMAL_TAIL_SIGMAS * std;
                let (mut lo, mut hi) = (lower.max(center - t), upper.min(center + t));
                if hi <= lo {
                    (lo, hi) = (*lower, *upper);
                }
                let kept = dist.cdf(hi) - dist.cdf(lo);
                (
                    lo,
                    hi,
                    vec![*center],
                    NORMAL_PANEL_SIGMAS * std,
                    (1.0 - kept).max(0.0),
                )
            }
            SpeedDistribution::Uniform { lower, upper } => {
                (*lower, *upper, Vec::new(), f64::INFINITY, 0.0)
            }
            SpeedDistribution::Triangular { lower, mode, upper } => {
                (*lower, *upper, vec![*mode], f64::INFINITY, 0.0)
            }
            SpeedDistribution::Constant | SpeedDistribution::Empirical { .. } => {
                (1.0, 1.0, Vec::new(), f64::INFINITY, 0.0)
            }
        }
    }

    fn one_pass(&self, omega: f64, x: f64) -> f64 {
        match self.coupling {
            ModeCoupling::Exact => self.tf.log_gain(omega, x),
            ModeCoupling::Independent => self.tf.log_gain_independent(omega, x),
        }
    }

    /// E[ln|A(i omega; x)|] to full accuracy with its error bound.
    fn eval(&self, omega: f64) -> Result<LogGainEstimate> {
        self.eval_with(omega, false)
    }

    /// The frequency scan's cheaper value: the 7-point Gauss rule on the
    /// initial mesh, no refinement; `error` is NaN (not estimated).
    fn scan(&self, omega: f64) -> Result<LogGainEstimate> {
        self.eval_with(omega, true)
    }

    fn quad<F: Fn(f64) -> f64>(&self, f: &F, mesh: &[(f64, f64)], scan: bool) -> Estimate {
        if scan {
            Estimate {
                value: gauss7(f, mesh),
                error: f64::NAN,
                evaluations: 7 * mesh.len(),
                converged: true,
            }
        } else {
            integrate(f, mesh, self.abs_tol)
        }
    }

    fn eval_with(&self, omega: f64, scan: bool) -> Result<LogGainEstimate> {
        let est = match self.dist {
            SpeedDistribution::Constant => {
                let v = self.one_pass(omega, 1.0);
                Estimate {
                    value: v,
                    error: 2.0 * f64::EPSILON * v.abs(),
                    evaluations: 1,
                    converged: true,
                }
            }
            SpeedDistribution::Empirical { ratios } => {
                let n = ratios.len() as f64;
                let mut abs_sum = 0.0;
                let value = neumaier_sum(ratios.iter().map(|&x| {
                    let v = self.one_pass(omega, x);
                    abs_sum += v.abs();
                    v
                })) / n;
                Estimate {
                    value,
                    error: 4.0 * f64::EPSILON * abs_sum / n,
                    evaluations: ratios.len(),
                    converged: true,
                }
            }
            _ => self.continuous(omega, scan)?,
        };
        Ok(LogGainEstimate {
            value: est.value,
            error: est.error + self.tail_error,
            evaluations: est.evaluations,
        })
    }

    /// E[ln|A(i omega; x)|] = int ln|A(i omega; x)| p(x) dx over [lo, hi] for
    /// a continuous speed distribution, on a mesh refined at the poles
    /// x = -i s_p / omega; an `Error::Accuracy` if the adaptive quadrature
    /// does not reach `abs_tol`.
    fn continuous(&self, omega: f64, scan: bool) -> Result<Estimate> {
        let singularities: Vec<Complex64> = self
            .poles
            .iter()
            .map(|&p| Complex64::new(0.0, -1.0) * p / omega)
            .collect();
        let hints = MeshHints {
            breakpoints: self.breakpoints.clone(),
            singularities,
            max_panel: self.max_panel,
        };
        let mesh = initial_mesh(self.lo, self.hi, &hints);
        let est = match self.dist {
            SpeedDistribution::Normal { std } => {
                let c = 1.0 / (std * (std::f64::consts::TAU).sqrt());
                let inv = 1.0 / std;
                if self.lo == 0.0 {
                    // Fold the tail below 0: p(x) + p(-x) on x >= 0.
                    let f = |x: f64| {
                        let (z, zm) = ((x - 1.0) * inv, (x + 1.0) * inv);
                        self.one_pass(omega, x)
                            * c
                            * ((-0.5 * z * z).exp() + (-0.5 * zm * zm).exp())
                    };
                    self.quad(&f, &mesh, scan)
                } else {
                    let f = |x: f64| {
                        let z = (x - 1.0) * inv;
                        self.one_pass(omega, x) * c * (-0.5 * z * z).exp()
                    };
                    self.quad(&f, &mesh, scan)
                }
            }
            SpeedDistribution::Uniform { lower, upper } => {
                let c = 1.0 / (upper - lower);
                let f = |x: f64| self.one_pass(omega, x) * c;
                self.quad(&f, &mesh, scan)
            }
            d => {
                let f = |x: f64| self.one_pass(omega, x) * d.pdf(x).unwrap_or(0.0);
                self.quad(&f, &mesh, scan)
            }
        };
        if !est.converged {
            return Err(Error::Accuracy {
                reason: format!(
                    "speed average at {:.6} Hz: quadrature error bound {:e} exceeds the tolerance {:e} after {} evaluations",
                    omega / std::f64::consts::TAU,
                    est.error,
                    self.abs_tol,
                    est.evaluations
                ),
            });
        }
        Ok(est)
    }

    /// A rigorous upper bound on E[ln|A(i omega; x)|] (either coupling).
    /// With w = K_b (1 - sum_i K_ci / D_i), ln|1 + w| <= Re w + |w|^2 / 2 and
    /// |Re(1 / D_i)| = |Re D_i| / |D_i|^2 <= min(1 / (2 g_i), 1 / r_i), where
    /// g_i = 2 zeta_i w_i x_lo w bounds Im D_i from below and r_i = |w_i^2 -
    /// x_c^2 w^2| bounds |Re D_i| from below over the support (x_c the support
    /// point nearest the resonance w_i / w). So
    /// ln|A| <= |K_b| (1 + sum_i K_ci min(1/(2 g_i), 1/r_i)) / (1 - |K_b|)
    ///        + (|K_b| (1 + sum_i K_ci / max(g_i, r_i)) / (1 - |K_b|))^2 / 2,
    /// which also bounds the independent-mode form term by term; plus the
    /// bound on the pdf's truncated tails.
    fn upper_bound(&self, omega: f64, force_gains: &[f64]) -> f64 {
        let (x_lo, x_hi) = match self.dist {
            SpeedDistribution::Constant | SpeedDistribution::Empirical { .. } => {
                self.dist.support()
            }
            _ => (self.lo, self.hi),
        };
        let kb = self.tf.wear_gain().abs();
        let (mut re_sum, mut abs_sum) = (0.0, 0.0);
        for (r, &k) in self.resonances.iter().zip(force_gains) {
            let xc = (r.omega / omega).clamp(x_lo, x_hi);
            let detune = (r.omega * r.omega - xc * xc * omega * omega).abs();
            let damp = 2.0 * r.zeta * r.omega * x_lo * omega;
            re_sum += k * (0.5 / damp).min(1.0 / detune);
            abs_sum += k / detune.max(damp);
        }
        let first = kb * (1.0 + re_sum) / (1.0 - kb);
        let w_abs = kb * (1.0 + abs_sum) / (1.0 - kb);
        first + 0.5 * w_abs * w_abs + self.tail_error
    }

    /// The narrowest resonance, min_i zeta_i (each capped at 1, as in the
    /// search geometry): the width in nu = ln w of the sharpest feature.
    fn narrowest_width(&self) -> f64 {
        self.resonances
            .iter()
            .map(|r| r.zeta.min(1.0))
            .fold(f64::INFINITY, f64::min)
    }

    /// The search geometry of [`peak`].
    fn geometry(&self) -> SearchGeometry {
        let modes = self
            .resonances
            .iter()
            .map(|r| (r.omega.ln(), r.zeta.min(1.0)))
            .collect();
        let (mut special, floor, support) = match self.dist {
            SpeedDistribution::Constant => (vec![0.0], 0.0, (1.0, 1.0)),
            SpeedDistribution::Normal { std } => (vec![0.0], *std, (self.lo, self.hi)),
            SpeedDistribution::TruncatedNormal {
                center,
                lower,
                upper,
                ..
            } => (
                vec![lower.ln(), upper.ln(), center.ln()],
                0.0,
                (self.lo, self.hi),
            ),
            SpeedDistribution::Uniform { lower, upper } => {
                (vec![lower.ln(), upper.ln()], 0.0, (self.lo, self.hi))
            }
            SpeedDistribution::Triangular { lower, mode, upper } => (
                vec![lower.ln(), mode.ln(), upper.ln()],
                0.0,
                (self.lo, self.hi),
            ),
            SpeedDistribution::Empirical { ratios } => {
                let s: Vec<f64> = ratios.iter().map(|x| x.ln()).collect();
                let (lo, hi) = self.dist.support();
                (s, 0.0, (lo, hi))
            }
        };
        special.sort_by(f64::total_cmp);
        special.dedup();
        let lo = if support.0 > 0.0 {
            support.0.ln()
        } else {
            // The normal's lower tail reaches x = 0: search down to the
            // lowest speed ratio with any mass, 1e-3.
            1e-3f64.ln()
        };
        SearchGeometry {
            modes,
            special_ln_x: special,
            floor,
            ln_support: (lo, support.1.max(support.0).ln()),
        }
    }
}

/// Grid points are scanned in chunks of this many, highest bound first.
const SCAN_CHUNK: usize = 8;

/// Scans the grid in decreasing order of the upper bound, in fixed chunks
/// (so the result is independent of the thread count), skipping every
/// point whose bound is below 0.9 of the best value found so far: such a
/// point can neither be the maximum nor, by the grid-resolution argument of
/// [`peak`] (a grid value within ~2 % of any peak's top), stand next to a
/// higher one. Skipped points are `None`.
fn scan_pruned(
    avg: &Averager<'_>,
    grid: &[f64],
    bounds: &[f64],
) -> Result<Vec<Option<LogGainEstimate>>> {
    let mut order: Vec<usize> = (0..grid.len()).collect();
    order.sort_by(|&a, &b| bounds[b].total_cmp(&bounds[a]).then(a.cmp(&b)));
    let mut out: Vec<Option<LogGainEstimate>> = vec![None; grid.len()];
    let mut best = f64::NEG_INFINITY;
    for chunk in order.chunks(SCAN_CHUNK) {
        if best > 0.0 && bounds[chunk[0]] < 0.9 * best {
            break;
        }
        let vals: Vec<LogGainEstimate> =
            par::try_map(chunk.len(), &|j| avg.scan(grid[chunk[j]].exp()))?;
        for (&k, v) in chunk.iter().zip(vals) {
            best = best.max(v.value);
            out[k] = Some(v);
        }
    }
    Ok(out)
}

/// E[ln|A(i w; x)|] = ln g(w) over the speed distribution (eq 12-13), exact
/// in all modes; `omega` is the angular frequency at mean speed, rad/s.
///
/// Returns NaN where [`expected_log_gain_with`] would return an error (an
/// invalid distribution or a quadrature that cannot meet its tolerance);
/// use that function for the error bound.
///
/// # Example
///
/// At its peak, 317.8 Hz, a normal spread of 5 % std gives the example
/// model ln g = ln(1 + G_r) with G_r = 1.495e-6 (docs/model.md, "Results on
/// the Table-1-like example model"); at constant speed the average is the
/// one-pass gain itself.
///
/// ```
/// use corrugation::{ModalModel, PassTransfer};
/// use corrugation::growth::expected_log_gain;
/// use corrugation::speed::{Family, SpeedDistribution, Spread};
///
/// let tf = PassTransfer::new(&ModalModel::example(2e-7));
/// let normal = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05))?;
/// let omega = std::f64::consts::TAU * 317.8;
/// let ln_g = expected_log_gain(&tf, &normal, omega);
/// assert!((ln_g.exp_m1() / 1.495e-6 - 1.0).abs() < 5e-4);
/// let constant = expected_log_gain(&tf, &SpeedDistribution::Constant, omega);
/// assert_eq!(constant, tf.log_gain(omega, 1.0));
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn expected_log_gain(tf: &PassTransfer, dist: &SpeedDistribution, omega: f64) -> f64 {
    expected_log_gain_with(tf, dist, omega, &GrowthOptions::default())
        .map(|e| e.value)
        .unwrap_or(f64::NAN)
}

/// E[ln|A(i w; x)|] with its error bound and the chosen mode coupling.
/// Constant speed gives ln|A(i w; 1)|, an empirical distribution the exact
/// average over its atoms (compensated sum).
pub fn expected_log_gain_with(
    tf: &PassTransfer,
    dist: &SpeedDistribution,
    omega: f64,
    opts: &GrowthOptions,
) -> Result<LogGainEstimate> {
    require_positive("omega", omega)?;
    Averager::new(tf, dist, opts)?.eval(omega)
}

/// The expected growth rate under a speed distribution, eq (33)-(34).
#[derive(Debug, Clone, PartialEq)]
pub struct GrowthResult {
    /// G_r = max_w g(w) - 1 per pass of the model as given, eq (34).
    pub growth_rate: f64,
    /// ln g at the peak, = ln(1 + G_r) (kept exact: G_r = expm1 of it).
    pub log_gain_peak: f64,
    /// Angular frequency of the peak at mean speed, rad/s.
    pub peak_angular_frequency: f64,
    /// Frequency of the peak at mean speed, Hz.
    pub peak_frequency_hz: f64,
    /// Corrugation wavelength of the peak, V / f, m.
    pub peak_wavelength_m: f64,
    /// Upper bound on the absolute error of `growth_rate`.
    pub error_estimate: f64,
    /// Real passes per model pass (the model's `wear_acceleration`).
    pub wear_acceleration: f64,
    /// G_r per real pass, expm1(ln g / F); equal to `growth_rate` when F = 1.
    pub growth_rate_per_real_pass: f64,
    /// Standard deviation of the speed ratio.
    pub std: f64,
    /// Variance of the speed ratio, eq (37).
    pub variance: f64,
    /// Width of the central interval holding 95 % of passes.
    pub width95: f64,
    /// Mode coupling used.
    pub coupling: ModeCoupling,
    /// Frequencies on the global search grid.
    pub search_points: usize,
    /// Evaluations of ln|A| spent in all.
    pub evaluations: usize,
    /// True only where nothing grows (G_r <= 0) and ln g has no interior
    /// maximum: G_r is then the supremum, the limit at w -> 0 or infinity,
    /// and the peak fields give the end of the search band it is nearest.
    pub peak_at_search_edge: bool,
}

/// G_r for a model and a speed distribution (eq 33-34): the global maximum
/// over frequency of g(w) = exp(E[ln|A(i w; x)|]).
///
/// The search covers every resonance band with a grid whose step is a third
/// of the narrowest feature the model and the pdf can make there (skipping
/// points where a rigorous upper bound on ln g is below 0.9 of the best
/// found), then refines the best local maxima by Brent's method to
/// [`BRENT_TOLERANCE`] in ln w (docs/model.md, "Global peak search"). Fails
/// with [`Error::Accuracy`] if a positive maximum is at the edge of the
/// searched range or the quadrature cannot meet its tolerance; a model in
/// which nothing grows anywhere gets its supremum (<= 0) with
/// [`GrowthResult::peak_at_search_edge`] set. A fitted model (the section
/// form) has no modes to seed this search: it is searched over the part of
/// its band every speed ratio keeps inside the band, refused where there is
/// none ([`fitted`]).
///
/// # Example
///
/// The preset Table 1 model (real passes, K_b = 1.985e-7) at constant
/// speed: G_r = 2.319e-5 per pass at 298.20 Hz (docs/model.md, "The preset
/// `table1`").
///
/// ```
/// use corrugation::growth::{GrowthOptions, growth_rate};
/// use corrugation::speed::SpeedDistribution;
///
/// let model = corrugation::physical::table1_model();
/// let g = growth_rate(&model, &SpeedDistribution::Constant, &GrowthOptions::default())?;
/// assert!((g.growth_rate / 2.319e-5 - 1.0).abs() < 1e-3, "{}", g.growth_rate);
/// assert!((g.peak_frequency_hz - 298.2).abs() < 0.05);
/// assert!(g.error_estimate < 1e-8 * g.growth_rate);
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn growth_rate(
    model: &ModalModel,
    dist: &SpeedDistribution,
    opts: &GrowthOptions,
) -> Result<GrowthResult> {
    model.validate()?;
    if model.is_fitted() {
        return fitted::growth_rate_fitted(model, dist, opts);
    }
    let tf = PassTransfer::new(model);
    let avg = Averager::new(&tf, dist, opts)?;
    let scan = GridScan::run(&avg, model)?;
    let n = scan.grid.len();
    let top = scan.candidates[0];
    if top == 0 || top + 1 == n {
        let edge = edge_supremum(&avg, &tf, &scan, top)?;
        let nu = scan.grid[top];
        return Ok(result(
            model,
            dist,
            opts,
            nu,
            edge,
            n,
            scan.evaluations,
            true,
        ));
    }
    let (nu, at, evaluations) = refine_peak(&avg, &scan)?;
    Ok(result(model, dist, opts, nu, at, n, evaluations, false))
}

/// The global scan of ln g over the search grid of [`peak`]: the cheap
/// values (Gauss rule on the initial mesh) at the points not pruned by the
/// upper bound, and the local maxima worth refining.
struct GridScan {
    /// The grid in nu = ln w.
    grid: Vec<f64>,
    /// Scan value at each grid point (-infinity where pruned).
    values: Vec<LogGainEstimate>,
    /// Grid indices of the local maxima to refine, best first.
    candidates: Vec<usize>,
    /// Evaluations of ln|A| spent on the scan.
    evaluations: usize,
}

impl GridScan {
    fn run(avg: &Averager<'_>, model: &ModalModel) -> Result<Self> {
        let grid = avg.geometry().grid();
        let force_gains: Vec<f64> = model
            .modes
            .iter()
            .map(|m| m.force_gain(model.contact_stiffness))
            .collect();
        let bounds: Vec<f64> = grid
            .iter()
            .map(|&nu| avg.upper_bound(nu.exp(), &force_gains))
            .collect();
        let scanned = scan_pruned(avg, &grid, &bounds)?;
        let evaluations = scanned.iter().flatten().map(|v| v.evaluations).sum();
        let values: Vec<LogGainEstimate> = scanned
            .into_iter()
            .map(|v| {
                v.unwrap_or(LogGainEstimate {
                    value: f64::NEG_INFINITY,
                    error: f64::NAN,
                    evaluations: 0,
                })
            })
            .collect();
        let grid_values: Vec<f64> = values.iter().map(|v| v.value).collect();
        if let Some(k) = grid_values.iter().position(|v| v.is_nan()) {
            return Err(Error::Accuracy {
                reason: format!(
                    "E[ln|A|] at {:.6} Hz is not a number: the speed distribution or the model is outside what the quadrature evaluates",
                    grid[k].exp() / std::f64::consts::TAU
                ),
            });
        }
        let candidates = peak::candidates(&grid_values);
        if candidates.is_empty() {
            return Err(Error::Accuracy {
                reason: "no point of the frequency search could be evaluated".to_string(),
            });
        }
        Ok(GridScan {
            grid,
            values,
            candidates,
            evaluations,
        })
    }
}

/// The supremum of ln g when the best grid value is at grid end `k`.
/// Positive growth there is refused (the peak would lie outside the
/// resonance bands); otherwise nothing grows, ln g is monotone beyond the
/// band (module `peak`), and its supremum is the limit at w -> 0
/// (ln|A(0)|, the same for every speed) or at w -> infinity (ln alpha),
/// or the end's full-accuracy value where that is larger.
fn edge_supremum(
    avg: &Averager<'_>,
    tf: &PassTransfer,
    scan: &GridScan,
    k: usize,
) -> Result<LogGainEstimate> {
    let grid = &scan.grid;
    let n = grid.len();
    if scan.values[k].value > 0.0 {
        return Err(Error::Accuracy {
            reason: format!(
                "the largest growth lies at the edge of the searched band ({:.4e} to {:.4e} Hz), not at a resonance",
                grid[0].exp() / std::f64::consts::TAU,
                grid[n - 1].exp() / std::f64::consts::TAU
            ),
        });
    }
    let limit = if k == 0 {
        crate::pass::transfer::log_abs_one_plus(tf.increment(Complex64::new(0.0, 0.0), 1.0))
    } else {
        tf.alpha().ln()
    };
    let full = avg.eval(grid[k].exp())?;
    Ok(LogGainEstimate {
        value: full.value.max(limit),
        ..full
    })
}

/// One interior candidate refined: the maximiser of the scan value on the
/// candidate's bracketing grid interval [grid[k-1], grid[k+1]], by
/// [`maximize`] to [`BRENT_TOLERANCE`]. Returns the maximum and the
/// evaluations of ln|A| spent; a failed scan evaluation is returned as the
/// error.
fn refine_candidate(avg: &Averager<'_>, lo: f64, hi: f64) -> Result<(Maximum, usize)> {
    let mut failure: Option<Error> = None;
    let mut spent = 0usize;
    let max = maximize(
        |nu| match avg.scan(nu.exp()) {
            Ok(e) => {
                spent += e.evaluations;
                e.value
            }
            Err(e) => {
                failure.get_or_insert(e);
                f64::NEG_INFINITY
            }
        },
        lo,
        hi,
        BRENT_TOLERANCE,
    );
    match failure {
        Some(e) => Err(e),
        None => Ok((max, spent)),
    }
}

/// Refines every interior candidate of the scan ([`refine_candidate`]),
/// evaluates each refined point to full accuracy and keeps the best.
/// Returns (nu = ln w of the peak, ln g there with its error bound, the
/// evaluations of ln|A| spent in all, the scan's included).
///
/// The error bound adds, to the quadrature's: twice the scan's own error
/// at the point, |G7 - K15| (the scan's maximiser is at most that much
/// twice below the true maximum), and the location error of Brent's stop:
/// ln g'' is at most ~ |ln g| / zeta_min^2 at the peak, so stopping
/// [`BRENT_TOLERANCE`] from the maximiser costs at most about
/// |ln g| (BRENT_TOLERANCE / zeta_min)^2.
fn refine_peak(avg: &Averager<'_>, scan: &GridScan) -> Result<(f64, LogGainEstimate, usize)> {
    let grid = &scan.grid;
    let n = grid.len();
    let mut evaluations = scan.evaluations;
    let mut best: Option<(f64, LogGainEstimate, f64)> = None;
    for &k in &scan.candidates {
        if k == 0 || k + 1 == n {
            continue;
        }
        let (max, spent) = refine_candidate(avg, grid[k - 1], grid[k + 1])?;
        evaluations += spent;
        let at = avg.eval(max.x.exp())?;
        evaluations += at.evaluations;
        let scan_error = (at.value - max.value).abs();
        if best.as_ref().is_none_or(|b| at.value > b.1.value) {
            best = Some((max.x, at, scan_error));
        }
    }
    let (nu, mut at, scan_error) = best.expect("an interior candidate exists");
    let zeta_min = avg.narrowest_width();
    at.error += 2.0 * scan_error + at.value.abs() * (BRENT_TOLERANCE / zeta_min).powi(2);
    Ok((nu, at, evaluations))
}

#[allow(clippy::too_many_arguments)]
fn result(
    model: &ModalModel,
    dist: &SpeedDistribution,
    opts: &GrowthOptions,
    nu: f64,
    at: LogGainEstimate,
    search_points: usize,
    evaluations: usize,
    peak_at_search_edge: bool,
) -> GrowthResult {
    let omega = nu.exp();
    let lg = at.value;
    let f = model.wear_acceleration;
    let frequency_hz = omega / std::f64::consts::TAU;
    GrowthResult {
        growth_rate: lg.exp_m1(),
        log_gain_peak: lg,
        peak_angular_frequency: omega,
        peak_frequency_hz: frequency_hz,
        peak_wavelength_m: model.wavelength_of(frequency_hz),
        error_estimate: at.error * lg.exp(),
        wear_acceleration: f,
        growth_rate_per_real_pass: (lg / f).exp_m1(),
        std: dist.std(),
        variance: dist.variance(),
        width95: dist.width95(),
        coupling: opts.coupling,
        search_points,
        evaluations,
        peak_at_search_edge,
    }
}

/// The grind-interval factor of fig 13.
#[derive(Debug, Clone, PartialEq)]
pub struct GrindIntervalFactor {
    /// f = ln(1 + G_r(constant)) / ln(1 + G_r): how many times longer the
    /// corrugation takes to reach the same amplitude. `None` where it is
    /// unbounded or undefined; then `reason` says why.
    pub factor: Option<f64>,
    /// Why `factor` is `None`.
    pub reason: Option<String>,
}

/// The grind-interval factor f = ln(1 + G_r(0)) / ln(1 + G_r(sigma)) from the
/// two peak log gains ln(1 + G_r) (passes to reach an amplitude scale as
/// 1 / ln(1 + G_r)). Where G_r <= 0 nothing grows: `factor` is `None`.
pub fn grind_interval_factor(baseline_log_gain: f64, log_gain: f64) -> GrindIntervalFactor {
    if baseline_log_gain <= 0.0 {
        GrindIntervalFactor {
            factor: None,
            reason: Some(format!(
                "no growth at constant speed (ln(1 + G_r) = {baseline_log_gain:e} <= 0): there is no grind interval to compare against"
            )),
        }
    } else if log_gain <= 0.0 {
        GrindIntervalFactor {
            factor: None,
            reason: Some(format!(
                "no growth under this speed distribution (ln(1 + G_r) = {log_gain:e} <= 0): the grind interval is unbounded"
            )),
        }
    } else {
        GrindIntervalFactor {
            factor: Some(baseline_log_gain / log_gain),
            reason: None,
        }
    }
}

/// [`grind_interval_factor`] that decides no sign inside an error
/// estimate: where |ln(1 + G_r)| of the baseline (constant speed) or of
/// the spread is not larger than its error estimate (`baseline_error`,
/// `error`: absolute, on ln(1 + G_r)), the factor is `None` and the reason
/// says the sign is not decided, with both numbers, instead of "no
/// growth, the interval is unbounded".
///
/// # Example
/// ```
/// use corrugation::growth::grind_interval_factor_within;
/// let f = grind_interval_factor_within(2e-7, 1e-15, 1e-7, 1e-15);
/// assert!((f.factor.unwrap() - 2.0).abs() < 1e-12);
/// let f = grind_interval_factor_within(1.8e-2, 1e-17, -1.7e-8, 4.8e-4);
/// assert!(f.factor.is_none() && f.reason.unwrap().contains("not decided"));
/// ```
pub fn grind_interval_factor_within(
    baseline_log_gain: f64,
    baseline_error: f64,
    log_gain: f64,
    error: f64,
) -> GrindIntervalFactor {
    for (what, v, e) in [
        ("at constant speed", baseline_log_gain, baseline_error),
        ("under this speed distribution", log_gain, error),
    ] {
        if e.is_nan() || e >= v.abs() {
            return GrindIntervalFactor {
                factor: None,
                reason: Some(format!(
                    "the growth {what} is not decided: ln(1 + G_r) = {v:e} lies inside its error \
                     estimate {e:e}, so neither its sign nor a grind interval can be given (add \
                     damping)"
                )),
            };
        }
    }
    grind_interval_factor(baseline_log_gain, log_gain)
}

/// The model for real passes: K_b / F, `wear_acceleration` 1.
pub fn real_pass_model(model: &ModalModel) -> ModalModel {
    let mut m = model.clone();
    m.wear_gain /= model.wear_acceleration;
    m.wear_acceleration = 1.0;
    m
}

/// The accelerated-wear shortcut's error (K_b -> F K_b with n / F passes).
#[derive(Debug, Clone, PartialEq)]
pub struct AcceleratedWearError {
    /// F.
    pub factor: f64,
    /// n, real passes.
    pub real_passes: f64,
    /// G_r per real pass.
    pub growth_rate_real: f64,
    /// G_r per accelerated pass (K_b -> F K_b).
    pub growth_rate_accelerated: f64,
    /// Frequency at mean speed of the real model's growth peak, Hz.
    pub peak_frequency_hz: f64,
    /// ln g(K_b) = ln(1 + G_r) per real pass, at its peak.
    pub log_gain_real: f64,
    /// ln g(F K_b) per accelerated pass, at its own peak.
    pub log_gain_accelerated: f64,
    /// ln g(F K_b) per accelerated pass at the real model's peak frequency.
    pub log_gain_accelerated_at_real_peak: f64,
    /// The paper's eq (36): 100 (n / 2)(F - 1) G_r^2, percent.
    pub paper_estimate_percent: f64,
    /// n [ln g(K_b) - ln g(F K_b) / F] at the peak: the real log growth
    /// minus the accelerated one (positive: the shortcut underestimates).
    pub exact_log_error: f64,
    /// 100 expm1(exact_log_error), percent of the accelerated amplitude.
    pub exact_percent: f64,
    /// n [ln g(K_b) - ln g(F K_b) / F] with both gains at the real model's
    /// peak frequency: the shortcut's error at that fixed frequency (it
    /// differs from `exact_log_error` by the shift of the peak with F K_b).
    pub exact_log_error_at_real_peak: f64,
    /// F |K_b| / (4 zeta_min), the sharpness measure that must be << 1.
    pub sharpness: f64,
}

/// Largest F |K_b| / (4 zeta_min) accepted by [`accelerated_wear_error`].
pub const MAX_ACCELERATION_SHARPNESS: f64 = 0.1;

/// The accelerated-wear error for a model of real passes (its
/// `wear_acceleration` is divided out first, see [`real_pass_model`]),
/// acceleration `factor` F and `real_passes` n: the paper's eq (36) and the
/// exact n [ln g(K_b) - ln g(F K_b) / F], each g at its own peak (and both at
/// the real model's peak frequency).
///
/// Refuses (an [`Error::Accuracy`]) an F with F |K_b| / (4 zeta_min) >
/// [`MAX_ACCELERATION_SHARPNESS`]: the accelerated gain is then no longer
/// small against the resonance's sharpness and the shortcut itself is not
/// meaningful.
///
/// # Example
/// The example model at K_b = 2e-7 per real pass, accelerated by F = 1000
/// for 1e5 real passes at constant speed: eq (36) gives 2.7 %, the exact
/// error of the peak growth is 50 times smaller (0.055 %); at the real
/// model's peak frequency, where the accelerated peak no longer lies, the
/// shortcut errs by twice that (1.15e-3 in ln amplitude).
/// ```
/// use corrugation::ModalModel;
/// use corrugation::growth::{GrowthOptions, accelerated_wear_error};
/// use corrugation::speed::SpeedDistribution;
/// let m = ModalModel::example(2e-7);
/// let d = SpeedDistribution::Constant;
/// let e = accelerated_wear_error(&m, &d, 1000.0, 1e5, &GrowthOptions::default()).unwrap();
/// assert!((e.peak_frequency_hz - 298.2).abs() < 0.1);
/// assert!((e.paper_estimate_percent - 2.728).abs() < 1e-3, "{}", e.paper_estimate_percent);
/// assert!((e.exact_percent - 0.05495).abs() < 1e-5, "{}", e.exact_percent);
/// assert!((e.exact_log_error_at_real_peak - 1.1458e-3).abs() < 1e-6);
/// // F = 1e5 makes F K_b comparable to the resonance: refused.
/// assert!(accelerated_wear_error(&m, &d, 1e5, 1e5, &GrowthOptions::default()).is_err());
/// ```
pub fn accelerated_wear_error(
    model: &ModalModel,
    dist: &SpeedDistribution,
    factor: f64,
    real_passes: f64,
    opts: &GrowthOptions,
) -> Result<AcceleratedWearError> {
    require_finite("factor", factor)?;
    if factor < 1.0 {
        return Err(Error::invalid("factor", factor, "must be >= 1"));
    }
    require_positive("real_passes", real_passes)?;
    let real = real_pass_model(model);
    real.validate()?;
    let zeta_min = real.min_damping_ratio();
    let sharpness = factor * real.wear_gain.abs() / (4.0 * zeta_min);
    if sharpness > MAX_ACCELERATION_SHARPNESS {
        return Err(Error::Accuracy {
            reason: format!(
                "acceleration F = {factor}: F |K_b| / (4 zeta_min) = {sharpness:.3} > {MAX_ACCELERATION_SHARPNESS}: the accelerated wear gain is not small against the resonance; use a smaller F"
            ),
        });
    }
    let fast = real.accelerated(factor)?;
    let g1 = growth_rate(&real, dist, opts)?;
    let gf = growth_rate(&fast, dist, opts)?;
    let exact_log_error = real_passes * (g1.log_gain_peak - gf.log_gain_peak / factor);
    let at_real_peak = expected_log_gain_with(
        &PassTransfer::new(&fast),
        dist,
        g1.peak_angular_frequency,
        opts,
    )?
    .value;
    Ok(AcceleratedWearError {
        factor,
        real_passes,
        growth_rate_real: g1.growth_rate,
        growth_rate_accelerated: gf.growth_rate,
        peak_frequency_hz: g1.peak_frequency_hz,
        log_gain_real: g1.log_gain_peak,
        log_gain_accelerated: gf.log_gain_peak,
        log_gain_accelerated_at_real_peak: at_real_peak,
        paper_estimate_percent: 100.0
            * (real_passes / 2.0)
            * (factor - 1.0)
            * g1.growth_rate
            * g1.growth_rate,
        exact_log_error,
        exact_percent: 100.0 * exact_log_error.exp_m1(),
        exact_log_error_at_real_peak: real_passes * (g1.log_gain_peak - at_real_peak / factor),
        sharpness,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::Mode;
    use crate::speed::{Family, Spread};
    use proptest::prelude::*;

    fn example(kb: f64, damping: f64) -> ModalModel {
        ModalModel {
            name: None,
            mean_speed: 22.22,
            contact_stiffness: 1.254e9,
            wheel_load: None,
            wear_gain: kb,
            wear_acceleration: 1.0,
            contact_filter: None,
            contact_semi_axis: None,
            fit_band_hz: None,
            fit_error: None,
            fit_sections: Vec::new(),
            modes: vec![
                Mode {
                    frequency_hz: 297.53,
                    damping_ratio: 0.0021 * damping,
                    modal_mass: 580763.7,
                    wheel_participation: 40.733,
                },
                Mode {
                    frequency_hz: 5095.9,
                    damping_ratio: 0.01 * damping,
                    modal_mass: 50.004,
                    wheel_participation: -0.003507,
                },
            ],
        }
    }

    proptest! {
        /// The pruning bound is an upper bound of the speed-averaged gain
        /// (both couplings), everywhere: the scan's pruning relies on it.
        #[test]
        fn upper_bound_bounds_the_average(
            f in 10.0f64..20000.0,
            kb in prop_oneof![1e-8f64..1e-3, -1e-3f64..-1e-8],
            damping in 0.2f64..20.0,
            s in 0.0f64..0.2,
            family in prop_oneof![Just(Family::Normal), Just(Family::Uniform), Just(Family::Triangular)],
            independent in proptest::bool::ANY,
        ) {
            let model = example(kb, damping);
            let tf = PassTransfer::new(&model);
            let std = if family == Family::Normal { s } else { s.min(0.15) };
            let d = SpeedDistribution::symmetric(family, Spread::Std(std)).unwrap();
            let opts = GrowthOptions {
                coupling: if independent { ModeCoupling::Independent } else { ModeCoupling::Exact },
                ..GrowthOptions::default()
            };
            let avg = Averager::new(&tf, &d, &opts).unwrap();
            let gains: Vec<f64> = model.modes.iter().map(|m| m.force_gain(model.contact_stiffness)).collect();
            let w = std::f64::consts::TAU * f;
            let v = avg.eval(w).unwrap();
            let b = avg.upper_bound(w, &gains);
            prop_assert!(v.value <= b, "{} > {}", v.value, b);
            // And the scan value too (it is what the pruning compares).
            prop_assert!(avg.scan(w).unwrap().value <= b);
        }
    }
}
