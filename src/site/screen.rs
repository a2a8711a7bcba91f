//! Screening of an observed speed log before any growth is computed: a row
//! far from the bulk of the log (a speed recorded in the wrong unit, a
//! train that stopped, a detector's glitch) would otherwise move the mean
//! speed, the growth and, through the observed range, the limits of the
//! optimal policy. See docs/hardening-site.md, "Measured data that lies".
//!
//! * Outliers: rows farther than [`OUTLIER_IQR_MULTIPLE`] interquartile
//!   ranges from the median speed are left out of every result and listed
//!   by row. The quartiles and the median are the linearly interpolated
//!   sample quantiles (type 7); the interquartile range is taken as at least
//!   [`MIN_IQR_FRACTION`] of the median, so that a log whose middle half
//!   holds one value does not make every other speed an outlier.
//! * Policy limits: unless given, the [`LIMIT_TAIL`] and 1 - [`LIMIT_TAIL`]
//!   quantiles of the kept speeds (the smallest kept speed with at least
//!   0.5 % of the kept rows at or below it, and its mirror), so one or two
//!   extreme rows do not set the range a policy may use; below 200 rows
//!   these are the lowest and highest kept speeds.

use serde::Serialize;

/// Rows farther than this many interquartile ranges from the median speed
/// are outliers, left out.
pub const OUTLIER_IQR_MULTIPLE: f64 = 5.0;

/// The interquartile range used for the outlier rule is at least this
/// fraction of the median speed (2 %, the spread of one service's speeds).
pub const MIN_IQR_FRACTION: f64 = 0.02;

/// Fraction of the kept rows below the lower and above the upper default
/// policy limit at most: 0.5 %.
pub const LIMIT_TAIL: f64 = 0.005;

/// A row of the speed log left out as an outlier.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExcludedRow {
    /// Its row: the line of the file where the speeds came with lines
    /// ([`super::SiteInputs::speed_rows`]), else its position from 1.
    pub row: usize,
    /// Its speed, m/s.
    pub speed_ms: f64,
    /// The same in km/h.
    pub speed_kmh: f64,
    /// (speed - median) / interquartile range: beyond -5 or 5.
    pub iqr_from_median: f64,
}

/// The outlier rule as applied to one log (speeds in km/h).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutlierRule {
    /// Median speed of the whole log, km/h.
    pub median_kmh: f64,
    /// Interquartile range used (at least 2 % of the median), km/h.
    pub iqr_kmh: f64,
    /// Rows farther than this many interquartile ranges are left out.
    pub iqr_multiple: f64,
    /// [lowest, highest] speed kept, km/h: median -+ 5 IQR.
    pub kept_range_kmh: [f64; 2],
}

/// A screened speed log.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Screened {
    /// The kept speeds, m/s, in log order.
    pub kept: Vec<f64>,
    /// The rows left out, in log order.
    pub excluded: Vec<ExcludedRow>,
    /// The rule.
    pub rule: OutlierRule,
    /// The [`LIMIT_TAIL`] and 1 - [`LIMIT_TAIL`] quantiles of the kept
    /// speeds, m/s.
    pub quantiles: (f64, f64),
}

/// The type-7 sample quantile of sorted values at probability p.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    let h = (sorted.len() - 1) as f64 * p;
    let i = h.floor() as usize;
    let j = (i + 1).min(sorted.len() - 1);
    sorted[i] + (sorted[j] - sorted[i]) * (h - i as f64)
}

/// The symmetric nearest-rank tail quantiles of sorted values: the k-th
/// smallest and k-th largest, k = ceil(tail n) (at least 1).
fn tail_quantiles(sorted: &[f64], tail: f64) -> (f64, f64) {
    let n = sorted.len();
    let k = ((tail * n as f64).ceil() as usize).clamp(1, n);
    (sorted[k - 1], sorted[n - k])
}

fn sorted(v: &[f64]) -> Vec<f64> {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    s
}

/// Screens `speeds` (m/s, finite and > 0, at least one) whose rows are
/// `rows` (empty: 1, 2, ...).
pub(super) fn screen(speeds: &[f64], rows: &[usize]) -> Screened {
    let all = sorted(speeds);
    let median = quantile(&all, 0.5);
    let iqr = (quantile(&all, 0.75) - quantile(&all, 0.25)).max(MIN_IQR_FRACTION * median);
    let (lo, hi) = (
        median - OUTLIER_IQR_MULTIPLE * iqr,
        median + OUTLIER_IQR_MULTIPLE * iqr,
    );
    let mut kept = Vec::with_capacity(speeds.len());
    let mut excluded = Vec::new();
    for (k, &v) in speeds.iter().enumerate() {
        if (lo..=hi).contains(&v) {
            kept.push(v);
        } else {
            excluded.push(ExcludedRow {
                row: rows.get(k).copied().unwrap_or(k + 1),
                speed_ms: v,
                speed_kmh: v * 3.6,
                iqr_from_median: (v - median) / iqr,
            });
        }
    }
    let quantiles = tail_quantiles(&sorted(&kept), LIMIT_TAIL);
    Screened {
        kept,
        excluded,
        rule: OutlierRule {
            median_kmh: median * 3.6,
            iqr_kmh: iqr * 3.6,
            iqr_multiple: OUTLIER_IQR_MULTIPLE,
            kept_range_kmh: [lo * 3.6, hi * 3.6],
        },
        quantiles,
    }
}

/// The screened logs of a traffic's types pooled as the speeds of one
/// log at the reference speed `v_ref` (m/s): each type's kept speeds over
/// its own mean `means[i]` times `v_ref`, in type order; the rows left out
/// of every log; the first log's rule; the tail quantiles of the pooled
/// speeds (the default limits of a policy of common speed ratios).
pub(super) fn pooled(logs: &[Screened], means: &[f64], v_ref: f64) -> Screened {
    let kept: Vec<f64> = logs
        .iter()
        .zip(means)
        .flat_map(|(s, &m)| s.kept.iter().map(move |v| v / m * v_ref))
        .collect();
    let quantiles = tail_quantiles(&sorted(&kept), LIMIT_TAIL);
    Screened {
        kept,
        excluded: logs.iter().flat_map(|s| s.excluded.clone()).collect(),
        rule: logs[0].rule.clone(),
        quantiles,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_bad_row_is_left_out_and_named() {
        // 400 speeds 70 .. 90 km/h and one row at 8.1 km/h, one at 800.
        let mut v: Vec<f64> = (0..400).map(|k| (70.0 + 0.05 * k as f64) / 3.6).collect();
        v.insert(57, 8.1 / 3.6);
        v.push(800.0 / 3.6);
        let rows: Vec<usize> = (0..v.len()).map(|k| k + 3).collect();
        let s = screen(&v, &rows);
        assert_eq!(s.kept.len(), 400);
        let got: Vec<(usize, f64)> = s.excluded.iter().map(|e| (e.row, e.speed_kmh)).collect();
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].0, 60);
        assert!((got[0].1 - 8.1).abs() < 1e-9);
        assert_eq!(got[1].0, 404);
        // Quantiles of the 400 kept rows: the 2nd smallest and 2nd largest.
        assert!((s.quantiles.0 * 3.6 - 70.05).abs() < 1e-9);
        assert!((s.quantiles.1 * 3.6 - 89.9).abs() < 1e-9);
    }

    #[test]
    fn equal_speeds_are_no_outliers_and_small_logs_keep_their_range() {
        let s = screen(&[22.0, 22.0, 22.0, 22.3], &[]);
        assert!(s.excluded.is_empty());
        let s = screen(&[21.0, 22.0, 23.0], &[]);
        assert_eq!(s.quantiles, (21.0, 23.0));
        // Far from a log of one value: beyond 5 x 2 % of the median.
        let s = screen(&[22.0, 22.0, 22.0, 22.0, 22.0, 22.0, 22.0, 30.0], &[]);
        assert_eq!(s.excluded.len(), 1);
        assert_eq!(s.excluded[0].row, 8);
    }
}
