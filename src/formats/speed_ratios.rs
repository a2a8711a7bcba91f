//! Speed-ratio files: one pass speed ratio a = V_pass / V (dimensionless)
//! per line, one line per (model) pass, in pass order.

use super::physical_lines;
use crate::error::{Error, Result};
use crate::plausible::{Plausibility, SPEED_RATIO};

/// The kind of file, as errors name it.
const WHAT: &str = "speed-ratio file";

/// Parses a speed-ratio file: one speed ratio a > 0 (finite) per line, in
/// pass order; `#` comment lines anywhere; blank lines only after the last
/// speed ratio. At least one speed ratio.
///
/// Errors name the line and the value as written (`line 2: speed ratio
/// "fast" is not a number`); an empty file (or one of comments only) is
/// refused as a whole.
///
/// # Example
///
/// ```
/// use corrugation::formats::parse_speed_ratios;
///
/// let a = parse_speed_ratios("# two passes\n1.0\n0.95\n\n").unwrap();
/// assert_eq!(a, vec![1.0, 0.95]);
/// let e = parse_speed_ratios("1.0\n\n1.1\n").unwrap_err();
/// assert_eq!(e.line(), Some(2));
/// ```
pub fn parse_speed_ratios(text: &str) -> Result<Vec<f64>> {
    parse_speed_ratios_with(text, &mut Plausibility::strict())
}

/// [`parse_speed_ratios`] with every ratio checked against
/// [`crate::plausible::SPEED_RATIO`] (0.05 to 5) by `plausibility`: the
/// first ratio outside is named with its line (a file of speeds in km/h,
/// 80, is named as such).
///
/// # Example
///
/// ```
/// use corrugation::formats::parse_speed_ratios;
///
/// let e = parse_speed_ratios("1.0\n80\n").unwrap_err();
/// assert_eq!(e.line(), Some(2));
/// assert!(e.to_string().contains("km/h typed as ratios?"), "{e}");
/// ```
pub fn parse_speed_ratios_with(text: &str, plausibility: &mut Plausibility) -> Result<Vec<f64>> {
    let lines = physical_lines(text);
    let last = lines
        .iter()
        .rposition(|(_, l)| !l.is_empty() && !super::is_comment(l));
    let Some(last) = last else {
        return Err(Error::parse(
            WHAT,
            "the file is empty or holds only comments: no speed ratios (one per line)",
        ));
    };
    let mut out = Vec::with_capacity(last + 1);
    let (mut outside, mut count) = (None, 0usize);
    for &(line, l) in &lines[..=last] {
        if super::is_comment(l) {
            continue;
        }
        if l.is_empty() {
            return Err(Error::at_line(
                WHAT,
                line,
                None,
                "empty line (one speed ratio per line; blank lines only after the last one)",
            ));
        }
        let v: f64 = l.parse().map_err(|_| {
            Error::at_line(
                WHAT,
                line,
                None,
                format!("speed ratio {l:?} is not a number (pass speed / mean speed)"),
            )
        })?;
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::at_line(
                WHAT,
                line,
                None,
                format!("speed ratio {l:?}: must be a finite number > 0"),
            ));
        }
        if !SPEED_RATIO.contains(v) {
            outside.get_or_insert((line, l, v));
            count += 1;
        }
        out.push(v);
    }
    if let Some((line, l, v)) = outside {
        plausibility.refuse(Error::at_line(
            WHAT,
            line,
            None,
            format!(
                "speed ratio {l}: {} ({count} of {} ratios outside)",
                SPEED_RATIO.reason(v),
                out.len()
            ),
        ))?;
    }
    Ok(out)
}
