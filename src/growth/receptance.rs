//! Growth on a transfer without modes (docs/model.md, "Growth on a real
//! track: search and quadrature"): G_r = max_w g(w) - 1 with
//! ln g(w) = E[ln|A(i w; x)|] (eq 12-13, 33-34), for any [`LogGain`]: the
//! pass transfer on receptances ([`ReceptanceTransfer`]) or, for
//! comparison, the modal [`PassTransfer`] (whose own search, [`super::growth_rate`],
//! is seeded by its modes and stays as it is).
//!
//! Without modes there are no resonances to seed the peak search: the
//! search covers a stated band of mean-speed frequencies [fmin, fmax]
//! (defaults [`DEFAULT_FMIN_HZ`], [`DEFAULT_FMAX_HZ`]) on a grid uniform in
//! ln w whose step resolves the receptance's features (the table step of
//! [`ReceptanceTransfer::grid_step`]; for a normal spread sigma, which
//! smooths ln g over sigma in ln w, the larger of that and sigma / 6), and
//! refines the best interior grid maximum by Brent's method. Where the
//! largest value lies at an end of the band, the result says so
//! ([`BandGrowth::peak_at_edge`]) instead of calling the edge a peak.

use serde::Serialize;

use super::quadrature::{MeshHints, gauss7, gauss7_nodes, initial_mesh, integrate, neumaier_sum};
use super::{LogGainEstimate, NORMAL_PANEL_SIGMAS, NORMAL_TAIL_SIGMAS};
use crate::error::{Error, Result};
use crate::numeric::maximize::maximize;
use crate::pass::receptance::RailReceptance;
use crate::pass::{PassTransfer, ReceptanceTransfer};
use crate::speed::SpeedDistribution;

/// Default lowest mean-speed frequency of the search, Hz.
pub const DEFAULT_FMIN_HZ: f64 = 20.0;
/// Default highest mean-speed frequency of the search, Hz.
pub const DEFAULT_FMAX_HZ: f64 = 3000.0;
/// The longest quadrature panel in the speed ratio x: receptance features
/// have relative widths of eta / 2 ~ 0.01 (rail loss factor 0.02), so
/// panels of 0.02 put 15 Kronrod (7 Gauss) nodes across each before the
/// adaptive refinement.
pub const MAX_PANEL_X: f64 = 0.02;
/// Target absolute error of E[ln|A|], relative to |K_b|.
pub const TOLERANCE: f64 = 1e-8;

/// One pass's ln|A(i w; a)|: the seam between the growth machinery and a
/// transfer, modal or on receptances.
pub trait LogGain: Sync {
    /// ln|A(i omega; a)|, `omega` at mean speed (rad/s), `speed_ratio` a.
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64;
    /// K_b, the wear gain per pass (the scale of the tolerance).
    fn wear_gain(&self) -> f64;
    /// a -> ln|A(i omega; a)| at one `omega` (rad/s), with what does not
    /// depend on the speed ratio formed once (the contact filter's
    /// K_b H(omega / V)^2 on receptances); the same values as
    /// [`LogGain::log_gain`], bit for bit.
    ///
    /// # Example
    /// ```
    /// use corrugation::growth::receptance::LogGain;
    /// let tf = corrugation::PassTransfer::new(&corrugation::physical::table1_model());
    /// let at = LogGain::log_gain_at(&tf, 1900.0);
    /// assert_eq!(at(1.05), LogGain::log_gain(&tf, 1900.0, 1.05));
    /// ```
    fn log_gain_at(&self, omega: f64) -> impl Fn(f64) -> f64 + '_ {
        move |speed_ratio| self.log_gain(omega, speed_ratio)
    }
    /// The largest grid step in ln w of the peak search that a spread of
    /// speeds does not relax, where ln g has structure fixed by the
    /// wavelength rather than the wheel frequency (a train's interference
    /// e^{-i k s}); `omega_max` the top of the band, rad/s. `None` (the
    /// default): every feature moves with the wheel frequency and is
    /// smoothed by a spread.
    fn wavelength_step(&self, omega_max: f64) -> Option<f64> {
        let _ = omega_max;
        None
    }
    /// A fast scan of E[ln|A(i w; x)|] at every point of `grid` (ln w,
    /// rad/s) with the speed rule's `nodes` (speed ratio, weight: the
    /// scan's Gauss rule times the density, or the observed ratios), for a
    /// transfer whose structure fixed by the wavelength makes the fine grid
    /// costly pass by pass: each value with a bound on its distance from the
    /// generic scan's. `smooth_step` is the grid step in ln w that resolves
    /// what moves with the wheel frequency under this distribution (the
    /// receptance's, relaxed to sigma / 6 for a normal spread). `None` (the
    /// default): the generic scan.
    fn fast_scan(
        &self,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Option<Result<Vec<(f64, f64)>>> {
        let _ = (nodes, grid, smooth_step);
        None
    }
    /// The peak of [`LogGain::fast_scan`] alone: the index of its largest
    /// value on `grid` (the last of equal ones) and the largest of its
    /// bounds, as the full scan gives them (a transfer may find them
    /// without forming every point); `None` where there is no fast scan
    /// (the default forms the full scan), `Ok(None)` for an empty grid.
    fn fast_scan_top(
        &self,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Option<Result<Option<(usize, f64)>>> {
        let fast = self.fast_scan(nodes, grid, smooth_step)?;
        Some(fast.map(|v| {
            let bound = v.iter().map(|x| x.1).fold(0.0, f64::max);
            (0..v.len())
                .max_by(|&a, &b| v[a].0.total_cmp(&v[b].0))
                .map(|top| (top, bound))
        }))
    }
    /// sum_k v_k ln|A(i w; x_k)| over the speed-ratio nodes `ratios` (x_k)
    /// with masses `weights` (v_k) at each mean-speed angular frequency of
    /// `omegas` (rad/s), each value with a bound on its distance (Np per
    /// pass) from the same sum of [`LogGain::log_gain`] formed in node
    /// order (`SpeedMixture::expected_log_gain`). Narrower than
    /// [`LogGain::fast_scan`] (a bound against that exact sum, no
    /// smoothing): it only ranks the speed policy's verification grid
    /// (`optimize::mixture::scanned_maxima`), which evaluates every value it
    /// reports by `log_gain` itself. `None` (the default): no such scan.
    fn mixture_scan(
        &self,
        ratios: &[f64],
        weights: &[f64],
        omegas: &[f64],
    ) -> Option<Vec<(f64, f64)>> {
        let _ = (ratios, weights, omegas);
        None
    }
    /// [`LogGain::fast_scan_top`] told the distribution `dist` whose scan
    /// rule `nodes` are: a transfer may average a smooth density its own
    /// way, its bound then against the scan at `nodes` still. The default
    /// ignores `dist`.
    fn fast_scan_top_on(
        &self,
        dist: &SpeedDistribution,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Option<Result<Option<(usize, f64)>>> {
        let _ = dist;
        self.fast_scan_top(nodes, grid, smooth_step)
    }
    /// Why ln|A| can be not a number at a frequency an average needs, for
    /// the message: the band of a measured receptance, else the values.
    fn no_value_cause(&self) -> String {
        "the pass transfer is not finite at a frequency the average needs (check the model's values)"
            .into()
    }
}

impl LogGain for PassTransfer {
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        PassTransfer::log_gain(self, omega, speed_ratio)
    }
    fn wear_gain(&self) -> f64 {
        PassTransfer::wear_gain(self)
    }
    /// The modes' scan ([`PassTransfer::mixture_scan`]).
    fn mixture_scan(
        &self,
        ratios: &[f64],
        weights: &[f64],
        omegas: &[f64],
    ) -> Option<Vec<(f64, f64)>> {
        PassTransfer::mixture_scan(self, ratios, weights, omegas)
    }
}

impl LogGain for ReceptanceTransfer {
    fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        ReceptanceTransfer::log_gain(self, omega, speed_ratio)
    }
    fn wear_gain(&self) -> f64 {
        ReceptanceTransfer::wear_gain(self)
    }
    fn log_gain_at(&self, omega: f64) -> impl Fn(f64) -> f64 + '_ {
        ReceptanceTransfer::log_gain_at(self, omega)
    }
    fn no_value_cause(&self) -> String {
        receptance_gap(self)
    }
}

/// Why a transfer on receptances has no finite value somewhere: a
/// measured receptance is refused outside its band (named, in the wheel's
/// frequency: the speed ratios of the average scale the band's
/// frequencies), a modelled track or lumped rail has a value everywhere,
/// so a gap there is in the values.
pub fn receptance_gap(tf: &ReceptanceTransfer) -> String {
    match tf.rail() {
        RailReceptance::Measured(m) => {
            let (lo, hi) = m.band();
            format!(
                "the measured receptance covers {lo} to {hi} Hz only, and a frequency the average \
                 needs (at a speed ratio of the distribution) is outside it: keep the searched band \
                 (fmin, fmax) times the speed ratios inside that band"
            )
        }
        _ => "the modelled track's receptance is not finite at a frequency the average needs \
              (check the track's values)"
            .into(),
    }
}

/// The searched band of mean-speed frequencies, Hz.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Band {
    /// Lowest, Hz.
    pub fmin_hz: f64,
    /// Highest, Hz.
    pub fmax_hz: f64,
}

impl Default for Band {
    fn default() -> Self {
        Band {
            fmin_hz: DEFAULT_FMIN_HZ,
            fmax_hz: DEFAULT_FMAX_HZ,
        }
    }
}

impl Band {
    /// Checks 0 < fmin < fmax, both finite (fields `fmin`, `fmax`).
    pub fn validate(&self) -> Result<()> {
        if !(self.fmin_hz.is_finite() && self.fmin_hz > 0.0) {
            return Err(Error::invalid(
                "fmin",
                self.fmin_hz,
                "must be a finite frequency > 0 Hz",
            ));
        }
        if !(self.fmax_hz.is_finite() && self.fmax_hz > self.fmin_hz) {
            return Err(Error::invalid(
                "fmax",
                self.fmax_hz,
                format!("must be finite and above fmin = {} Hz", self.fmin_hz),
            ));
        }
        Ok(())
    }

    /// The wheel frequencies the analysis of `dist` needs, Hz: the band
    /// times the speed ratios carrying mass ([`speed_support`]).
    pub fn wheel_band(&self, dist: &SpeedDistribution) -> (f64, f64) {
        let (lo, hi) = speed_support(dist);
        (self.fmin_hz * lo, self.fmax_hz * hi)
    }
}

/// The speed ratios the average integrates over: a normal's mean -+
/// [`NORMAL_TAIL_SIGMAS`] std (below 0 folded onto x > 0, down to 1e-3),
/// the support of the others.
pub fn speed_support(dist: &SpeedDistribution) -> (f64, f64) {
    match dist {
        SpeedDistribution::Normal { std } => {
            let t = NORMAL_TAIL_SIGMAS * std;
            ((1.0 - t).max(1e-3), 1.0 + t)
        }
        SpeedDistribution::TruncatedNormal {
            center,
            std,
            lower,
            upper,
        } => {
            let t = NORMAL_TAIL_SIGMAS * std;
            (lower.max(center - t), upper.min(center + t))
        }
        d => d.support(),
    }
}

/// E[ln|A(i omega; x)|] over `dist`: exact for constant and empirical
/// speeds (compensated sum), else the adaptive Gauss-Kronrod quadrature of
/// `growth::quadrature` on panels no longer than [`MAX_PANEL_X`] (and 1.5
/// std for the normals) to [`TOLERANCE`] |K_b|; `scan` takes the 7-point
/// Gauss rule on the initial panels only (no error estimate).
pub fn expected_log_gain_on<T: LogGain>(
    tf: &T,
    dist: &SpeedDistribution,
    omega: f64,
    scan: bool,
) -> Result<LogGainEstimate> {
    SpeedRule::new(dist).estimate(tf, dist, omega, scan)
}

/// The nodes of the scan of [`expected_log_gain_on`] under `dist` (`scan`
/// true): (speed ratio, weight) with sum w_i f(x_i) the scan of f, as a
/// [`LogGain::fast_scan`] receives them.
pub fn scan_nodes(dist: &SpeedDistribution) -> Vec<(f64, f64)> {
    SpeedRule::new(dist).scan_nodes()
}

/// The speed-ratio side of [`expected_log_gain_on`], formed once per
/// distribution and shared by every frequency: the initial mesh, and the
/// scan's Gauss nodes with the density there (pdf(x), plus pdf(-x) for a
/// normal, whose tail below 0 is folded onto x > 0).
enum SpeedRule {
    /// One speed.
    Constant,
    /// The observed ratios.
    Empirical(Vec<f64>),
    /// A density on the initial mesh.
    Density {
        mesh: Vec<(f64, f64)>,
        nodes: Vec<f64>,
        density: Vec<f64>,
    },
}

/// The density the quadrature integrates against at x (module
/// documentation of [`expected_log_gain_on`]).
fn folded_pdf(d: &SpeedDistribution, x: f64) -> f64 {
    d.pdf(x).unwrap_or(0.0)
        + d.pdf(-x).unwrap_or(0.0) * f64::from(matches!(d, SpeedDistribution::Normal { .. }))
}

impl SpeedRule {
    fn new(dist: &SpeedDistribution) -> SpeedRule {
        match dist {
            SpeedDistribution::Constant => SpeedRule::Constant,
            SpeedDistribution::Empirical { ratios } => SpeedRule::Empirical(ratios.clone()),
            d => {
                let (lo, hi) = speed_support(d);
                let (breakpoints, max_panel) = match d {
                    SpeedDistribution::Normal { std } => {
                        (vec![1.0], (NORMAL_PANEL_SIGMAS * std).min(MAX_PANEL_X))
                    }
                    SpeedDistribution::TruncatedNormal { center, std, .. } => {
                        (vec![*center], (NORMAL_PANEL_SIGMAS * std).min(MAX_PANEL_X))
                    }
                    SpeedDistribution::Triangular { mode, .. } => (vec![*mode], MAX_PANEL_X),
                    _ => (Vec::new(), MAX_PANEL_X),
                };
                let hints = MeshHints {
                    breakpoints,
                    singularities: Vec::new(),
                    max_panel,
                };
                let mesh = initial_mesh(lo, hi, &hints);
                // The scan's nodes, in the order the Gauss rule visits them.
                let nodes = std::cell::RefCell::new(Vec::new());
                gauss7(
                    &|x: f64| {
                        nodes.borrow_mut().push(x);
                        0.0
                    },
                    &mesh,
                );
                let nodes = nodes.into_inner();
                let density = nodes.iter().map(|&x| folded_pdf(d, x)).collect();
                SpeedRule::Density {
                    mesh,
                    nodes,
                    density,
                }
            }
        }
    }

    /// The scan's nodes: (speed ratio, weight) with sum w_i f(x_i) the
    /// scan of f.
    fn scan_nodes(&self) -> Vec<(f64, f64)> {
        match self {
            SpeedRule::Constant => vec![(1.0, 1.0)],
            SpeedRule::Empirical(r) => r.iter().map(|&x| (x, 1.0 / r.len() as f64)).collect(),
            SpeedRule::Density { mesh, density, .. } => gauss7_nodes(mesh)
                .into_iter()
                .zip(density)
                .map(|((x, w), d)| (x, w * d))
                .collect(),
        }
    }

    /// [`expected_log_gain_on`] with this rule (made from `dist`).
    fn estimate<T: LogGain>(
        &self,
        tf: &T,
        dist: &SpeedDistribution,
        omega: f64,
        scan: bool,
    ) -> Result<LogGainEstimate> {
        let one = tf.log_gain_at(omega);
        let (value, error, evaluations) = match self {
            SpeedRule::Constant => {
                let v = one(1.0);
                (v, 2.0 * f64::EPSILON * v.abs(), 1)
            }
            SpeedRule::Empirical(ratios) => {
                let n = ratios.len() as f64;
                let v = neumaier_sum(ratios.iter().map(|&x| one(x))) / n;
                (v, 4.0 * f64::EPSILON * v.abs(), ratios.len())
            }
            SpeedRule::Density {
                mesh,
                nodes,
                density,
            } => {
                if scan {
                    // The Gauss rule visits the recorded nodes in order: the
                    // density comes from the table, the same product as
                    // one(x) * folded_pdf(d, x).
                    let next = std::cell::Cell::new(0usize);
                    let f = |x: f64| {
                        let k = next.get();
                        next.set(k + 1);
                        debug_assert_eq!(x, nodes[k]);
                        one(x) * density[k]
                    };
                    (gauss7(&f, mesh), f64::NAN, nodes.len())
                } else {
                    let f = |x: f64| one(x) * folded_pdf(dist, x);
                    let abs_tol = TOLERANCE * tf.wear_gain().abs().max(f64::MIN_POSITIVE);
                    let est = integrate(&f, mesh, abs_tol);
                    if !est.converged {
                        return Err(Error::Accuracy {
                            reason: format!(
                                "speed average at {:.6} Hz: quadrature error bound {:e} exceeds the tolerance {abs_tol:e}",
                                omega / std::f64::consts::TAU,
                                est.error
                            ),
                        });
                    }
                    (est.value, est.error, est.evaluations)
                }
            }
        };
        if value.is_nan() {
            return Err(Error::Accuracy {
                reason: format!(
                    "E[ln|A|] at {:.6} Hz is not a number: {}",
                    omega / std::f64::consts::TAU,
                    tf.no_value_cause()
                ),
            });
        }
        Ok(LogGainEstimate {
            value,
            error,
            evaluations,
        })
    }
}

/// The growth peak over a band ([`growth_rate_on`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandGrowth {
    /// G_r = expm1(ln g) at the peak (or at the edge), per model pass.
    pub growth_rate: f64,
    /// ln g there, Np per pass.
    pub log_gain_peak: f64,
    /// Frequency at mean speed, Hz.
    pub peak_frequency_hz: f64,
    /// Wavelength V / f, m.
    pub peak_wavelength_m: f64,
    /// `Some("fmin")` or `Some("fmax")` where the largest value lies at
    /// that end of the band: then the supremum over the band is at the
    /// edge and no interior peak was found; `None` for an interior peak.
    pub peak_at_edge: Option<&'static str>,
    /// Error bound on ln g (quadrature, plus twice the scan's error at the
    /// refined point).
    pub error_estimate: f64,
    /// Points of the search grid.
    pub search_points: usize,
    /// Step of the search grid in ln w.
    pub search_step: f64,
    /// Evaluations of ln|A|.
    pub evaluations: usize,
}

/// G_r of `tf` under `dist` over `band` (module documentation), with mean
/// speed `mean_speed` (m/s, for the wavelength) and the grid step
/// `step` (in ln w: the receptance's resolution,
/// [`ReceptanceTransfer::grid_step`]).
///
/// # Example
/// The modal Table 1 model through this search agrees with its own
/// mode-seeded search: G_r = 2.319e-5 at 298.2 Hz at constant speed.
/// ```
/// use corrugation::PassTransfer;
/// use corrugation::growth::receptance::{Band, growth_rate_on};
/// use corrugation::speed::SpeedDistribution;
/// let tf = PassTransfer::new(&corrugation::physical::table1_model());
/// let g = growth_rate_on(&tf, 22.22, &SpeedDistribution::Constant, &Band::default(), 1e-3)?;
/// assert!((g.growth_rate / 2.319e-5 - 1.0).abs() < 1e-3);
/// assert!((g.peak_frequency_hz - 298.2).abs() < 0.05 && g.peak_at_edge.is_none());
/// # Ok::<(), corrugation::Error>(())
/// ```
pub fn growth_rate_on<T: LogGain>(
    tf: &T,
    mean_speed: f64,
    dist: &SpeedDistribution,
    band: &Band,
    step: f64,
) -> Result<BandGrowth> {
    band.validate()?;
    dist.validate()?;
    let step = match dist {
        SpeedDistribution::Normal { std } => step.max(std / 6.0),
        _ => step,
    };
    let (lo, hi) = (
        (std::f64::consts::TAU * band.fmin_hz).ln(),
        (std::f64::consts::TAU * band.fmax_hz).ln(),
    );
    let smooth_step = step;
    let step = match tf.wavelength_step(hi.exp()) {
        Some(limit) => step.min(limit),
        None => step,
    };
    let grid = search_grid(lo, hi, step);
    let n = grid.len();
    let rule = SpeedRule::new(dist);
    let (top, scan_bound, mut evaluations) = scan(tf, &rule, dist, &grid, smooth_step)?;
    let (nu, mut at, edge) = if top == 0 || top + 1 == n {
        let at = rule.estimate(tf, dist, grid[top].exp(), false)?;
        let edge = if top == 0 { "fmin" } else { "fmax" };
        (grid[top], at, Some(edge))
    } else {
        let (x, at) = refine_peak(tf, &rule, dist, &grid, top, &mut evaluations)?;
        (x, at, None)
    };
    evaluations += at.evaluations;
    // A fast scan may rank the grid points by up to its bound: the peak
    // refined from its top may lie below the best of the grid by twice it.
    at.error += 2.0 * scan_bound;
    let f = nu.exp() / std::f64::consts::TAU;
    require_decided(at.value, at.error, f)?;
    Ok(BandGrowth {
        growth_rate: at.value.exp_m1(),
        log_gain_peak: at.value,
        peak_frequency_hz: f,
        peak_wavelength_m: mean_speed / f,
        peak_at_edge: edge,
        error_estimate: at.error,
        search_points: n,
        search_step: step,
        evaluations,
    })
}

/// Brackets tried by [`refine_peak`] before it refuses.
const MAX_BRACKET_SHIFTS: usize = 8;

/// The peak of the speed average refined by Brent's method on the bracket
/// [grid[top - 1], grid[top + 1]] of the scan's top: (ln w, the estimate
/// there). Under a density the refinement runs twice: on the scan's fixed
/// Gauss rule (as the scan ranked the grid), then on the adaptive estimate
/// itself, whose maximum may lie away from the rule's (in ln w by the
/// rule's error over the curvature; the value at the rule's maximum may lie
/// below the average's maximum by more than the two rules' gap there). The
/// value is the second's; it may lie below the true maximum by the
/// quadrature errors at both points (twice the one at the refined point),
/// and the scan may have ranked the grid wrongly by about the gap between
/// its rule and the estimate: twice the larger gap at the two refined
/// points is added (a rule that does not resolve the average is then
/// refused by [`require_decided`]). Where the estimate's maximum lies at an
/// end of the bracket, the bracket moves one grid point that way, at most
/// [`MAX_BRACKET_SHIFTS`] times. A constant speed or an empirical log has
/// one rule (the scan's values are the estimate's): one refinement.
fn refine_peak<T: LogGain>(
    tf: &T,
    rule: &SpeedRule,
    dist: &SpeedDistribution,
    grid: &[f64],
    mut top: usize,
    evaluations: &mut usize,
) -> Result<(f64, LogGainEstimate)> {
    let (a, b) = (grid[top - 1], grid[top + 1]);
    let on_rule = brent_on(tf, rule, dist, (a, b), true, evaluations)?;
    let mut at = rule.estimate(tf, dist, on_rule.x.exp(), false)?;
    let gap = (at.value - on_rule.value).abs();
    if !matches!(rule, SpeedRule::Density { .. }) {
        at.error += 2.0 * gap;
        return Ok((on_rule.x, at));
    }
    for _ in 0..MAX_BRACKET_SHIFTS {
        let (a, b) = (grid[top - 1], grid[top + 1]);
        let max = brent_on(tf, rule, dist, (a, b), false, evaluations)?;
        let end = 1e-6 * (b - a);
        if max.x - a <= end && top > 1 {
            top -= 1;
        } else if b - max.x <= end && top + 2 < grid.len() {
            top += 1;
        } else {
            let mut at = rule.estimate(tf, dist, max.x.exp(), false)?;
            let scanned = rule.estimate(tf, dist, max.x.exp(), true)?.value;
            at.error = 2.0 * at.error + 2.0 * gap.max((at.value - scanned).abs());
            return Ok((max.x, at));
        }
    }
    Err(Error::refused(format!(
        "the growth peak near {:.3} Hz: the speed average's maximum left {MAX_BRACKET_SHIFTS} \\
         brackets of the search grid in turn (a peak the scan does not resolve)",
        grid[top].exp() / std::f64::consts::TAU
    )))
}

/// Brent's maximum of the speed average on `bracket` (ln w): on the scan's
/// rule (`scan`) or the adaptive estimate; the first failure of an
/// estimate is returned.
fn brent_on<T: LogGain>(
    tf: &T,
    rule: &SpeedRule,
    dist: &SpeedDistribution,
    bracket: (f64, f64),
    scan: bool,
    evaluations: &mut usize,
) -> Result<crate::numeric::maximize::Maximum> {
    let mut failure = None;
    let max = maximize(
        |nu| match rule.estimate(tf, dist, nu.exp(), scan) {
            Ok(e) => {
                *evaluations += e.evaluations;
                e.value
            }
            Err(e) => {
                failure.get_or_insert(e);
                f64::NEG_INFINITY
            }
        },
        bracket.0,
        bracket.1,
        super::BRENT_TOLERANCE,
    );
    match failure {
        Some(e) => Err(e),
        None => Ok(max),
    }
}

/// The scan of the search grid: the index of its largest value (the last
/// of equal ones), the largest bound of the values against the generic
/// scan, and the evaluations of ln|A|: the transfer's fast scan where it
/// has one ([`LogGain::fast_scan_top`]), else the generic scan (bound 0).
fn scan<T: LogGain>(
    tf: &T,
    rule: &SpeedRule,
    dist: &SpeedDistribution,
    grid: &[f64],
    smooth_step: f64,
) -> Result<(usize, f64, usize)> {
    use crate::numeric::par;
    let nodes = rule.scan_nodes();
    if let Some(fast) = tf.fast_scan_top_on(dist, &nodes, grid, smooth_step) {
        let (top, bound) = fast?.ok_or_else(|| Error::refused("an empty search grid"))?;
        return Ok((top, bound, 0));
    }
    let scanned: Vec<LogGainEstimate> = par::try_map(grid.len(), &|i| {
        rule.estimate(tf, dist, grid[i].exp(), true)
    })?;
    let evaluations = scanned.iter().map(|v| v.evaluations).sum();
    let top = (0..grid.len())
        .max_by(|&a, &b| scanned[a].value.total_cmp(&scanned[b].value))
        .expect("a grid");
    Ok((top, 0.0, evaluations))
}

/// The search grid on [lo, hi] (ln w) at most `step` apart, both ends
/// included (the last exactly `hi`).
fn search_grid(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    let n = (((hi - lo) / step).ceil() as usize).max(2) + 1;
    (0..n)
        .map(|k| {
            if k + 1 == n {
                hi
            } else {
                lo + (hi - lo) * k as f64 / (n - 1) as f64
            }
        })
        .collect()
}

/// What to change where a growth rate is not decided (the message of
/// [`require_decided`]).
pub const UNDECIDED_HINT: &str = "The model is resolved too poorly for this: a resonance \
     narrower than the search's grid and panels (an undamped or very lightly damped model: on a \
     track, loss factors of 0 leave the resonances of rail, pads or ballast undamped, where the \
     growth at constant speed is unbounded). Add damping (larger loss factors), or narrow the band \
     (--fmin, --fmax) away from the resonance";

/// Refuses ([`Error::Accuracy`]) a peak log gain ln g = `value` (Np per
/// pass) whose error estimate `error` is not below |ln g|: its sign (growth
/// or decay), and every bound drawn from it (the grind-interval factor, an
/// unbounded interval), would be decided inside the estimate. `frequency_hz`
/// names where. A NaN error counts as undecided.
///
/// # Example
/// ```
/// use corrugation::growth::receptance::require_decided;
/// assert!(require_decided(1e-7, 1e-12, 280.0).is_ok());
/// let e = require_decided(-1.7e-8, 4.8e-4, 1167.4).unwrap_err().to_string();
/// assert!(e.contains("add damping") || e.contains("Add damping"), "{e}");
/// ```
pub fn require_decided(value: f64, error: f64, frequency_hz: f64) -> Result<()> {
    if error < value.abs() {
        return Ok(());
    }
    Err(Error::Accuracy {
        reason: format!(
            "the peak growth ln(1 + G_r) = {value:e} per pass at {frequency_hz:.6} Hz lies inside \
             its own error estimate {error:e} ({:.3e} times the value): its sign is not decided. \
             {UNDECIDED_HINT}",
            error / value.abs()
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pass::ContactFilter;
    use crate::physical::track::derive_track;

    fn example(filter: bool, dist: &SpeedDistribution) -> (ReceptanceTransfer, f64) {
        let text = include_str!("../../examples/track-60e1-physical.toml");
        let mut tf = derive_track(text, None, None).unwrap().transfer;
        if !filter {
            tf = tf.with_filter(ContactFilter::None);
        }
        let (lo, hi) = Band::default().wheel_band(dist);
        tf.tabulate(lo, hi, tf.grid_step()).unwrap();
        let step = tf.grid_step();
        (tf, step)
    }

    /// A measured wheel receptance (`wheel_receptance = "wheel.csv"`) that
    /// tabulates a rigid wheel's G_w = -1 / (m_w w^2) at 40 frequencies
    /// from 5 Hz to 10 kHz gives the growth of the rigid wheel itself. The
    /// measured table is interpolated in ln|G| and arg G linearly in ln f,
    /// which reproduces a power law (|G_w| ~ f^-2, phase pi) exactly up to
    /// rounding (the format's own test: 1e-13), so the tolerance is set by
    /// rounding amplified by the resonances (1 / eta ~ 50): G_r to 1e-9
    /// relative; the peak frequency to 1e-4 (a maximiser is located only to
    /// about the square root of its value's precision), with and without the filter
    /// and at constant speed and a 5 % spread.
    #[test]
    fn measured_rigid_wheel_table_gives_the_rigid_wheel_growth() {
        let text = include_str!("../../examples/track-60e1-physical.toml");
        let m = 350.0;
        let mut csv = String::from("frequency_hz,real,imag\n");
        for j in 0..40 {
            let f = 5.0 * 2000f64.powf(j as f64 / 39.0);
            let w = std::f64::consts::TAU * f;
            csv.push_str(&format!("{f:e},{:e},0\n", -1.0 / (m * w * w)));
        }
        let with = text.replace(
            "wear_acceleration = 1.0",
            "wear_acceleration = 1.0\nwheel_receptance = \"wheel.csv\"",
        );
        assert_ne!(with, text);
        let files = crate::physical::track::named_files(&with).unwrap();
        assert_eq!(files.wheel_receptance.as_deref(), Some("wheel.csv"));
        let rigid = derive_track(text, None, None).unwrap();
        let measured = derive_track(&with, None, Some(&csv)).unwrap();
        assert_eq!(measured.wheel, "measured");
        // The measured wheel's table sets a finer grid step: use the same
        // step for both, so that only the wheel differs.
        let step = measured
            .transfer
            .grid_step()
            .min(rigid.transfer.grid_step());
        for filter in [true, false] {
            for dist in [
                SpeedDistribution::Constant,
                SpeedDistribution::Normal { std: 0.05 },
            ] {
                let band = Band::default();
                let (lo, hi) = band.wheel_band(&dist);
                let g: Vec<BandGrowth> = [&rigid, &measured]
                    .iter()
                    .map(|d| {
                        let mut tf = d.transfer.clone();
                        if !filter {
                            tf = tf.with_filter(ContactFilter::None);
                        }
                        tf.tabulate(lo, hi, step).unwrap();
                        growth_rate_on(&tf, 22.22, &dist, &band, step).unwrap()
                    })
                    .collect();
                let rel = g[1].growth_rate / g[0].growth_rate - 1.0;
                assert!(rel.abs() < 1e-9, "{filter} {dist:?}: {rel:e}");
                let df = g[1].peak_frequency_hz / g[0].peak_frequency_hz - 1.0;
                assert!(df.abs() < 1e-4, "{filter} {dist:?}: {df:e}");
            }
        }
    }

    /// Growth on the example track (60E1, discrete, midspan): finite and
    /// positive at constant speed and under a 5 % normal spread, with an
    /// interior peak when the filter is on; the spread lowers it (the
    /// average of ln|A| is at most its maximum).
    #[test]
    fn example_track_grows_with_an_interior_peak() {
        let normal = SpeedDistribution::Normal { std: 0.05 };
        for filter in [true, false] {
            let (tf, step) = example(filter, &normal);
            let band = Band::default();
            let c = growth_rate_on(&tf, 22.22, &SpeedDistribution::Constant, &band, step).unwrap();
            let s = growth_rate_on(&tf, 22.22, &normal, &band, step).unwrap();
            eprintln!(
                "filter {filter}: constant {c:?}\nnormal {s:?}\nfactor {}",
                c.log_gain_peak / s.log_gain_peak
            );
            assert!(c.growth_rate.is_finite() && c.growth_rate > 0.0);
            assert!(s.growth_rate > 0.0 && s.growth_rate <= c.growth_rate);
            if filter {
                assert!(c.peak_at_edge.is_none() && s.peak_at_edge.is_none());
            }
        }
    }
}
