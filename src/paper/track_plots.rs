//! Figures 15-17 and their claims, from the study of
//! [`super::track_figures`] (the data; this module only arranges it into
//! [`Figure`]s, [`Claim`]s and report lines).

use crate::error::{Error, Result};
use crate::figures::{Curve, CurveStyle, Figure, LogAxis, Scale};

use super::track_figures::{
    CLAIM_STD, SPECTRUM_STDS, SpreadSweep, StudyTrack, TrackStudy, band, compute,
};
use super::{Claim, PaperRun, PaperSettings};

/// |G| in dB re 1 m/N.
fn db(g: num_complex::Complex64) -> f64 {
    20.0 * g.norm().log10()
}

fn fig15(st: &TrackStudy) -> Figure {
    let r = &st.receptances;
    let mut fig = Figure::new(
        "fig15_track_receptance",
        "Fig 15: receptance of the 60E1 track, continuous and discrete supports",
        "frequency, Hz",
        "|G_r|, dB re 1 m/N",
    );
    let f = r.frequency_hz.clone();
    for (label, g, style, c) in [
        ("continuous support", &r.continuous, CurveStyle::Line, 0),
        ("discrete, above a sleeper", &r.sleeper, CurveStyle::Line, 1),
        ("discrete, midspan", &r.midspan, CurveStyle::Dashed, 2),
    ] {
        let y = g.iter().map(|&v| db(v)).collect();
        fig.curves.push(Curve::new(label, f.clone(), y, style, c));
    }
    let t = &st.tracks[1].track;
    fig.note = Some(format!(
        "60E1 rail (loss factor {}), sleepers every {} m; per seat a pad of {:.2e} N/m (loss factor {}), {} kg of sleeper, ballast {:.1e} N/m (loss factor {}); the continuous support spreads the seats over the spacing; {} log-spaced frequencies; pinned-pinned frequency of the bay {:.0} Hz{}",
        t.rail_loss_factor,
        t.sleeper_spacing,
        t.support.pad_stiffness,
        t.support.pad_loss_factor,
        t.support.sleeper_mass,
        t.support.ballast_stiffness,
        t.support.ballast_loss_factor,
        f.len(),
        r.pinned_pinned_hz,
        r.pinned_pinned_band_hz
            .map_or(String::new(), |(a, b)| format!(
                "; |G_midspan| > 2 |G_sleeper| from {a:.0} to {b:.0} Hz"
            ))
    ));
    fig
}

fn spread_label(std: f64) -> String {
    if std == 0.0 {
        "constant speed".into()
    } else {
        format!("std {:.1} %", 100.0 * std)
    }
}

fn fig16(st: &TrackStudy, k: usize, filter: bool, letter: char) -> Figure {
    let t = &st.tracks[k];
    let fname = if filter { "" } else { "_no_filter" };
    let mut fig = Figure::new(
        format!("fig16{letter}_growth_spectrum_{}{fname}", t.support),
        format!(
            "Fig 16{letter}: growth spectrum on the {} track, {}",
            t.label,
            if filter {
                "Hertz contact filter"
            } else {
                "no contact filter"
            }
        ),
        "frequency at mean speed f = V / wavelength, Hz",
        "ln g(w) = E[ln|A|], Np per real pass",
    );
    for (j, &sd) in SPECTRUM_STDS.iter().enumerate() {
        fig.curves.push(Curve::new(
            spread_label(sd),
            st.spectrum_hz.clone(),
            st.spectra[k][usize::from(!filter)][j].clone(),
            CurveStyle::Line,
            j,
        ));
    }
    fig.note = Some(format!(
        "Table 1's wheel, contact and wear (real passes, K_b = {:.4e}) on the {} track{}; normal speeds; V = {} m/s (wavelength = V / f: 100 Hz is {:.0} mm, 1 kHz {:.1} mm); {}",
        t.transfer(filter).wear_gain(),
        t.label,
        if t.support == "discrete" {
            format!(
                " (the wheel at {} in the bay, the file's contact_position)",
                t.contact_position
            )
        } else {
            String::new()
        },
        t.transfer(filter).mean_speed(),
        1e3 * t.transfer(filter).mean_speed() / 100.0,
        1e3 * t.transfer(filter).mean_speed() / 1000.0,
        if filter {
            format!(
                "Hertz line-load filter H(k) = 3 j1(ka)/(ka), a = {:.3} mm",
                1e3 * t.derivation.contact.semi_axis_rolling
            )
        } else {
            "H = 1".to_string()
        }
    ));
    fig
}

fn fig17(st: &TrackStudy) -> Result<[Figure; 3]> {
    let mut a = Figure::new(
        "fig17a_track_growth_vs_std",
        "Fig 17a: growth rate against standard deviation, real track beside Table 1",
        "standard deviation of the speed ratio",
        "growth rate G_r per real pass",
    );
    let mut b = Figure::new(
        "fig17b_track_grind_interval_factor",
        "Fig 17b: factor of increase in grind interval, real track beside Table 1",
        "standard deviation of the speed ratio",
        "grind-interval factor f = ln(1 + G_r(0)) / ln(1 + G_r)",
    );
    let mut c = Figure::new(
        "fig17c_track_peak_wavelength",
        "Fig 17c: wavelength of the fastest growth against standard deviation",
        "standard deviation of the speed ratio",
        "wavelength V / f of the growth peak, mm",
    );
    for (k, sw) in st.sweeps.iter().enumerate() {
        let style = if k == 0 || sw.label.ends_with("on") {
            CurveStyle::Line
        } else {
            CurveStyle::Dashed
        };
        a.curves.push(Curve::new(
            &sw.label,
            sw.std.clone(),
            sw.growth_rate.clone(),
            style,
            k,
        ));
        let (x, y): (Vec<f64>, Vec<f64>) = sw
            .std
            .iter()
            .zip(&sw.grind_interval_factor)
            .filter_map(|(&x, f)| f.map(|f| (x, f)))
            .unzip();
        b.curves.push(Curve::new(&sw.label, x, y, style, k));
        let mm = sw.peak_wavelength_m.iter().map(|w| 1e3 * w).collect();
        c.curves
            .push(Curve::new(&sw.label, sw.std.clone(), mm, style, k));
    }
    let axis =
        LogAxis::fit(st.sweeps.iter().flat_map(|s| s.growth_rate.clone())).ok_or_else(|| {
            Error::Accuracy {
                reason: "fig 17a: no positive growth rate to draw on a log axis".into(),
            }
        })?;
    a.y_scale = Scale::Log10(axis);
    let note = format!(
        "normal speeds; real passes; the tracks searched over {:.0}-{:.0} Hz at mean speed (the default band of growth --physical), Table 1 by its own mode-seeded search; the discrete track at {}",
        band().fmin_hz,
        band().fmax_hz,
        st.tracks[1].contact_position
    );
    a.note = Some(note.clone());
    b.note = Some(note.clone());
    c.note = Some(note);
    b.y_from_zero = true;
    b.log_companion = Some("f".into());
    c.y_from_zero = true;
    Ok([a, b, c])
}

fn factor_at(sw: &SpreadSweep, std: f64) -> String {
    sw.grind_interval_factor[sw.nearest(std)].map_or("unbounded".into(), |f| format!("{f:.2}"))
}

/// Whether G_r never rises with the standard deviation (to 1e-9 relative:
/// the search's tolerance).
fn non_increasing(sw: &SpreadSweep) -> bool {
    sw.growth_rate
        .windows(2)
        .all(|w| w[1] <= w[0] * (1.0 + 1e-9))
}

fn spread_claim(st: &TrackStudy) -> Claim {
    let t1 = &st.sweeps[0];
    let tracks = &st.sweeps[1..];
    let k = t1.nearest(CLAIM_STD);
    let rows: Vec<String> = tracks
        .iter()
        .map(|sw| {
            let j = sw.nearest(CLAIM_STD);
            let edge = sw
                .peak_at_edge
                .iter()
                .find_map(|e| *e)
                .map_or(String::new(), |e| {
                    format!(" (no finite peak: the supremum lies at the band's {e} edge)")
                });
            format!(
                "{}{edge}: G_r {:.3e} -> {:.3e}, factor {} at {:.0} % ({} at 10 %)",
                sw.label,
                sw.growth_rate[0],
                sw.growth_rate[j],
                factor_at(sw, CLAIM_STD),
                100.0 * sw.std[j],
                factor_at(sw, 0.1)
            )
        })
        .collect();
    // Sweeps with an interior peak at every point (an edge value is no peak).
    let largest = tracks
        .iter()
        .filter(|sw| sw.peak_at_edge.iter().all(Option::is_none))
        .filter_map(|sw| sw.grind_interval_factor[sw.nearest(CLAIM_STD)])
        .fold(0.0, f64::max);
    let table1 = t1.grind_interval_factor[k].unwrap_or(f64::NAN);
    let monotone = st.sweeps.iter().all(non_increasing);
    Claim {
        figure: "fig17b_track_grind_interval_factor".into(),
        paper_says: format!(
            "(not in the paper) does a spread of pass speeds lengthen the grind interval many times on a realistic track, as on Table 1's model ({table1:.1} times at a {:.0} % standard deviation)?",
            100.0 * t1.std[k]
        ),
        we_find: format!(
            "a spread lengthens it on every track with an interior peak, but far less: {}; the largest factor at {:.0} % of a track with an interior peak is {largest:.2}, {:.0} times less than Table 1's; G_r {} with the spread on any track and filter",
            rows.join("; "),
            100.0 * CLAIM_STD,
            table1 / largest,
            if monotone {
                "never rises"
            } else {
                "does NOT always fall"
            }
        ),
        holds: monotone && largest >= 1.0,
    }
}

/// The frequencies (Hz) where the spectrum `g` is at least half its
/// largest value, as the span from the first to the last such point.
fn half_peak_span(f: &[f64], g: &[f64]) -> (f64, f64) {
    let top = g.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let idx: Vec<usize> = (0..g.len()).filter(|&k| g[k] >= 0.5 * top).collect();
    (f[idx[0]], f[idx[idx.len() - 1]])
}

/// How near the pinned-pinned frequency f_pp the discrete track's
/// constant-speed growth peak must lie to be called a pinned-pinned
/// corrugation: within [f_pp, 1.25 f_pp] (the contact spring stiffens the
/// bay's resonance, so the coupled peak lies above f_pp).
pub const PINNED_PINNED_RANGE: (f64, f64) = (1.0, 1.25);

fn wavelength_claim(st: &TrackStudy) -> Claim {
    let v = st.tracks[1].transfer(true).mean_speed();
    let mm = |f: f64| 1e3 * v / f;
    let r = &st.receptances;
    let disc = &st.sweeps[3];
    let cont = &st.sweeps[1];
    let j = disc.nearest(CLAIM_STD);
    let (lo, hi) = half_peak_span(&st.spectrum_hz, &st.spectra[1][0][0]);
    let near = |f: f64| {
        let q = f / r.pinned_pinned_hz;
        (PINNED_PINNED_RANGE.0..=PINNED_PINNED_RANGE.1).contains(&q)
    };
    let pp_band = r
        .pinned_pinned_band_hz
        .map_or("none found".into(), |(a, b)| {
            format!("{a:.0}-{b:.0} Hz, {:.1}-{:.1} mm", mm(b), mm(a))
        });
    let f0 = disc.peak_frequency_hz[0];
    Claim {
        figure: "fig16c_growth_spectrum_discrete".into(),
        paper_says: "(not in the paper) at which wavelengths corrugation grows on a realistic track (Table 1's model: one peak at its contact resonance, near 300 Hz, 74.5 mm)".into(),
        we_find: format!(
            "on the discrete track ({}, filter on) at constant speed the fastest growth is at {f0:.0} Hz ({:.1} mm), {:.2} times the pinned-pinned frequency {:.0} Hz (|G_midspan| > 2 |G_sleeper| at {pp_band}){}; g is above half its peak from {lo:.0} to {hi:.0} Hz ({:.1}-{:.1} mm); at a {:.0} % spread the peak moves to {:.0} Hz ({:.1} mm){}; on the continuous track (no bays) the peak is at {:.0} Hz ({:.1} mm) at constant speed and {:.0} Hz ({:.1} mm) at {:.0} %",
            st.tracks[1].contact_position,
            mm(f0),
            f0 / r.pinned_pinned_hz,
            r.pinned_pinned_hz,
            if in_band_of(r.pinned_pinned_band_hz, f0) { ", inside that band" } else { ", just outside that band" },
            mm(hi),
            mm(lo),
            100.0 * disc.std[j],
            disc.peak_frequency_hz[j],
            mm(disc.peak_frequency_hz[j]),
            if near(disc.peak_frequency_hz[j]) {
                ", still near the pinned-pinned frequency"
            } else {
                ", away from the pinned-pinned frequency: the spread lowers the narrow pinned-pinned peak below the broad one near the contact resonance, which it barely changes"
            },
            cont.peak_frequency_hz[0],
            mm(cont.peak_frequency_hz[0]),
            cont.peak_frequency_hz[j],
            mm(cont.peak_frequency_hz[j]),
            100.0 * cont.std[j],
        ),
        holds: near(f0) && !near(cont.peak_frequency_hz[0]) && disc.peak_at_edge[0].is_none(),
    }
}

fn in_band_of(band: Option<(f64, f64)>, f: f64) -> bool {
    band.is_some_and(|(a, b)| (a..=b).contains(&f))
}

fn settings(tracks: &[StudyTrack], run: &mut PaperRun) {
    let d = &tracks[1].derivation;
    let tf = tracks[1].transfer(true);
    let mut put = |k: &str, v: String| run.settings.push((k.to_string(), v));
    put(
        "track study (figs 15-17)",
        format!(
            "examples/track-60e1-physical.toml (embedded): Table 1's wheel ({}), contact and wear on a 60E1 rail on discrete supports, the wheel at {} (the file's contact_position), and the same track on continuous support; k_c = {:.4e} N/m, K_b = {:.4e} per real pass, Hertz semi-axis along the rail a = {:.3} mm; contact filter on (the file's default) and off",
            d.wheel,
            d.contact_position,
            tf.contact_stiffness(),
            tf.wear_gain(),
            1e3 * d.contact.semi_axis_rolling
        ),
    );
    put(
        "assumptions of the track study",
        "the pass sees the receptance at one fixed position in the bay (the real wheel crosses it); no coupling of neighbouring wheels through the rail; the contact spring is undamped (all damping from the track's loss factors); the wear laid in proportion to the contact pressure (the filter's second factor)".into(),
    );
}

/// The stage: figs 15-17 with their claims.
pub fn stage(s: &PaperSettings, run: &mut PaperRun) -> Result<()> {
    let st = compute(s)?;
    settings(&st.tracks, run);
    run.claims.push(wavelength_claim(&st));
    run.claims.push(spread_claim(&st));
    run.figures.push(fig15(&st));
    let mut letters = ['a', 'b', 'c', 'd'].into_iter();
    for k in 0..st.tracks.len() {
        for filter in [true, false] {
            let letter = letters.next().unwrap_or('z');
            run.figures.push(fig16(&st, k, filter, letter));
        }
    }
    run.figures.extend(fig17(&st)?);
    Ok(())
}
