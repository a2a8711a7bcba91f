//! Reproduction of the paper's figures 2-13 and its quantitative claims.
//!
//! Each figure is computed into a [`Figure`] (pure data); each claim of the
//! paper is checked into a [`Claim`] that puts the paper's statement beside
//! our number. The command line renders the figures and writes the report
//! ([`report`]).

pub mod distributions;
pub mod growth_figures;
pub mod report;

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
    pub fn delta(&self, since: [usize; 4]) -> PaperRun {
        PaperRun {
            figures: self.figures[since[0]..].to_vec(),
            claims: self.claims[since[1]..].to_vec(),
            settings: self.settings[since[2]..].to_vec(),
            notes: self.notes[since[3]..].to_vec(),
        }
    }

    /// The lengths of the four lists, to take a [`PaperRun::delta`] later.
    pub fn lengths(&self) -> [usize; 4] {
        [
            self.figures.len(),
            self.claims.len(),
            self.settings.len(),
            self.notes.len(),
        ]
    }

    /// Appends another run's items.
    pub fn extend(&mut self, other: PaperRun) {
        self.figures.extend(other.figures);
        self.claims.extend(other.claims);
        self.settings.extend(other.settings);
        self.notes.extend(other.notes);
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
}

/// A named stage of the reproduction.
pub type Step = (
    &'static str,
    fn(&PaperSettings, &mut PaperRun) -> crate::Result<()>,
);

/// The stages of the reproduction, in order.
pub fn steps() -> Vec<Step> {
    vec![
        ("figs 8, 10: speed distributions", distributions_step),
        ("figs 9, 11-13: growth against speed spread", growth_step),
    ]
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
