//! Reproduction of the paper's figures 2-13 and its quantitative claims,
//! figure 14 (where the paper's linear model ends) and figures 15-17 (the
//! paper's study on a real track).
//!
//! Each figure is computed into a [`Figure`] (pure data); each claim of the
//! paper is checked into a [`Claim`] that puts the paper's statement beside
//! our number. The command line renders the figures and writes the report
//! ([`report`]).

pub mod distributions;
pub mod growth_figures;
pub mod limit_figures;
pub mod moving_figures;
pub mod profile_figures;
pub mod report;
pub mod track_figures;
pub mod track_plots;
pub mod train_figures;

use serde::{Deserialize, Serialize};

use crate::figures::Figure;

/// Settings of a reproduction run.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperSettings {
    /// Coarser grids and fewer passes/sequences, for CI (same files).
    pub quick: bool,
    /// Seed of every random speed sequence.
    pub seed: u64,
}

impl Default for PaperSettings {
    fn default() -> Self {
        PaperSettings {
            quick: false,
            seed: 2007,
        }
    }
}

/// One of the paper's statements next to what we find.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// The figure (stem) or section the claim belongs to.
    pub figure: String,
    /// What the paper says.
    pub paper_says: String,
    /// What we measure.
    pub we_find: String,
    /// Whether our number supports the statement.
    pub holds: bool,
}

impl PaperRun {
    /// What was added after a run of lengths `since` (see [`PaperRun::lengths`]).
    pub fn delta(&self, since: [usize; 5]) -> PaperRun {
        PaperRun {
            figures: self.figures[since[0]..].to_vec(),
            claims: self.claims[since[1]..].to_vec(),
            settings: self.settings[since[2]..].to_vec(),
            notes: self.notes[since[3]..].to_vec(),
            sections: self.sections[since[4]..].to_vec(),
        }
    }

    /// The lengths of the five lists, to take a [`PaperRun::delta`] later.
    pub fn lengths(&self) -> [usize; 5] {
        [
            self.figures.len(),
            self.claims.len(),
            self.settings.len(),
            self.notes.len(),
            self.sections.len(),
        ]
    }

    /// Appends another run's items.
    pub fn extend(&mut self, other: PaperRun) {
        self.figures.extend(other.figures);
        self.claims.extend(other.claims);
        self.settings.extend(other.settings);
        self.notes.extend(other.notes);
        self.sections.extend(other.sections);
    }
}

/// Everything a reproduction run produced.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PaperRun {
    /// The figures, in order.
    pub figures: Vec<Figure>,
    /// The claims, in order.
    pub claims: Vec<Claim>,
    /// Model, assumptions and settings, as (name, value) lines for the report.
    pub settings: Vec<(String, String)>,
    /// Free-text notes (method choices, where and why we differ).
    pub notes: Vec<String>,
    /// Sections of their own in the report, after the notes: (title,
    /// Markdown body: paragraphs, `* ` lists and `|` tables).
    #[serde(default)]
    pub sections: Vec<(String, String)>,
}

/// A named stage of the reproduction.
pub type Step = (
    &'static str,
    fn(&PaperSettings, &mut PaperRun) -> crate::Result<()>,
);

/// The stages of the reproduction, in order.
pub fn steps() -> Vec<Step> {
    vec![
        ("the table1 model", model_step),
        ("figs 8, 10: speed distributions", distributions_step),
        ("figs 9, 11-13: growth against speed spread", growth_step),
        ("figs 2-6: profiles, spectra, peak growth", profiles_step),
        ("fig 7: theory against Monte Carlo", monte_carlo_step),
        ("fig 14: where the linear model ends", limit_figures::stage),
        ("figs 15-17: the study on a real track", track_plots::stage),
        ("fig 18: trains on a real track", train_figures::stage),
        (
            "fig 19: the moving wheel on a real track",
            moving_figures::stage,
        ),
    ]
}

/// The CPU seconds each stage of [`steps`] took, in its order (release
/// build on the 2-core Zen 3 machine, 2026-12-24; fig 7 3.4 s, fig 14
/// 2.9 s, figs 2-6 1.7 s, figs 15-17 1.4 s, fig 19 0.74 s, fig 18 0.51 s):
/// the work's shares for [`longest_first`], not a promise of times.
pub const STEP_CPU_SECONDS: [f64; 9] = [0.001, 0.001, 0.05, 1.7, 3.4, 2.9, 1.4, 0.51, 0.74];

/// The indices of [`steps`], longest first by [`STEP_CPU_SECONDS`]: the
/// order to start them in when they run side by side, so that the last
/// to start are the short ones and both cores stay busy to the end.
///
/// ```
/// let order = corrugation::paper::longest_first();
/// assert_eq!(order.len(), corrugation::paper::steps().len());
/// assert_eq!(order[0], 4); // fig 7
/// ```
pub fn longest_first() -> Vec<usize> {
    let mut order: Vec<usize> = (0..STEP_CPU_SECONDS.len()).collect();
    order.sort_by(|&a, &b| STEP_CPU_SECONDS[b].total_cmp(&STEP_CPU_SECONDS[a]));
    order
}

fn distributions_step(_s: &PaperSettings, run: &mut PaperRun) -> crate::Result<()> {
    run.figures.push(distributions::fig08(0.05)?);
    run.figures.push(distributions::fig10(0.2)?);
    Ok(())
}

/// The model of every figure: the `table1` preset for real passes.
pub fn paper_model() -> crate::ModalModel {
    crate::physical::table1_model()
}

fn growth_step(s: &PaperSettings, run: &mut PaperRun) -> crate::Result<()> {
    growth_figures::stage(&paper_model(), s, run)
}

fn model_step(_s: &PaperSettings, run: &mut PaperRun) -> crate::Result<()> {
    let params = crate::physical::PhysicalParameters::table1();
    let d = crate::physical::derive(&params)?;
    let c = &d.contact;
    let w = &d.wear;
    let mut put = |k: &str, v: String| run.settings.push((k.to_string(), v));
    put(
        "model",
        "preset table1: the paper's Table 1 plus the assumptions below (docs/model.md)".into(),
    );
    put("mean speed V", format!("{} m/s", params.mean_speed));
    put(
        "Hertz contact (elliptic)",
        format!(
            "semi-axes a = {:.3} mm (rolling), b = {:.3} mm; peak pressure {:.0} MPa; approach {:.2} um",
            1e3 * c.semi_axis_rolling,
            1e3 * c.semi_axis_lateral,
            1e-6 * c.peak_pressure,
            1e6 * c.approach
        ),
    );
    put(
        "contact stiffness k_c = 3 P0 / (2 delta)",
        format!(
            "{:.4e} N/m (sqrt(k_c / m_w) / 2 pi = {:.1} Hz)",
            c.contact_stiffness,
            (c.contact_stiffness / params.wheel_mass).sqrt() / std::f64::consts::TAU
        ),
    );
    for (k, m) in d.model.modes.iter().enumerate() {
        put(
            &format!("mode {}", k + 1),
            format!(
                "{:.2} Hz, damping ratio {}, modal mass {:.6e} kg, wheel participation {:.6}",
                m.frequency_hz, m.damping_ratio, m.modal_mass, m.wheel_participation
            ),
        );
    }
    let layers: Vec<String> = params
        .rail
        .layers
        .iter()
        .map(|l| format!("{} kg on {:e} N/m", l.mass, l.stiffness))
        .collect();
    put(
        "assumption: rail",
        format!(
            "lumped rail under the contact (not in Table 1): {}; a stiff local rail, so the contact mode stays near the rigid-rail 301 Hz and the rail mode lies far above the band",
            layers.join(", then ")
        ),
    );
    put(
        "assumption: traction ratio",
        format!("q = T / (mu P0) = {} (not in Table 1)", w.traction_ratio),
    );
    put(
        "assumption: wear coefficient",
        format!(
            "Table 1's 1e-6 kg/(N m) read as accelerated by F = 1000 (taken as real, 50,000 constant-speed passes grow by e^1160, past a double); real k_w = {:e} kg/(N m)",
            params.wear_coefficient / params.wear_acceleration.max(1.0)
        ),
    );
    put(
        "creep law and wear",
        format!(
            "Carter creepage xi = {:.4e}; T gamma wear dz0 = {:.4e} m per real pass; C_xi = {:.4}; K_b = C_xi k_c dz0 / P0 = {:.4e} per real pass (> 0: the growth peak lies above the resonance)",
            w.creepage,
            w.steady_wear_per_pass,
            w.creep_coefficient,
            d.model.wear_gain / d.model.wear_acceleration
        ),
    );
    put(
        "static force fraction sum K_ci / w_i^2",
        format!("{:.16} (A(0) = 1)", d.model.static_force_fraction()),
    );
    Ok(())
}

fn profiles_step(s: &PaperSettings, run: &mut PaperRun) -> crate::Result<()> {
    profile_figures::stage_profiles(&paper_model(), s, run)
}

fn monte_carlo_step(s: &PaperSettings, run: &mut PaperRun) -> crate::Result<()> {
    profile_figures::stage_monte_carlo(&paper_model(), s, run)
}
