//! The size of an optimisation, known before it runs: how many evaluations
//! of ln|A(i w; x)| and how much simplex work [`super::assess`] will do, and
//! about how much memory it needs, from the limits, the settings and the
//! model's damping alone. A front end turns these counts into seconds with
//! its own measured rates (the command line: `corrugation optimize` and
//! `corrugation site`, which refuse a run past a day and announce a long
//! one).
//!
//! Where the work goes (see the module documentation of [`super`]): each
//! conventional candidate is a composite Gauss-Legendre rule with panels of
//! zeta_min min_ratio / 2, evaluated on a verification grid of relative
//! step zeta_min / 8 across every resonance seen over its range, twice (the
//! growth analysis and the cross-check); so the work grows as
//! (range / (zeta_min min_ratio)) x (ln(max/min) / zeta_min), and the
//! simplex as rows x atoms x (rows + atoms) per solve.

use crate::error::Result;
use crate::modal::ModalModel;
use crate::speed::MAX_NORMAL_STD;

use super::{
    OptimizeSettings, PolicyLimits, atom_count, check_column_nodes, check_settings,
    column_node_count, robust_models, search_band,
};

/// LP solves assumed by [`estimate_work`]: the loop usually closes in 4 to
/// 12 (the example model, ranges 0.9-1.1 to 0.2-5).
pub const ASSUMED_LP_SOLVES: usize = 8;

/// Atoms of the optimum assumed for the verification of each solve (the
/// LP's optimum is a vertex: few atoms carry mass).
const ASSUMED_POLICY_ATOMS: f64 = 50.0;

/// The size of an optimisation (see [`estimate_work`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorkEstimate {
    /// Models the policy is verified on (1 unless robust).
    pub models: usize,
    /// Columns (atoms) of the LP (one more where the ratio 1 is added).
    pub atoms: usize,
    /// Quadrature nodes of the LP's columns (the atoms themselves for exact
    /// speeds).
    pub column_nodes: usize,
    /// Rows of the final LP, about (the initial rows and 20 cuts per model
    /// per solve).
    pub lp_rows: usize,
    /// Frequencies of the verification grid of the whole range, per model.
    pub grid_points: usize,
    /// Quadrature nodes of the conventional candidates, together.
    pub candidate_nodes: usize,
    /// Evaluations of ln|A(i w; x)| (each a sum over the modes), about.
    pub log_gain_evaluations: f64,
    /// Simplex work: [`ASSUMED_LP_SOLVES`] x rows x atoms x (rows + atoms).
    pub simplex_work: f64,
    /// Memory, bytes, about: the LP (rows x atoms, four copies), the node
    /// grids and the verification grids.
    pub bytes: f64,
}

/// Points of a logarithmic grid on [a, b] of relative step `step`.
fn log_points(a: f64, b: f64, step: f64) -> f64 {
    if b > a {
        ((b / a).ln() / step.ln_1p()).ceil()
    } else {
        0.0
    }
}

/// The fine part of a grid: relative step `step` (`None`: 4 zeta_i of each
/// mode) from 0.8 w_i / xhi to 1.25 w_i / xlo around each mode, within
/// the band (rad/s).
fn fine_points(
    model: &ModalModel,
    (xlo, xhi): (f64, f64),
    (lo, hi): (f64, f64),
    step: Option<f64>,
) -> f64 {
    model
        .resonances()
        .into_iter()
        .map(|(f, zeta)| {
            let w = std::f64::consts::TAU * f;
            let s = step.unwrap_or(4.0 * zeta);
            log_points((0.8 * w / xhi).max(lo), (1.25 * w / xlo).min(hi), s)
        })
        .sum()
}

/// The band in rad/s.
fn angular(band_hz: (f64, f64)) -> (f64, f64) {
    let tau = std::f64::consts::TAU;
    (tau * band_hz.0, tau * band_hz.1)
}

/// Points of the verification grid of `model` for a mixture spanning
/// `[xlo, xhi]`: relative step `step` around each mode's resonances (within
/// the band), 1 % elsewhere (as [`super::verify_mixture`] builds it).
pub(crate) fn grid_points(
    model: &ModalModel,
    range: (f64, f64),
    band_hz: (f64, f64),
    step: f64,
) -> f64 {
    let (lo, hi) = angular(band_hz);
    fine_points(model, range, (lo, hi), Some(step)) + log_points(lo, hi, step.max(0.01))
}

/// The initial rows of the cutting-plane loop: a 5 % grid of the band, a
/// relative step of 4 zeta_i around each mode's resonances, and each mode at
/// every 8th atom.
fn initial_rows(model: &ModalModel, range: (f64, f64), band_hz: (f64, f64), atoms: usize) -> f64 {
    let (lo, hi) = angular(band_hz);
    log_points(lo, hi, 0.05)
        + fine_points(model, range, (lo, hi), None)
        + (model.resonances().len() * atoms.div_ceil(8)) as f64
}

/// The conventional candidates' (nodes, verification grid points) for
/// limits [lo, hi] on quadrature panels `panel`: the uniform, triangle and
/// truncated normal on [1 - h, 1 + h], h = min(1 - lo, hi - 1) at most, and
/// the normal of std h / 2 cut at 8 std where it is valid.
fn candidate_sizes(
    model: &ModalModel,
    (lo, hi): (f64, f64),
    band_hz: (f64, f64),
    step: f64,
    panel: f64,
) -> Vec<(f64, f64)> {
    let h = (1.0 - lo).min(hi - 1.0);
    let nodes = |width: f64| 4.0 * (width / panel).ceil().max(1.0);
    let bounded = (
        nodes(2.0 * h),
        grid_points(model, (1.0 - h, 1.0 + h), band_hz, step),
    );
    let mut out = vec![bounded; 3];
    if 0.5 * h <= MAX_NORMAL_STD {
        let span = ((1.0 - 4.0 * h).max(1e-3), 1.0 + 4.0 * h);
        out.push((nodes(8.0 * h), grid_points(model, span, band_hz, step)));
    }
    out
}

/// Estimates the work of [`super::assess`] (the optimum and its
/// comparisons) for `model`, `limits` and `settings` without doing it;
/// the same errors as the optimisation for invalid limits or settings.
///
/// # Example
///
/// The example model between ratios 0.9 and 1.1 is a small run; between
/// 0.2 and 5 the candidates alone need some 50 times more evaluations.
///
/// ```
/// use corrugation::ModalModel;
/// use corrugation::optimize::{PolicyFlags, estimate_work, settings_from};
/// let m = ModalModel::example(2e-7);
/// let (l, s) = settings_from(&PolicyFlags::within(0.9, 1.1)).unwrap();
/// let small = estimate_work(&m, &l, &s).unwrap();
/// let (l, s) = settings_from(&PolicyFlags::within(0.2, 5.0)).unwrap();
/// let wide = estimate_work(&m, &l, &s).unwrap();
/// assert_eq!((small.models, small.atoms), (1, 192));
/// assert!(small.log_gain_evaluations < 2e8);
/// assert!(wide.log_gain_evaluations > 20.0 * small.log_gain_evaluations);
/// ```
pub fn estimate_work(
    model: &ModalModel,
    limits: &PolicyLimits,
    settings: &OptimizeSettings,
) -> Result<WorkEstimate> {
    model.validate()?;
    limits.validate()?;
    check_settings(settings)?;
    let models = robust_models(model, &settings.robust)?;
    let nm = models.len() as f64;
    let zeta = super::min_damping(&models);
    let (lo, hi) = (limits.min_ratio, limits.max_ratio);
    let atoms = atom_count(settings, zeta, lo, hi)?;
    let band = search_band(settings, &models, lo, hi)?;
    let step = zeta / 8.0;
    let precision = settings.speed_precision;
    let resolution = 0.5 * zeta * lo;
    check_column_nodes(lo, hi, precision, resolution)?;
    let column_nodes = match column_node_count(lo, hi, precision, resolution) {
        0.0 => atoms as f64,
        n => n,
    };
    // Nodes of the realised policy: its atoms, each smeared over 12 P.
    let realised = if precision == 0.0 {
        ASSUMED_POLICY_ATOMS.min(atoms as f64)
    } else {
        column_nodes.min(
            ASSUMED_POLICY_ATOMS * column_node_count(0.0, 12.0 * precision, precision, resolution),
        )
    };
    let solves = ASSUMED_LP_SOLVES as f64;
    let rows = initial_rows(model, (lo, hi), band, atoms) + 20.0 * nm * solves;
    let grid = grid_points(model, (lo, hi), band, step);
    let cands = candidate_sizes(model, (lo, hi), band, step, resolution);
    let candidate_nodes: f64 = cands.iter().map(|c| c.0).sum();
    // Rows built from the column nodes; each solve verified on every model;
    // each candidate by the growth analysis and the cross-check; the
    // nominal check of the policy.
    let evaluations = rows * column_nodes
        + (solves + 1.0) * nm * grid * realised
        + 2.0 * nm * cands.iter().map(|(n, g)| n * g).sum::<f64>();
    let cols = atoms as f64;
    let bytes =
        4.0 * 8.0 * rows * cols + 16.0 * (column_nodes + candidate_nodes) + 16.0 * nm * grid;
    Ok(WorkEstimate {
        models: models.len(),
        atoms,
        column_nodes: column_nodes as usize,
        lp_rows: rows as usize,
        grid_points: grid as usize,
        candidate_nodes: candidate_nodes as usize,
        log_gain_evaluations: evaluations,
        simplex_work: solves * rows * cols * (rows + cols),
        bytes,
    })
}
