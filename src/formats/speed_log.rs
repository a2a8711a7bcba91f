//! Speed logs: the observed speed of each pass over a site, as a CSV table
//! with a speed column, or as bare numbers one per line.

use serde::{Deserialize, Serialize};

use super::{Table, content_lines, split_fields};
use crate::error::{Error, Result};

/// The kind of file, as errors name it.
const WHAT: &str = "speed log";

/// Header names of a speed column (lower case), in the order they are
/// documented.
const SPEED_COLUMNS: [&str; 4] = ["speed", "speed_kmh", "speed_ms", "speed_m_s"];

/// Unit of the speeds in a speed log. In a site TOML it is written `"kmh"`
/// or `"ms"`.
///
/// # Example
///
/// ```
/// use corrugation::formats::SpeedUnit;
///
/// let u: SpeedUnit = "kmh".parse().unwrap();
/// assert_eq!((u.name(), u.column(), u.to_ms(36.0)), ("kmh", "speed_kmh", 10.0));
/// assert_eq!(SpeedUnit::ALL.map(|u| u.name()), ["kmh", "ms"]);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SpeedUnit {
    /// Kilometres per hour.
    Kmh,
    /// Metres per second.
    Ms,
}

impl SpeedUnit {
    /// Every unit, in the order the command line lists them.
    pub const ALL: [SpeedUnit; 2] = [SpeedUnit::Kmh, SpeedUnit::Ms];

    /// The unit's name as written on the command line and in a site TOML.
    pub fn name(self) -> &'static str {
        match self {
            SpeedUnit::Kmh => "kmh",
            SpeedUnit::Ms => "ms",
        }
    }

    /// A description for help texts.
    pub fn description(self) -> &'static str {
        match self {
            SpeedUnit::Kmh => "kilometres per hour",
            SpeedUnit::Ms => "metres per second",
        }
    }

    /// The header name of a column in this unit.
    pub fn column(self) -> &'static str {
        match self {
            SpeedUnit::Kmh => "speed_kmh",
            SpeedUnit::Ms => "speed_ms",
        }
    }

    /// A speed `v` in this unit, in m/s (km/h: v (1 / 3.6), the factor
    /// rounded once).
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::formats::SpeedUnit;
    ///
    /// assert_eq!(SpeedUnit::Kmh.to_ms(72.0), 20.0);
    /// assert_eq!(SpeedUnit::Ms.to_ms(20.0), 20.0);
    /// ```
    pub fn to_ms(self, v: f64) -> f64 {
        match self {
            SpeedUnit::Kmh => v * (1.0 / 3.6),
            SpeedUnit::Ms => v,
        }
    }
}

impl std::fmt::Display for SpeedUnit {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for SpeedUnit {
    type Err = Error;

    /// `kmh` or `ms`, without regard to case.
    fn from_str(s: &str) -> Result<Self> {
        SpeedUnit::ALL
            .into_iter()
            .find(|u| u.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| Error::invalid("speed unit", s, "must be kmh or ms"))
    }
}

/// Parses a speed log; returns the speeds in m/s, in file order. Two forms:
///
/// * a CSV table whose header has a speed column: `speed_kmh` (km/h),
///   `speed_ms` or `speed_m_s` (m/s), or `speed` (in `unit`, km/h if none);
///   names without regard to case, the first speed column wins, other
///   columns are ignored; a row whose speed cell is empty is skipped;
/// * bare numbers, one per line (the first line that is neither blank nor
///   a comment starts with a digit, a sign or `.` and names no speed
///   column), in `unit`, which must then be given.
///
/// `#` comment lines and blank lines anywhere. Every speed finite and > 0;
/// at least 2 speeds. A `unit` contradicting the column's unit suffix is
/// refused.
///
/// # Example
///
/// ```
/// use corrugation::formats::{SpeedUnit, parse_speed_log};
///
/// let v = parse_speed_log("# log\npass,speed_kmh\n1,72\n2,90\n", None).unwrap();
/// assert_eq!(v, vec![20.0, 25.0]);
/// let v = parse_speed_log("20\n25\n", Some(SpeedUnit::Ms)).unwrap();
/// assert_eq!(v, vec![20.0, 25.0]);
/// let e = parse_speed_log("speed_kmh\n72\n-3\n", None).unwrap_err();
/// assert_eq!(e.line(), Some(3));
/// ```
pub fn parse_speed_log(text: &str, unit: Option<SpeedUnit>) -> Result<Vec<f64>> {
    Ok(parse_speed_log_rows(text, unit)?
        .into_iter()
        .map(|(_, v)| v)
        .collect())
}

/// [`parse_speed_log`] with the line of the file (1-based) that holds each
/// speed: `(line, speed in m/s)`, in file order. The same rules and errors.
///
/// # Example
///
/// ```
/// use corrugation::formats::parse_speed_log_rows;
///
/// let v = parse_speed_log_rows("# log\npass,speed_kmh\n1,72\n\n2,90\n", None).unwrap();
/// assert_eq!(v, vec![(3, 20.0), (5, 25.0)]);
/// ```
pub fn parse_speed_log_rows(text: &str, unit: Option<SpeedUnit>) -> Result<Vec<(usize, f64)>> {
    let lines = content_lines(text);
    let Some(&(first_line, first)) = lines.first() else {
        return Err(Error::parse(
            WHAT,
            "no speeds in the file (it is empty or holds only comments)",
        ));
    };
    let names_a_column = split_fields(WHAT, first_line, first)?
        .iter()
        .any(|f| SPEED_COLUMNS.contains(&f.to_ascii_lowercase().as_str()));
    let bare = !names_a_column
        && first.starts_with(|c: char| c.is_ascii_digit() || matches!(c, '-' | '+' | '.'));
    let speeds = if bare {
        bare_numbers(&lines, unit)?
    } else {
        table(text, unit)?
    };
    if speeds.len() < 2 {
        return Err(Error::parse(
            WHAT,
            format!(
                "{} speed(s) in the file; at least 2 observed speeds are needed",
                speeds.len()
            ),
        ));
    }
    Ok(speeds)
}

/// A pass speed `v` (in `unit`) in m/s, refused unless finite and > 0.
fn speed(
    line: usize,
    column: Option<usize>,
    name: &str,
    cell: &str,
    unit: SpeedUnit,
) -> Result<f64> {
    let v: f64 = cell.parse().map_err(|_| {
        Error::at_line(
            WHAT,
            line,
            column,
            format!(
                "{name} = {cell:?} is not a number (a speed in {})",
                unit.description()
            ),
        )
    })?;
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::at_line(
            WHAT,
            line,
            column,
            format!("{name} = {cell}: a pass speed must be a finite number > 0"),
        ));
    }
    Ok(unit.to_ms(v))
}

/// The bare-numbers form.
fn bare_numbers(lines: &[(usize, &str)], unit: Option<SpeedUnit>) -> Result<Vec<(usize, f64)>> {
    let Some(unit) = unit else {
        return Err(Error::at_line(
            WHAT,
            lines[0].0,
            None,
            "a log of bare numbers needs a speed unit (kmh or ms: --speed-unit on the command \
             line, speed_unit in a site TOML), or a header with a column speed_kmh or speed_ms",
        ));
    };
    lines
        .iter()
        .map(|&(line, l)| Ok((line, speed(line, None, "speed", l, unit)?)))
        .collect()
}

/// The CSV form.
fn table(text: &str, unit: Option<SpeedUnit>) -> Result<Vec<(usize, f64)>> {
    let Some(table) = Table::parse(WHAT, text)? else {
        return Ok(Vec::new());
    };
    let Some((col, name)) = table.column(&SPEED_COLUMNS) else {
        return Err(Error::at_line(
            WHAT,
            table.header_line,
            None,
            format!(
                "no column named speed, speed_kmh or speed_ms (header is {})",
                table.header_list()
            ),
        ));
    };
    let col_unit = match name.as_str() {
        "speed_kmh" => Some(SpeedUnit::Kmh),
        "speed_ms" | "speed_m_s" => Some(SpeedUnit::Ms),
        _ => None,
    };
    if let (Some(c), Some(u)) = (col_unit, unit)
        && c != u
    {
        return Err(Error::at_line(
            WHAT,
            table.header_line,
            Some(col + 1),
            format!(
                "the speed unit {u} contradicts the column {}",
                table.header[col]
            ),
        ));
    }
    let unit = col_unit.or(unit).unwrap_or(SpeedUnit::Kmh);
    let name = &table.header[col];
    table
        .rows
        .iter()
        .filter(|(_, fields)| !fields[col].is_empty())
        .map(|(line, fields)| {
            Ok((
                *line,
                speed(*line, Some(col + 1), name, &fields[col], unit)?,
            ))
        })
        .collect()
}
