//! Which of the project's TOML files a text is, told from its top-level
//! keys and tables, for the error path of every loader: a track file given
//! where physical parameters are expected is told as such, not as
//! "unknown field `support`", and a misspelt key or table (`[trak]`) is
//! given the nearest known name.
//!
//! The kinds and their top-level keys are those of docs/formats.md: the
//! modal model (`[[mode]]`), the fitted model (`[[section]]`), physical
//! parameters in the lumped form (`[rail]` layers) or with a `[track]`
//! table, the track file (`support = ...`), the site file and the train
//! file.

use crate::Error;

/// A TOML file kind of the project.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TomlKind {
    /// A modal model, `[[mode]]` form (`model --model`, `--model` of the
    /// commands).
    Model,
    /// A fitted model, `[[section]]` form (written by `model --fit`).
    FittedModel,
    /// Physical parameters with `[rail]` layers (the lumped form).
    LumpedPhysical,
    /// Physical parameters with a `[track]` table.
    TrackPhysical,
    /// A track file (`receptance --track`).
    Track,
    /// A site file (`site --site`).
    Site,
    /// A train file (`--train`).
    Train,
}

const MODEL_COMMON: [&str; 8] = [
    "name",
    "mean_speed",
    "contact_stiffness",
    "wheel_load",
    "wear_gain",
    "wear_acceleration",
    "contact_filter",
    "contact_semi_axis",
];

const PHYSICAL_COMMON: [&str; 14] = [
    "name",
    "mean_speed",
    "wheel_mass",
    "wheel_radius",
    "rail_crown_radius",
    "wheel_load",
    "youngs_modulus",
    "poisson_ratio",
    "friction_coefficient",
    "rail_density",
    "contact_damping_ratio",
    "traction_ratio",
    "wear_coefficient",
    "wear_acceleration",
];

const TRACK_KEYS: [&str; 13] = [
    "support",
    "sleeper_spacing",
    "pad_stiffness",
    "pad_loss_factor",
    "sleeper_mass",
    "ballast_stiffness",
    "ballast_loss_factor",
    "rail_loss_factor",
    "contact_position",
    "rail",
    "measured",
    "damping",
    "damping_reference_hz",
];

const SITE_KEYS: [&str; 18] = [
    "model",
    "physical",
    "speeds_log",
    "speed_unit",
    "roughness",
    "passes_per_day",
    "limit_depth_mm",
    "limit_spectrum",
    "depth_band_mm",
    "contact_length_mm",
    "horizon_years",
    "min_ratio",
    "max_ratio",
    "max_std",
    "speed_precision",
    "train",
    "en13231_limits_mm",
    "traffic",
];

/// Every kind, in the order ties are broken.
const ALL: [TomlKind; 7] = [
    TomlKind::Model,
    TomlKind::FittedModel,
    TomlKind::TrackPhysical,
    TomlKind::LumpedPhysical,
    TomlKind::Track,
    TomlKind::Site,
    TomlKind::Train,
];

const TRAIN_KEYS: [&str; 11] = [
    "name",
    "wheel",
    "cars",
    "car_length",
    "bogies",
    "bogie_centres",
    "axles_per_bogie",
    "bogie_wheelbase",
    "load",
    "mass",
    "wheel_receptance",
];

impl TomlKind {
    /// The kind as a message names it.
    pub fn name(self) -> &'static str {
        match self {
            TomlKind::Model => "a modal model (the [[mode]] form)",
            TomlKind::FittedModel => "a fitted model (the [[section]] form)",
            TomlKind::LumpedPhysical => {
                "a physical parameters file in the lumped form ([rail] layers)"
            }
            TomlKind::TrackPhysical => "a physical parameters file with a [track] table",
            TomlKind::Track => "a track file",
            TomlKind::Site => "a site file",
            TomlKind::Train => "a train file",
        }
    }

    /// What a file of this kind holds, for "X expects ...".
    pub fn shape(self) -> &'static str {
        match self {
            TomlKind::Model | TomlKind::FittedModel => {
                "a modal model: mean_speed, contact_stiffness, wear_gain and [[mode]] tables \
                 (or the [[section]] tables of a fitted model)"
            }
            TomlKind::LumpedPhysical | TomlKind::TrackPhysical => {
                "physical parameters: mean_speed, wheel_mass, wheel_radius, wheel_load, \
                 youngs_modulus, ... and either a [track] table (examples/track-60e1-physical.toml) \
                 or a [rail] table of layers (examples/table1-physical.toml)"
            }
            TomlKind::Track => {
                "a track file: support = \"continuous\" | \"discrete\" | \"measured\" and the \
                 keys of that support, at the top level (examples/track-60e1-discrete.toml)"
            }
            TomlKind::Site => "a site file: model or physical, speeds_log, passes_per_day, ...",
            TomlKind::Train => {
                "a train file: [[wheel]] entries with their offsets, or the short form (bogies, \
                 axles_per_bogie, bogie_wheelbase, ...; examples/train-bogie.toml)"
            }
        }
    }

    /// The top-level keys and tables a file of this kind may hold.
    pub fn keys(self) -> Vec<&'static str> {
        match self {
            TomlKind::Model => [&MODEL_COMMON[..], &["mode"]].concat(),
            TomlKind::FittedModel => {
                [&MODEL_COMMON[..], &["fit_band_hz", "fit_error", "section"]].concat()
            }
            TomlKind::LumpedPhysical => [&PHYSICAL_COMMON[..], &["rail"]].concat(),
            TomlKind::TrackPhysical => [
                &PHYSICAL_COMMON[..],
                &["contact_filter", "wheel_receptance", "track"],
            ]
            .concat(),
            TomlKind::Track => TRACK_KEYS.to_vec(),
            TomlKind::Site => SITE_KEYS.to_vec(),
            TomlKind::Train => TRAIN_KEYS.to_vec(),
        }
    }

    /// The keys that tell this kind best, shown first as evidence.
    fn signature(self) -> &'static [&'static str] {
        match self {
            TomlKind::Model => &["mode", "contact_stiffness", "wear_gain"],
            TomlKind::FittedModel => &["section", "fit_band_hz", "contact_stiffness"],
            TomlKind::LumpedPhysical => &["rail", "wheel_mass", "youngs_modulus"],
            TomlKind::TrackPhysical => &["track", "wheel_mass", "youngs_modulus"],
            TomlKind::Track => &["support", "rail", "sleeper_spacing"],
            TomlKind::Site => &["speeds_log", "passes_per_day", "model"],
            TomlKind::Train => &["wheel", "bogies", "bogie_wheelbase"],
        }
    }

    /// Whether `other` is the same family (both models, both physical).
    fn same_family(self, other: TomlKind) -> bool {
        self.family() == other.family()
    }

    fn family(self) -> u8 {
        match self {
            TomlKind::Model | TomlKind::FittedModel => 0,
            TomlKind::LumpedPhysical | TomlKind::TrackPhysical => 1,
            TomlKind::Track => 2,
            TomlKind::Site => 3,
            TomlKind::Train => 4,
        }
    }
}

/// The kind of a parsed TOML table: the kind whose top-level keys match
/// most of the table's (ties broken in the order of [`TomlKind`]; a
/// `[track]` table or a `[[section]]` decides between the two forms of
/// one family); `None` when no key is known.
///
/// # Example
///
/// ```
/// use corrugation::toml_kind::{TomlKind, recognise};
/// let t: toml::Table = "support = \"discrete\"\nsleeper_spacing = 0.6\n".parse().unwrap();
/// assert_eq!(recognise(&t), Some(TomlKind::Track));
/// ```
pub fn recognise(table: &toml::Table) -> Option<TomlKind> {
    let score = |k: TomlKind| {
        let keys = k.keys();
        table.keys().filter(|t| keys.contains(&t.as_str())).count()
    };
    let best = ALL.iter().map(|&k| score(k)).max().unwrap_or(0);
    if best == 0 {
        return None;
    }
    let mut kind = *ALL.iter().find(|&&k| score(k) == best)?;
    if kind.same_family(TomlKind::TrackPhysical) {
        kind = if table.contains_key("track") {
            TomlKind::TrackPhysical
        } else if table.contains_key("rail") {
            TomlKind::LumpedPhysical
        } else {
            kind
        };
    }
    if kind.same_family(TomlKind::Model) && table.contains_key("section") {
        kind = TomlKind::FittedModel;
    }
    Some(kind)
}

/// The loader's error `err` for `text`, which was read as one of
/// `expected` and refused, told in the user's terms: when the text is
/// another kind of file, an [`Error::Refused`] that says which (with the
/// keys that tell it) and what was expected; otherwise `err` with the
/// nearest known name for an unknown key ([`suggest`]) and, for the two
/// forms of physical parameters, the key that belongs to the other form.
/// A JSON object is told as JSON; another text that is not TOML keeps
/// `err` as it is.
pub fn explain(text: &str, expected: &[TomlKind], err: Error) -> Error {
    let Ok(table) = text.parse::<toml::Table>() else {
        if serde_json::from_str::<serde_json::Value>(text).is_ok_and(|v| v.is_object()) {
            return Error::refused(
                "this is JSON, not TOML (a command's JSON report?): write a model file with \
                 `model ... --format toml`",
            );
        }
        return err;
    };
    match recognise(&table) {
        Some(kind) if !expected.iter().any(|e| e.same_family(kind)) => {
            let want = expected
                .first()
                .map_or("another kind of file", |e| e.shape());
            return Error::refused(format!(
                "this is {} (it has {}); expected here is {want}",
                kind.name(),
                evidence(&table, kind, expected),
            ));
        }
        _ => {}
    }
    let err = match misspelt_key(&table, expected) {
        Some(hint) => append(err, &hint),
        None => suggest(err),
    };
    match other_form_hint(&table, expected) {
        Some(hint) => append(err, &hint),
        None => err,
    }
}

/// The first top-level key of `table` that no kind of `expected` knows
/// and that is within a few edits of one they know: "`[trak]` is not a
/// key of this file: did you mean `[track]`?".
fn misspelt_key(table: &toml::Table, expected: &[TomlKind]) -> Option<String> {
    let known: Vec<&str> = expected.iter().flat_map(|e| e.keys()).collect();
    table
        .iter()
        .filter(|(k, _)| !known.contains(&k.as_str()))
        .find_map(|(k, v)| {
            let (d, near) = known
                .iter()
                .map(|n| (edit_distance(k, n), *n))
                .min_by_key(|&(d, _)| d)?;
            (d <= near_enough(k)).then(|| {
                let show = |n: &str| match v {
                    toml::Value::Table(_) => format!("[{n}]"),
                    _ => format!("`{n}`"),
                };
                format!(
                    "{} is not a key of this file: did you mean {}?",
                    show(k),
                    show(near)
                )
            })
        })
}

/// The largest edit distance at which a name is taken for a misspelling.
fn near_enough(name: &str) -> usize {
    (name.chars().count() / 3).max(1)
}

/// Up to three of the table's keys that belong to `kind` and to none of
/// `expected`, as `key` or `[table]`.
fn evidence(table: &toml::Table, kind: TomlKind, expected: &[TomlKind]) -> String {
    let theirs = kind.keys();
    let ours: Vec<&str> = expected.iter().flat_map(|e| e.keys()).collect();
    let mut keys: Vec<(&String, &toml::Value)> = table
        .iter()
        .filter(|(k, _)| theirs.contains(&k.as_str()) && !ours.contains(&k.as_str()))
        .collect();
    let sig = kind.signature();
    keys.sort_by_key(|(k, _)| sig.iter().position(|s| s == k).unwrap_or(sig.len()));
    let shown: Vec<String> = keys
        .into_iter()
        .take(3)
        .map(|(k, v)| match v {
            toml::Value::Table(_) => format!("[{k}]"),
            toml::Value::Array(a) if a.iter().all(toml::Value::is_table) && !a.is_empty() => {
                format!("[[{k}]]")
            }
            _ => format!("`{k}`"),
        })
        .collect();
    if shown.is_empty() {
        "its keys".into()
    } else {
        shown.join(", ")
    }
}

/// A physical file without `[track]` holding a key of the `[track]` form
/// (`contact_filter`, `wheel_receptance`): read in the lumped form, which
/// refuses it.
fn other_form_hint(table: &toml::Table, expected: &[TomlKind]) -> Option<String> {
    if !expected.contains(&TomlKind::LumpedPhysical) || table.contains_key("track") {
        return None;
    }
    let key = ["contact_filter", "wheel_receptance"]
        .into_iter()
        .find(|k| table.contains_key(*k))?;
    Some(format!(
        "`{key}` belongs to a physical file with a [track] table; this file has no [track] \
         table, so it is read in the lumped form ([rail] layers), which has no `{key}`"
    ))
}

/// `err` with "did you mean `NAME`?" added where its message is the TOML
/// parser's "unknown field `X`, expected one of `A`, `B`, ..." and one of
/// the expected names is within a few edits of `X`.
///
/// # Example
///
/// ```
/// use corrugation::{Error, toml_kind::suggest};
/// let e = Error::parse("t", "unknown field `trak`, expected one of `rail`, `track`");
/// assert!(suggest(e).to_string().ends_with("(did you mean `track`?)"));
/// ```
pub fn suggest(err: Error) -> Error {
    let text = err.to_string();
    let Some(rest) = text.split("unknown field `").nth(1) else {
        return err;
    };
    let Some((unknown, tail)) = rest.split_once('`') else {
        return err;
    };
    let names = tail.split('`').skip(1).step_by(2);
    let best = names
        .map(|n| (edit_distance(unknown, n), n))
        .min_by_key(|&(d, _)| d);
    match best {
        Some((d, name)) if d <= near_enough(unknown) => {
            append(err, &format!("(did you mean `{name}`?)"))
        }
        _ => err,
    }
}

/// `err` with `more` after its reason or message.
fn append(err: Error, more: &str) -> Error {
    match err {
        Error::Parse { what, reason } => Error::Parse {
            what,
            reason: joined(&reason, more),
        },
        Error::Refused { message } => Error::Refused {
            message: if message.fields().next().is_none() {
                joined(&message, more).into()
            } else {
                let sep = if message.contains('\n') { "\n" } else { " " };
                message.appended(&format!("{sep}{more}"))
            },
        },
        other => other,
    }
}

/// `text` and `more` on one line, or on lines of their own where `text`
/// is the parser's multi-line message.
fn joined(text: &str, more: &str) -> String {
    let sep = if text.contains('\n') { "\n" } else { " " };
    format!("{}{sep}{more}", text.trim_end())
}

/// The Levenshtein distance between `a` and `b` (insertions, deletions
/// and substitutions of one character each count 1).
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diag = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let next = (row[j + 1] + 1)
                .min(row[j] + 1)
                .min(diag + usize::from(ca != cb));
            diag = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(text: &str) -> toml::Table {
        text.parse().unwrap()
    }

    fn example(name: &str) -> String {
        std::fs::read_to_string(format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
    }

    #[test]
    fn the_examples_are_recognised_as_their_kind() {
        let cases = [
            ("table1-physical.toml", TomlKind::LumpedPhysical),
            ("track-60e1-physical.toml", TomlKind::TrackPhysical),
            ("track-60e1-discrete.toml", TomlKind::Track),
            ("track-measured.toml", TomlKind::Track),
            ("site/site.toml", TomlKind::Site),
            ("site/model.toml", TomlKind::Model),
            ("site/track.toml", TomlKind::Site),
        ];
        for (file, kind) in cases {
            assert_eq!(recognise(&table(&example(file))), Some(kind), "{file}");
        }
        let fitted = "mean_speed = 1\ncontact_stiffness = 1\nwear_gain = 1\nfit_band_hz = [1, 2]\n\
                      [[section]]\nr = 1\np = 1\n";
        assert_eq!(recognise(&table(fitted)), Some(TomlKind::FittedModel));
        assert_eq!(recognise(&table("colour = 3\n")), None);
    }

    /// Each kind's key list is the one its parser knows: an unknown key
    /// makes the parser list its names, which must be ours.
    #[test]
    fn the_key_lists_are_the_parsers_own() {
        let listed = |e: Error| -> Vec<String> {
            let t = e.to_string();
            let tail = t.split("expected one of").nth(1).unwrap().to_string();
            let mut v: Vec<String> = tail
                .split('`')
                .skip(1)
                .step_by(2)
                .map(String::from)
                .collect();
            v.sort();
            v
        };
        let sorted = |k: TomlKind| {
            let mut v: Vec<String> = k.keys().into_iter().map(String::from).collect();
            v.sort();
            v.dedup();
            v
        };
        let probe = "zz_probe = 1\n";
        let model = crate::ModalModel::from_toml_str(probe).unwrap_err();
        let mut both: Vec<String> =
            [sorted(TomlKind::Model), sorted(TomlKind::FittedModel)].concat();
        both.sort();
        both.dedup();
        assert_eq!(listed(model), both);
        let lumped = crate::physical::PhysicalParameters::from_toml_str(probe).unwrap_err();
        assert_eq!(listed(lumped), sorted(TomlKind::LumpedPhysical));
        let track = crate::track::spec::TrackFile::from_toml_str(probe).unwrap_err();
        assert_eq!(listed(track), sorted(TomlKind::Track));
        let site = crate::site::SiteFile::from_toml_str(probe).unwrap_err();
        assert_eq!(listed(site), sorted(TomlKind::Site));
        let p = &mut crate::plausible::Plausibility::strict();
        let train = crate::train::Train::from_toml_str(probe, p).unwrap_err();
        assert_eq!(listed(train), sorted(TomlKind::Train));
        let with_track =
            crate::physical::track::named_files("zz_probe = 1\n[track]\n").unwrap_err();
        assert_eq!(listed(with_track), sorted(TomlKind::TrackPhysical));
    }

    #[test]
    fn a_track_file_given_as_physical_parameters_is_told_as_such() {
        let text = example("track-60e1-discrete.toml");
        let e = crate::physical::PhysicalParameters::from_toml_str(&text)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("this is a track file (it has `support`"),
            "{e}"
        );
        assert!(e.contains("[track] table"), "{e}");
    }

    #[test]
    fn a_misspelt_track_table_gets_the_nearest_name() {
        let text = example("track-60e1-physical.toml").replace("[track]", "[trak]");
        let e = crate::physical::PhysicalParameters::from_toml_str(&text)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("[trak] is not a key of this file: did you mean [track]?"),
            "{e}"
        );
        assert!(
            e.contains("`contact_filter` belongs to a physical file with a [track]"),
            "{e}"
        );
    }

    #[test]
    fn a_json_document_is_told_as_json() {
        let e = crate::ModalModel::from_toml_str("{\n  \"name\": \"table1\"\n}\n")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("this is JSON, not TOML"), "{e}");
        let e = crate::ModalModel::from_toml_str("name = \n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("model TOML"), "{e}");
    }

    #[test]
    fn edit_distances() {
        assert_eq!(edit_distance("trak", "track"), 1);
        assert_eq!(edit_distance("wear_gian", "wear_gain"), 2);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn far_names_get_no_suggestion() {
        let e = Error::parse(
            "t",
            "unknown field `colour`, expected one of `rail`, `track`",
        );
        assert_eq!(suggest(e.clone()), e);
    }
}
