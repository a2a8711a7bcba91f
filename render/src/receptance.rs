//! The plot of a track's rail receptance (the command line's `receptance
//! --plot`): the magnitude |G| in dB re 1 m/N over the phase in degrees,
//! against frequency in Hz on a log axis
//! ([`corrugation::track::receptance_figures`]), one curve per load
//! position, each labelled where it is ([`position_label`]).
//!
//! # Example
//!
//! ```
//! use corrugation::track::spec::TrackSpec;
//! use corrugation_render::PlotFormat;
//! use corrugation_render::receptance::receptance_plot;
//! use num_complex::Complex64;
//! let csv = "frequency_hz,real,imag\n10,1e-8,-1e-9\n100,1e-9,-1e-9\n1000,-1e-11,-1e-10\n";
//! let toml = "support = \"measured\"\nmeasured = \"r.csv\"\n";
//! let spec = TrackSpec::from_toml_str(toml, |_| Ok(csv.into())).unwrap();
//! let freqs = [10.0, 100.0, 1000.0];
//! let g = spec.receptances(None, 0.0, &freqs).unwrap();
//! let track = std::path::Path::new("measured.toml");
//! let svg = receptance_plot(PlotFormat::Svg, &spec, track, 0.0, &freqs, (None, &g), &[]).unwrap();
//! let svg = String::from_utf8(svg).unwrap();
//! assert!(svg.contains("Rail receptance, measured (measured.toml)"));
//! ```

use std::path::Path;

use anyhow::Result;
use corrugation::track::SupportKind;
use corrugation::track::spec::{ContactPosition, RailDynamics, TrackSpec};
use num_complex::Complex64;

use crate::{Arrangement, PlotFormat};

/// The plot's size, pixels: magnitude over phase.
pub const PLOT_SIZE: (u32, u32) = (1000, 900);

/// The label of the receptance of `spec` at load position `p` (default:
/// its contact position) with the response `distance` m along the rail:
/// "measured", "continuous support", "above a sleeper", "midspan" or
/// "x m past a sleeper", then ", response d m along" where d is not 0.
pub fn position_label(spec: &TrackSpec, p: Option<ContactPosition>, distance: f64) -> String {
    let at = match (&spec.dynamics, p.unwrap_or(spec.contact_position)) {
        (RailDynamics::Measured(_), _) => "measured".to_string(),
        (RailDynamics::Modelled(t), _) if t.kind == SupportKind::Continuous => {
            "continuous support".to_string()
        }
        (_, ContactPosition::Sleeper) => "above a sleeper".to_string(),
        (_, ContactPosition::Midspan) => "midspan".to_string(),
        (_, ContactPosition::Offset(x)) => format!("{x} m past a sleeper"),
    };
    if distance == 0.0 {
        at
    } else {
        format!("{at}, response {distance} m along")
    }
}

/// The plot of the receptances (m/N) of `spec`, read from the file
/// `track`, at `freqs_hz` with the response `distance` m along the rail:
/// `first` (a load position and its receptances, already computed) and
/// each position of `compare` (computed here), in `format` at
/// [`PLOT_SIZE`]; the bytes of the PNG or SVG file.
pub fn receptance_plot(
    format: PlotFormat,
    spec: &TrackSpec,
    track: &Path,
    distance: f64,
    freqs_hz: &[f64],
    first: (Option<ContactPosition>, &[Complex64]),
    compare: &[ContactPosition],
) -> Result<Vec<u8>> {
    let mut curves = vec![(position_label(spec, first.0, distance), first.1.to_vec())];
    for p in compare {
        let v = spec.receptances(Some(*p), distance, freqs_hz)?;
        curves.push((position_label(spec, Some(*p), distance), v));
    }
    let title = format!(
        "Rail receptance, {} ({})",
        spec.support_name(),
        track.display()
    );
    let figures = corrugation::track::receptance_figures(&title, freqs_hz, &curves);
    format.render(PLOT_SIZE, &figures, Arrangement::Column)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn measured() -> TrackSpec {
        let csv = "frequency_hz,real,imag\n10,1e-8,-1e-9\n100,1e-9,-1e-9\n1000,-1e-11,-1e-10\n";
        let toml = "support = \"measured\"\nmeasured = \"r.csv\"\n";
        TrackSpec::from_toml_str(toml, |_| Ok(csv.into())).unwrap()
    }

    #[test]
    fn labels_say_where_the_load_is() {
        let m = measured();
        assert_eq!(position_label(&m, None, 0.0), "measured");
        assert_eq!(
            position_label(&m, None, 0.5),
            "measured, response 0.5 m along"
        );
    }

    #[test]
    fn the_plot_draws_each_position_in_the_format_asked() {
        let m = measured();
        let freqs = [10.0, 100.0, 1000.0];
        let g = m.receptances(None, 0.0, &freqs).unwrap();
        let png = receptance_plot(
            PlotFormat::Png,
            &m,
            Path::new("t.toml"),
            0.0,
            &freqs,
            (None, &g),
            &[],
        )
        .unwrap();
        assert_eq!(&png[1..4], b"PNG");
        // A measured receptance cannot be moved: a compared position is
        // refused by the track, not drawn.
        let e = receptance_plot(
            PlotFormat::Svg,
            &m,
            Path::new("t.toml"),
            0.0,
            &freqs,
            (None, &g),
            &[ContactPosition::Midspan],
        )
        .unwrap_err();
        assert!(e.to_string().contains("cannot be moved"), "{e}");
    }
}
