//! The figures of a receptance plot (`receptance --plot`), stacked: the
//! magnitude in dB re 1 m/N over the phase in degrees, against frequency on
//! a log10 axis, one curve per position. Pure data: the command line draws
//! them.

use num_complex::Complex64;

use crate::figures::{Curve, CurveStyle, Figure, LogAxis, Scale};

/// The magnitude figure (20 log10 |G|, dB re 1 m/N, titled `title`) and
/// the phase figure (arg G, degrees, held to -180..180) of the receptances
/// `curves` (a label and G(f) in m/N at each of `freqs_hz`), against
/// frequency on a log10 axis over the whole decades around `freqs_hz`.
///
/// # Example
///
/// ```
/// use corrugation::track::receptance_figures;
/// use num_complex::Complex64;
/// let g = vec![Complex64::new(1e-9, -1e-9); 2];
/// let figs = receptance_figures("t", &[100.0, 1000.0], &[("midspan".into(), g)]);
/// assert_eq!(figs.len(), 2);
/// assert!((figs[0].curves[0].y[0] - 20.0 * (2f64.sqrt() * 1e-9).log10()).abs() < 1e-9);
/// assert!((figs[1].curves[0].y[0] + 45.0).abs() < 1e-9);
/// ```
pub fn receptance_figures(
    title: &str,
    freqs_hz: &[f64],
    curves: &[(String, Vec<Complex64>)],
) -> Vec<Figure> {
    let figure = |stem: &str, title: &str, y_label: &str, f: &dyn Fn(Complex64) -> f64| {
        let mut fig = Figure::new(stem, title, "frequency, Hz", y_label);
        for (k, (label, g)) in curves.iter().enumerate() {
            let y = g.iter().map(|&v| f(v)).collect();
            fig.curves.push(Curve::new(
                label.clone(),
                freqs_hz.to_vec(),
                y,
                CurveStyle::Line,
                k,
            ));
        }
        if let Some(axis) = LogAxis::fit(freqs_hz.iter().copied()) {
            fig.x_scale = Scale::Log10(axis);
        }
        fig
    };
    let mut phase = figure("receptance_phase", "Phase", "phase, degrees", &|g| {
        g.arg().to_degrees()
    });
    phase.y_limits = Some((-180.0, 180.0));
    vec![
        figure("receptance_magnitude", title, "|G|, dB re 1 m/N", &|g| {
            20.0 * g.norm().log10()
        }),
        phase,
    ]
}
