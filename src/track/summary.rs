//! The characteristic frequencies of a track, found on a computed
//! receptance (not from formulas), and the decay rate of rail waves.
//!
//! * **Track resonance** ([`track_resonance`]): the low-frequency peak of
//!   |G|, where the rail and sleepers bounce on the pads and ballast. On the
//!   frequency grid it is the lowest-frequency interior point k whose |G_k|
//!   is the largest of all grid points up to 2 f_k and larger than
//!   |G_{k+1}|: the magnitude rose to it from the start of the band and
//!   falls after it (a small wiggle on a rising curve, as measured data
//!   have, is passed over). A band that starts above the track resonance
//!   finds the next peak instead (on the example track of docs/formats.md,
//!   the rail on its pads near 530 Hz, after the track resonance near
//!   76 Hz): start the band well below 100 Hz. The peak is then refined by Brent's maximiser
//!   (the crate's one 1-D maximiser) of ln|G| over ln f between the grid's neighbours
//!   f_{k-1} and f_{k+1}, to a relative frequency tolerance of
//!   [`REFINE_TOLERANCE`].
//! * **Pinned-pinned resonance** ([`pinned_pinned`]): the bay resonance of a
//!   discretely supported rail, where the rail bends between two sleepers as
//!   a beam pinned at both: the receptance at midspan peaks and the one above
//!   a sleeper dips. Physics puts it near the pinned-pinned frequency f_pp of
//!   the free Timoshenko bay (eq (T15),
//!   [`super::RailSection::pinned_pinned_frequency_hz`]; the supports sit at
//!   the mode's nodes and move the peak by 0.2 % at most on 60E1, 54E1 and
//!   136RE rails, 0.5-0.75 m bays, soft to stiff pads, light to heavy
//!   damping). On the grid, the interior local maxima of |G_midspan| within
//!   a factor [`PINNED_PINNED_WINDOW`] of f_pp at which |G_midspan| /
//!   |G_sleeper| is at least [`PINNED_PINNED_MIN_RATIO`] are the candidates;
//!   the one nearest f_pp (in ln f) is the peak, refined as above. Other
//!   peaks of the ratio (the dip of the above-sleeper receptance where the
//!   sleeper's seat stiffness has its pole, sqrt((k_p + k_b) / m_s) / 2 pi,
//!   near 270 Hz on the example track) and of |G_midspan| (the rail on its
//!   pads, near 530 Hz) lie outside the window. None found is said with the
//!   reason: the band misses the window, or no peak of the midspan
//!   receptance stands above the above-sleeper one there (heavily damped
//!   bays, or a grid too coarse to hold the peak).
//! * **Decay** ([`decay`]): [`Track::decay_db_per_m`] at each frequency.

use num_complex::Complex64;
use serde::Serialize;

use super::spec::{ContactPosition, RailDynamics, TrackSpec};
use super::{SupportKind, Track};
use crate::error::Message;
use crate::numeric::grid::{FMAX, FMIN};
pub use crate::numeric::grid::{check_grid, frequency_grid};
use crate::numeric::maximize::maximize;
use crate::{Error, Result, message};

/// Relative frequency tolerance of the refinement of a peak (Brent's
/// maximiser works in ln f, where an absolute tolerance is relative).
pub const REFINE_TOLERANCE: f64 = 1e-7;

/// The smallest ratio |G_midspan| / |G_sleeper| taken as the sign of the
/// pinned-pinned resonance: away from it the two receptances lie within
/// some tens of percent of each other (the example track's: at most 1.6
/// below 900 Hz, 1.4 at the rail's resonance on its pads), at it the ratio
/// is 12-60 on the tracks of the module documentation (the lightly damped
/// example track: 22 on a 400-point grid from 20 Hz to 3 kHz).
pub const PINNED_PINNED_MIN_RATIO: f64 = 2.0;

/// How far from the Timoshenko pinned-pinned frequency f_pp (eq (T15)) the
/// pinned-pinned peak is looked for: from f_pp / 1.15 to 1.15 f_pp. The
/// supports move the peak by 0.2 % at most (module documentation); the
/// other peaks mostly lie a factor 1.3 or more away on ballasted tracks
/// (the rail on its pads near f_pp / 2 on the example track, 0.8 f_pp with
/// pads of 1e9 N/m; the second bay mode near 3 f_pp), and one inside the
/// window (54E1 on 0.65 m bays on pads of 1e9 N/m: 805 Hz, f_pp 891 Hz)
/// is farther from f_pp than the bay's own peak.
pub const PINNED_PINNED_WINDOW: f64 = 1.15;

/// A peak of a receptance's magnitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Its frequency, Hz.
    pub frequency_hz: f64,
    /// |G| there, m/N.
    pub magnitude: f64,
}

/// The decay rate of rail waves against frequency.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Decay {
    /// How it is computed, in words.
    pub method: &'static str,
    /// Frequencies, Hz.
    pub frequency_hz: Vec<f64>,
    /// The decay rate at each, dB/m.
    pub decay_db_per_m: Vec<f64>,
}

/// Refines a grid peak at index k (0 < k < n - 1) of |g| by Brent's
/// maximiser of ln|g| between the neighbours (in ln f where both are > 0).
fn refine(grid: &[f64], k: usize, magnitude_k: f64, g: &impl Fn(f64) -> Complex64) -> Peak {
    let (a, b) = (grid[k - 1], grid[k + 1]);
    let grid_peak = Peak {
        frequency_hz: grid[k],
        magnitude: magnitude_k,
    };
    let best = if a > 0.0 {
        let m = maximize(|u| g(u.exp()).norm().ln(), a.ln(), b.ln(), REFINE_TOLERANCE);
        Peak {
            frequency_hz: m.x.exp(),
            magnitude: m.value.exp(),
        }
    } else {
        let m = maximize(|f| g(f).norm().ln(), a, b, REFINE_TOLERANCE * b);
        Peak {
            frequency_hz: m.x,
            magnitude: m.value.exp(),
        }
    };
    if best.magnitude.is_finite() && best.magnitude >= magnitude_k {
        best
    } else {
        grid_peak
    }
}

/// The track resonance: the low-frequency peak of |G| (module
/// documentation) of the receptance `g` (m/N) evaluated on `grid` (Hz,
/// increasing), refined between grid points; `None` when |G| has no such
/// interior peak on the grid (the band starts above the resonance or ends
/// below it).
///
/// # Example
///
/// ```
/// use corrugation::track::summary::{frequency_grid, track_resonance};
/// use num_complex::Complex64;
///
/// // One mass on a spring with a loss factor: |G| peaks at sqrt(k / m) / 2 pi = 100 Hz.
/// let (k, m) = (1e8, 1e8 / (200.0 * std::f64::consts::PI).powi(2));
/// let g = |f: f64| {
///     let w = std::f64::consts::TAU * f;
///     Complex64::new(1.0, 0.0) / Complex64::new(k - m * w * w, 0.3 * k)
/// };
/// let p = track_resonance(&frequency_grid(20.0, 2000.0, 60, true), g).unwrap();
/// assert!((p.frequency_hz / 100.0 - 1.0).abs() < 1e-6, "{p:?}");
/// ```
pub fn track_resonance(grid: &[f64], g: impl Fn(f64) -> Complex64) -> Option<Peak> {
    let mag: Vec<f64> = grid.iter().map(|&f| g(f).norm()).collect();
    let n = mag.len();
    let mut running_max = f64::NEG_INFINITY;
    for k in 0..n {
        let is_candidate = k > 0
            && k + 1 < n
            && mag[k] >= running_max
            && mag[k] > mag[k + 1]
            && grid
                .iter()
                .zip(&mag)
                .skip(k + 1)
                .take_while(|(f, _)| **f <= 2.0 * grid[k])
                .all(|(_, m)| *m <= mag[k]);
        if is_candidate {
            return Some(refine(grid, k, mag[k], &g));
        }
        running_max = running_max.max(mag[k]);
    }
    None
}

/// The interior local maxima of `v`, by index.
fn local_maxima(v: &[f64]) -> impl Iterator<Item = usize> + '_ {
    (1..v.len().saturating_sub(1)).filter(move |&k| v[k] >= v[k - 1] && v[k] > v[k + 1])
}

/// The pinned-pinned resonance (module documentation) from the midspan and
/// above-sleeper receptances (m/N) of a discretely supported rail,
/// evaluated on `grid` (Hz, increasing), looked for within a factor
/// [`PINNED_PINNED_WINDOW`] of `expected_hz`, the bay's Timoshenko
/// pinned-pinned frequency f_pp (Hz, eq (T15)). `Err` holds why none is
/// found, in words: the band misses the window, or no interior local
/// maximum of |G_midspan| in it has |G_midspan| >= [`PINNED_PINNED_MIN_RATIO`]
/// |G_sleeper|.
///
/// # Example
///
/// ```
/// use corrugation::track::summary::{frequency_grid, pinned_pinned};
/// use num_complex::Complex64;
///
/// // A smooth background; at midspan a resonance at 1 kHz added, and a
/// // dip of the above-sleeper receptance at 300 Hz (a larger ratio).
/// let w = |f: f64| std::f64::consts::TAU * f;
/// let sleeper = |f: f64| Complex64::new(0.0, -1e-6) / w(f) * (1.0 - 0.9 / (1.0 + ((f - 300.0) / 5.0).powi(2)));
/// let (k, m) = (1e8, 1e8 / (2000.0 * std::f64::consts::PI).powi(2));
/// let midspan = |f: f64| Complex64::new(0.0, -1e-6) / w(f) + Complex64::new(1.0, 0.0) / Complex64::new(k - m * w(f) * w(f), 0.05 * k);
/// let grid = frequency_grid(100.0, 3000.0, 200, true);
/// let p = pinned_pinned(&grid, 1050.0, midspan, sleeper).unwrap();
/// assert!((p.frequency_hz / 1000.0 - 1.0).abs() < 2e-3, "{p:?}");
/// // A band that ends below the window says so.
/// let low = frequency_grid(100.0, 800.0, 200, true);
/// assert!(pinned_pinned(&low, 1050.0, midspan, sleeper).unwrap_err().contains("fmax"));
/// ```
pub fn pinned_pinned(
    grid: &[f64],
    expected_hz: f64,
    midspan: impl Fn(f64) -> Complex64,
    sleeper: impl Fn(f64) -> Complex64,
) -> std::result::Result<Peak, Message> {
    let (lo, hi) = (
        expected_hz / PINNED_PINNED_WINDOW,
        expected_hz * PINNED_PINNED_WINDOW,
    );
    let mid: Vec<f64> = grid.iter().map(|&f| midspan(f).norm()).collect();
    let ratio = |k: usize| mid[k] / sleeper(grid[k]).norm();
    let distance = |k: usize| (grid[k] / expected_hz).ln().abs();
    let found = local_maxima(&mid)
        .filter(|&k| (lo..=hi).contains(&grid[k]) && ratio(k) >= PINNED_PINNED_MIN_RATIO)
        .min_by(|&a, &b| distance(a).total_cmp(&distance(b)));
    if let Some(k) = found {
        return Ok(refine(grid, k, mid[k], &midspan));
    }
    let window = format!(
        "{lo:.0} to {hi:.0} Hz (within a factor {PINNED_PINNED_WINDOW} of the bay's Timoshenko \
         pinned-pinned frequency {expected_hz:.0} Hz, eq (T15))"
    );
    let (first, last) = (grid.first().copied(), grid.last().copied());
    match (first, last) {
        (Some(f0), Some(f1)) if f0 <= lo && f1 >= hi => {
            let inside = grid.iter().filter(|f| (lo..=hi).contains(*f)).count();
            Err(format!(
                "no bay resonance found: no peak of the midspan receptance from {window} stands \
                 {PINNED_PINNED_MIN_RATIO} times above the above-sleeper receptance (heavily \
                 damped bays, or too coarse a grid: {inside} of its frequencies there)"
            )
            .into())
        }
        (Some(f0), Some(f1)) => Err(message![
            format!("the band {f0} to {f1} Hz does not cover {window}: give "),
            FMIN,
            format!(" <= {lo:.0} and "),
            FMAX,
            format!(" >= {hi:.0}")
        ]),
        _ => Err("no frequencies".into()),
    }
}

/// The decay rate of rail waves on `track` at each frequency of `grid`
/// ([`Track::decay_db_per_m`]), with the method in words.
pub fn decay(track: &Track, grid: &[f64]) -> Decay {
    let method = match track.kind {
        SupportKind::Continuous => {
            "continuous support: 20 log10(e) |Im k| (8.686 |Im k|) dB/m of the least-decaying \
             wave, from the complex wavenumbers k of the Timoshenko rail on the support"
        }
        SupportKind::Discrete => {
            "discrete supports: the Floquet multiplier of the least-decaying wave over one bay, \
             20 log10 of its inverse magnitude divided by the sleeper spacing, dB/m"
        }
    };
    Decay {
        method,
        frequency_hz: grid.to_vec(),
        decay_db_per_m: grid.iter().map(|&f| track.decay_db_per_m(f)).collect(),
    }
}

/// How the summary's peaks are found, in words (the summary's `method`).
pub const SUMMARY_METHOD: &str = "found on the receptance computed at the run's frequencies: the \
    track resonance is the lowest-frequency grid peak of |G| that is the largest up to twice its \
    frequency, refined by Brent's maximiser of ln|G| over ln f between its neighbours; the \
    pinned-pinned resonance is the grid peak of the midspan |G| nearest the bay's Timoshenko \
    pinned-pinned frequency f_pp (eq (T15), `pinned_pinned_formula_hz`) among those within a \
    factor 1.15 of it where |G_midspan| >= 2 |G_sleeper|, refined the same way";

/// The characteristic frequencies of a track found on its receptance at
/// a frequency grid, and the decay rates (the document of `corrugation
/// receptance --summary`; docs/formats.md). Frequencies in Hz,
/// magnitudes |G| in m/N, positions and distances in m.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackSummary {
    /// "continuous", "discrete" or "measured".
    pub support: &'static str,
    /// The load position past a sleeper, m (none for a measured receptance).
    pub position_m: Option<f64>,
    /// Distance from the load to the response, m.
    pub distance_m: f64,
    /// The track resonance ([`track_resonance`]), Hz.
    pub track_resonance_hz: Option<f64>,
    /// |G| at it, m/N.
    pub track_resonance_magnitude: Option<f64>,
    /// Why none was found (naming the grid's arguments as fields).
    pub track_resonance_reason: Option<Message>,
    /// The pinned-pinned resonance ([`pinned_pinned`]), Hz.
    pub pinned_pinned_hz: Option<f64>,
    /// |G_midspan| at it, m/N.
    pub pinned_pinned_magnitude: Option<f64>,
    /// Why none was found (or none can be; naming the grid's arguments
    /// as fields).
    pub pinned_pinned_reason: Option<Message>,
    /// The bay's Timoshenko pinned-pinned frequency f_pp (eq (T15),
    /// [`super::RailSection::pinned_pinned_frequency_hz`]) near which the
    /// peak is looked for, Hz; discrete modelled tracks only.
    pub pinned_pinned_formula_hz: Option<f64>,
    /// How the peaks are found ([`SUMMARY_METHOD`]).
    pub method: &'static str,
    /// The decay rates, where asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay: Option<Decay>,
}

/// The pinned-pinned resonance of `spec` on `freqs` ([`pinned_pinned`]),
/// or why there is none, and the bay's Timoshenko frequency f_pp (Hz)
/// where the track has bays.
fn pinned_pinned_of(
    spec: &TrackSpec,
    freqs: &[f64],
) -> (Option<Peak>, Option<Message>, Option<f64>) {
    match &spec.dynamics {
        RailDynamics::Modelled(t) if t.kind == SupportKind::Discrete => {
            let on = |p: ContactPosition| {
                move |f: f64| t.receptance(p.metres(t.sleeper_spacing), 0.0, f)
            };
            let expected = t.rail.pinned_pinned_frequency_hz(t.sleeper_spacing);
            let found = pinned_pinned(
                freqs,
                expected,
                on(ContactPosition::Midspan),
                on(ContactPosition::Sleeper),
            );
            (found.as_ref().ok().copied(), found.err(), Some(expected))
        }
        RailDynamics::Modelled(_) => (
            None,
            Some("continuous support: no bays, no pinned-pinned resonance".into()),
            None,
        ),
        RailDynamics::Measured(_) => (
            None,
            Some("a measured receptance: one position only, so the midspan and above-sleeper receptances cannot be compared".into()),
            None,
        ),
    }
}

/// The summary of `spec` loaded at `position` (default: its contact
/// position), response at `distance` (m), on the frequency grid `freqs`
/// (Hz, as [`frequency_grid`] makes it), with the decay rates where
/// `with_decay` (modelled tracks only).
///
/// # Example
///
/// ```
/// use corrugation::track::Track;
/// use corrugation::track::spec::{ContactPosition, RailDynamics, TrackSpec};
/// use corrugation::track::summary::{frequency_grid, summarise};
///
/// let spec = TrackSpec { dynamics: RailDynamics::Modelled(Track::example()), contact_position: ContactPosition::Midspan };
/// let s = summarise(&spec, None, 0.0, &frequency_grid(20.0, 2000.0, 400, true), false).unwrap();
/// // the example track's resonance near 76 Hz and its bay resonance near 1 kHz (docs/formats.md)
/// assert!((s.track_resonance_hz.unwrap() - 76.0).abs() < 5.0, "{s:?}");
/// assert!(s.pinned_pinned_hz.unwrap() > 800.0 && s.decay.is_none());
/// ```
pub fn summarise(
    spec: &TrackSpec,
    position: Option<ContactPosition>,
    distance: f64,
    freqs: &[f64],
    with_decay: bool,
) -> Result<TrackSummary> {
    let position_m = spec.load_position(position)?;
    let decay_out = match (&spec.dynamics, with_decay) {
        (RailDynamics::Modelled(t), true) => Some(decay(t, freqs)),
        (RailDynamics::Measured(_), true) => {
            return Err(Error::refused(
                "decay: the decay rate of rail waves needs a modelled track (this one holds a measured receptance)",
            ));
        }
        _ => None,
    };
    spec.receptances(position, distance, &[])?;
    let at = |p: Option<ContactPosition>| {
        move |f: f64| {
            spec.receptance(p, distance, f)
                .unwrap_or(Complex64::new(f64::NAN, f64::NAN))
        }
    };
    let tr = track_resonance(freqs, at(position));
    let (pp, pp_reason, pp_formula) = pinned_pinned_of(spec, freqs);
    Ok(TrackSummary {
        support: spec.support_name(),
        position_m,
        distance_m: distance,
        track_resonance_hz: tr.map(|p| p.frequency_hz),
        track_resonance_magnitude: tr.map(|p| p.magnitude),
        track_resonance_reason: tr.is_none().then(|| {
            message![
                "no low-frequency peak of |G| in the band (it only falls, or rises to its end): start ",
                FMIN,
                " lower or end ",
                FMAX,
                " higher"
            ]
        }),
        pinned_pinned_hz: pp.map(|p| p.frequency_hz),
        pinned_pinned_magnitude: pp.map(|p| p.magnitude),
        pinned_pinned_reason: pp_reason,
        pinned_pinned_formula_hz: pp_formula,
        method: SUMMARY_METHOD,
        decay: decay_out,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::measured::MeasuredReceptance;

    const EXAMPLE: &str = include_str!("../../tests/data/track-receptance-example.csv");

    /// The example track's receptance in `column` ("continuous", "sleeper",
    /// "midspan") as a measured receptance.
    fn example(column: &str) -> MeasuredReceptance {
        let mut lines = EXAMPLE.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let re = header
            .iter()
            .position(|h| *h == format!("{column}_real"))
            .unwrap();
        let (mut f, mut g) = (Vec::new(), Vec::new());
        for l in lines {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            f.push(v[0]);
            g.push(Complex64::new(v[re], v[re + 1]));
        }
        MeasuredReceptance::new(f, g).unwrap()
    }

    /// The largest |G| among the raw points of `m` in [lo, hi] Hz.
    fn brute_peak(m: &MeasuredReceptance, lo: f64, hi: f64) -> (f64, f64) {
        m.frequencies()
            .iter()
            .zip(m.values())
            .filter(|(f, _)| (lo..=hi).contains(*f))
            .map(|(f, g)| (*f, g.norm()))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap()
    }

    #[test]
    fn the_pinned_pinned_peak_of_the_example_track_is_found_near_1_khz() {
        let (mid, sl) = (example("midspan"), example("sleeper"));
        let at = |m: &MeasuredReceptance| {
            let m = m.clone();
            move |f: f64| m.at(f).unwrap()
        };
        let grid = frequency_grid(20.0, 3000.0, 400, true);
        let expected = Track::example().rail.pinned_pinned_frequency_hz(0.6);
        let p = pinned_pinned(&grid, expected, at(&mid), at(&sl)).unwrap();
        // Against the largest midspan point of the data between 700 Hz and
        // 2 kHz: on the interpolant, the peak is that measured point (to the
        // refinement's tolerance).
        let (f_raw, m_raw) = brute_peak(&mid, 700.0, 2000.0);
        assert!(
            (p.frequency_hz / f_raw - 1.0).abs() < 1e-5,
            "{p:?} vs {f_raw}"
        );
        assert!((p.magnitude / m_raw - 1.0).abs() < 1e-5);
        assert!((1000.0..1250.0).contains(&p.frequency_hz), "{p:?}");
        // A continuous support has no bays: midspan against itself.
        let cont = example("continuous");
        let e = pinned_pinned(&grid, expected, at(&cont), at(&cont)).unwrap_err();
        assert!(e.contains("no bay resonance found"), "{e}");
    }

    #[test]
    fn the_track_resonance_of_the_example_track() {
        let grid = frequency_grid(20.0, 3000.0, 400, true);
        for column in ["continuous", "sleeper", "midspan"] {
            let m = example(column);
            let p = track_resonance(&grid, |f| m.at(f).unwrap()).unwrap();
            let (f_raw, m_raw) = brute_peak(&m, 20.0, 300.0);
            assert!(
                (p.frequency_hz / f_raw - 1.0).abs() < 1e-5,
                "{column}: {p:?} vs {f_raw}"
            );
            assert!((p.magnitude / m_raw - 1.0).abs() < 1e-5);
            assert!((60.0..95.0).contains(&p.frequency_hz), "{column}: {p:?}");
        }
        // A band in which |G| only falls has none; one that starts above the
        // resonance finds the next peak (the rail on its pads, near 530 Hz).
        let m = example("midspan");
        let falling = frequency_grid(100.0, 300.0, 100, true);
        assert_eq!(track_resonance(&falling, |f| m.at(f).unwrap()), None);
        let high = frequency_grid(150.0, 3000.0, 200, true);
        let p = track_resonance(&high, |f| m.at(f).unwrap()).unwrap();
        let f_raw = brute_peak(&m, 300.0, 800.0).0;
        assert!(
            (p.frequency_hz / f_raw - 1.0).abs() < 1e-6,
            "{p:?} vs {f_raw}"
        );
    }

    #[test]
    fn a_wiggle_on_a_rising_curve_is_passed_over() {
        // Rising |G| with a 1 % bump at 30 Hz, then a resonance at 100 Hz.
        let (k, mass) = (1e8, 1e8 / (200.0 * std::f64::consts::PI).powi(2));
        let g = |f: f64| {
            let w = std::f64::consts::TAU * f;
            let bump = 1.0 + 0.01 * (-((f - 30.0) / 1.0).powi(2)).exp();
            Complex64::new(bump, 0.0) / Complex64::new(k - mass * w * w, 0.3 * k)
        };
        let grid = frequency_grid(20.0, 1000.0, 400, true);
        let p = track_resonance(&grid, g).unwrap();
        assert!((p.frequency_hz / 100.0 - 1.0).abs() < 1e-6, "{p:?}");
    }
}
