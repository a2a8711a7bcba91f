//! Figures 8 and 10: the uniform, triangular and normal densities matched by
//! variance and by 95 % width (eq 30-32, 37).

use crate::error::Result;
use crate::figures::{Curve, CurveStyle, Figure};
use crate::pass::transfer::linear_grid;
use crate::speed::{Family, SpeedDistribution, Spread};

/// The three families compared throughout the paper, with their labels.
pub const FAMILIES: [(Family, &str); 3] = [
    (Family::Uniform, "uniform"),
    (Family::Triangular, "triangular"),
    (Family::Normal, "normal"),
];

fn density_figure(stem: &str, title: &str, spread: Spread, note: String) -> Result<Figure> {
    let mut fig = Figure::new(
        stem,
        title,
        "speed ratio x = pass speed / mean speed",
        "probability density p(x)",
    );
    let xs = linear_grid(0.75, 1.25, 1001);
    for (k, (family, name)) in FAMILIES.iter().enumerate() {
        let d = SpeedDistribution::symmetric(*family, spread)?;
        let ys = xs.iter().map(|&x| d.pdf(x).unwrap_or(0.0)).collect();
        fig.curves
            .push(Curve::new(*name, xs.clone(), ys, CurveStyle::Line, k));
    }
    fig.note = Some(note);
    fig.y_from_zero = true;
    Ok(fig)
}

/// Figure 8: densities with matched variance (standard deviation `std`).
pub fn fig08(std: f64) -> Result<Figure> {
    density_figure(
        "fig08_densities_matched_variance",
        "Fig 8: speed distributions with matched variance",
        Spread::Std(std),
        format!(
            "standard deviation {:.1} % of the mean speed for all three",
            100.0 * std
        ),
    )
}

/// Figure 10: densities with matched 95 % width `width`.
pub fn fig10(width: f64) -> Result<Figure> {
    density_figure(
        "fig10_densities_matched_width95",
        "Fig 10: speed distributions with matched 95 % width",
        Spread::Width95(width),
        format!(
            "95 % of passes within a width of {:.1} % of the mean speed for all three",
            100.0 * width
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matched_densities_have_the_matched_property() {
        let f = fig08(0.05).unwrap();
        assert_eq!(f.curves.len(), 3);
        for c in &f.curves {
            // Trapezoid integral of the density over [0.75, 1.25]: the normal
            // loses 2 Phi(-5) ~ 6e-7 to its tails; a jump of the uniform
            // density (height 5.8) costs up to h * 5.8 / 2 = 1.4e-3 per edge.
            let h = c.x[1] - c.x[0];
            let area: f64 = c.y.windows(2).map(|w| 0.5 * (w[0] + w[1]) * h).sum();
            assert!((area - 1.0).abs() < 3e-3, "{} {area}", c.label);
        }
        // Closed-form peak heights at std s: triangle 1/(sqrt(6) s) = 8.16,
        // normal 1/(sqrt(2 pi) s) = 7.98, uniform 1/(2 sqrt(3) s) = 5.77.
        let peak = |f: &Figure, l: &str| f.curve(l).unwrap().y.iter().cloned().fold(0.0, f64::max);
        assert!((peak(&f, "triangular") - 1.0 / (6f64.sqrt() * 0.05)).abs() < 1e-2);
        assert!(
            (peak(&f, "normal") - 1.0 / ((2.0 * std::f64::consts::PI).sqrt() * 0.05)).abs() < 1e-2
        );
        assert!((peak(&f, "uniform") - 1.0 / (2.0 * 3f64.sqrt() * 0.05)).abs() < 1e-2);
        // Matched 95 % width 0.2: uniform 0.95/0.2 = 4.75, the others near 7.8.
        let g = fig10(0.2).unwrap();
        assert!((peak(&g, "uniform") - 0.95 / 0.2).abs() < 1e-2);
        assert!(peak(&g, "triangular") > 7.7 && peak(&g, "normal") > 7.7);
    }
}
