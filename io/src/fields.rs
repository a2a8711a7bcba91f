//! The library's typed fields in a front end's words: an error or a
//! message of the library names each field it is about
//! ([`corrugation::error::Field`], its whole path), and a front end gives
//! the table of its own names for them (the command line its flags, the
//! Python package its keywords); the text is rendered with each field so
//! named ([`name_of`], [`render_error`], [`render_message`]), never
//! rewritten word by word. A field the table lacks keeps its name.
//!
//! # Example
//!
//! ```
//! use corrugation::error::Field;
//! use corrugation_io::fields::{name_of, render_error};
//! let flags = [("max_std", "--max-std")];
//! let e = corrugation::Error::invalid("max_std", -1, "must be >= 0");
//! assert_eq!(render_error(&e, &flags), "--max-std = -1: must be >= 0");
//! assert_eq!(name_of(&flags, &Field::named("atoms")), None);
//! ```

use corrugation::error::{Field, Message};

/// The name in `table` ((library field, front end's name) pairs) of the
/// library's `field`: a lookup on the field's whole path; `None` where the
/// table has no name for it.
pub fn name_of(table: &[(&str, &str)], field: &Field) -> Option<String> {
    table
        .iter()
        .find(|(name, _)| *field == *name)
        .map(|(_, flag)| flag.to_string())
}

/// The text of the library's error `e` with each field it names written
/// as its name in `table` ([`name_of`], [`corrugation::Error::render`]),
/// the rest of its text as it is.
pub fn render_error(e: &corrugation::Error, table: &[(&str, &str)]) -> String {
    e.render(&|f| name_of(table, f))
}

/// A message of the library (a reason in an output) with each field it
/// names written as its name in `table`.
pub fn render_message(m: &Message, table: &[(&str, &str)]) -> String {
    m.render(&|f| name_of(table, f))
}

#[cfg(test)]
mod tests {
    use super::*;
    use corrugation::message;

    #[test]
    fn typed_fields_take_the_names_of_the_table() {
        let table = [
            ("min_ratio", "--min-ratio"),
            ("max_ratio", "--max-ratio"),
            ("fmax", "--fmax"),
            ("tolerance", "--tolerance"),
        ];
        let e = corrugation::Error::refused(message![
            Field::named("min_ratio"),
            " = 0.9, ",
            Field::named("max_ratio"),
            " = 0.95: need min < 1 < max; given without ",
            Field::named("fmax"),
            " (fmax_hz)"
        ]);
        assert_eq!(
            render_error(&e, &table),
            "--min-ratio = 0.9, --max-ratio = 0.95: need min < 1 < max; given without --fmax (fmax_hz)"
        );
        // The library's text names the fields by their library names, and
        // a field the table lacks keeps its name.
        assert_eq!(
            e.to_string(),
            "min_ratio = 0.9, max_ratio = 0.95: need min < 1 < max; given without fmax (fmax_hz)"
        );
        let fitted = [("damping_scale", "--damping-scale")];
        assert_eq!(render_error(&e, &fitted), e.to_string());
        let one = corrugation::Error::invalid("tolerance", 2, "must be < 1 (tolerance of the LP)");
        assert_eq!(
            render_error(&one, &table),
            "--tolerance = 2: must be < 1 (tolerance of the LP)"
        );
        // The whole path is looked up: a field inside another is not its
        // last part's.
        assert_eq!(name_of(&table, &Field::named("policy.fmax")), None);
        let m = message!["band up to ", Field::named("fmax")];
        assert_eq!(render_message(&m, &table), "band up to --fmax");
    }
}
