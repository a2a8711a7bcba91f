//! The paper's study with the moving wheel (fig 19, src/paper/moving_figures.rs,
//! docs/model.md "The study with the moving wheel"): the study's
//! extraction of the growth per wavelength and per place in the bay
//! against the fixed-position model at slow speed (an independent,
//! frequency-domain route), its spread quadrature against the adaptive
//! expected growth of figs 16-17, and the report's pieces.

use corrugation::paper::moving_figures::{
    CompressionTable, GRASSIE_BANDS_HZ, MovingSetup, Window, compression_scan, expected_log_gain,
    moving_response, observe,
};
use corrugation::paper::track_figures::growth_spectrum;
use corrugation::paper::{PaperRun, report};
use corrugation::pass::receptance::BayPosition;
use corrugation::track::summary::frequency_grid;
use num_complex::Complex64;

/// A ring for 300-1500 Hz (small enough for debug builds).
fn setup() -> MovingSetup {
    MovingSetup::new([300.0, 1500.0]).unwrap()
}

/// Slow (2 m/s, 800 Hz, lambda 2.5 mm, 32 points per wavelength): the
/// study's local compression in each eighth of the bay against the mean
/// of the ring's stationary compressions at the same grid points (the
/// fixed-position model at each `contact_position` on the same track
/// model, in the frequency domain) within 1.5 %; the bay mean against
/// the stationary bay mean within 1 %, the growth ln|1 + K_b H^2 c| to
/// the same relative error of K_b |c|; the compression of the
/// bay-averaged receptance ("average") printed beside it.
#[test]
fn slow_wheel_follows_the_fixed_position_model_at_each_place() {
    let s = setup();
    let (f, v) = (800.0, 2.0);
    let window = Window {
        points_per_wavelength: 32.0,
        max_step: 5e-3,
        settle_bays: 1,
        bays: 2,
        positions: 8,
    };
    let r = moving_response(&s, &[0.0], v, f, &window, None).unwrap();
    let l = s.track.sleeper_spacing;
    let per_bay = window.steps_per_bay(v / f, l);
    let dx = l / per_bay as f64;
    assert_eq!(r.local.len(), 8);
    for (b, &(x, c)) in r.local.iter().enumerate() {
        let points: Vec<usize> = (0..per_bay).filter(|i| i * 8 / per_bay == b).collect();
        let own = points
            .iter()
            .map(|&i| s.ring_compression(i as f64 * dx, f))
            .sum::<Complex64>()
            / points.len() as f64;
        let rel = (c - own).norm() / own.norm();
        println!("x {x:.4}: moving {c:.4} stationary {own:.4} (rel {rel:.2e})");
        assert!(rel < 0.015, "x {x}: {rel}");
        assert!(x >= b as f64 * l / 8.0 && x < (b + 1) as f64 * l / 8.0);
    }
    let mean = s.ring_mean_compression(f);
    let rel = (r.mean - mean).norm() / mean.norm();
    let average = s
        .fixed(BayPosition::Average)
        .unwrap()
        .compression(std::f64::consts::TAU * f);
    println!(
        "bay: moving {:.4}, stationary bay mean {mean:.4} (rel {rel:.2e}), \"average\" (the track's averaged receptance) {average:.4}",
        r.mean
    );
    assert!(rel < 0.01, "{rel}");
    let lambda = v / f;
    let scale = s.wear_gain * mean.norm();
    let dg = (s.log_gain(lambda, r.mean) - s.log_gain(lambda, mean)).abs();
    assert!(dg < 0.01 * scale, "{dg} against {scale}");
}

/// The spread quadrature of the study (eq (MS4): the trapezoidal rule on
/// a tabulated compression) against the adaptive expected growth of figs
/// 16-17 (`growth_spectrum`, the exact compression) on the fixed-position
/// midspan transfer, at a 5 % normal spread: within 1 % of the largest
/// |ln g| of the band (the table's linear interpolation between points
/// 1 % apart in f); at the table's nodes at constant speed, the
/// transfer's own ln|A| to 1e-9 of it.
#[test]
fn spread_quadrature_agrees_with_the_adaptive_expected_growth() {
    let s = setup();
    let tf = s.fixed(BayPosition::At(0.3)).unwrap();
    let fine = frequency_grid(100.0, 2000.0, 400, true);
    let table = CompressionTable::stationary(&fine, |f| tf.compression(std::f64::consts::TAU * f));
    let probe = [150.0, 320.0, 700.0, 1000.0, 1060.0, 1200.0];
    let want = growth_spectrum(&tf, 0.05, &probe).unwrap();
    let scale = want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (&f, &w) in probe.iter().zip(&want) {
        let got = expected_log_gain(&s, &table, f, 0.05);
        println!("f {f}: quadrature {got:.6e}, adaptive {w:.6e}");
        assert!((got - w).abs() < 0.01 * scale, "f {f}: {got} {w}");
    }
    for &f in &fine[100..110] {
        let got = expected_log_gain(&s, &table, f, 0.0);
        let w = tf.log_gain(std::f64::consts::TAU * f, 1.0);
        assert!(
            (got - w).abs() < 1e-9 * w.abs().max(1e-12),
            "f {f}: {got} {w}"
        );
    }
}

/// Without moving passes the table's correction is 1 and the compression
/// the tabulated one at its nodes (the interpolation passes through them).
#[test]
fn a_table_without_moving_passes_is_the_stationary_compression() {
    let f = [100.0, 200.0, 400.0];
    let c = |h: f64| Complex64::new(1.0 / h, h.sqrt());
    let t = CompressionTable::stationary(&f, c);
    for h in f {
        assert_eq!(t.correction(h, 1.03), Complex64::new(1.0, 0.0));
        assert!((t.at(h, 1.0) - c(h)).norm() < 1e-12 * c(h).norm());
    }
}

/// "Against observations" reads its bands off the spectrum it is given: a
/// synthetic spectrum with peaks at 70 Hz and 900 Hz has both as interior
/// band maxima and the larger as the fastest growth; a rising one has
/// none inside.
#[test]
fn observe_finds_the_peaks_in_grassies_bands() {
    let s = setup();
    let f = frequency_grid(40.0, 1500.0, 300, true);
    let bump = |x: f64, at: f64, w: f64| (-((x / at).ln() / w).powi(2)).exp();
    let y: Vec<f64> = f
        .iter()
        .map(|&x| 1e-7 * bump(x, 70.0, 0.1) + 2e-7 * bump(x, 900.0, 0.05))
        .collect();
    let scan = compression_scan(|h| Complex64::new(1.0, 1e-3 * (h - 80.0).abs().min(1.0)));
    assert_eq!(scan.0, None, "{scan:?}");
    let peaked =
        compression_scan(|h| Complex64::new(1.0 / (1.0 + ((h - 90.0) / 10.0).powi(2)), 0.0));
    assert_eq!(peaked, (Some(90.0), 90.0));
    let o = observe("synthetic", &s.track, &f, &y, scan);
    assert!((o.fastest.0 / 900.0 - 1.0).abs() < 0.02, "{:?}", o.fastest);
    assert!(o.in_band[0].1 && o.in_band[1].1, "{:?}", o.in_band);
    assert!((o.in_band[0].0.0 / 70.0 - 1.0).abs() < 0.02);
    let rising: Vec<f64> = f.iter().map(|&x| 1e-10 * x).collect();
    let o = observe("rising", &s.track, &f, &rising, scan);
    assert!(!o.in_band[0].1 && !o.in_band[1].1);
    assert!(o.in_band[1].0.0 <= GRASSIE_BANDS_HZ[1][1]);
}

/// The report puts each section under its own heading, in Markdown and
/// in HTML (its table as a table).
#[test]
fn report_sections_are_rendered() {
    let run = PaperRun {
        sections: vec![(
            "Against observations".into(),
            "Text.\n\n| a | b |\n|---|---|\n| 1 | 2 |\n\n* item\n".into(),
        )],
        ..PaperRun::default()
    };
    let md = report::markdown(&run);
    assert!(
        md.contains("\n## Against observations\n\nText.\n\n| a | b |"),
        "{md}"
    );
    let html = report::html(&run, &[]);
    assert!(html.contains("<h2>Against observations</h2>"), "{html}");
    assert!(
        html.contains("<tr><th>a</th><th>b</th></tr>\n<tr><td>1</td><td>2</td></tr>"),
        "{html}"
    );
    assert!(html.contains("<ul>\n<li>item</li>\n</ul>"), "{html}");
}
