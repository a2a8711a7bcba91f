//! Texts in and out, with the file named in every error: the one reader of
//! every input of the command line ([`read_text`], by
//! [`crate::files::read_input`]: regular files only, at most
//! [`crate::files::MAX_INPUT_BYTES`]), a model file read and validated
//! ([`load_any_model`]), and an output written atomically or printed on
//! stdout ([`write_atomic`], [`emit`]).
//!
//! # Example
//!
//! ```
//! use corrugation_io::text::{read_text, write_atomic};
//! let dir = tempfile::tempdir().unwrap();
//! let p = dir.path().join("a.txt");
//! write_atomic(&p, b"speed\n").unwrap();
//! assert_eq!(read_text(&p).unwrap(), "speed\n");
//! let e = read_text(&dir.path().join("none.toml")).unwrap_err();
//! assert!(format!("{e:#}").contains("none.toml: cannot read file"), "{e:#}");
//! ```

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result, anyhow};
use corrugation::ModalModel;

/// The file name of `path` alone (empty where it has none), so that an
/// output does not depend on where the file was found.
pub fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Reads a whole text file, naming it in the error (`PATH: cannot read
/// file: ...`, also for text that is not UTF-8, with the byte where it
/// stops being so).
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = crate::files::read_input(path)
        .with_context(|| format!("{}: cannot read file", path.display()))?;
    String::from_utf8(bytes).map_err(|e| {
        anyhow!(
            "{}: cannot read file: not UTF-8 text (byte {})",
            path.display(),
            e.utf8_error().valid_up_to()
        )
    })
}

/// Loads and validates a model TOML of either form (`[[mode]]` or the
/// fitted `[[section]]` form), its errors prefixed with the file.
pub fn load_any_model(path: &Path) -> Result<ModalModel> {
    let text = read_text(path)?;
    ModalModel::from_toml_str(&text).map_err(|e| anyhow!("{}: {e}", path.display()))
}

/// Writes `bytes` to `path` atomically ([`crate::files::write_atomic`]: a
/// temporary file in the same folder, flushed and synced, then renamed over
/// the target), naming the file in the error. A killed run leaves either
/// the old file or the new one, never half of one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    crate::files::write_atomic(path, bytes)
        .with_context(|| format!("{}: cannot write file", path.display()))
}

/// Serialises `value` to pretty JSON with a trailing newline; where
/// `warnings` is not empty (values outside their plausible range kept) an
/// object gets the key `"warnings"`, a list of strings, after its own.
pub fn to_json_with(value: &impl serde::Serialize, warnings: &[String]) -> Result<String> {
    let mut s = if warnings.is_empty() {
        serde_json::to_string_pretty(value)?
    } else {
        let mut v = serde_json::to_value(value)?;
        if let Some(map) = v.as_object_mut() {
            map.insert("warnings".into(), serde_json::json!(warnings));
        }
        serde_json::to_string_pretty(&v)?
    };
    s.push('\n');
    Ok(s)
}

/// Prints `text` to stdout, or writes it atomically to `out` when given
/// ([`write_atomic`]). A closed pipe (`| head`) is not an error.
pub fn emit(text: &str, out: Option<&Path>) -> Result<()> {
    match out {
        Some(p) => write_atomic(p, text.as_bytes()),
        None => {
            let mut stdout = std::io::stdout().lock();
            match stdout
                .write_all(text.as_bytes())
                .and_then(|_| stdout.flush())
            {
                Ok(()) => Ok(()),
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
                Err(e) => Err(e.into()),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_texts_and_models_name_their_file() {
        let d = tempfile::tempdir().unwrap();
        let bin = d.path().join("bin.toml");
        std::fs::write(&bin, b"ab\xffcd").unwrap();
        let e = read_text(&bin).unwrap_err().to_string();
        assert!(
            e.ends_with("bin.toml: cannot read file: not UTF-8 text (byte 2)"),
            "{e}"
        );
        let model = d.path().join("m.toml");
        std::fs::write(&model, ModalModel::example(1e-4).to_toml_string()).unwrap();
        let m = load_any_model(&model).unwrap();
        assert_eq!(m, ModalModel::example(1e-4));
        std::fs::write(&model, "mean_speed = -1\n").unwrap();
        let e = load_any_model(&model).unwrap_err().to_string();
        assert!(e.starts_with(&format!("{}: ", model.display())), "{e}");
        let e = write_atomic(d.path(), b"x").unwrap_err();
        assert!(format!("{e:#}").contains("cannot write file"), "{e:#}");
    }

    #[test]
    fn warnings_are_added_to_an_object_only() {
        #[derive(serde::Serialize)]
        struct Doc {
            z: f64,
            a: u8,
        }
        let doc = Doc { z: 0.5, a: 1 };
        assert_eq!(
            to_json_with(&doc, &[]).unwrap(),
            "{\n  \"z\": 0.5,\n  \"a\": 1\n}\n"
        );
        let w = ["f.toml: implausible value kept".to_string()];
        let text = to_json_with(&doc, &w).unwrap();
        let back: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back["warnings"][0], "f.toml: implausible value kept");
        assert_eq!(back["z"], 0.5);
        // A list has no key to add: it stays as it is.
        assert_eq!(to_json_with(&[1, 2], &w).unwrap(), "[\n  1,\n  2\n]\n");
    }
}
