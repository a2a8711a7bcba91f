//! The figures of the `optimize` plot of a modal model, side by side: the
//! optimal policy's probabilities against the speed ratio, and the log
//! growth per pass, E[ln|A(i w)|] (eq 13), against frequency near the peak
//! for the policy, the candidates and constant speed. Pure data: the
//! command line draws them.

use crate::figures::{Curve, CurveStyle, Figure};
use crate::pass::PassTransfer;

use super::Assessment;
use super::mixture::SpeedMixture;

/// Frequencies of the growth figure, log-spaced over 0.8-1.25 times the
/// peak frequency.
const GROWTH_POINTS: usize = 1200;

impl Assessment {
    /// The policy figure ([`Assessment::policy_figure`]) and the growth
    /// figure ([`Assessment::policy_growth_figure`]), left to right.
    pub fn plot_figures(&self) -> Vec<Figure> {
        vec![self.policy_figure(), self.policy_growth_figure()]
    }

    /// The optimal policy: each atom's probability (bars) against its
    /// speed ratio x.
    pub fn policy_figure(&self) -> Figure {
        let p = &self.policy;
        let mut fig = Figure::new(
            "optimize_policy",
            format!("optimal policy ({} atoms)", p.speed_ratio.len()),
            "speed ratio x",
            "probability",
        );
        fig.curves.push(Curve::new(
            "probability",
            p.speed_ratio.clone(),
            p.probability.clone(),
            CurveStyle::Bars,
            1,
        ));
        fig.y_from_zero = true;
        fig
    }

    /// E[ln|A(i w)|] per pass x 1e6 (eq 13, on the policy's peak model)
    /// against the frequency at the mean speed, 0.8-1.25 times the peak
    /// frequency, for the realised optimum and each candidate; the y axis
    /// symmetric about zero at three times the optimum's growth.
    pub fn policy_growth_figure(&self) -> Figure {
        let p = &self.policy;
        let tf = PassTransfer::new(&p.models[p.peak_model]);
        let (f0, f1) = (0.8 * p.peak_frequency_hz, 1.25 * p.peak_frequency_hz);
        let freqs: Vec<f64> = (0..=GROWTH_POINTS)
            .map(|k| f0 * (f1 / f0).powf(k as f64 / GROWTH_POINTS as f64))
            .collect();
        let curve = |label: String, m: &SpeedMixture, color: usize| {
            let y = freqs
                .iter()
                .map(|&f| 1e6 * m.expected_log_gain(&tf, std::f64::consts::TAU * f))
                .collect();
            Curve::new(label, freqs.clone(), y, CurveStyle::Line, color)
        };
        let mut fig = Figure::new(
            "optimize_growth",
            format!(
                "growth per pass (constant speed: G_r {:.3e})",
                self.baseline.log_growth.exp_m1()
            ),
            "frequency at mean speed, Hz",
            "E[ln|A|] per pass x 1e6",
        );
        fig.curves.push(curve(
            format!("optimum (G_r {:.3e})", p.growth_rate),
            &p.realised,
            1,
        ));
        for (c, color) in self.comparisons.iter().zip([0, 2, 3, 5]) {
            let label = format!(
                "{} (G_r {:.3e})",
                c.candidate.name,
                c.growth.log_growth.exp_m1()
            );
            fig.curves.push(curve(label, &c.candidate.mixture, color));
        }
        let ymax = 1e6 * p.log_growth * 3.0;
        fig.y_limits = (ymax > 0.0).then_some((-ymax, ymax));
        fig
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ModalModel;
    use crate::optimize::{MeanConstraint, OptimizeSettings, PolicyLimits, assess};

    /// The growth figure's curve of the optimum is E[ln|A|] of the realised
    /// policy: its maximum over the figure's band is the policy's verified
    /// worst growth (the LP's minimax, checked on a finer grid than the
    /// figure's), within the grid's resolution: never above it by more
    /// than 1e-3 of it, and within 2 % below it.
    #[test]
    fn the_optimum_s_curve_peaks_at_the_policy_s_growth() {
        let limits = PolicyLimits {
            min_ratio: 0.95,
            max_ratio: 1.05,
            max_std: None,
            mean: MeanConstraint::MeanSpeed,
        };
        let settings = OptimizeSettings {
            atoms: Some(41),
            band_hz: Some((250.0, 350.0)),
            ..OptimizeSettings::default()
        };
        let a = assess(&ModalModel::example(2e-7), &limits, &settings).unwrap();
        let figs = a.plot_figures();
        assert_eq!(figs.len(), 2);
        let bars = &figs[0].curves[0];
        assert_eq!(bars.style, CurveStyle::Bars);
        assert!((bars.y.iter().sum::<f64>() - 1.0).abs() < 1e-9);
        let optimum = &figs[1].curves[0];
        let peak = optimum.y.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let worst = 1e6 * a.policy.log_growth;
        assert!(peak <= worst * (1.0 + 1e-3), "{peak} > {worst}");
        assert!(peak >= worst * 0.98, "{peak} << {worst}");
        assert_eq!(figs[1].y_limits, Some((-3.0 * worst, 3.0 * worst)));
    }
}
