//! One-third-octave spectra: a CSV table of band centre wavelengths and
//! levels L = 20 log10(r_rms / 1 um) (dB re 1 um, EN 15610). The roughness
//! spectrum of a generated profile and the limit spectrum of a site
//! assessment share the grammar; a limit's wavelengths must also name
//! standard bands.

use super::{Table, number};
use crate::error::{Error, Result};
use crate::profile::RoughnessBand;
use crate::roughness::ThirdOctaveBand;

/// Wavelength columns (lower case) and their factor to metres.
const WAVELENGTH_COLUMNS: [(&str, f64); 2] = [("wavelength_m", 1.0), ("wavelength_mm", 1e-3)];

/// One row: its line, the wavelength's column (from 1) and text as written,
/// the wavelength (m) and the level (dB re 1 um).
struct Row {
    line: usize,
    column: usize,
    written: String,
    wavelength: f64,
    level_db: f64,
}

/// The grammar shared by both spectra; `what` names the file in errors.
fn rows(what: &str, text: &str) -> Result<Vec<Row>> {
    let Some(table) = Table::parse(what, text)? else {
        return Err(Error::parse(
            what,
            "the file is empty (need a header wavelength_m,level_db or wavelength_mm,level_db)",
        ));
    };
    let names: Vec<&str> = WAVELENGTH_COLUMNS.iter().map(|(n, _)| *n).collect();
    let missing = |name: &str| {
        Error::at_line(
            what,
            table.header_line,
            None,
            format!(
                "missing column {name} (need wavelength_m or wavelength_mm, and level_db; \
                 header is {})",
                table.header_list()
            ),
        )
    };
    let (cw, wn) = table
        .column(&names)
        .ok_or_else(|| missing("\"wavelength_m\""))?;
    let (cl, _) = table
        .column(&["level_db"])
        .ok_or_else(|| missing("\"level_db\""))?;
    let factor = WAVELENGTH_COLUMNS
        .iter()
        .find(|(n, _)| *n == wn)
        .map_or(1.0, |p| p.1);
    let (wname, lname) = (&table.header[cw], &table.header[cl]);
    let mut out = Vec::with_capacity(table.rows.len());
    for (line, fields) in &table.rows {
        let w = number(what, *line, cw, wname, &fields[cw])?;
        let level_db = number(what, *line, cl, lname, &fields[cl])?;
        if w <= 0.0 {
            return Err(Error::at_line(
                what,
                *line,
                Some(cw + 1),
                format!("{wname} = {}: must be > 0", fields[cw]),
            ));
        }
        out.push(Row {
            line: *line,
            column: cw + 1,
            written: format!("{wname} = {}", fields[cw]),
            wavelength: w * factor,
            level_db,
        });
    }
    if out.is_empty() {
        return Err(Error::parse(what, "no bands (a header but no rows)"));
    }
    Ok(out)
}

/// Parses a one-third-octave roughness spectrum: a CSV table with a band
/// centre wavelength column (`wavelength_m` in m, or `wavelength_mm` in mm)
/// and `level_db` (dB re 1 um); names without regard to case; other
/// columns ignored; `#` comment lines and blank lines anywhere. At least
/// one band; wavelengths finite and > 0, levels finite. Any wavelength is
/// taken as the centre of a band [c 2^-1/6, c 2^1/6) (see
/// [`crate::profile::roughness`]).
///
/// # Example
///
/// ```
/// use corrugation::formats::parse_third_octave_spectrum;
///
/// let b = parse_third_octave_spectrum("wavelength_mm,level_db\n80,5\n63,3\n").unwrap();
/// assert_eq!((b.len(), b[0].wavelength, b[1].level_db), (2, 0.08, 3.0));
/// ```
pub fn parse_third_octave_spectrum(text: &str) -> Result<Vec<RoughnessBand>> {
    let rows = rows("spectrum", text)?;
    Ok(rows
        .into_iter()
        .map(|r| RoughnessBand {
            wavelength: r.wavelength,
            level_db: r.level_db,
        })
        .collect())
}

/// Parses a limit spectrum: the grammar of [`parse_third_octave_spectrum`],
/// where each wavelength must name a standard one-third-octave band (within
/// 3 % of its nominal or exact centre, [`ThirdOctaveBand::nearest`]) and no
/// band may be given twice. Returns each band with its limit level, dB re
/// 1 um, in file order.
///
/// # Example
///
/// ```
/// use corrugation::formats::parse_limit_spectrum;
///
/// let l = parse_limit_spectrum("# limit\nwavelength_mm,level_db\n63,10\n31.5,5\n").unwrap();
/// assert_eq!((l[0].0.index, l[0].1, l[1].0.nominal_mm), (-12, 10.0, 31.5));
/// assert!(parse_limit_spectrum("wavelength_mm,level_db\n35,10\n").is_err());
/// ```
pub fn parse_limit_spectrum(text: &str) -> Result<Vec<(ThirdOctaveBand, f64)>> {
    const WHAT: &str = "limit spectrum";
    let rows = rows(WHAT, text)?;
    let mut out: Vec<(ThirdOctaveBand, f64, usize)> = Vec::with_capacity(rows.len());
    for r in rows {
        let band = ThirdOctaveBand::nearest(r.wavelength).ok_or_else(|| {
            Error::at_line(
                WHAT,
                r.line,
                Some(r.column),
                format!(
                    "{}: not the centre of a standard one-third-octave band (within 3 % of \
                     its nominal or exact centre)",
                    r.written
                ),
            )
        })?;
        if let Some((_, _, first)) = out.iter().find(|(b, _, _)| b.index == band.index) {
            return Err(Error::at_line(
                WHAT,
                r.line,
                Some(r.column),
                format!("{}: band given twice (first on line {first})", r.written),
            ));
        }
        out.push((band, r.level_db, r.line));
    }
    Ok(out.into_iter().map(|(b, l, _)| (b, l)).collect())
}
