//! `growth`, `sweep` and `response` on a fitted model (`--model FILE` in
//! the `[[section]]` form, written by `corrugation model --physical`)
//! against the same commands on the physical file directly.
//!
//! The bound: the fitted model's A differs from the direct one by
//! A_fit - A = -K_b H(k)^2 (D_fit - D), and |D_fit - D| <= e M on the band
//! at the fitted samples (e = `fit_error`, M = max |1 - D| over the
//! samples), about 1.5 e M between them (tests/fitmodel.rs). With
//! H^2 <= 1 and |A| = 1 + O(K_b),
//!
//!     |ln|A_fit| - ln|A|| <= delta = 1.5 K_b M e (1 + 2 K_b),
//!
//! at every frequency and speed ratio inside the band; ln g = E[ln|A|] is
//! an average of such values, and the maximum of a function moved by at
//! most delta moves by at most delta, so |d ln g_peak| <= delta, and
//! G_r = expm1(ln g) to delta (1 + G_r). Both sides carry their
//! quadrature error (at most `error_estimate` each), added to the
//! tolerance. The peak frequency: near an interior peak ln g = L -
//! c (ln f - ln f0)^2 / 2, and a perturbation of at most delta moves the
//! maximiser by at most 2 sqrt(delta / c) in ln f; with c >= L / zeta^2 for
//! a resonance of damping zeta, |d ln f| <= 2 zeta sqrt(delta / L); we take
//! zeta <= 0.5 (a wide resonance: the loss factors of the example are 0.02
//! to 0.25) and check |d ln f| <= sqrt(delta / L) (plus the maximiser's own
//! location error, 1e-4).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use corrugation::fit::pass_dynamics_samples;
use corrugation::physical::track::derive_track;
use serde_json::Value;

const EXAMPLE: &str = include_str!("../../../examples/track-60e1-physical.toml");

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_corrugation"))
}

fn example_path() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).join("examples/track-60e1-physical.toml")
}

/// The example file's fitted model over 20-3000 Hz, with the filter (as
/// written) and without (its `contact_filter` lines removed), in a
/// directory kept for the test process.
struct Fitted {
    _dir: tempfile::TempDir,
    with_filter: PathBuf,
    without_filter: PathBuf,
    physical_no_filter: PathBuf,
}

fn fitted() -> &'static Fitted {
    static F: OnceLock<Fitted> = OnceLock::new();
    F.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let with_filter = dir.path().join("fit.toml");
        let out = bin()
            .args(["model", "--physical"])
            .arg(example_path())
            .args([
                "--fmin", "20", "--fmax", "3000", "--format", "toml", "--out",
            ])
            .arg(&with_filter)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let text = std::fs::read_to_string(&with_filter).unwrap();
        assert!(text.contains("contact_filter = \"hertz\""), "{text}");
        let plain: String = text
            .lines()
            .filter(|l| !l.starts_with("contact_filter") && !l.starts_with("contact_semi_axis"))
            .map(|l| format!("{l}\n"))
            .collect();
        let without_filter = dir.path().join("fit-none.toml");
        std::fs::write(&without_filter, plain).unwrap();
        let physical_no_filter = example_path();
        Fitted {
            _dir: dir,
            with_filter,
            without_filter,
            physical_no_filter,
        }
    })
}

fn json(args: &[&str], files: &[(&str, &Path)]) -> Value {
    let mut c = bin();
    c.args(args);
    for (flag, p) in files {
        c.arg(flag).arg(p);
    }
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// delta of the module documentation for a fitted model file.
fn delta(model: &Path) -> f64 {
    let m =
        corrugation::ModalModel::from_toml_str(&std::fs::read_to_string(model).unwrap()).unwrap();
    let d = derive_track(EXAMPLE, None, None).unwrap();
    let (_, samples) = pass_dynamics_samples(&d.transfer, [20.0, 3000.0], 400).unwrap();
    let big_m = samples.iter().map(|v| (1.0 - v).norm()).fold(0.0, f64::max);
    let kb = m.wear_gain();
    1.5 * kb * big_m * m.fit_error().unwrap() * (1.0 + 2.0 * kb)
}

fn f(v: &Value, key: &str) -> f64 {
    v[key].as_f64().unwrap_or_else(|| panic!("{key} in {v}"))
}

/// ln g and the peak of `fit` against `direct` (module documentation).
fn check_growth(fit: &Value, direct: &Value, delta: f64, what: &str) {
    let (a, b) = (f(fit, "log_gain_peak"), f(direct, "log_gain_peak"));
    let tol = delta + f(fit, "error_estimate") + f(direct, "error_estimate");
    assert!(
        (a - b).abs() <= tol,
        "{what}: ln g {a:e} vs {b:e}, tol {tol:e}"
    );
    let (ga, gb) = (f(fit, "growth_rate"), f(direct, "growth_rate"));
    assert!(
        (ga - gb).abs() <= tol * (1.0 + gb.abs()),
        "{what}: G_r {ga:e} vs {gb:e}"
    );
    let df = (f(fit, "peak_frequency_hz") / f(direct, "peak_frequency_hz")).ln();
    let ftol = (delta / b.abs()).sqrt() + 1e-4;
    assert!(df.abs() <= ftol, "{what}: d ln f {df:e} vs {ftol:e}");
}

/// `growth` on the fitted example track against `growth --physical`, with
/// the filter (constant speed and a 5 % normal spread: interior peaks) and
/// without (the direct search given the fitted model's reported search
/// band): the same peak, or the same supremum at the same end.
#[test]
fn growth_on_the_fitted_track_matches_the_direct_track() {
    let fx = fitted();
    for (model, filter) in [(&fx.with_filter, "hertz"), (&fx.without_filter, "none")] {
        let dl = delta(model);
        for dist in [
            ["--dist", "constant", "--std", "0"],
            ["--dist", "normal", "--std", "0.05"],
        ] {
            let dist: &[&str] = if dist[1] == "constant" {
                &dist[..2]
            } else {
                &dist
            };
            let mut args = vec!["growth", "--format", "json"];
            args.extend_from_slice(dist);
            let fit = json(&args, &[("--model", model)]);
            let m = &fit["model"];
            assert_eq!(m["form"], "fitted");
            assert_eq!(m["contact_filter"], filter);
            assert!(m["order"].as_u64().unwrap() >= 2, "{m}");
            assert_eq!(m["fit_band_hz"][1].as_f64(), Some(3000.0));
            let mut dargs = args.clone();
            dargs.extend(["--contact-filter", filter]);
            let (lo, hi) = (
                m["search_fmin_hz"].as_f64().unwrap().to_string(),
                m["search_fmax_hz"].as_f64().unwrap().to_string(),
            );
            if filter == "none" {
                dargs.extend(["--fmin", lo.as_str(), "--fmax", hi.as_str()]);
            }
            let direct = json(&dargs, &[("--physical", &fx.physical_no_filter)]);
            let edge = direct["peak_at_edge"].is_string();
            assert_eq!(
                fit["peak_at_search_edge"].as_bool().unwrap_or(false),
                edge,
                "{fit}\n{direct}"
            );
            if filter == "hertz" {
                assert!(!edge, "{direct}");
            }
            if edge {
                // The supremum at the same end of the same band: the same
                // value, to the same bound.
                let (a, b) = (f(&fit, "log_gain_peak"), f(&direct, "log_gain_peak"));
                let tol = dl + f(&fit, "error_estimate") + f(&direct, "error_estimate");
                assert!((a - b).abs() <= tol, "{dist:?}: {a:e} vs {b:e} ({tol:e})");
            } else {
                check_growth(&fit, &direct, dl, &format!("{filter} {dist:?}"));
            }
        }
    }
}

/// `sweep` on the fitted model (filter on) against `sweep --physical`,
/// three points of a normal spread to 5 %: each point to the bound.
#[test]
fn sweep_on_the_fitted_track_matches_the_direct_track() {
    let fx = fitted();
    let dl = delta(&fx.with_filter);
    let args = [
        "sweep",
        "--dist",
        "normal",
        "--std-max",
        "0.05",
        "--points",
        "3",
        "--format",
        "json",
    ];
    let fit = json(&args, &[("--model", &fx.with_filter)]);
    let direct = json(&args, &[("--physical", &fx.physical_no_filter)]);
    assert_eq!(fit["model"]["form"], "fitted");
    for k in 0..3 {
        let point = |v: &Value| {
            serde_json::json!({
                "log_gain_peak": v["log_gain_peak"][k],
                "growth_rate": v["growth_rate"][k],
                "error_estimate": v["error_estimate"][k],
                "peak_frequency_hz": v["peak_frequency_hz"][k],
            })
        };
        check_growth(&point(&fit), &point(&direct), dl, &format!("point {k}"));
    }
}

/// `response` on the fitted model against `response --physical`: ln|A| at
/// 300 frequencies from 25 to 2500 Hz at speed ratio 1.1, each within
/// delta; the JSON names the form.
#[test]
fn response_on_the_fitted_track_matches_the_direct_track() {
    let fx = fitted();
    let dl = delta(&fx.with_filter);
    let args = [
        "response",
        "--fmin",
        "25",
        "--fmax",
        "2500",
        "--points",
        "300",
        "--speed-ratio",
        "1.1",
        "--format",
        "json",
    ];
    let fit = json(&args, &[("--model", &fx.with_filter)]);
    let direct = json(&args, &[("--physical", &fx.physical_no_filter)]);
    assert_eq!(fit["model"]["form"], "fitted");
    let (a, b) = (
        fit["log_gain"].as_array().unwrap(),
        direct["log_gain"].as_array().unwrap(),
    );
    assert_eq!(a.len(), 300);
    for (x, y) in a.iter().zip(b) {
        let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
        assert!((x - y).abs() <= dl, "{x:e} vs {y:e} ({dl:e})");
    }
}

/// Options that need modes are refused on a fitted model, naming the flag.
#[test]
fn modal_options_are_refused_on_a_fitted_model() {
    let fx = fitted();
    for extra in [["--damping-scale", "2"], ["--independent-modes", ""]] {
        let mut c = bin();
        c.args([
            "growth", "--dist", "constant", "--format", "json", "--model",
        ]);
        c.arg(&fx.with_filter);
        c.args(extra.iter().filter(|s| !s.is_empty()));
        let out = c.output().unwrap();
        assert_eq!(out.status.code(), Some(2));
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(e.contains(extra[0]), "{e}");
        assert!(out.stdout.is_empty());
    }
}

/// |G_a - G_b| allowed between two optimised policies on models whose ln|A|
/// differ by at most `dl` on every evaluation: the min-max values differ by
/// at most dl (in ln g, so dl (1 + G) in G_r), plus each policy's gap
/// between its verified G_r and its LP bound, plus `tolerance` (the LP's
/// relative stopping tolerance, 1e-4 by default) of each.
fn policy_tol(dl: f64, (ga, lpa): (f64, f64), (gb, lpb): (f64, f64)) -> f64 {
    dl * (1.0 + ga.abs()) + (ga - lpa).abs() + (gb - lpb).abs() + 1e-4 * (ga.abs() + gb.abs())
}

/// `optimize` on the fitted example track (filter on) against `optimize
/// --physical` with the same ratio limits: the policy's G_r to the fit-error
/// bound plus both methods' LP gaps and tolerances; the fitted run's band
/// keeps every evaluation x f inside fit_band_hz.
#[test]
fn optimize_on_the_fitted_track_matches_the_direct_track() {
    let fx = fitted();
    let dl = delta(&fx.with_filter);
    let args = ["optimize", "--min-ratio", "0.9", "--max-ratio", "1.1"];
    let fit = json(&args, &[("--model", &fx.with_filter)]);
    let direct = json(&args, &[("--physical", &fx.physical_no_filter)]);
    let band = &fit["band_hz"];
    let (blo, bhi) = (band[0].as_f64().unwrap(), band[1].as_f64().unwrap());
    assert!(
        blo * 0.9 >= 20.0 * (1.0 - 1e-12) && bhi * 1.1 <= 3000.0 * (1.0 + 1e-12),
        "{band}"
    );
    let ga = f(&fit, "growth_rate");
    let gb = f(&direct, "growth_rate");
    let tol = policy_tol(
        dl,
        (ga, f(&fit, "lp_growth_rate")),
        (gb, f(&direct, "lp_log_growth").exp_m1()),
    );
    assert!(ga > 0.0 && gb > 0.0);
    eprintln!("optimize: G_r {ga:e} vs {gb:e}, tol {tol:e} (delta {dl:e})");
    assert!(
        (ga - gb).abs() <= tol,
        "G_r {ga:e} vs {gb:e}, tol {tol:e} (delta {dl:e})"
    );
    // The baseline (constant speed) comes from the growth analysis: to the
    // bound of the module documentation.
    let (ba, bb) = (
        f(&fit, "baseline_growth_rate"),
        f(&direct, "baseline_growth_rate"),
    );
    assert!(
        (ba - bb).abs() <= dl * (1.0 + bb) + 1e-12 * bb,
        "baseline {ba:e} vs {bb:e}"
    );
}

/// `site` with a site file naming the fitted model file against the track
/// site examples/site/track.toml (the same speeds and profile on the
/// direct track): the observed G_r to the fit-error bound plus both
/// quadratures' error estimates, and the optimal policy's G_r to the bound
/// of [`policy_tol`].
#[test]
fn site_with_a_fitted_model_file_matches_the_track_site() {
    let fx = fitted();
    let dl = delta(&fx.with_filter);
    let root = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let dir = tempfile::tempdir().unwrap();
    for name in ["speeds.csv", "profile.csv"] {
        std::fs::copy(root.join("examples/site").join(name), dir.path().join(name)).unwrap();
    }
    std::fs::copy(&fx.with_filter, dir.path().join("fit.toml")).unwrap();
    let track = std::fs::read_to_string(root.join("examples/site/track.toml")).unwrap();
    let site: String = track
        .lines()
        .map(|l| {
            if l.starts_with("physical =") {
                "model = \"fit.toml\"\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    std::fs::write(dir.path().join("site.toml"), site).unwrap();
    let run = |site: &Path, out: &Path| -> Value {
        let o = bin()
            .arg("site")
            .arg("--site")
            .arg(site)
            .arg("--out-dir")
            .arg(out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_str(&std::fs::read_to_string(out.join("site.json")).unwrap()).unwrap()
    };
    let fit = run(&dir.path().join("site.toml"), &dir.path().join("fit-out"));
    let direct = run(
        &root.join("examples/site/track.toml"),
        &dir.path().join("track-out"),
    );
    let (a, b) = (&fit["observed"], &direct["observed"]);
    let (ga, gb) = (f(a, "growth_rate"), f(b, "growth_rate"));
    let tol = dl * (1.0 + gb) + f(a, "error_estimate") + f(b, "error_estimate");
    assert!(
        (ga - gb).abs() <= tol,
        "observed G_r {ga:e} vs {gb:e}, tol {tol:e}"
    );
    let (pa, pb) = (&fit["optimal"]["policy"], &direct["optimal"]["policy"]);
    let (ga, gb) = (f(pa, "growth_rate"), f(pb, "growth_rate"));
    let tol = policy_tol(
        dl,
        (ga, f(pa, "lp_growth_rate")),
        (gb, f(pb, "lp_log_growth").exp_m1()),
    );
    assert!(
        (ga - gb).abs() <= tol,
        "optimal G_r {ga:e} vs {gb:e}, tol {tol:e}"
    );
}
