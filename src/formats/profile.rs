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
        let lines = super::content_lines(text);
        let ((header_line, first), rest) = lines.split_first()?;
        let header = super::split_fields(WHAT, *header_line, first).ok()?;
        let width = header.len();
        let mut cells = Vec::with_capacity(rest.len() * width);
        let mut numbers = Vec::with_capacity(rest.len());
        for &(line, l) in rest {
            if l.contains('"') {
                return None;
            }
            let before = cells.len();
            cells.extend(l.split(',').map(str::trim));
            if cells.len() - before != width {
                return None;
            }
            numbers.push(line);
        }
        let table = Table {
            header_line: *header_line,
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
