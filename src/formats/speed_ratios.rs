//! Speed-ratio files: one pass speed ratio a = V_pass / V (dimensionless)
//! per line, one line per (model) pass, in pass order.

use super::physical_lines;
use crate::error::{Error, Result};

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
        out.push(v);
    }
    Ok(out)
}
