//! The documents a front end writes of a receptance and of an analytic
//! profile, as serialisable values (the JSON keys are a contract) and
//! their CSV text: [`ReceptanceTable`] (the rail receptance G, m/N, of a
//! track against frequency, Hz, with the check of what is asked of the
//! track, [`ReceptanceRequest`]) and [`AnalyticDocument`] (the profile
//! z_n(x), m, after n passes, eq 14-29, and its summary line,
//! [`analytic_summary`]).
//!
//! # Example
//!
//! ```
//! use corrugation::track::spec::TrackSpec;
//! use corrugation_io::documents::ReceptanceTable;
//! use num_complex::Complex64;
//! let csv = "frequency_hz,real,imag\n10,1e-8,-1e-9\n1000,-1e-11,-1e-10\n";
//! let toml = "support = \"measured\"\nmeasured = \"r.csv\"\n";
//! let spec = TrackSpec::from_toml_str(toml, |_| Ok(csv.into())).unwrap();
//! let g = [Complex64::new(1e-8, -1e-9)];
//! let t = ReceptanceTable::new(&spec, None, 0.0, false, &[10.0], &g);
//! assert_eq!(t.csv(), "frequency_hz,real,imag\n10.0,1e-8,-1e-9\n");
//! assert!(serde_json::to_string(&t).unwrap().starts_with(r#"{"support":"measured""#));
//! ```

use std::path::Path;

use corrugation::analytic::AnalyticProfile;
use corrugation::error::Field;
use corrugation::formats::push_f64;
use corrugation::track::SupportKind;
use corrugation::track::spec::{ContactPosition, RailDynamics, TrackSpec};
use corrugation::{Error, ModalModel, message};
use num_complex::Complex64;
use serde::Serialize;

/// The rail receptance of a track against frequency (the command line's
/// `receptance --format json`): the support, the load position (m past a
/// sleeper; none for a measured receptance), the distance to the response
/// (m), the spacing of the frequencies, and G = real + i imag, m/N, at
/// each frequency, Hz.
#[derive(Debug, Serialize)]
pub struct ReceptanceTable<'a> {
    /// "continuous", "discrete" or "measured".
    pub support: &'static str,
    /// The load position, m past a sleeper.
    pub position_m: Option<f64>,
    /// The distance along the rail from the load to the response, m.
    pub distance_m: f64,
    /// "log" or "linear".
    pub spacing: &'static str,
    /// The frequencies, Hz.
    pub frequency_hz: &'a [f64],
    /// Re G, m/N.
    pub real: Vec<f64>,
    /// Im G, m/N.
    pub imag: Vec<f64>,
}

impl<'a> ReceptanceTable<'a> {
    /// The table of the receptances `g` (m/N) of `spec` at `freqs_hz`, the
    /// load at `position_m`, the response `distance_m` along, the
    /// frequencies log-spaced where `log`.
    pub fn new(
        spec: &TrackSpec,
        position_m: Option<f64>,
        distance_m: f64,
        log: bool,
        freqs_hz: &'a [f64],
        g: &[Complex64],
    ) -> Self {
        ReceptanceTable {
            support: spec.support_name(),
            position_m,
            distance_m,
            spacing: if log { "log" } else { "linear" },
            frequency_hz: freqs_hz,
            real: g.iter().map(|g| g.re).collect(),
            imag: g.iter().map(|g| g.im).collect(),
        }
    }

    /// The CSV `frequency_hz,real,imag` with a header row, each number in
    /// its shortest round-tripping form ([`push_f64`]).
    pub fn csv(&self) -> String {
        let mut s = String::from("frequency_hz,real,imag\n");
        for ((f, re), im) in self.frequency_hz.iter().zip(&self.real).zip(&self.imag) {
            for (x, end) in [(f, ','), (re, ','), (im, '\n')] {
                push_f64(&mut s, *x);
                s.push(end);
            }
        }
        s
    }
}

/// What a receptance run asks of a track (the command line's `receptance`
/// flags): the load position (default: the track's contact position) and
/// the positions compared with it, the distance to the response (m) and
/// the band (Hz), and whether the decay rates of rail waves are wanted.
#[derive(Debug, Clone, Copy)]
pub struct ReceptanceRequest<'a> {
    /// The load position.
    pub position: Option<ContactPosition>,
    /// The positions drawn beside it.
    pub compare: &'a [ContactPosition],
    /// The distance along the rail from the load to the response, m.
    pub distance: f64,
    /// The lowest frequency, Hz.
    pub fmin: f64,
    /// The highest frequency, Hz.
    pub fmax: f64,
    /// Whether the decay rates of rail waves are asked for.
    pub decay: bool,
}

impl ReceptanceRequest<'_> {
    /// Checks the request against the track `spec` of the file `path`:
    /// each position in the bay (a measured receptance takes none), a
    /// measured receptance's band holding [fmin, fmax] (it is not
    /// extrapolated), its distance 0 (a driving-point receptance) and no
    /// decay rates; compared positions on a discrete track only. The
    /// errors name the request's fields (`position`, `compare`, `fmin`,
    /// `fmax`, `distance`, `decay`) as typed fields.
    pub fn check(&self, spec: &TrackSpec, path: &Path) -> corrugation::Result<()> {
        spec.load_position(self.position)?;
        for p in self.compare {
            spec.load_position(Some(*p))
                .map_err(|e| Error::refused(message![Field::named("compare"), format!(": {e}")]))?;
        }
        match &spec.dynamics {
            RailDynamics::Measured(m) => {
                let (lo, hi) = m.band();
                if self.fmin < lo || self.fmax > hi {
                    return Err(Error::refused(message![
                        Field::named("fmin"),
                        format!(" {} to ", self.fmin),
                        Field::named("fmax"),
                        format!(
                            " {} Hz: outside the band of the measured receptance of {}, {lo} to {hi} Hz (a measured receptance is not extrapolated)",
                            self.fmax,
                            path.display()
                        )
                    ]));
                }
                if self.distance != 0.0 {
                    return Err(Error::invalid(
                        "distance",
                        self.distance,
                        "a measured receptance is a driving-point receptance (distance 0); a transfer receptance needs a modelled track",
                    ));
                }
                if self.decay {
                    return Err(Error::refused(message![
                        Field::named("decay"),
                        format!(
                            ": the decay rate of rail waves needs a modelled track ({} holds a measured receptance)",
                            path.display()
                        )
                    ]));
                }
            }
            RailDynamics::Modelled(t) => {
                if !self.compare.is_empty() && t.kind != SupportKind::Discrete {
                    return Err(Error::refused(message![
                        Field::named("compare"),
                        ": a continuous support is the same at every position; compare positions on a discrete track"
                    ]));
                }
            }
        }
        Ok(())
    }
}

/// The analytic profile after the passes (the command line's `analytic
/// --format json`): the initial profile's name, the passes n, the
/// arithmetic used, the positions x (m), z_n(x) (m), the error estimate
/// (m) overall and at each point, the delta term's coefficient (m^2, an
/// impulse only), and the model's form and contact filter.
#[derive(Debug, Serialize)]
pub struct AnalyticDocument<'a> {
    /// "impulse", "step", "sine" or "bump".
    pub profile: &'static str,
    /// The number of passes n.
    pub passes: usize,
    /// "double" or "double-double".
    pub precision: &'static str,
    /// Positions, m.
    pub x: &'a [f64],
    /// z_n(x), m.
    pub z: &'a [f64],
    /// The largest point error, m.
    pub error_estimate: f64,
    /// The error estimate at each x, m.
    pub point_error: &'a [f64],
    /// alpha^n A, m^2, of an impulse's delta(x) term (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub delta_coefficient: Option<f64>,
    /// "modes" or "sections" (the fitted form).
    pub model_form: &'static str,
    /// The model's contact filter, "none" or "hertz".
    pub contact_filter: &'static str,
}

impl<'a> AnalyticDocument<'a> {
    /// The document of `result`, the profile named `profile`, on `model`
    /// (its form "sections" where fitted, else "modes").
    pub fn new(profile: &'static str, result: &'a AnalyticProfile, model: &ModalModel) -> Self {
        let model_form = if model.is_fitted() {
            "sections"
        } else {
            "modes"
        };
        AnalyticDocument {
            profile,
            passes: result.passes,
            precision: result.precision_used.name(),
            x: &result.x,
            z: &result.z,
            error_estimate: result.error_estimate,
            point_error: &result.point_error,
            delta_coefficient: result.delta_coefficient,
            model_form,
            contact_filter: model.filter().name(),
        }
    }
}

/// The receptances G (m/N) of the track `spec` at the frequencies
/// `freqs` (Hz), the load at `position` and the response `distance` (m)
/// along the rail ([`TrackSpec::receptances`]); one that is not a finite
/// number is refused, naming its frequency.
pub fn finite_receptances(
    spec: &TrackSpec,
    position: Option<ContactPosition>,
    distance: f64,
    freqs: &[f64],
) -> anyhow::Result<Vec<Complex64>> {
    let g = spec.receptances(position, distance, freqs)?;
    match g
        .iter()
        .position(|g| !(g.re.is_finite() && g.im.is_finite()))
    {
        Some(k) => anyhow::bail!("the receptance at {} Hz is not a finite number", freqs[k]),
        None => Ok(g),
    }
}

/// The line that sums up an analytic profile beside its CSV: the passes,
/// the arithmetic, the error estimate (m) and an impulse's delta
/// coefficient (m^2), each number in its shortest round-tripping form.
pub fn analytic_summary(result: &AnalyticProfile) -> String {
    let mut s = format!(
        "analytic: {} passes, {} precision, error estimate ",
        result.passes,
        result.precision_used.name()
    );
    push_f64(&mut s, result.error_estimate);
    s.push_str(" m");
    if let Some(d) = result.delta_coefficient {
        s.push_str(", delta coefficient ");
        push_f64(&mut s, d);
        s.push_str(" m^2");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use corrugation::analytic::{AnalyticSolution, InitialProfile};

    #[test]
    fn the_receptance_csv_reads_back_to_the_same_numbers() {
        let csv = "frequency_hz,real,imag\n10,1e-8,-1e-9\n1000,-1e-11,-1e-10\n";
        let toml = "support = \"measured\"\nmeasured = \"r.csv\"\n";
        let spec = TrackSpec::from_toml_str(toml, |_| Ok(csv.into())).unwrap();
        let freqs = [10.0, 123.456, 1000.0];
        let g = spec.receptances(None, 0.0, &freqs).unwrap();
        let t = ReceptanceTable::new(&spec, None, 0.0, true, &freqs, &g);
        let rows: Vec<Vec<f64>> = t
            .csv()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), 3);
        for (row, (f, g)) in rows.iter().zip(freqs.iter().zip(&g)) {
            assert_eq!(row, &[*f, g.re, g.im]);
        }
        let v = serde_json::to_value(&t).unwrap();
        assert_eq!(v["spacing"], "log");
        assert_eq!(v["position_m"], serde_json::Value::Null);
    }

    #[test]
    fn a_measured_receptance_refuses_what_it_does_not_hold() {
        let csv = "frequency_hz,real,imag\n10,1e-8,-1e-9\n1000,-1e-11,-1e-10\n";
        let toml = "support = \"measured\"\nmeasured = \"r.csv\"\n";
        let spec = TrackSpec::from_toml_str(toml, |_| Ok(csv.into())).unwrap();
        let ok = ReceptanceRequest {
            position: None,
            compare: &[],
            distance: 0.0,
            fmin: 10.0,
            fmax: 1000.0,
            decay: false,
        };
        let path = Path::new("m.toml");
        assert!(ok.check(&spec, path).is_ok());
        let flags = [
            ("fmin", "--fmin"),
            ("fmax", "--fmax"),
            ("distance", "--distance"),
        ];
        let e = |r: ReceptanceRequest| {
            crate::fields::render_error(&r.check(&spec, path).unwrap_err(), &flags)
        };
        // Just outside the measured band, on either side.
        let wide = ReceptanceRequest { fmin: 9.99, ..ok };
        assert!(
            e(wide).starts_with("--fmin 9.99 to --fmax 1000 Hz: outside the band"),
            "{}",
            e(wide)
        );
        assert!(e(wide).contains("m.toml, 10 to 1000 Hz"));
        assert!(
            ReceptanceRequest { fmax: 1000.5, ..ok }
                .check(&spec, path)
                .is_err()
        );
        let far = ReceptanceRequest {
            distance: 0.5,
            ..ok
        };
        assert!(e(far).starts_with("--distance = 0.5: a measured receptance is a driving-point"));
        let decay = ReceptanceRequest { decay: true, ..ok };
        assert!(e(decay).starts_with("decay: the decay rate of rail waves needs a modelled track"));
        let moved = ReceptanceRequest {
            position: Some(ContactPosition::Midspan),
            ..ok
        };
        assert!(e(moved).starts_with("position = midspan: "), "{}", e(moved));
    }

    #[test]
    fn the_finite_receptances_are_the_tracks() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../examples/track-60e1-discrete.toml"
        );
        let text = std::fs::read_to_string(path).unwrap();
        let spec = TrackSpec::from_toml_str(&text, |_| unreachable!("modelled")).unwrap();
        let freqs = [50.0, 500.0, 1000.0];
        let g = finite_receptances(&spec, None, 0.0, &freqs).unwrap();
        for (f, g) in freqs.iter().zip(&g) {
            assert_eq!(*g, spec.receptance(None, 0.0, *f).unwrap());
        }
        // The track's own refusal passes through.
        assert!(finite_receptances(&spec, None, f64::NAN, &freqs).is_err());
    }

    #[test]
    fn the_analytic_document_has_its_keys_in_order() {
        let model = ModalModel::example(1e-4);
        let profile = InitialProfile::Step { height: 1e-7 };
        let sol = AnalyticSolution::new(&model, &[1.0, 1.0], profile).unwrap();
        let r = sol.profile_at(&[0.01, 0.02]).unwrap();
        let doc = AnalyticDocument::new("step", &r, &model);
        let text = serde_json::to_string(&doc).unwrap();
        let keys = [
            "profile",
            "passes",
            "precision",
            "x",
            "z",
            "error_estimate",
            "point_error",
            "model_form",
            "contact_filter",
        ];
        let at: Vec<usize> = keys
            .iter()
            .map(|k| text.find(&format!("\"{k}\"")).unwrap())
            .collect();
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{text}");
        // No delta term but for an impulse.
        assert!(!text.contains("delta_coefficient"));
        assert_eq!(doc.passes, 2);
        let line = analytic_summary(&r);
        let at = line.find("error estimate ").unwrap() + "error estimate ".len();
        let said: f64 = line[at..line.len() - 2].parse().unwrap();
        assert_eq!(said, r.error_estimate);
        assert!(line.starts_with("analytic: 2 passes, "), "{line}");
        assert_eq!(doc.contact_filter, model.filter().name());
        // The form is the model's: modes, or the sections of a fitted one.
        assert_eq!(doc.model_form, "modes");
        let fitted = ModalModel::example_section_form(1e-4);
        assert!(fitted.is_fitted());
        assert_eq!(
            AnalyticDocument::new("step", &r, &fitted).model_form,
            "sections"
        );
    }
}
