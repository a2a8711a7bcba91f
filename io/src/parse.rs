//! The forms in which users write counts, seeds, ranges and negative
//! numbers, parsed by one rule for every front end: a count `1000`,
//! `1_000`, `1e3` or `2.5e3` (whole, at least 0: [`parse_count`]), a seed
//! by the same rule ([`parse_seed`]), a range `LO,HI` of two finite
//! numbers > 0 ([`parse_range`]), and a negative number after a flag
//! (`--amplitude -1e-7`) joined to it ([`join_negative_numbers`]). The
//! errors quote the text and say what would do.
//!
//! # Example
//!
//! ```
//! use corrugation_io::parse::{parse_count, parse_range, parse_seed};
//! assert_eq!(parse_count("2.5e3"), Ok(2500));
//! assert_eq!(parse_seed("1_000"), Ok(1000));
//! assert_eq!(parse_range("--robust-damping", "0.5, 2").unwrap(), (0.5, 2.0));
//! assert!(parse_count("1.5").unwrap_err().contains("not a whole number"));
//! ```

use anyhow::{Result, bail};

/// The largest count taken, 9.007e15: below 2^53, so that every whole
/// number up to it is exact in an f64 (`1e15` and `1000000000000000` are
/// the same count).
const MAX_COUNT: f64 = 9.007e15;

/// Parses a count as users write it: `1000`, `1_000`, `1e6`, `2.5e3`
/// (a whole number >= 0, at most 9.007e15 when written with an exponent);
/// the error quotes `text` (for clap's `value_parser`, a `String`).
pub fn parse_count(text: &str) -> std::result::Result<usize, String> {
    let t = text.trim().replace('_', "");
    let bad = || format!("{text:?} is not a whole number (write 1000, 1_000 or 1e3)");
    if let Ok(n) = t.parse::<usize>() {
        return Ok(n);
    }
    let v: f64 = t.parse().map_err(|_| bad())?;
    if !v.is_finite() || v < 0.0 {
        return Err(format!("{text:?}: a count must be a whole number >= 0"));
    }
    if v.fract() != 0.0 {
        return Err(format!("{text:?} = {v}: not a whole number"));
    }
    if v > MAX_COUNT {
        return Err(format!("{text:?} = {v:e}: too large a count"));
    }
    Ok(v as usize)
}

/// Parses a random seed by the rules of [`parse_count`] (`7`, `1_000`,
/// `1e3`; whole and >= 0), the errors saying "a seed".
pub fn parse_seed(text: &str) -> std::result::Result<u64, String> {
    parse_count(text)
        .map(|n| n as u64)
        .map_err(|e| e.replace("a count", "a seed"))
}

/// Parses `LO,HI` (two finite numbers > 0, LO <= HI, spaces around each
/// allowed) given by `flag`, which the errors name with the text.
pub fn parse_range(flag: &str, text: &str) -> Result<(f64, f64)> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 2 {
        bail!("{flag} = {text:?}: expected LO,HI (two numbers separated by a comma)");
    }
    let num = |s: &str| -> Result<f64> {
        match s.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
            _ => bail!("{flag} = {text:?}: {s:?} is not a finite number > 0"),
        }
    };
    let (lo, hi) = (num(parts[0])?, num(parts[1])?);
    if hi < lo {
        bail!("{flag} = {text:?}: need LO <= HI");
    }
    Ok((lo, hi))
}

/// The command line with every negative number, or comma-separated list of
/// numbers that starts with one (`--peak-band -1,2`), that follows a long
/// flag joined to it (`--amplitude -1e-7` -> `--amplitude=-1e-7`), so that clap
/// reads it as the flag's value, whatever its form (clap's own test for a
/// negative number refuses a negative exponent): the value then meets the
/// flag's own check. A token that is not a number, or follows `--flag=x`,
/// `-x` or a bare `--`, is left as it is.
pub fn join_negative_numbers<I: IntoIterator<Item = std::ffi::OsString>>(
    args: I,
) -> Vec<std::ffi::OsString> {
    let mut out: Vec<std::ffi::OsString> = Vec::new();
    let mut done = false;
    for a in args {
        let text = a.to_str().map(str::to_string);
        let prev = out.last().and_then(|p| p.to_str()).map(str::to_string);
        if let (false, Some(t), Some(p)) = (done, &text, &prev)
            && t.starts_with('-')
            && t.split(',')
                .all(|x| x.replace('_', "").parse::<f64>().is_ok())
            && p.starts_with("--")
            && p.len() > 2
            && !p.contains('=')
        {
            let last = out.len() - 1;
            out[last] = format!("{p}={t}").into();
            continue;
        }
        done |= text.as_deref() == Some("--");
        out.push(a);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_in_the_forms_users_write() {
        assert_eq!(parse_count("1000"), Ok(1000));
        assert_eq!(parse_count("1_000_000"), Ok(1_000_000));
        assert_eq!(parse_count("1e6"), Ok(1_000_000));
        assert_eq!(parse_count("2.5e3"), Ok(2500));
        assert!(
            parse_count("1.5")
                .unwrap_err()
                .contains("not a whole number")
        );
        assert!(parse_count("-3").is_err());
        assert!(parse_count("1e300").unwrap_err().contains("too large"));
        assert!(
            parse_count("ten")
                .unwrap_err()
                .contains("not a whole number")
        );
    }

    #[test]
    fn every_written_form_of_a_count_is_the_same_number() {
        // Each whole number written plainly, with separators and in
        // exponent form reads back to the same count (an identity of the
        // forms, up to the 2^53 where f64 stops being exact).
        for n in [0usize, 7, 1000, 123_456, 9_007_000_000_000_000] {
            let plain = n.to_string();
            let mut grouped = String::new();
            for (i, c) in plain.chars().enumerate() {
                if i > 0 && (plain.len() - i) % 3 == 0 {
                    grouped.push('_');
                }
                grouped.push(c);
            }
            let exp = format!("{:e}", n as f64);
            for t in [&plain, &grouped, &exp] {
                assert_eq!(parse_count(t), Ok(n), "{t}");
            }
        }
        assert!(parse_count("9.1e15").unwrap_err().contains("too large"));
    }

    #[test]
    fn seeds_and_ranges_name_what_they_refuse() {
        assert_eq!(parse_seed("2007"), Ok(2007));
        assert_eq!(
            parse_seed("-1").unwrap_err(),
            "\"-1\": a seed must be a whole number >= 0"
        );
        assert_eq!(parse_range("--f", "1,1").unwrap(), (1.0, 1.0));
        let e = |t: &str| parse_range("--robust-damping", t).unwrap_err().to_string();
        assert_eq!(e("2,1"), "--robust-damping = \"2,1\": need LO <= HI");
        assert_eq!(
            e("1"),
            "--robust-damping = \"1\": expected LO,HI (two numbers separated by a comma)"
        );
        assert_eq!(
            e("0,1"),
            "--robust-damping = \"0,1\": \"0\" is not a finite number > 0"
        );
        assert!(e("1,inf").contains("\"inf\" is not a finite number > 0"));
    }

    #[test]
    fn negative_numbers_join_their_flag() {
        let v = |a: &[&str]| -> Vec<String> {
            join_negative_numbers(a.iter().map(std::ffi::OsString::from))
                .into_iter()
                .map(|s| s.into_string().unwrap())
                .collect()
        };
        assert_eq!(
            v(&[
                "c",
                "simulate",
                "--amplitude",
                "-1e-7",
                "--dx",
                "-1",
                "--x",
                "-1_000",
                "--peak-band",
                "-1,2"
            ]),
            [
                "c",
                "simulate",
                "--amplitude=-1e-7",
                "--dx=-1",
                "--x=-1_000",
                "--peak-band=-1,2"
            ]
        );
        assert_eq!(
            v(&["c", "--std", "--format", "json"]),
            ["c", "--std", "--format", "json"]
        );
        assert_eq!(v(&["c", "--a=1", "-2"]), ["c", "--a=1", "-2"]);
        assert_eq!(v(&["c", "--", "--a", "-2"]), ["c", "--", "--a", "-2"]);
        assert_eq!(v(&["c", "--a", "-inf"]), ["c", "--a=-inf"]);
    }
}
