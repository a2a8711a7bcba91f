//! Grids of sample points shared by the analyses: a linear grid with
//! exact ends ([`linear_grid`]), a linear or log-spaced frequency grid
//! ([`frequency_grid`]) and its check ([`check_grid`]).
//!
//! A leaf of the library. Their public paths are the old ones:
//! `pass::transfer::linear_grid`, `track::summary::frequency_grid` and
//! `track::summary::check_grid`.

use crate::error::Field;
use crate::{Error, Result, message};

/// The arguments of a frequency grid as messages name them
/// ([`check_grid`], the track summary's reasons): the lowest frequency
/// (Hz).
pub const FMIN: Field = Field::named("fmin");
/// The highest frequency (Hz).
pub const FMAX: Field = Field::named("fmax");
/// The number of frequencies.
pub const POINTS: Field = Field::named("points");
/// Log spacing.
pub const LOG: Field = Field::named("log");

/// `points` values from `start` to `end`, both included, linearly spaced.
/// `points == 1` gives `[start]`.
pub fn linear_grid(start: f64, end: f64, points: usize) -> Vec<f64> {
    match points {
        0 => Vec::new(),
        1 => vec![start],
        _ => {
            let step = (end - start) / (points - 1) as f64;
            (0..points)
                .map(|k| {
                    if k + 1 == points {
                        end
                    } else {
                        start + step * k as f64
                    }
                })
                .collect()
        }
    }
}

/// `points` frequencies from `fmin` to `fmax` (Hz), both included:
/// linearly spaced, or, with `log`, log spaced (fmin (fmax / fmin)^(k / (n
/// - 1)), fmin > 0). The ends are exact.
///
/// # Example
///
/// ```
/// use corrugation::track::summary::frequency_grid;
///
/// let g = frequency_grid(10.0, 1000.0, 3, true);
/// assert_eq!((g[0], g[2]), (10.0, 1000.0));
/// assert!((g[1] - 100.0).abs() < 1e-12);
/// assert_eq!(frequency_grid(0.0, 10.0, 3, false), vec![0.0, 5.0, 10.0]);
/// ```
pub fn frequency_grid(fmin: f64, fmax: f64, points: usize, log: bool) -> Vec<f64> {
    if !log || points < 2 {
        return linear_grid(fmin, fmax, points);
    }
    let ratio = (fmax / fmin).ln();
    (0..points)
        .map(|k| match k {
            0 => fmin,
            _ if k + 1 == points => fmax,
            _ => fmin * (ratio * k as f64 / (points - 1) as f64).exp(),
        })
        .collect()
}

/// Refuses a frequency grid ([`frequency_grid`]) that cannot mean one:
/// `fmin` finite and >= 0 (> 0 with `log`), `fmax` finite and > `fmin`
/// with `points` >= 2 (or equal to it with one point). Messages name the
/// arguments (`fmin`, `fmax`, `points`, `log`).
///
/// # Example
///
/// ```
/// use corrugation::track::summary::check_grid;
///
/// assert!(check_grid(10.0, 1000.0, 400, true).is_ok());
/// assert_eq!(
///     check_grid(0.0, 1000.0, 400, true).unwrap_err().to_string(),
///     "log with fmin = 0: log-spaced frequencies need fmin > 0"
/// );
/// ```
pub fn check_grid(fmin: f64, fmax: f64, points: usize, log: bool) -> Result<()> {
    if !(fmin.is_finite() && fmin >= 0.0) {
        return Err(Error::invalid(
            FMIN,
            fmin,
            "must be a finite number >= 0 (Hz)",
        ));
    }
    if !fmax.is_finite() {
        return Err(Error::invalid(FMAX, fmax, "must be a finite number (Hz)"));
    }
    if points == 0 {
        return Err(Error::invalid(
            POINTS,
            0,
            "at least one frequency is needed",
        ));
    }
    if points == 1 && fmax != fmin {
        return Err(Error::refused(message![
            POINTS,
            " 1 with ",
            FMIN,
            format!(" {fmin} and "),
            FMAX,
            format!(" {fmax}: one point is "),
            FMIN,
            " only; give ",
            POINTS,
            " >= 2, or ",
            FMAX,
            " equal to ",
            FMIN
        ]));
    }
    if points > 1 && fmax <= fmin {
        return Err(Error::invalid(
            FMAX,
            fmax,
            message![
                "must be > ",
                FMIN,
                format!(" ({fmin}) with "),
                POINTS,
                format!(" {points} (or give "),
                POINTS,
                " 1 and ",
                FMAX,
                " = ",
                FMIN,
                ")"
            ],
        ));
    }
    if log && fmin <= 0.0 {
        return Err(Error::refused(message![
            LOG,
            " with ",
            FMIN,
            format!(" = {fmin}: log-spaced frequencies need "),
            FMIN,
            " > 0"
        ]));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_grid_includes_both_ends() {
        let g = linear_grid(10.0, 20.0, 11);
        assert_eq!(g.len(), 11);
        assert_eq!(g[0], 10.0);
        assert_eq!(g[10], 20.0);
        assert!((g[3] - 13.0).abs() < 1e-12);
    }

    #[test]
    fn grids_hold_their_ends() {
        let g = frequency_grid(20.0, 3000.0, 7, true);
        assert_eq!((g[0], g[6], g.len()), (20.0, 3000.0, 7));
        for w in g.windows(2) {
            assert!((w[1] / w[0] - (150f64).powf(1.0 / 6.0)).abs() < 1e-12);
        }
        assert_eq!(frequency_grid(5.0, 5.0, 1, true), vec![5.0]);
    }
}
