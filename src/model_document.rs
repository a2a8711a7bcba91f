//! The document of a model: the keys of `corrugation model --format json`
//! and its TOML with the derivation as comments, and the same for a fitted
//! model (`model --physical TRACK.toml`); Python's `Model.to_dict` gives the
//! same keys (docs/formats.md, "model"). One place forms them, so that every
//! front end names and fills them alike.

use serde::Serialize;

use crate::modal::{ModalModel, Mode};
use crate::physical::Derivation;
use crate::sections::Section;

/// The Hertz contact of a derivation, as the document names it.
#[derive(Debug, Clone, PartialEq, Serialize)]
struct ContactKeys {
    semi_axis_rolling_m: f64,
    semi_axis_lateral_m: f64,
    peak_pressure_pa: f64,
    approach_m: f64,
    eccentricity: f64,
    effective_modulus_pa: f64,
    wheel_load_n: f64,
}

/// The derivation's quantities (eq 4-6: the contact, the creepage and the
/// frictional work), at the top level of the document.
#[derive(Debug, Clone, PartialEq, Serialize)]
struct DerivationKeys {
    contact: ContactKeys,
    /// 0-based index into `modes` of the wheel-on-contact-spring mode.
    contact_mode: usize,
    traction_ratio: f64,
    traction_force_n: f64,
    creepage: f64,
    frictional_work_j_per_m: f64,
    steady_wear_per_pass_m: f64,
    load_sensitivity: f64,
    creep_coefficient: f64,
    wear_gain_per_real_pass: f64,
}

/// The document of a model in the mode form (`model --format json`): its
/// keys, its modes, the static force fraction sum_i K_ci / w_i^2 (1 for a
/// physical model: A(0) = 1), and a derivation's quantities beside them at
/// the top level (`contact`, `creep_coefficient`, `traction_ratio`, ...).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModelDocument {
    #[serde(skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    mean_speed: f64,
    contact_stiffness: f64,
    wear_gain: f64,
    wear_acceleration: f64,
    modes: Vec<Mode>,
    static_force_fraction: f64,
    #[serde(flatten)]
    derivation: Option<DerivationKeys>,
}

impl ModelDocument {
    /// The document of `model`, with the quantities of the `derivation`
    /// it came from, if any.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::model_document::ModelDocument;
    /// use corrugation::physical::{derive, preset};
    /// let d = derive(&preset("table1").unwrap()).unwrap();
    /// let v = serde_json::to_value(ModelDocument::new(&d.model, Some(&d))).unwrap();
    /// assert_eq!(v["modes"].as_array().unwrap().len(), d.model.modes().len());
    /// assert!((v["contact"]["semi_axis_rolling_m"].as_f64().unwrap() - 6.2354e-3).abs() < 1e-7);
    /// assert!((v["static_force_fraction"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    /// ```
    pub fn new(model: &ModalModel, derivation: Option<&Derivation>) -> Self {
        ModelDocument {
            name: model.name.clone(),
            mean_speed: model.mean_speed,
            contact_stiffness: model.contact_stiffness,
            wear_gain: model.wear_gain,
            wear_acceleration: model.wear_acceleration,
            modes: model.modes.clone(),
            static_force_fraction: model.static_force_fraction(),
            derivation: derivation.map(derivation_keys),
        }
    }
}

fn derivation_keys(d: &Derivation) -> DerivationKeys {
    let (c, w) = (&d.contact, &d.wear);
    DerivationKeys {
        contact: ContactKeys {
            semi_axis_rolling_m: c.semi_axis_rolling,
            semi_axis_lateral_m: c.semi_axis_lateral,
            peak_pressure_pa: c.peak_pressure,
            approach_m: c.approach,
            eccentricity: c.eccentricity,
            effective_modulus_pa: c.effective_modulus,
            wheel_load_n: c.load,
        },
        contact_mode: d.contact_mode,
        traction_ratio: w.traction_ratio,
        traction_force_n: w.traction_force,
        creepage: w.creepage,
        frictional_work_j_per_m: w.frictional_work,
        steady_wear_per_pass_m: w.steady_wear_per_pass,
        load_sensitivity: w.load_sensitivity,
        creep_coefficient: w.creep_coefficient,
        wear_gain_per_real_pass: w.wear_gain,
    }
}

/// The document of a fitted model (`model --physical TRACK.toml --format
/// json`): its TOML keys, `sections` (each with b1, b0, a1, a0 or r, p),
/// `order` (the sum of the sections' orders), `static_force_fraction`
/// (D(0)) and, where the fit was timed here, `fit_seconds`. Keys in
/// alphabetical order.
pub fn fitted_document(model: &ModalModel, fit_seconds: Option<f64>) -> serde_json::Value {
    let sections = sections_value(&model.fit_sections);
    let order: usize = model
        .fit_sections
        .iter()
        .map(|t| match t {
            Section::Second { .. } => 2,
            Section::First { .. } => 1,
        })
        .sum();
    let mut doc = serde_json::json!({
        "name": model.name,
        "mean_speed": model.mean_speed,
        "contact_stiffness": model.contact_stiffness,
        "wheel_load": model.wheel_load,
        "wear_gain": model.wear_gain,
        "wear_acceleration": model.wear_acceleration,
        "contact_filter": model.filter().name(),
        "contact_semi_axis": model.contact_semi_axis,
        "fit_band_hz": model.fit_band_hz,
        "fit_error": model.fit_error,
        "order": order,
        "sections": sections,
        "static_force_fraction": model.static_force_fraction(),
    });
    if let (Some(s), Some(map)) = (fit_seconds, doc.as_object_mut()) {
        map.insert("fit_seconds".into(), serde_json::json!(s));
    }
    doc
}

/// Rational sections as the documents list them: each an object of `b1`,
/// `b0`, `a1`, `a0` (a second-order section) or `r`, `p` (a first-order
/// one).
pub fn sections_value(sections: &[Section]) -> serde_json::Value {
    serde_json::Value::Array(
        sections
            .iter()
            .map(|t| match *t {
                Section::Second { b1, b0, a1, a0 } => {
                    serde_json::json!({"b1": b1, "b0": b0, "a1": a1, "a0": a0})
                }
                Section::First { r, p } => serde_json::json!({"r": r, "p": p}),
            })
            .collect(),
    )
}

/// The modal-model TOML ([`ModalModel::to_toml_string`]) under comments
/// naming its `source` and, for a derived model, the derivation's
/// quantities (eq 4-6, each a double that reads back to itself) and the
/// static force fraction.
pub fn model_toml(model: &ModalModel, derivation: Option<&Derivation>, source: &str) -> String {
    let mut s = format!("# Modal model (eq 1-9) from {source}.\n");
    if let Some(d) = derivation {
        let (c, w) = (&d.contact, &d.wear);
        let lines = [
            ("Hertz semi-axis along the rail a, m", c.semi_axis_rolling),
            ("Hertz semi-axis across the rail b, m", c.semi_axis_lateral),
            ("peak pressure p0, Pa", c.peak_pressure),
            ("approach delta, m", c.approach),
            (
                "contact stiffness k_c = 3 P0 / (2 delta), N/m",
                c.contact_stiffness,
            ),
            ("traction ratio q = T / (mu P0)", w.traction_ratio),
            ("traction T, N", w.traction_force),
            ("Carter creepage xi", w.creepage),
            ("steady wear per real pass dz0, m", w.steady_wear_per_pass),
            (
                "load sensitivity c = d ln dz0 / d ln P at fixed T",
                w.load_sensitivity,
            ),
            ("creep coefficient C_xi = -c", w.creep_coefficient),
            (
                "wear gain per real pass K_b = C_xi k_c dz0 / P0",
                w.wear_gain,
            ),
        ];
        for (what, v) in lines {
            s.push_str(&format!("# {what}: {v:?}\n"));
        }
        s.push_str(&format!(
            "# mode {} is the wheel on the contact spring (contact damping ratio); the others \
             take the rail damping ratio.\n",
            d.contact_mode + 1
        ));
    }
    s.push_str(&format!(
        "# static force fraction sum_i K_ci / w_i^2 = {:?} (1 for a physical model: A(0) = 1)\n",
        model.static_force_fraction()
    ));
    s.push_str(&model.to_toml_string());
    s
}
