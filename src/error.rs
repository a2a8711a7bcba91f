//! The library's error type.
//!
//! Every variant carries what a user needs to fix the input: the field (as a
//! path such as `mode[2].modal_mass`), the offending value and the reason.
//! File names are added at the command-line edge, where files are read.
//!
//! The field is typed ([`Field`]), and a message that names fields in its
//! text ([`Message`]) keeps them as pieces of their own: a front end names
//! them its way ([`Error::render`]: the command line's flags, Python's
//! keywords) without rewriting text; the library's own text (`Display`)
//! names them by their library names.

use std::borrow::Cow;

use thiserror::Error;

/// The path of an input field an error names: a static name (`min_ratio`)
/// or a path built at run time (`mode[2].modal_mass`,
/// `policy.min_ratio`). Compared with a `&str` by its whole path.
///
/// # Example
///
/// ```
/// use corrugation::error::Field;
///
/// const MIN_RATIO: Field = Field::named("min_ratio");
/// assert_eq!(MIN_RATIO, "min_ratio");
/// assert_eq!(Field::from("mode").index(2).child("modal_mass"), "mode[2].modal_mass");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Field(Cow<'static, str>);

impl Field {
    /// A field of a static name (usable in a `const`).
    pub const fn named(name: &'static str) -> Self {
        Field(Cow::Borrowed(name))
    }

    /// The whole path as text (`mode[2].modal_mass`).
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The member `name` of this field (`policy` -> `policy.min_ratio`).
    pub fn child(&self, name: &str) -> Self {
        Field(Cow::Owned(format!("{}.{name}", self.0)))
    }

    /// The element `i` of this field (`mode` -> `mode[2]`).
    pub fn index(&self, i: usize) -> Self {
        Field(Cow::Owned(format!("{}[{i}]", self.0)))
    }
}

impl std::ops::Deref for Field {
    type Target = str;
    fn deref(&self) -> &str {
        &self.0
    }
}

impl std::fmt::Display for Field {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<&str> for Field {
    fn from(s: &str) -> Self {
        Field(Cow::Owned(s.to_string()))
    }
}

impl From<String> for Field {
    fn from(s: String) -> Self {
        Field(Cow::Owned(s))
    }
}

impl From<&String> for Field {
    fn from(s: &String) -> Self {
        Field(Cow::Owned(s.clone()))
    }
}

impl From<&Field> for Field {
    fn from(f: &Field) -> Self {
        f.clone()
    }
}

impl PartialEq<str> for Field {
    fn eq(&self, other: &str) -> bool {
        self.as_str() == other
    }
}

impl PartialEq<&str> for Field {
    fn eq(&self, other: &&str) -> bool {
        self.as_str() == *other
    }
}

impl PartialEq<String> for Field {
    fn eq(&self, other: &String) -> bool {
        self.as_str() == other
    }
}

/// One piece of a [`Message`]: text, or a field named in it.
#[derive(Debug, Clone, PartialEq)]
pub enum Piece {
    /// Text as written.
    Text(String),
    /// A field, written by the name a front end gives it.
    Field(Field),
}

impl From<&str> for Piece {
    fn from(s: &str) -> Self {
        Piece::Text(s.to_string())
    }
}

impl From<String> for Piece {
    fn from(s: String) -> Self {
        Piece::Text(s)
    }
}

impl From<Field> for Piece {
    fn from(f: Field) -> Self {
        Piece::Field(f)
    }
}

impl From<&Field> for Piece {
    fn from(f: &Field) -> Self {
        Piece::Field(f.clone())
    }
}

/// A message whose fields are pieces of their own ([`Piece::Field`]), so a
/// front end can name them by its flags or keywords ([`Message::render`]);
/// its text with the library's names is kept beside (`Display`, and
/// `Deref` to `str`, so it reads as the text it was).
///
/// # Example
///
/// ```
/// use corrugation::error::{Field, Message};
/// use corrugation::message;
///
/// const STD: Field = Field::named("std");
/// const WIDTH95: Field = Field::named("width95");
/// let m: Message = message!["give one of ", STD, " and ", WIDTH95];
/// assert_eq!(m.to_string(), "give one of std and width95");
/// let flag = |f: &Field| Some(format!("--{f}"));
/// assert_eq!(m.render(&flag), "give one of --std and --width95");
/// assert_eq!(m.fields().count(), 2);
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Message {
    pieces: Vec<Piece>,
    text: String,
}

impl Message {
    /// The message of `pieces` in order.
    pub fn from_pieces(pieces: Vec<Piece>) -> Self {
        let text = render_pieces(&pieces, &|_| None);
        Message { pieces, text }
    }

    /// The fields the message names, in order.
    pub fn fields(&self) -> impl Iterator<Item = &Field> {
        self.pieces.iter().filter_map(|p| match p {
            Piece::Field(f) => Some(f),
            Piece::Text(_) => None,
        })
    }

    /// The pieces, in order.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }

    /// The text with each field written as `name` gives it (its library
    /// name where `name` gives `None`).
    pub fn render(&self, name: &dyn Fn(&Field) -> Option<String>) -> String {
        render_pieces(&self.pieces, name)
    }

    /// `text` in front of the message (`context: ` before it).
    pub fn prefixed(self, text: &str) -> Self {
        let mut pieces = vec![Piece::Text(text.to_string())];
        pieces.extend(self.pieces);
        Message::from_pieces(pieces)
    }

    /// `text` after the message.
    pub fn appended(mut self, text: &str) -> Self {
        self.pieces.push(Piece::Text(text.to_string()));
        Message::from_pieces(self.pieces)
    }
}

fn render_pieces(pieces: &[Piece], name: &dyn Fn(&Field) -> Option<String>) -> String {
    let mut out = String::new();
    for p in pieces {
        match p {
            Piece::Text(t) => out.push_str(t),
            Piece::Field(f) => match name(f) {
                Some(n) => out.push_str(&n),
                None => out.push_str(f.as_str()),
            },
        }
    }
    out
}

/// A [`Message`] of pieces: text (`&str`, `String`) and fields ([`Field`]),
/// in order.
#[macro_export]
macro_rules! message {
    ($($piece:expr),* $(,)?) => {
        $crate::error::Message::from_pieces(vec![$($crate::error::Piece::from($piece)),*])
    };
}

impl std::ops::Deref for Message {
    type Target = str;
    fn deref(&self) -> &str {
        &self.text
    }
}

impl std::fmt::Display for Message {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl From<&str> for Message {
    fn from(s: &str) -> Self {
        Message::from_pieces(vec![Piece::from(s)])
    }
}

impl From<String> for Message {
    fn from(s: String) -> Self {
        Message::from_pieces(vec![Piece::from(s)])
    }
}

impl From<&String> for Message {
    fn from(s: &String) -> Self {
        Message::from(s.as_str())
    }
}

/// A message serialises as its text (the library's names).
impl serde::Serialize for Message {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(&self.text)
    }
}

impl PartialEq<Field> for str {
    fn eq(&self, other: &Field) -> bool {
        self == other.as_str()
    }
}

impl PartialEq<Field> for &str {
    fn eq(&self, other: &Field) -> bool {
        *self == other.as_str()
    }
}

impl PartialEq<str> for Message {
    fn eq(&self, other: &str) -> bool {
        self.text == other
    }
}

impl PartialEq<&str> for Message {
    fn eq(&self, other: &&str) -> bool {
        self.text == *other
    }
}

/// Errors raised by the library. All of them mean "bad input or a request the
/// numerics cannot honour"; none is a bug report.
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A parameter is outside its admissible range.
    #[error("{field} = {value}: {reason}")]
    InvalidParameter {
        /// Path of the field, e.g. `mode[2].modal_mass`.
        field: Field,
        /// The value as the user wrote it (or as parsed).
        value: String,
        /// Why it is refused (other fields it names are pieces of it).
        reason: Message,
    },
    /// The input could not be parsed (TOML, CSV, number).
    #[error("{what}: {reason}")]
    Parse {
        /// What was being parsed (a file section, a line).
        what: String,
        /// The parser's message.
        reason: String,
    },
    /// A line of a text input (a CSV table, a list of numbers) is refused.
    /// `line` counts the file's physical lines from 1 (comments and blank
    /// lines included); `column` is the CSV field, from 1, where it helps.
    #[error("{what} line {line}{}: {reason}", column_suffix(.column))]
    Line {
        /// The kind of input, e.g. `speed log` (the command line adds the
        /// file's path in front).
        what: String,
        /// Line number, from 1.
        line: usize,
        /// CSV field number, from 1, where it helps.
        column: Option<usize>,
        /// Why the line is refused (the value as written, and the rule).
        reason: String,
    },
    /// The numerics cannot deliver the requested accuracy; the result is
    /// refused rather than returned wrong.
    #[error("refused: {reason}")]
    Accuracy {
        /// Why the result cannot be trusted.
        reason: String,
    },
    /// An input refused as a whole, where no single `field = value` names
    /// it: two inputs given where one is meant (`give one of std and
    /// width95`), one missing that another needs, a document that does not
    /// parse. The message names the fields by the library's names (the
    /// command line maps them to its flags).
    #[error("{message}")]
    Refused {
        /// The whole message, naming the fields (as pieces of it).
        message: Message,
    },
    /// The caller's cancellation flag was set (e.g. Ctrl-C in a front end);
    /// the work stopped at a consistent point.
    #[error("cancelled after {passes_done} passes")]
    Cancelled {
        /// Passes done when the work stopped (the state holds exactly these).
        passes_done: usize,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub fn invalid(
        field: impl Into<Field>,
        value: impl ToString,
        reason: impl Into<Message>,
    ) -> Self {
        Error::InvalidParameter {
            field: field.into(),
            value: value.to_string(),
            reason: reason.into(),
        }
    }

    /// Two fields refused together (`min_ratio = 0.9, max_ratio = 0.95:
    /// need ...`): an [`Error::Refused`] whose message carries both fields.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::Error;
    ///
    /// let e = Error::invalid_pair("fmin", 10, "fmax", 5, "need fmin < fmax");
    /// assert_eq!(e.to_string(), "fmin = 10, fmax = 5: need fmin < fmax");
    /// assert_eq!(e.fields(), ["fmin", "fmax"]);
    /// ```
    pub fn invalid_pair(
        first: impl Into<Field>,
        first_value: impl ToString,
        second: impl Into<Field>,
        second_value: impl ToString,
        reason: impl Into<Message>,
    ) -> Self {
        let mut pieces = vec![
            Piece::Field(first.into()),
            Piece::Text(format!(" = {}, ", first_value.to_string())),
            Piece::Field(second.into()),
            Piece::Text(format!(" = {}: ", second_value.to_string())),
        ];
        pieces.extend(reason.into().pieces);
        Error::Refused {
            message: Message::from_pieces(pieces),
        }
    }

    /// Shorthand for [`Error::Refused`].
    pub fn refused(message: impl Into<Message>) -> Self {
        Error::Refused {
            message: message.into(),
        }
    }

    /// Shorthand for [`Error::Parse`].
    pub fn parse(what: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Parse {
            what: what.into(),
            reason: reason.into(),
        }
    }
}

impl Error {
    /// The message with each field written as `name` gives it (its library
    /// name where `name` gives `None`): the field of an
    /// [`Error::InvalidParameter`] and those its reason or an
    /// [`Error::Refused`] names. With `|_| None` it is the `Display` text.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::Error;
    /// use corrugation::error::Field;
    ///
    /// let e = Error::invalid("min_ratio", 0.9, "must be < 1");
    /// let flag = |f: &Field| (*f == "min_ratio").then(|| "--min-ratio".to_string());
    /// assert_eq!(e.render(&flag), "--min-ratio = 0.9: must be < 1");
    /// assert_eq!(e.render(&|_| None), e.to_string());
    /// ```
    pub fn render(&self, name: &dyn Fn(&Field) -> Option<String>) -> String {
        match self {
            Error::InvalidParameter {
                field,
                value,
                reason,
            } => {
                let field = name(field).unwrap_or_else(|| field.to_string());
                format!("{field} = {value}: {}", reason.render(name))
            }
            Error::Refused { message } => message.render(name),
            e => e.to_string(),
        }
    }

    /// The fields the error names: an [`Error::InvalidParameter`]'s field
    /// first, then those of its reason (or of an [`Error::Refused`]).
    pub fn fields(&self) -> Vec<&Field> {
        match self {
            Error::InvalidParameter { field, reason, .. } => {
                std::iter::once(field).chain(reason.fields()).collect()
            }
            Error::Refused { message } => message.fields().collect(),
            _ => Vec::new(),
        }
    }

    /// Shorthand for [`Error::Line`].
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::Error;
    ///
    /// let e = Error::at_line("speed log", 3, Some(2), "speed_kmh = -3: must be > 0");
    /// assert_eq!(e.to_string(), "speed log line 3, column 2: speed_kmh = -3: must be > 0");
    /// assert_eq!(e.line(), Some(3));
    /// assert_eq!(Error::parse("profile", "empty").line(), None);
    /// ```
    pub fn at_line(
        what: impl Into<String>,
        line: usize,
        column: Option<usize>,
        reason: impl Into<String>,
    ) -> Self {
        Error::Line {
            what: what.into(),
            line,
            column,
            reason: reason.into(),
        }
    }

    /// The line of the input an [`Error::Line`] names.
    pub fn line(&self) -> Option<usize> {
        match self {
            Error::Line { line, .. } => Some(*line),
            _ => None,
        }
    }
}

fn column_suffix(column: &Option<usize>) -> String {
    column.map_or_else(String::new, |c| format!(", column {c}"))
}

/// Result alias used throughout the library.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that `value` is finite; the common first rule of every validator.
pub fn require_finite(field: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::invalid(field, value, "must be a finite number"))
    }
}

/// Checks that `value` is finite and strictly positive.
pub fn require_positive(field: &str, value: f64) -> Result<()> {
    require_finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(field, value, "must be > 0"))
    }
}
