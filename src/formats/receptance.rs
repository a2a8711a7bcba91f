//! Measured receptances: a CSV table of frequencies and the complex
//! receptance (vertical rail displacement per unit vertical force, m/N,
//! time convention e^{i w t}) at each.

use num_complex::Complex64;

use super::{Table, number};
use crate::error::{Error, Result};

/// The kind of file, as errors name it.
const WHAT: &str = "measured receptance";

/// The largest |G| of a row not refused as absurd, m/N: a track or a
/// wheel under 1 N moving a kilometre is no receptance (plausible rows are
/// 1e-14 to 1e-5 m/N, [`crate::plausible::RECEPTANCE`]; this bound lets a
/// table in nm/N through to that check, which names the slip).
const ABSURD_RECEPTANCE_HIGH: f64 = 1e3;

/// The smallest non-zero |G| of a row not refused as absurd, m/N.
const ABSURD_RECEPTANCE_LOW: f64 = 1e-20;

/// Refuses a row whose |G| is not finite (real and imag near the largest
/// double) or absurd, naming its line; zero is refused later, with its
/// own reason.
fn absurd_row(line: usize, g: Complex64) -> Result<()> {
    let m = g.norm();
    if m == 0.0 || (m.is_finite() && (ABSURD_RECEPTANCE_LOW..=ABSURD_RECEPTANCE_HIGH).contains(&m))
    {
        return Ok(());
    }
    Err(Error::at_line(
        WHAT,
        line,
        None,
        format!(
            "|G| = {m:e} m/N (real {:e}, imag {:e}): absurd for a receptance (need \
             {ABSURD_RECEPTANCE_LOW:e} to {ABSURD_RECEPTANCE_HIGH:e} m/N; rail receptances are \
             1e-10 to 1e-7 m/N)",
            g.re, g.im
        ),
    ))
}

/// The columns (lower case), in the order they are documented.
const COLUMNS: [&str; 3] = ["frequency_hz", "real", "imag"];

/// A receptance table as read from its file: frequencies (Hz, strictly
/// increasing, finite, >= 0) and the receptance at each (m/N, e^{i w t}).
/// No physical check is made here: [`crate::track::measured::MeasuredReceptance::new`]
/// makes those.
#[derive(Debug, Clone, PartialEq)]
pub struct ReceptanceTable {
    /// Frequencies, Hz, strictly increasing.
    pub frequency_hz: Vec<f64>,
    /// The receptance at each frequency, m/N.
    pub receptance: Vec<Complex64>,
    /// The file line of each row (from 1), for messages.
    pub lines: Vec<usize>,
}

/// Parses a measured receptance: a CSV table with the columns
/// `frequency_hz` (Hz), `real` and `imag` (m/N, the real and imaginary
/// parts of the receptance in the e^{i w t} convention); names without
/// regard to case; other columns ignored; `#` comment lines and blank
/// lines anywhere. At least two rows; frequencies finite, >= 0 and
/// strictly increasing; both parts finite. The shared rules of
/// [`crate::formats`] apply.
///
/// # Example
///
/// ```
/// use corrugation::formats::parse_receptance;
///
/// let t = parse_receptance("frequency_hz,real,imag\n10,1e-9,-1e-10\n20,9e-10,-2e-10\n").unwrap();
/// assert_eq!((t.frequency_hz[1], t.receptance[0].im, t.lines[1]), (20.0, -1e-10, 3));
/// let e = parse_receptance("frequency_hz,real,imag\n20,1,0\n10,1,0\n").unwrap_err();
/// assert_eq!(e.line(), Some(3));
/// ```
pub fn parse_receptance(text: &str) -> Result<ReceptanceTable> {
    let Some(table) = Table::parse(WHAT, text)? else {
        return Err(Error::parse(
            WHAT,
            "the file is empty (need a header frequency_hz,real,imag and rows in m/N)",
        ));
    };
    let mut cols = [0usize; 3];
    for (c, name) in cols.iter_mut().zip(COLUMNS) {
        let (i, _) = table.column(&[name]).ok_or_else(|| {
            Error::at_line(
                WHAT,
                table.header_line,
                None,
                format!(
                    "missing column \"{name}\" (need frequency_hz, real and imag; header is {})",
                    table.header_list()
                ),
            )
        })?;
        *c = i;
    }
    let mut out = ReceptanceTable {
        frequency_hz: Vec::with_capacity(table.rows.len()),
        receptance: Vec::with_capacity(table.rows.len()),
        lines: Vec::with_capacity(table.rows.len()),
    };
    for (line, fields) in &table.rows {
        let cell = |k: usize| {
            number(
                WHAT,
                *line,
                cols[k],
                &table.header[cols[k]],
                &fields[cols[k]],
            )
        };
        let (f, re, im) = (cell(0)?, cell(1)?, cell(2)?);
        let fname = &table.header[cols[0]];
        let written = &fields[cols[0]];
        if f < 0.0 {
            return Err(Error::at_line(
                WHAT,
                *line,
                Some(cols[0] + 1),
                format!("{fname} = {written}: must be >= 0"),
            ));
        }
        if let (Some(&prev), Some(&prev_line)) = (out.frequency_hz.last(), out.lines.last())
            && f <= prev
        {
            return Err(Error::at_line(
                WHAT,
                *line,
                Some(cols[0] + 1),
                format!(
                    "{fname} = {written}: frequencies must be strictly increasing (line \
                     {prev_line} has {prev})"
                ),
            ));
        }
        let g = Complex64::new(re, im);
        absurd_row(*line, g)?;
        out.frequency_hz.push(f);
        out.receptance.push(g);
        out.lines.push(*line);
    }
    if out.frequency_hz.len() < 2 {
        return Err(Error::parse(
            WHAT,
            format!(
                "{} row(s): at least two frequencies are needed to interpolate",
                out.frequency_hz.len()
            ),
        ));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The error message, which must contain every needle; its line.
    fn refused(text: &str, needles: &[&str]) -> Option<usize> {
        let e = parse_receptance(text).unwrap_err();
        let msg = e.to_string();
        for n in needles {
            assert!(msg.contains(n), "{msg:?} lacks {n:?}");
        }
        e.line()
    }

    #[test]
    fn accepted_forms() {
        let want = (
            vec![0.0, 10.0, 100.5],
            vec![
                Complex64::new(1e-9, 0.0),
                Complex64::new(2e-9, -1e-10),
                Complex64::new(-3e-10, -4e-10),
            ],
        );
        for text in [
            "frequency_hz,real,imag\n0,1e-9,0\n10,2e-9,-1e-10\n100.5,-3e-10,-4e-10\n",
            "# a hammer test\nFrequency_Hz , REAL, Imag\r\n0,1e-9,0\r\n\r\n10,2e-9,-1e-10\r\n# mid\n100.5,-3e-10,-4e-10",
            "\u{feff}imag,note,frequency_hz,real\n0,\"a, b\",0,1e-9\n-1e-10,x,10,2e-9\n-4e-10,,100.5,-3e-10\n",
            "frequency_hz,real,imag,real\n0,1e-9,0,7\n1e1,2e-9,-1e-10,7\n100.5,-3e-10,-4e-10,7\n",
        ] {
            let t = parse_receptance(text).unwrap_or_else(|e| panic!("{text:?}: {e}"));
            assert_eq!((t.frequency_hz, t.receptance), want.clone(), "{text:?}");
        }
    }

    #[test]
    fn refusals_name_the_line_and_column() {
        let h = "frequency_hz,real,imag\n";
        assert_eq!(refused("", &["empty"]), None);
        assert_eq!(refused("# only a comment\n\n", &["empty"]), None);
        assert_eq!(refused(h, &["0 row(s)", "two frequencies"]), None);
        assert_eq!(refused(&format!("{h}10,1,0\n"), &["1 row(s)"]), None);
        assert_eq!(
            refused(
                "f,real,imag\n1,1,0\n",
                &["missing column \"frequency_hz\"", "\"f\""]
            ),
            Some(1)
        );
        assert_eq!(
            refused(
                "frequency_hz,re,imag\n1,1,0\n",
                &["missing column \"real\""]
            ),
            Some(1)
        );
        assert_eq!(
            refused("frequency_hz,real\n1,1\n", &["missing column \"imag\""]),
            Some(1)
        );
        for (rows, line, needle) in [
            (
                "10,1,0\n5,1,0\n",
                3,
                "column 1: frequency_hz = 5: frequencies must be strictly increasing (line 2 has 10)",
            ),
            ("10,1,0\n10,1,0\n", 3, "strictly increasing"),
            ("-1,1,0\n5,1,0\n", 2, "frequency_hz = -1: must be >= 0"),
            ("10,1,0\nnan,1,0\n", 3, "must be a finite number"),
            ("10,inf,0\n20,1,0\n", 2, "column 2: real = \"inf\""),
            (
                "10,1,x\n20,1,0\n",
                2,
                "column 3: imag = \"x\" is not a number",
            ),
            ("10,1\n20,1,0\n", 2, "2 field(s)"),
            ("10,1,0\n20,1,\"0\n", 3, "unterminated quote"),
            ("10,1,0\n20,1,1e400\n", 3, "finite"),
        ] {
            assert_eq!(
                refused(&format!("{h}{rows}"), &[needle]),
                Some(line),
                "{rows:?}"
            );
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

        /// No input makes the parser panic.
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
            let text = String::from_utf8_lossy(&bytes);
            let _ = parse_receptance(&text);
            let _ = parse_receptance(&format!("frequency_hz,real,imag\n{text}"));
        }

        /// Written rows read back exactly (the shortest round-trip form).
        #[test]
        fn rows_round_trip(
            steps in proptest::collection::vec(1e-3f64..1e3, 2..40),
            parts in proptest::collection::vec((-1e-6f64..1e-6, -1e-6f64..1e-6), 40),
        ) {
            let mut f = 0.0;
            let mut text = String::from("frequency_hz,real,imag\n");
            let mut want = Vec::new();
            for (s, (re, im)) in steps.iter().zip(&parts) {
                f += s;
                text.push_str(&format!("{f:?},{re:?},{im:?}\n"));
                want.push((f, Complex64::new(*re, *im)));
            }
            let t = parse_receptance(&text).unwrap();
            let got: Vec<_> = t.frequency_hz.into_iter().zip(t.receptance).collect();
            prop_assert_eq!(got, want);
        }
    }
}
