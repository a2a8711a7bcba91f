//! Measured receptances: a table of complex receptances (m/N, e^{i w t})
//! at increasing frequencies, interpolated in its band, with checks that
//! name the likely mistake of a file that is not a receptance in this
//! convention.
//!
//! **Interpolation.** Between two measured frequencies f_k < f < f_{k+1}
//! the magnitude and the phase are interpolated, not the real and
//! imaginary parts:
//!
//! ```text
//! t = (ln f - ln f_k) / (ln f_{k+1} - ln f_k)          (t = (f - f_k) / (f_{k+1} - f_k) when f_k = 0)
//! ln|G(f)| = (1 - t) ln|G_k| + t ln|G_{k+1}|
//! arg G(f) = (1 - t) phi_k + t phi_{k+1}               (phi unwrapped along the table)
//! ```
//!
//! A track receptance is close to a power law of frequency over a short
//! step away from its resonances (|G| ~ f^0 below the track resonance,
//! f^-1 to f^-1.5 above it) and its phase moves smoothly, so log-log
//! interpolation of the magnitude is exact on a power law and the phase
//! never passes through the small magnitudes that straight-line
//! interpolation of the real and imaginary parts gives between two points
//! of different phase. At a measured frequency the measured value is
//! returned exactly. The phase is unwrapped by taking, at each point, the
//! branch nearest to the previous point's phase: a table whose phase turns
//! by more than pi between two rows is ambiguous under any rule.
//!
//! **Checks** ([`check_plausible`]): a passive receptance in the e^{i w t}
//! convention has Im G <= 0 at every frequency, and the magnitude of a
//! track's receptance falls over a band of a decade or more; a mobility
//! (velocity per force, i w G) falls one power of frequency more slowly and
//! an accelerance (-w^2 G) two. The thresholds are in
//! [`RECEPTANCE_MAX_SLOPE`] and [`MOBILITY_MAX_SLOPE`].

use num_complex::Complex64;

use crate::error::{Error, Result};
use crate::formats::ReceptanceTable;
use crate::plausible::{Plausibility, RECEPTANCE};

/// The refusal of the first row of `table` whose |G| (non-zero) lies
/// outside [`RECEPTANCE`], with its line; `None` if every row is inside.
fn rows_outside(table: &ReceptanceTable) -> Option<Error> {
    let outside: Vec<usize> = (0..table.receptance.len())
        .filter(|&k| {
            let m = table.receptance[k].norm();
            m != 0.0 && !RECEPTANCE.contains(m)
        })
        .collect();
    let &k = outside.first()?;
    let m = table.receptance[k].norm();
    Some(Error::at_line(
        WHAT,
        table.lines[k],
        None,
        format!(
            "|G| = {m:e} m/N: {} ({} of {} rows outside)",
            RECEPTANCE.reason(m),
            outside.len(),
            table.receptance.len()
        ),
    ))
}

/// The kind of input, as errors name it.
const WHAT: &str = "measured receptance";

/// The slope check ([`magnitude_slope`]) is made only on a band whose
/// highest frequency is at least this many times its lowest non-zero one:
/// over a narrower band the slope of a receptance near a resonance says
/// nothing about the quantity.
pub const MIN_SLOPE_BAND_RATIO: f64 = 10.0;

/// The largest magnitude slope d ln|G| / d ln f (least squares over a band
/// of a decade or more) accepted for a receptance. The example track's
/// receptances (continuous, above a sleeper, at midspan, 20 Hz to 3 kHz)
/// have slopes from -0.97 to -0.31 over every band of a decade or more in
/// it, and their mobilities slopes from 0.03 to 0.69: the threshold lies in
/// the gap.
pub const RECEPTANCE_MAX_SLOPE: f64 = -0.15;

/// The largest magnitude slope taken as a mobility; above it the values
/// look like an accelerance (the example track's accelerances: 1.03 to
/// 1.69).
pub const MOBILITY_MAX_SLOPE: f64 = 0.85;

/// A measured receptance, m/N (e^{i w t}), interpolated in its band by the
/// rule of the module documentation.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredReceptance {
    frequency_hz: Vec<f64>,
    values: Vec<Complex64>,
    log_magnitude: Vec<f64>,
    phase: Vec<f64>,
}

impl MeasuredReceptance {
    /// A measured receptance from its frequencies (Hz: finite, >= 0,
    /// strictly increasing, at least two) and values (m/N, e^{i w t}:
    /// finite, non-zero), checked by [`check_plausible`].
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::track::measured::MeasuredReceptance;
    /// use num_complex::Complex64;
    ///
    /// // |G| = 1e-8 (f / 100 Hz)^-1, phase -90 degrees: a power law in its band.
    /// let f = vec![10.0, 100.0, 1000.0];
    /// let g: Vec<Complex64> = f.iter().map(|&f| Complex64::new(0.0, -1e-6 / f)).collect();
    /// let m = MeasuredReceptance::new(f, g).unwrap();
    /// assert_eq!(m.band(), (10.0, 1000.0));
    /// // Between the points, exact on a power law (to rounding).
    /// let g316 = m.at(316.0).unwrap();
    /// assert!((g316.im / (-1e-6 / 316.0) - 1.0).abs() < 1e-12);
    /// assert!(m.at(2000.0).unwrap_err().to_string().contains("10 to 1000 Hz"));
    /// ```
    pub fn new(frequency_hz: Vec<f64>, values: Vec<Complex64>) -> Result<Self> {
        if frequency_hz.len() != values.len() {
            return Err(Error::invalid(
                "values",
                format!("{} values", values.len()),
                format!(
                    "one value per frequency ({} frequencies)",
                    frequency_hz.len()
                ),
            ));
        }
        if frequency_hz.len() < 2 {
            return Err(Error::invalid(
                "frequency_hz",
                format!("{} frequencies", frequency_hz.len()),
                "at least two are needed to interpolate",
            ));
        }
        for (k, &f) in frequency_hz.iter().enumerate() {
            if !(f.is_finite() && f >= 0.0) {
                return Err(Error::invalid(
                    format!("frequency_hz[{k}]"),
                    f,
                    "must be a finite number >= 0",
                ));
            }
            if k > 0 && f <= frequency_hz[k - 1] {
                return Err(Error::invalid(
                    format!("frequency_hz[{k}]"),
                    f,
                    format!(
                        "frequencies must be strictly increasing (the one before is {})",
                        frequency_hz[k - 1]
                    ),
                ));
            }
        }
        for (k, g) in values.iter().enumerate() {
            if !(g.re.is_finite() && g.im.is_finite()) || g.norm() == 0.0 {
                return Err(Error::invalid(
                    format!("values[{k}]"),
                    g,
                    "must be finite and non-zero (a receptance of zero is an infinitely stiff track)",
                ));
            }
        }
        check_plausible(&frequency_hz, &values)?;
        let log_magnitude = values.iter().map(|g| g.norm().ln()).collect();
        let phase = unwrapped_phase(&values);
        Ok(MeasuredReceptance {
            frequency_hz,
            values,
            log_magnitude,
            phase,
        })
    }

    /// [`MeasuredReceptance::new`] from a parsed file; a zero value is
    /// refused with its line.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::formats::parse_receptance;
    /// use corrugation::track::measured::MeasuredReceptance;
    ///
    /// let t = parse_receptance("frequency_hz,real,imag\n10,1e-9,-1e-10\n20,1e-9,-2e-10\n").unwrap();
    /// let m = MeasuredReceptance::from_table(t).unwrap();
    /// assert_eq!(m.at(20.0).unwrap().im, -2e-10);
    /// let t = parse_receptance("frequency_hz,real,imag\n10,1e-9,-1e-10\n20,0,0\n").unwrap();
    /// assert_eq!(MeasuredReceptance::from_table(t).unwrap_err().line(), Some(3));
    /// ```
    pub fn from_table(table: ReceptanceTable) -> Result<Self> {
        Self::from_table_with(table, &mut Plausibility::strict())
    }

    /// [`MeasuredReceptance::from_table`] with every row's |G| checked
    /// against [`crate::plausible::RECEPTANCE`] (1e-14 to 1e-5 m/N) by
    /// `plausibility`: the first row outside is named with its line and
    /// the count of rows outside (a table in nm/N has every row 1e9 times
    /// too large).
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::formats::parse_receptance;
    /// use corrugation::plausible::Plausibility;
    /// use corrugation::track::measured::MeasuredReceptance;
    ///
    /// let t = parse_receptance("frequency_hz,real,imag\n10,1,-0.1\n20,1,-0.2\n").unwrap();
    /// let e = MeasuredReceptance::from_table(t.clone()).unwrap_err();
    /// assert!(e.to_string().contains("nm/N typed for m/N?"), "{e}");
    /// assert_eq!(e.line(), Some(2));
    /// let mut allow = Plausibility::allowing();
    /// assert!(MeasuredReceptance::from_table_with(t, &mut allow).is_ok());
    /// assert_eq!(allow.warnings().len(), 1);
    /// ```
    pub fn from_table_with(
        table: ReceptanceTable,
        plausibility: &mut Plausibility,
    ) -> Result<Self> {
        // The magnitudes are judged after the quantity and the convention
        // (a mobility's or an accelerance's are outside too: those checks
        // name the mistake better).
        let outside = rows_outside(&table);
        if let Some(k) = table.receptance.iter().position(|g| g.norm() == 0.0) {
            return Err(Error::at_line(
                WHAT,
                table.lines[k],
                None,
                "real = imag = 0: a receptance of zero is an infinitely stiff track",
            ));
        }
        let m = Self::new(table.frequency_hz, table.receptance)?;
        match outside {
            Some(e) => plausibility.refuse(e).map(|()| m),
            None => Ok(m),
        }
    }

    /// The band (lowest, highest frequency), Hz.
    pub fn band(&self) -> (f64, f64) {
        (
            self.frequency_hz[0],
            self.frequency_hz[self.frequency_hz.len() - 1],
        )
    }

    /// The measured frequencies, Hz.
    pub fn frequencies(&self) -> &[f64] {
        &self.frequency_hz
    }

    /// The measured values, m/N.
    pub fn values(&self) -> &[Complex64] {
        &self.values
    }

    /// The receptance at `frequency_hz`, m/N (e^{i w t}): the measured value
    /// at a measured frequency, interpolated (module documentation) between
    /// them; refused outside the band, with the band in the message.
    pub fn at(&self, frequency_hz: f64) -> Result<Complex64> {
        let (lo, hi) = self.band();
        if !(frequency_hz >= lo && frequency_hz <= hi) {
            return Err(Error::invalid(
                "frequency_hz",
                frequency_hz,
                format!(
                    "outside the band of the measured receptance, {lo} to {hi} Hz (a measured \
                     receptance is not extrapolated)"
                ),
            ));
        }
        let k = self.frequency_hz.partition_point(|&f| f < frequency_hz);
        if self.frequency_hz[k] == frequency_hz {
            return Ok(self.values[k]);
        }
        // f_{k-1} < frequency_hz < f_k.
        let (f0, f1) = (self.frequency_hz[k - 1], self.frequency_hz[k]);
        let t = if f0 > 0.0 {
            (frequency_hz / f0).ln() / (f1 / f0).ln()
        } else {
            frequency_hz / f1
        };
        let lerp = |v: &[f64]| (1.0 - t) * v[k - 1] + t * v[k];
        Ok(Complex64::from_polar(
            lerp(&self.log_magnitude).exp(),
            lerp(&self.phase),
        ))
    }
}

/// The phases of `values`, each on the branch nearest to the one before.
fn unwrapped_phase(values: &[Complex64]) -> Vec<f64> {
    let tau = std::f64::consts::TAU;
    let mut out: Vec<f64> = Vec::with_capacity(values.len());
    for g in values {
        let p = g.arg();
        let q = match out.last() {
            Some(&prev) => p + tau * ((prev - p) / tau).round(),
            None => p,
        };
        out.push(q);
    }
    out
}

/// The least-squares slope of ln|G| against ln f over the points with
/// f > 0, when the band of those points spans at least
/// [`MIN_SLOPE_BAND_RATIO`]; `None` for a narrower band.
///
/// # Example
///
/// ```
/// use corrugation::track::measured::magnitude_slope;
/// use num_complex::Complex64;
///
/// let f = [0.0, 10.0, 100.0, 1000.0];
/// let g: Vec<Complex64> = f.iter().map(|&f: &f64| Complex64::new(1.0 / (1.0 + f * f), 0.0)).collect();
/// let s = magnitude_slope(&f, &g).unwrap();
/// assert!((s + 2.0).abs() < 0.01, "{s}");
/// // Over less than a decade, no slope is taken.
/// assert_eq!(magnitude_slope(&[10.0, 50.0], &g[1..3]), None);
/// ```
pub fn magnitude_slope(frequency_hz: &[f64], values: &[Complex64]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = frequency_hz
        .iter()
        .zip(values)
        .filter(|(f, g)| **f > 0.0 && g.norm() > 0.0)
        .map(|(f, g)| (f.ln(), g.norm().ln()))
        .collect();
    let (first, last) = (pts.first()?, pts.last()?);
    if last.0 - first.0 < MIN_SLOPE_BAND_RATIO.ln() {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    Some(sxy / sxx)
}

/// How many of the points with f > 0 have a positive imaginary part, and
/// how many points with f > 0 there are.
fn positive_imaginary(frequency_hz: &[f64], values: &[Complex64]) -> (usize, usize) {
    let pts = frequency_hz.iter().zip(values).filter(|(f, _)| **f > 0.0);
    let n = pts.clone().count();
    (pts.filter(|(_, g)| g.im > 0.0).count(), n)
}

/// Refuses a table that does not look like a receptance in the e^{i w t}
/// convention, naming the likely mistake:
///
/// 1. the magnitude slope ([`magnitude_slope`], over a decade or more) above
///    [`MOBILITY_MAX_SLOPE`]: an accelerance (divide by -w^2);
/// 2. above [`RECEPTANCE_MAX_SLOPE`]: a mobility (divide by i w);
/// 3. more than half of the points with f > 0 with Im G > 0: the e^{-i w t}
///    convention (conjugate it).
///
/// In case 1 the message also says when the converted values would have a
/// mostly positive imaginary part (the other convention as well); in case
/// 2 the convention cannot be told from the values (i w G and the conjugate
/// of -i w G have imaginary parts of one sign), and the message says so.
/// Limitation: a receptance measured only below the track resonance,
/// where its magnitude still rises, can fail check 2.
///
/// # Example
///
/// ```
/// use corrugation::track::measured::check_plausible;
/// use num_complex::Complex64;
///
/// let f = [10.0, 100.0, 1000.0];
/// let g = [Complex64::new(1e-8, -1e-9), Complex64::new(1e-9, -1e-9), Complex64::new(-1e-11, -1e-10)];
/// assert!(check_plausible(&f, &g).is_ok());
/// let conj: Vec<Complex64> = g.iter().map(|g| g.conj()).collect();
/// assert!(check_plausible(&f, &conj).unwrap_err().to_string().contains("conjugate"));
/// ```
pub fn check_plausible(frequency_hz: &[f64], values: &[Complex64]) -> Result<()> {
    if let Some(s) = magnitude_slope(frequency_hz, values)
        && s > RECEPTANCE_MAX_SLOPE
    {
        let (quantity, how, power) = if s > MOBILITY_MAX_SLOPE {
            (
                "an accelerance (acceleration per force)",
                "divide by -w^2",
                2,
            )
        } else {
            ("a mobility (velocity per force)", "divide by i w", 1)
        };
        // The values converted back to a receptance, for the convention: an
        // accelerance's shows in the sign of the converted imaginary part; a
        // mobility's does not (i w G and the conjugate of -i w G have
        // imaginary parts of one sign).
        let converted: Vec<Complex64> = frequency_hz
            .iter()
            .zip(values)
            .map(|(&f, &g)| {
                let iw = Complex64::new(0.0, std::f64::consts::TAU * f);
                g / iw.powi(power)
            })
            .collect();
        let (pos, n) = positive_imaginary(frequency_hz, &converted);
        let also = if power == 1 {
            "; if the analyser uses the e^{-i w t} convention, conjugate it first (its values \
             cannot tell)"
        } else if 2 * pos > n {
            "; converted, its imaginary part would be mostly positive: it is also in the \
             e^{-i w t} convention (conjugate it too)"
        } else {
            ""
        };
        return Err(Error::parse(
            WHAT,
            format!(
                "the magnitude falls too slowly for a receptance: d ln|G| / d ln f = {s:.2} over \
                 the band (least squares; a track's receptance falls, slope <= \
                 {RECEPTANCE_MAX_SLOPE} over a decade or more); this looks like {quantity}: \
                 {how} (w = 2 pi f) to get the receptance in m/N{also}"
            ),
        ));
    }
    let (pos, n) = positive_imaginary(frequency_hz, values);
    if 2 * pos > n {
        return Err(Error::parse(
            WHAT,
            format!(
                "the imaginary part is positive at {pos} of {n} frequencies: a passive receptance \
                 in the e^{{i w t}} convention has imag <= 0; this looks like the e^{{-i w t}} \
                 convention (conjugate it: imag -> -imag)"
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_power_law_is_interpolated_exactly() {
        // G = c f^-1.5 e^{-i (0.3 + 0.2 ln f)}: log-log magnitude and phase
        // linear in ln f, so the rule is exact (to rounding, 1e-13).
        let g = |f: f64| Complex64::from_polar(1e-6 * f.powf(-1.5), -0.3 - 0.2 * f.ln());
        let f: Vec<f64> = (0..12).map(|k| 10.0 * 2f64.powi(k)).collect();
        let m = MeasuredReceptance::new(f.clone(), f.iter().map(|&x| g(x)).collect()).unwrap();
        for k in 0..220 {
            let x = 10.0 * 2f64.powf(k as f64 * 0.05);
            let got = m.at(x).unwrap();
            assert!(
                (got - g(x)).norm() <= 1e-13 * g(x).norm(),
                "{x}: {got} vs {}",
                g(x)
            );
        }
    }

    #[test]
    fn measured_points_come_back_exactly_and_zero_hz_is_linear() {
        let f = vec![0.0, 10.0, 20.0];
        let g = vec![
            Complex64::new(1e-9, 0.0),
            Complex64::new(1e-9, -1e-10),
            Complex64::new(8e-10, -3e-10),
        ];
        let m = MeasuredReceptance::new(f.clone(), g.clone()).unwrap();
        for (x, v) in f.iter().zip(&g) {
            assert_eq!(m.at(*x).unwrap(), *v);
        }
        // Halfway to 10 Hz from 0: linear in f of ln|G| and phase.
        let mid = m.at(5.0).unwrap();
        let want = Complex64::from_polar(
            (0.5 * (g[0].norm().ln() + g[1].norm().ln())).exp(),
            0.5 * g[1].arg(),
        );
        assert!((mid - want).norm() < 1e-15 * want.norm());
        let e = m.at(-1.0).unwrap_err().to_string();
        assert!(e.contains("0 to 20 Hz"), "{e}");
        assert!(m.at(f64::NAN).is_err());
    }

    #[test]
    fn the_phase_is_unwrapped_across_the_negative_real_axis() {
        // Phases -170 and +170 degrees (i.e. -190): the interpolant turns
        // through -180, not through 0.
        let d = std::f64::consts::PI / 180.0;
        let g = vec![
            Complex64::from_polar(1e-9, -170.0 * d),
            Complex64::from_polar(1e-9, 170.0 * d),
        ];
        let p = unwrapped_phase(&g);
        assert!((p[1] + 190.0 * d).abs() < 1e-12);
    }

    /// The example track's receptances (300 points, 20 Hz to 3 kHz): the
    /// frequencies, and the columns continuous, sleeper, midspan.
    fn example() -> (Vec<f64>, [Vec<Complex64>; 3]) {
        let text = include_str!("../../tests/data/track-receptance-example.csv");
        let mut f = Vec::new();
        let mut g: [Vec<Complex64>; 3] = Default::default();
        for l in text.lines().skip(1) {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            f.push(v[0]);
            for (c, col) in g.iter_mut().enumerate() {
                col.push(Complex64::new(v[1 + 2 * c], v[2 + 2 * c]));
            }
        }
        (f, g)
    }

    #[test]
    fn between_points_the_example_track_is_interpolated_within_tolerance() {
        // Every other point as the measurement (a step of 3.4 % in
        // frequency); the points left out as the truth. Relative error
        // |G_interp - G| / |G|: below 1 % away from the bay resonances (0.82 %
        // at worst), below 50 % at them.
        let (f, cols) = example();
        for (c, g) in cols.iter().enumerate() {
            let even = |v: &[f64]| v.iter().step_by(2).copied().collect::<Vec<_>>();
            let m =
                MeasuredReceptance::new(even(&f), g.iter().step_by(2).copied().collect()).unwrap();
            let (mut worst, mut worst_away) = (0f64, 0f64);
            for k in (1..f.len() - 1).step_by(2) {
                let e = (m.at(f[k]).unwrap() - g[k]).norm() / g[k].norm();
                worst = worst.max(e);
                // Away from the sharp bay resonances (the pinned-pinned peak
                // and dip, 900 to 1400 Hz, and the next bay feature, 2.6 to
                // 3 kHz), where a 3.4 % step does not resolve the curve.
                if !(900.0..1400.0).contains(&f[k]) && f[k] < 2600.0 {
                    worst_away = worst_away.max(e);
                }
            }
            eprintln!("column {c}: worst {worst:.2e}, away from pinned-pinned {worst_away:.2e}");
            assert!(
                worst < 0.5 && worst_away < 1e-2,
                "column {c}: {worst} {worst_away}"
            );
        }
    }

    #[test]
    fn the_example_track_is_plausible_and_its_mistakes_are_named() {
        let (f, cols) = example();
        for g in &cols {
            check_plausible(&f, g).unwrap();
            let iw = |f: f64| Complex64::new(0.0, std::f64::consts::TAU * f);
            let mobility: Vec<Complex64> = f.iter().zip(g).map(|(&f, g)| g * iw(f)).collect();
            let accelerance: Vec<Complex64> =
                f.iter().zip(g).map(|(&f, g)| g * iw(f) * iw(f)).collect();
            let conj = |v: &[Complex64]| v.iter().map(|g| g.conj()).collect::<Vec<_>>();
            for (values, needles) in [
                (conj(g), &["e^{-i w t}", "conjugate it"][..]),
                (mobility.clone(), &["a mobility", "divide by i w"][..]),
                (
                    conj(&mobility),
                    &["a mobility", "divide by i w", "conjugate it first"][..],
                ),
                (
                    accelerance.clone(),
                    &["an accelerance", "divide by -w^2"][..],
                ),
                (
                    conj(&accelerance),
                    &["an accelerance", "conjugate it too"][..],
                ),
            ] {
                let e = MeasuredReceptance::new(f.clone(), values)
                    .unwrap_err()
                    .to_string();
                for n in needles {
                    assert!(e.contains(n), "{e:?} lacks {n:?}");
                }
            }
            // The conversions named in the message undo the mistake.
            let back: Vec<Complex64> = f.iter().zip(&mobility).map(|(&f, y)| y / iw(f)).collect();
            assert!(MeasuredReceptance::new(f.clone(), back).is_ok());
        }
        // Every sub-band of a decade or more passes, and its mobility fails.
        let n = f.len();
        for a in (0..n).step_by(25) {
            for b in (a + 1..n).step_by(25) {
                if f[b] / f[a] < MIN_SLOPE_BAND_RATIO {
                    continue;
                }
                for g in &cols {
                    check_plausible(&f[a..=b], &g[a..=b])
                        .unwrap_or_else(|e| panic!("{a} {b}: {e}"));
                    let y: Vec<Complex64> = f[a..=b]
                        .iter()
                        .zip(&g[a..=b])
                        .map(|(&f, g)| g * Complex64::new(0.0, std::f64::consts::TAU * f))
                        .collect();
                    assert!(check_plausible(&f[a..=b], &y).is_err(), "{a} {b}");
                }
            }
        }
    }

    #[test]
    fn malformed_tables_are_refused_by_name() {
        let one = Complex64::new(1e-9, -1e-10);
        let cases: [(Vec<f64>, Vec<Complex64>, &str); 5] = [
            (vec![1.0], vec![one], "at least two"),
            (vec![1.0, 2.0], vec![one], "one value per frequency"),
            (
                vec![2.0, 1.0],
                vec![one, one],
                "frequency_hz[1] = 1: frequencies must be strictly",
            ),
            (vec![-1.0, 1.0], vec![one, one], "frequency_hz[0] = -1"),
            (
                vec![1.0, 2.0],
                vec![one, Complex64::new(0.0, 0.0)],
                "values[1]",
            ),
        ];
        for (f, g, needle) in cases {
            let e = MeasuredReceptance::new(f, g).unwrap_err().to_string();
            assert!(e.contains(needle), "{e}");
        }
    }
}
