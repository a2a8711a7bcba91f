//! Profiles: a CSV table of positions x along the rail and heights z,
//! uniformly spaced; each read in the unit its header names.

use super::{SPACING_TOLERANCE, Table, number};
use crate::error::{Error, Result};
use crate::roughness::{MIN_PROFILE_SAMPLES, Profile};

/// The kind of file, as errors name it.
const WHAT: &str = "profile";

/// Position columns (lower case) and their factor to metres.
const X_COLUMNS: [(&str, f64); 3] = [("x", 1.0), ("x_m", 1.0), ("x_mm", 1e-3)];

/// Height columns (lower case) and their factor to metres.
const Z_COLUMNS: [(&str, f64); 4] = [("z", 1.0), ("z_m", 1.0), ("z_mm", 1e-3), ("z_um", 1e-6)];

/// A profile sampled on a uniform grid x_j = x0 + j spacing, SI units
/// (the result of [`parse_profile`]).
///
/// # Example
///
/// ```
/// use corrugation::formats::SampledProfile;
///
/// let p = SampledProfile { x0: 0.0, spacing: 2e-4, heights: vec![0.0, 1e-6] };
/// assert_eq!(p.from_origin().unwrap().heights[1], 1e-6);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct SampledProfile {
    /// First position x0, m.
    pub x0: f64,
    /// Spacing dx = (x_{N-1} - x0) / (N - 1), m.
    pub spacing: f64,
    /// Heights z_j, m.
    pub heights: Vec<f64>,
}

impl SampledProfile {
    /// The profile on the simulation's grid x_j = j dx: refuses a first
    /// position farther than [`SPACING_TOLERANCE`] dx from x = 0 (the
    /// simulation takes the profile as zero before x = 0, docs/model.md
    /// "Grid").
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::formats::parse_profile;
    ///
    /// let p = parse_profile("x,z\n0,0\n0.001,1e-6\n").unwrap().from_origin().unwrap();
    /// assert_eq!(p.spacing, 0.001);
    /// assert!(parse_profile("x,z\n0.5,0\n0.6,0\n").unwrap().from_origin().is_err());
    /// ```
    pub fn from_origin(self) -> Result<Self> {
        if self.x0.abs() > SPACING_TOLERANCE * self.spacing {
            return Err(Error::invalid(
                "x",
                self.x0,
                format!(
                    "the first position must be x = 0: the simulation grid is x_j = j dx \
                     (dx = {} m here); shift the positions",
                    self.spacing
                ),
            ));
        }
        Ok(self)
    }

    /// The profile as a roughness record for the one-third-octave analysis
    /// ([`crate::roughness`]): at least [`MIN_PROFILE_SAMPLES`] samples.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::formats::parse_profile;
    ///
    /// let text: String = std::iter::once("x_mm,z_um\n".to_string())
    ///     .chain((0..64).map(|j| format!("{j},0.5\n")))
    ///     .collect();
    /// let r = parse_profile(&text).unwrap().into_roughness().unwrap();
    /// assert_eq!((r.spacing, r.heights.len(), r.heights[0]), (1e-3, 64, 5e-7));
    /// ```
    pub fn into_roughness(self) -> Result<Profile> {
        if self.heights.len() < MIN_PROFILE_SAMPLES {
            return Err(Error::invalid(
                "x",
                self.heights.len(),
                format!("a roughness profile needs at least {MIN_PROFILE_SAMPLES} samples"),
            ));
        }
        Ok(Profile {
            spacing: self.spacing,
            heights: self.heights,
        })
    }
}

/// The first column of `table` named in `names`, with its factor to metres;
/// errors name the column kind and what was found.
fn column(table: &Table, kind: &str, names: &[(&str, f64)]) -> Result<(usize, f64)> {
    let list: Vec<&str> = names.iter().map(|(n, _)| *n).collect();
    let (c, name) = table.column(&list).ok_or_else(|| {
        Error::at_line(
            WHAT,
            table.header_line,
            None,
            format!(
                "no {kind} column: need one of {} (header is {})",
                list.iter()
                    .map(|n| format!("{n:?}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                table.header_list()
            ),
        )
    })?;
    let factor = names.iter().find(|(n, _)| *n == name).map_or(1.0, |p| p.1);
    Ok((c, factor))
}

/// Largest |z| of a profile (m): heights must stay within 10 mm of the
/// zero the simulation takes before x = 0. Corrugation and roughness of a
/// rail in service are micrometres to a few millimetres; 10 mm is over 100
/// times the Hertz approach (0.08 mm for Table 1), far beyond the linearised
/// contact of docs/model.md. Heights in mm under a metres header read as
/// 1e-3 .. 1 m and are refused (docs/formats.md, "Plausible heights").
pub const MAX_PROFILE_HEIGHT: f64 = 1e-2;

/// Largest peak-to-peak height (m) of a measured roughness profile after
/// the end-matching of the one-third-octave analysis (the straight line
/// through the first and last samples removed): 5 mm. Rail roughness and
/// corrugation are micrometres to a few millimetres (the deepest
/// corrugation reported is about 1 to 2 mm peak to peak; rails are ground
/// long before).
pub const MAX_ROUGHNESS_RANGE: f64 = 5e-3;

/// Smallest non-zero peak-to-peak height (m) of a measured roughness
/// profile, after end-matching: 1 nm, below the resolution of any rail
/// roughness instrument. Metres under a `z_um` header read 1e-6 times too
/// small and land here.
pub const MIN_ROUGHNESS_RANGE: f64 = 1e-9;

/// The height column a profile was read from: its name as written, its
/// column (from 0) and the line of each data row.
#[derive(Debug, Clone)]
struct HeightColumn {
    name: String,
    column: usize,
    lines: Vec<usize>,
}

impl HeightColumn {
    /// The unit the column is read in, and the likely mistake: the column
    /// to name if the heights are in the next smaller (`too_large`) or
    /// larger unit.
    fn unit_and_hint(&self, too_large: bool) -> (&'static str, &'static str) {
        let lower = self.name.to_ascii_lowercase();
        let unit = match lower.as_str() {
            "z" | "z_m" => "metres",
            "z_mm" => "millimetres",
            _ => "micrometres",
        };
        let hint = match (too_large, lower.as_str()) {
            (true, "z" | "z_m") => "if they are millimetres, name the column z_mm",
            (true, "z_mm") => "if they are micrometres, name the column z_um",
            (false, "z_um") => "if they are metres, name the column z_m; if millimetres, z_mm",
            (false, "z_mm") => "if they are metres, name the column z_m",
            _ => "check the unit of the heights",
        };
        (unit, hint)
    }

    /// The refusal at data row `k`: `finding`, the unit and the advice.
    fn refuse(&self, k: usize, too_large: bool, finding: &str) -> Error {
        let (unit, hint) = self.unit_and_hint(too_large);
        Error::at_line(
            WHAT,
            self.lines[k],
            Some(self.column + 1),
            format!("column {} is read in {unit}: {finding}; {hint}", self.name),
        )
    }
}

/// Parses a profile: a CSV table whose header names a position column
/// (`x` or `x_m` in m, `x_mm` in mm) and a height column (`z` or `z_m` in
/// m, `z_mm` in mm, `z_um` in um); names without regard to case, the first
/// match wins, other columns are ignored. At least 2 rows; x increasing and
/// uniformly spaced: every step within [`SPACING_TOLERANCE`] (0.1 %) of the
/// mean spacing dx = (x_{N-1} - x0) / (N - 1). `#` comment lines and blank
/// lines anywhere. Every |z| at most [`MAX_PROFILE_HEIGHT`] (10 mm): larger
/// heights are refused as a unit mistake, naming the column to use.
///
/// # Example
///
/// ```
/// use corrugation::formats::parse_profile;
///
/// let p = parse_profile("# measured\nx_mm,z_um\n0,1\n1,2\n2,3\n").unwrap();
/// assert_eq!((p.x0, p.spacing), (0.0, 0.001));
/// assert_eq!(p.heights, vec![1e-6, 2e-6, 3e-6]);
/// let e = parse_profile("x,z\n0,0\n0.001,abc\n").unwrap_err();
/// assert_eq!(e.line(), Some(3));
/// // Millimetres under a metres header.
/// let e = parse_profile("x,z\n0,0.05\n0.001,0.85\n").unwrap_err().to_string();
/// assert!(e.contains("name the column z_mm"), "{e}");
/// ```
pub fn parse_profile(text: &str) -> Result<SampledProfile> {
    let (p, column) = read_profile(text)?;
    let worst = p
        .heights
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
    if let Some((k, z)) = worst
        && z.abs() > MAX_PROFILE_HEIGHT
    {
        let finding = format!(
            "heights up to |z| = {} m are not a rail surface (at most {MAX_PROFILE_HEIGHT:e} m, \
             docs/formats.md)",
            readable(z.abs())
        );
        return Err(column.refuse(k, true, &finding));
    }
    Ok(p)
}

/// The data rows of a profile table as borrowed cells: row k's field c is
/// `cells[k * width + c]`, on line `lines[k]`.
struct Cells<'a> {
    width: usize,
    cells: Vec<&'a str>,
    lines: Vec<usize>,
}

impl<'a> Cells<'a> {
    /// Field `c` of data row `k`.
    fn at(&self, k: usize, c: usize) -> &'a str {
        self.cells[k * self.width + c]
    }

    /// The cells of a table read by [`Table::parse`].
    fn of(table: &'a Table) -> Self {
        Cells {
            width: table.header.len(),
            cells: table
                .rows
                .iter()
                .flat_map(|(_, f)| f.iter().map(String::as_str))
                .collect(),
            lines: table.rows.iter().map(|(l, _)| *l).collect(),
        }
    }

    /// [`Table::parse`] without a string per field, for the common file:
    /// the header and its line as there (its fields may be quoted), the data
    /// lines split at every `,` and trimmed, which is what `Table::parse`
    /// gives for a line without `"`. `None` (read it with `Table::parse`,
    /// which then reports what is wrong) where there is no header, a data
    /// line holds a `"` or a row's field count differs from the header's.
    fn quick(text: &'a str) -> Option<(Table, Self)> {
        let mut lines = ContentLines::of(text);
        let (header_line, first) = lines.next()?;
        let header = super::split_fields(WHAT, header_line, first).ok()?;
        let width = header.len();
        // About 30 bytes a row in a written profile.
        let rows = text.len() / 30 + 1;
        let mut cells = Vec::with_capacity(rows * width);
        let mut numbers = Vec::with_capacity(rows);
        for (line, l) in lines {
            let before = cells.len();
            // The fields at every `,`, trimmed; none in quotes.
            let mut start = 0;
            for (i, b) in l.bytes().enumerate() {
                match b {
                    b'"' => return None,
                    b',' => {
                        cells.push(l[start..i].trim());
                        start = i + 1;
                    }
                    _ => {}
                }
            }
            cells.push(l[start..].trim());
            if cells.len() - before != width {
                return None;
            }
            numbers.push(line);
        }
        let table = Table {
            header_line,
            header,
            rows: Vec::new(),
        };
        Some((
            table,
            Cells {
                width,
                cells,
                lines: numbers,
            },
        ))
    }
}

/// Appends to `out` the shortest decimal that reads back to the double `x`,
/// in the form of Rust's `{:?}` (the same bytes: `1.0`, `0.0002`,
/// `-2.5e-9`, `1e16`, `NaN`, `inf`), about four times as fast as
/// `format!("{x:?}")`.
///
/// The digits are ryu's where they are certainly Rust's
/// (see docs/formats.md, "Numbers written"), else the standard formatter
/// writes the number.
///
/// # Example
///
/// ```
/// use corrugation::formats::push_f64;
/// let mut s = String::new();
/// for x in [1.0, 2e-4, 3.5e-5, -1.25e-9, 1e16, 0.1 + 0.2] {
///     push_f64(&mut s, x);
///     s.push(' ');
/// }
/// assert_eq!(s, "1.0 0.0002 3.5e-5 -1.25e-9 1e16 0.30000000000000004 ");
/// ```
pub fn push_f64(out: &mut String, x: f64) {
    if ryu_is_debug(x) {
        out.push_str(ryu::Buffer::new().format_finite(x));
    } else {
        use std::fmt::Write;
        // Writing to a String cannot fail.
        let _ = write!(out, "{x:?}");
    }
}

/// Whether ryu writes the double `x` as `{:?}` does.
///
/// Both give the shortest digits that read back to x and among those the
/// nearest to x (a bound included where x's mantissa is even), and lay
/// them out alike except for 1e-5 <= |x| < 1e-4 (ryu `0.0000ddd`, `{:?}`
/// `d.ddde-5`). They differ in a tie: two shortest candidates equally near
/// x (ryu rounds the tie to even, Rust up: 1711306863379281.25 is `.2` and
/// `.3`). A tie at n digits needs x's exact decimal to have n + 1 <= 18
/// significant digits; x = m 2^-k with m odd has those of m 5^k, below
/// 10^18 < 2^60 only where bits(m) + k log2 5 < 60. So ryu is taken where
/// that exceeds 66 and |x| < 2^48 (the neighbours' midpoints are long
/// decimals too), never for zero, for a number that is not finite or in
/// ryu's other layout.
fn ryu_is_debug(x: f64) -> bool {
    if !x.is_finite() || (1e-5..1e-4).contains(&x.abs()) {
        return false;
    }
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i64;
    let fraction = bits & ((1u64 << 52) - 1);
    // x = m 2^e exactly.
    let (m, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | 1u64 << 52, biased - 1075)
    };
    if m == 0 || e > -5 {
        return false;
    }
    let zeros = i64::from(m.trailing_zeros());
    let (odd, k) = (m >> zeros, -(e + zeros));
    let odd_bits = f64::from(64 - odd.leading_zeros());
    k > 0 && odd_bits + k as f64 * std::f64::consts::LOG2_10 - k as f64 > 66.0
}

/// The CSV of a profile on the grid x_j = j dx (dx in m): the header
/// `x,<height_column>`, then one row `x_j,z_j` per height, each number the
/// shortest decimal that reads back to its double ([`push_f64`]), lines
/// ended by `\n`. [`parse_profile`] reads it back to the same doubles
/// where `height_column` is `z` (metres).
///
/// # Example
///
/// ```
/// use corrugation::formats::{parse_profile, write_profile_csv};
/// let z = [0.0, 1e-6, -2.5e-7];
/// let text = write_profile_csv(2e-4, &z, "z");
/// assert_eq!(text, "x,z\n0.0,0.0\n0.0002,1e-6\n0.0004,-2.5e-7\n");
/// assert_eq!(parse_profile(&text).unwrap().heights, z);
/// ```
pub fn write_profile_csv(dx: f64, z: &[f64], height_column: &str) -> String {
    // x and z take at most 24 bytes each ("-2.2250738585072014e-308").
    let mut s = String::with_capacity(height_column.len() + 3 + z.len() * 50);
    s.push_str("x,");
    s.push_str(height_column);
    s.push('\n');
    for (j, v) in z.iter().enumerate() {
        push_f64(&mut s, j as f64 * dx);
        s.push(',');
        push_f64(&mut s, *v);
        s.push('\n');
    }
    s
}

/// The lines of a text as [`super::content_lines`] gives them (numbered
/// from 1, trimmed, the blank and comment lines left out; lines end at
/// `\n`, `\r\n` or `\r`, a leading byte-order mark dropped), one at a
/// time, without a list of every line first.
struct ContentLines<'a> {
    text: &'a str,
    /// Where the next line starts (bytes).
    pos: usize,
    /// The number of the last line read.
    line: usize,
}

impl<'a> ContentLines<'a> {
    fn of(text: &'a str) -> Self {
        ContentLines {
            text: text.strip_prefix('\u{feff}').unwrap_or(text),
            pos: 0,
            line: 0,
        }
    }
}

impl<'a> Iterator for ContentLines<'a> {
    type Item = (usize, &'a str);

    fn next(&mut self) -> Option<(usize, &'a str)> {
        let bytes = self.text.as_bytes();
        while self.pos < bytes.len() {
            let start = self.pos;
            let end = bytes[start..]
                .iter()
                .position(|&b| b == b'\n' || b == b'\r')
                .map_or(bytes.len(), |k| start + k);
            let crlf = bytes.get(end) == Some(&b'\r') && bytes.get(end + 1) == Some(&b'\n');
            self.pos = (end + 1 + usize::from(crlf)).min(bytes.len());
            self.line += 1;
            let l = self.text[start..end].trim();
            if !l.is_empty() && !super::is_comment(l) {
                return Some((self.line, l));
            }
        }
        None
    }
}

/// The profile and the column its heights came from (no plausibility check).
fn read_profile(text: &str) -> Result<(SampledProfile, HeightColumn)> {
    let general;
    let (table, cells) = match Cells::quick(text) {
        Some(quick) => quick,
        None => {
            let Some(t) = Table::parse(WHAT, text)? else {
                return Err(Error::parse(
                    WHAT,
                    "the file is empty (need a header such as x,z and at least 2 rows)",
                ));
            };
            general = t;
            let head = Table {
                header_line: general.header_line,
                header: general.header.clone(),
                rows: Vec::new(),
            };
            (head, Cells::of(&general))
        }
    };
    let (cx, fx) = column(&table, "position", &X_COLUMNS)?;
    let (cz, fz) = column(&table, "height", &Z_COLUMNS)?;
    let (xn, zn) = (&table.header[cx], &table.header[cz]);
    let n = cells.lines.len();
    if n < 2 {
        return Err(Error::parse(
            WHAT,
            format!("{n} data row(s); need at least 2"),
        ));
    }
    let mut x: Vec<f64> = Vec::with_capacity(n);
    let mut z = Vec::with_capacity(n);
    for (k, &line) in cells.lines.iter().enumerate() {
        let xv = number(WHAT, line, cx, xn, cells.at(k, cx))? * fx;
        let zv = number(WHAT, line, cz, zn, cells.at(k, cz))? * fz;
        if k > 0 && xv <= x[k - 1] {
            return Err(Error::at_line(
                WHAT,
                line,
                Some(cx + 1),
                format!(
                    "{xn} = {}: positions must increase (previous {xn} = {})",
                    cells.at(k, cx),
                    cells.at(k - 1, cx)
                ),
            ));
        }
        x.push(xv);
        z.push(zv);
    }
    let dx = uniform_spacing(&x, &cells, cx, xn)?;
    let column = HeightColumn {
        name: zn.clone(),
        column: cz,
        lines: cells.lines,
    };
    Ok((
        SampledProfile {
            x0: x[0],
            spacing: dx,
            heights: z,
        },
        column,
    ))
}

/// The mean spacing of the positions `x` (m), refused where it is not
/// finite or a step departs from it by more than [`SPACING_TOLERANCE`]
/// (naming the line and the column `xn`, number `cx`, of `cells`).
fn uniform_spacing(x: &[f64], cells: &Cells, cx: usize, xn: &str) -> Result<f64> {
    let n = x.len();
    let dx = (x[n - 1] - x[0]) / (n - 1) as f64;
    if !dx.is_finite() {
        return Err(Error::parse(
            WHAT,
            format!(
                "positions from {} m to {} m: the spacing is not finite",
                x[0],
                x[n - 1]
            ),
        ));
    }
    for k in 1..n {
        let step = x[k] - x[k - 1];
        if (step - dx).abs() > SPACING_TOLERANCE * dx {
            return Err(Error::at_line(
                WHAT,
                cells.lines[k],
                Some(cx + 1),
                format!(
                    "{xn} = {}: the positions must be uniformly spaced to {} % (mean spacing \
                     {dx} m, this step {step} m); resample the profile",
                    cells.at(k, cx),
                    100.0 * SPACING_TOLERANCE
                ),
            ));
        }
    }
    Ok(dx)
}

/// Parses a measured roughness profile for the one-third-octave analysis:
/// the profile grammar of [`parse_profile`] (any |z|: an offset is not
/// roughness), at least [`MIN_PROFILE_SAMPLES`] samples
/// ([`SampledProfile::into_roughness`]), and a plausible roughness: the
/// peak-to-peak height after end-matching (the line through the first and
/// last samples removed, as the analysis does) at most
/// [`MAX_ROUGHNESS_RANGE`] (5 mm) and, unless the profile is flat, at least
/// [`MIN_ROUGHNESS_RANGE`] (1 nm; a range at the rounding of the numbers counts
/// as flat). A refusal names the row of the largest
/// height, the unit it was read in and the column to name instead.
///
/// # Example
///
/// ```
/// use corrugation::formats::parse_roughness_profile;
///
/// let text: String = std::iter::once("x_m,z_um\n".to_string())
///     .chain((0..100).map(|j| format!("{},{}\n", j as f64 * 1e-3, j % 2)))
///     .collect();
/// let r = parse_roughness_profile(&text).unwrap();
/// assert_eq!((r.heights.len(), r.heights[1]), (100, 1e-6));
/// assert!(parse_roughness_profile("x_mm,z_um\n0,1\n1,2\n").is_err());
/// // The same heights in millimetres under a metres header.
/// let mm = text.replace("x_m,z_um", "x_m,z");
/// let e = parse_roughness_profile(&mm).unwrap_err().to_string();
/// assert!(e.contains("column z is read in metres") && e.contains("z_mm"), "{e}");
/// ```
pub fn parse_roughness_profile(text: &str) -> Result<Profile> {
    let (p, column) = read_profile(text)?;
    let r = p.into_roughness()?;
    check_roughness_range(&r.heights, &column)?;
    Ok(r)
}

/// A number for a message: 4 significant digits, plain between 1e-3 and
/// 1e4, else in exponent form.
fn readable(v: f64) -> String {
    if v == 0.0 || (1e-3..1e4).contains(&v.abs()) {
        let digits = (3 - v.abs().log10().floor() as i32).clamp(0, 6) as usize;
        let s = format!("{v:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{v:.3e}")
    }
}

/// The heights after end-matching: z_j minus the line through the first and
/// last samples.
fn end_matched(z: &[f64]) -> impl Iterator<Item = f64> + '_ {
    let n = z.len();
    let (first, last) = (z[0], z[n - 1]);
    let slope = (last - first) / (n - 1).max(1) as f64;
    z.iter()
        .enumerate()
        .map(move |(j, v)| v - (first + slope * j as f64))
}

/// Refuses a roughness whose end-matched peak-to-peak height is outside
/// [`MIN_ROUGHNESS_RANGE`, `MAX_ROUGHNESS_RANGE`] (a flat profile passes).
fn check_roughness_range(z: &[f64], column: &HeightColumn) -> Result<()> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut worst = (0, 0.0f64);
    for (j, v) in end_matched(z).enumerate() {
        lo = lo.min(v);
        hi = hi.max(v);
        if v.abs() > worst.1.abs() {
            worst = (j, v);
        }
    }
    let range = hi - lo;
    // A range at the rounding of the numbers (an offset or a drift written
    // in decimal) is a flat profile.
    let largest = z.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let flat = range <= 1e-10 * largest;
    let m = |v: f64| format!("{} m", readable(v));
    if range > MAX_ROUGHNESS_RANGE {
        let finding = format!(
            "heights spanning {} peak to peak ({} on this line, the straight line through the \
             first and last samples removed) are not a rail roughness (at most \
             {MAX_ROUGHNESS_RANGE:e} m, docs/formats.md)",
            m(range),
            m(worst.1)
        );
        return Err(column.refuse(worst.0, true, &finding));
    }
    if !flat && range > 0.0 && range < MIN_ROUGHNESS_RANGE {
        let finding = format!(
            "heights spanning {} peak to peak are below any roughness measurement (at least \
             {MIN_ROUGHNESS_RANGE:e} m, docs/formats.md)",
            m(range)
        );
        return Err(column.refuse(worst.0, false, &finding));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Doubles of every kind: any bit pattern, the paper's grid positions,
    /// heights of nanometres to millimetres, and the band where ryu's
    /// layout differs from `{:?}`'s (1e-5 <= |x| < 1e-4) and its edges.
    fn doubles() -> impl Strategy<Value = f64> {
        prop_oneof![
            any::<u64>().prop_map(f64::from_bits),
            (0usize..1_000_000).prop_map(|j| j as f64 * 2e-4),
            (-12.0f64..-2.0, any::<bool>()).prop_map(|(e, neg)| {
                let v = 10f64.powf(e);
                if neg { -v } else { v }
            }),
            (-5.2f64..-3.8).prop_map(|e| 10f64.powf(e)),
            (15.0f64..22.0).prop_map(|e| 10f64.powf(e)),
            // Short exact decimals m 2^-k (m odd), where ties can fall.
            (0u64..1 << 53, 0u32..54, -10i32..90)
                .prop_map(|(m, shift, k)| { ((m >> shift) | 1) as f64 * 2f64.powi(-k) }),
            prop::sample::select(vec![
                0.0,
                -0.0,
                1e-5,
                1e-4,
                1e16,
                f64::from_bits(1e-5f64.to_bits() - 1),
                f64::from_bits(1e-4f64.to_bits() - 1),
                f64::from_bits(1e16f64.to_bits() - 1),
                f64::MIN_POSITIVE,
                f64::MAX,
                f64::EPSILON,
                5e-324,
                f64::NAN,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ]),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        /// push_f64 writes the bytes of `format!("{:?}")`.
        #[test]
        fn push_f64_writes_the_bytes_of_debug(x in doubles()) {
            let mut s = String::new();
            push_f64(&mut s, x);
            prop_assert_eq!(s, format!("{x:?}"));
        }
    }

    proptest! {
        /// The line scanner gives the lines of `content_lines`.
        #[test]
        fn content_lines_one_at_a_time_are_content_lines(
            parts in prop::collection::vec(
                prop::sample::select(vec!["\n", "\r", "\r\n", " ", "\t", "#", ",", "a", "1", "\u{feff}", "\u{a0}", "\"", "é"]),
                0..60,
            )
        ) {
            let text: String = parts.concat();
            let ours: Vec<(usize, &str)> = ContentLines::of(&text).collect();
            prop_assert_eq!(ours, crate::formats::content_lines(&text));
        }

        /// A written profile reads back to the same doubles, and the
        /// writer's bytes are those of a `format!("{:?}")` per number.
        #[test]
        fn a_written_profile_reads_back_bit_for_bit(
            z in prop::collection::vec(-1e-3f64..1e-3, 2..200),
            dx in 1e-5f64..1e-2,
        ) {
            let text = write_profile_csv(dx, &z, "z");
            let mut old = String::from("x,z\n");
            for (j, v) in z.iter().enumerate() {
                old.push_str(&format!("{:?},{v:?}\n", j as f64 * dx));
            }
            prop_assert_eq!(&text, &old);
            let p = parse_profile(&text).unwrap();
            prop_assert_eq!(p.heights.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
                z.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
            prop_assert_eq!(p.x0, 0.0);
        }
    }
}
