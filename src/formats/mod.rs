//! Parsers of the input files, one per file format: text in, typed values in
//! SI units out, `&str -> Result<T>`. The grammars are documented in full,
//! with an example file each, in `docs/formats.md`.
//!
//! | format | parser | result | read by |
//! |---|---|---|---|
//! | speed ratios: one pass speed / mean speed per line | [`parse_speed_ratios`] | `Vec<f64>` | `simulate --speeds-file`, `analytic --speeds-file` |
//! | speed log: observed pass speeds, CSV or one number per line | [`parse_speed_log`] | `Vec<f64>`, m/s | `growth --speeds-log`, `site --speeds-log` |
//! | profile: CSV of positions and heights, uniformly spaced | [`parse_profile`], [`parse_roughness_profile`] | [`SampledProfile`], [`crate::roughness::Profile`] | `simulate --profile-csv`, `site --roughness` |
//! | one-third-octave spectrum: CSV of band wavelengths and levels | [`parse_third_octave_spectrum`], [`parse_limit_spectrum`] | bands with levels, dB re 1 um | `simulate --roughness-spectrum`, `site --limit-spectrum` |
//! | measured receptance: CSV of frequencies and complex receptances | [`parse_receptance`] | [`ReceptanceTable`], Hz and m/N | `measured` of a track file (`receptance --track`) |
//!
//! The writers of the analyses' output tables are in [`crate::tables`]
//! (above the analyses they write, so that this module stays below them).
//!
//! Rules shared by every format:
//!
//! * Lines end at `\n`, `\r\n` or `\r`; a leading UTF-8 byte-order mark is
//!   dropped. Line numbers count every physical line from 1, comments and
//!   blank lines included.
//! * A line whose first non-blank character is `#` is a comment, anywhere
//!   in the file.
//! * CSV formats: fields are separated by `,`; spaces and tabs around a
//!   field are ignored; a field may be quoted (`"..."`, `""` for a quote
//!   inside) but may not span lines. Blank lines are skipped anywhere. The
//!   first line that is neither blank nor a comment is the header; header
//!   names are matched without regard to case, the first matching column
//!   wins, other columns are ignored. Every row has as many fields as the
//!   header.
//! * Numbers are decimal, as Rust's `f64` parser reads them: an optional
//!   sign, digits with an optional `.` fraction, an optional exponent
//!   (`1`, `-0.5`, `.5`, `2.`, `1e-3`, `1E+3`). `inf` and `nan` are read but
//!   refused: every value must be finite.
//! * Errors are [`crate::Error::Line`] (the kind of file, the line, the
//!   column where it helps, the value as written and the rule) or, for the
//!   file as a whole, [`crate::Error::Parse`]; the command line adds the
//!   file's path.

mod profile;
mod receptance;
mod speed_log;
mod speed_ratios;
mod third_octave;

pub use profile::{
    MAX_PROFILE_HEIGHT, MAX_ROUGHNESS_RANGE, MIN_ROUGHNESS_RANGE, SampledProfile, parse_profile,
    parse_roughness_profile,
};
pub use profile::{push_f64, write_profile_csv};
pub use receptance::{ReceptanceTable, parse_receptance};
pub use speed_log::{SpeedUnit, parse_speed_log};
pub use speed_ratios::{parse_speed_ratios, parse_speed_ratios_with};
pub use third_octave::{parse_limit_spectrum, parse_third_octave_spectrum};
// The speeds with their lines (issue 15, `site`'s report of outlier rows).
pub use speed_log::parse_speed_log_rows;

use crate::error::{Error, Result};

/// The relative tolerance of a uniform spacing, at its old path (the
/// roughness record the profile parser makes holds it).
pub use crate::roughness::SPACING_TOLERANCE;

/// The physical lines of `text` (numbered from 1), trimmed; a leading BOM
/// dropped. A final line end does not start another line.
pub(crate) fn physical_lines(text: &str) -> Vec<(usize, &str)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let (mut start, mut i) = (0, 0);
    while i < bytes.len() {
        match bytes[i] {
            b'\n' => {
                out.push(&text[start..i]);
                start = i + 1;
            }
            b'\r' => {
                out.push(&text[start..i]);
                if bytes.get(i + 1) == Some(&b'\n') {
                    i += 1;
                }
                start = i + 1;
            }
            _ => {}
        }
        i += 1;
    }
    if start < bytes.len() {
        out.push(&text[start..]);
    }
    out.into_iter()
        .enumerate()
        .map(|(k, l)| (k + 1, l.trim()))
        .collect()
}

/// Whether a trimmed line is a comment.
pub(crate) fn is_comment(line: &str) -> bool {
    line.starts_with('#')
}

/// The lines that are neither blank nor comments, numbered, trimmed.
pub(crate) fn content_lines(text: &str) -> Vec<(usize, &str)> {
    physical_lines(text)
        .into_iter()
        .filter(|(_, l)| !l.is_empty() && !is_comment(l))
        .collect()
}

/// The fields of one CSV line: split at `,` outside quotes, unquoted, trimmed.
pub(crate) fn split_fields(what: &str, line: usize, text: &str) -> Result<Vec<String>> {
    let mut fields = Vec::new();
    let mut field = String::new();
    let mut quoted = false;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match (quoted, c) {
            (true, '"') if chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            (true, '"') => quoted = false,
            (false, '"') if field.trim().is_empty() => {
                field.clear();
                quoted = true;
            }
            (false, ',') => fields.push(std::mem::take(&mut field).trim().to_string()),
            _ => field.push(c),
        }
    }
    if quoted {
        return Err(Error::at_line(
            what,
            line,
            Some(fields.len() + 1),
            "unterminated quote (a quoted field may not span lines)",
        ));
    }
    fields.push(field.trim().to_string());
    Ok(fields)
}

/// A CSV table: the header and the data rows, each with its line number.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Table {
    /// Line of the header.
    pub header_line: usize,
    /// Header names as written (trimmed, unquoted).
    pub header: Vec<String>,
    /// Data rows: line number and fields.
    pub rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    /// Reads a table; `Ok(None)` for a file with no header (empty, or only
    /// blank and comment lines).
    pub fn parse(what: &str, text: &str) -> Result<Option<Table>> {
        let lines = content_lines(text);
        let Some(((header_line, first), rest)) = lines.split_first() else {
            return Ok(None);
        };
        let header = split_fields(what, *header_line, first)?;
        let mut rows = Vec::with_capacity(rest.len());
        for &(line, l) in rest {
            let fields = split_fields(what, line, l)?;
            if fields.len() != header.len() {
                return Err(Error::at_line(
                    what,
                    line,
                    None,
                    format!(
                        "{} field(s); the header (line {header_line}) has {}",
                        fields.len(),
                        header.len()
                    ),
                ));
            }
            rows.push((line, fields));
        }
        Ok(Some(Table {
            header_line: *header_line,
            header,
            rows,
        }))
    }

    /// The first column whose name is one of `names` (lower case), without
    /// regard to case: its index and its lower-case name.
    pub fn column(&self, names: &[&str]) -> Option<(usize, String)> {
        self.header.iter().enumerate().find_map(|(i, h)| {
            let h = h.to_ascii_lowercase();
            names.contains(&h.as_str()).then_some((i, h))
        })
    }

    /// The header as a list for messages: `"x", "h"`.
    pub fn header_list(&self) -> String {
        self.header
            .iter()
            .map(|h| format!("{h:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

/// A finite number from a cell; errors name the line, the column (from 0
/// here, from 1 in the message) and the column's name.
pub(crate) fn number(
    what: &str,
    line: usize,
    column: usize,
    name: &str,
    cell: &str,
) -> Result<f64> {
    let v: f64 = cell.parse().map_err(|_| {
        Error::at_line(
            what,
            line,
            Some(column + 1),
            format!("{name} = {cell:?} is not a number"),
        )
    })?;
    if !v.is_finite() {
        return Err(Error::at_line(
            what,
            line,
            Some(column + 1),
            format!("{name} = {cell:?}: must be a finite number"),
        ));
    }
    Ok(v)
}
