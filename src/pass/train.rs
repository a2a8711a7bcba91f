//! The pass of a train: N wheels on one rail, coupled through the rail's
//! transfer receptance, all at the train's speed (docs/model.md, "The pass
//! of a train").
//!
//! Wheel j stands s_j behind the first (x_j = x_1 - s_j). A profile
//! component z = Z e^{i k x} (k = w / V) reaches wheel j with phase
//! e^{-i k s_j} at the wheel frequency a w. With each contact's compression
//! y_r(x_j) + H_j z(x_j) - y_w,j and the rail's transfer receptance
//! G_r,jl (the rail's response at wheel j to a unit force at wheel l), the
//! contact forces per unit profile height p solve
//!
//! ```text
//! [diag(1/k_c,j + G_w,j) + G_r(a w)] p = (H_j e^{-i k s_j})_j
//! A_train(i w; a) = 1 + sum_j (K_b,j H_j / k_c,j) p_j e^{+i k s_j}
//! ```
//!
//! Each wheel lays wear K_b,j H_j times its compression p_j / k_c,j where it
//! stands; the wheel at x_j passes a point s_j later than the first, hence
//! the phase e^{+i k s_j}. The form is first order in K_b within one train:
//! every wheel meets the profile as it was before this train (the wear of
//! the wheels ahead, ~K_b Z, changes what a wheel behind meets by a
//! relative K_b: the neglected part of A - 1 is below N max_j |A_j - 1|
//! times |A - 1|, 1e-6 of it at K_b ~ 1e-7 and N <= 64). One wheel gives
//! [`super::receptance::ReceptanceTransfer`]'s A; wheels far apart (G_r,jl
//! -> 0) give A - 1 = sum_j (A_j - 1).

use num_complex::Complex64;

mod scan;
mod spread;

use super::receptance::{BAY_GAUSS, WheelReceptance, bay_average, cubic_weights, ln_1p_small};
use crate::contact_filter::ContactFilter;
use crate::error::{Error, Result, require_positive};
use crate::track::{SupportKind, Track};

/// One wheel's contact in a train.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainContact {
    /// s_j, m behind the first wheel.
    pub offset: f64,
    /// K_b,j per model pass.
    pub wear_gain: f64,
    /// k_c,j, N/m.
    pub contact_stiffness: f64,
    /// H_j, the contact filter of its patch.
    pub filter: ContactFilter,
    /// G_w,j.
    pub wheel: WheelReceptance,
}

/// Where the first wheel stands in a bay of a discretely supported rail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrainPosition {
    /// x_1 metres past a sleeper.
    At(f64),
    /// The rail's receptances averaged over the train's position in the bay.
    Average,
}

/// One distinct entry of the rail's transfer-receptance matrix.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Entry {
    /// A continuous support: G depends on the distance only.
    Distance(f64),
    /// Discrete supports: the response at x_1 - s_j to a load at x_1 - s_l.
    Pair { response: f64, load: f64 },
    /// The driving point averaged over the bay (the same for every wheel).
    PointAverage,
    /// The transfer between offsets s_j and s_l averaged over the bay.
    PairAverage { response: f64, load: f64 },
}

/// The rail's entries tabulated on a uniform grid in ln f.
#[derive(Debug, Clone, PartialEq)]
struct EntryTable {
    ln_f0: f64,
    step: f64,
    /// values[node][entry].
    values: Vec<Vec<Complex64>>,
}

/// The pass transfer of a train on a modelled track, ready to evaluate.
#[derive(Debug, Clone, PartialEq)]
pub struct TrainTransfer {
    mean_speed: f64,
    wheels: Vec<TrainContact>,
    track: Track,
    position: TrainPosition,
    entries: Vec<Entry>,
    /// index[j * n + l]: the entry of G_r,jl.
    index: Vec<usize>,
    /// On discrete supports at one position: the wheels' positions
    /// x_1 - s_j and the (response, load) wheels of each entry, evaluated
    /// together ([`Track::receptance_pairs`]).
    stations: Option<Stations>,
    /// Whether wheel j has wheel j - 1's receptance and k_c.
    repeats: Vec<bool>,
    receptance_step: f64,
    table: Option<EntryTable>,
}

/// How a train's rail receptances were tabulated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainTabulation {
    /// Lowest and highest tabulated wheel frequency, Hz.
    pub band_hz: (f64, f64),
    /// Step in ln f.
    pub step: f64,
    /// Nodes.
    pub points: usize,
    /// Distinct entries of the matrix.
    pub entries: usize,
    /// Largest |G_table - G| / max |G| over the entries at the midpoints of
    /// every 8th interval.
    pub interpolation_error: f64,
}

impl TrainTransfer {
    /// The transfer of `wheels` (offsets 0 first, strictly increasing) on
    /// `track` at mean speed V (m/s), the first wheel at `position`;
    /// `receptance_step` the ln-f step that resolves the receptances of
    /// one wheel ([`super::ReceptanceTransfer::grid_step`]).
    pub fn new(
        mean_speed: f64,
        wheels: Vec<TrainContact>,
        track: Track,
        position: TrainPosition,
        receptance_step: f64,
    ) -> Result<Self> {
        require_positive("mean_speed", mean_speed)?;
        require_positive("receptance step", receptance_step)?;
        check_wheels(&wheels)?;
        let (entries, index) = entries_of(&wheels, &track, position);
        let stations = stations_of(&wheels, &track, position, &index);
        let repeats = (0..wheels.len())
            .map(|j| {
                j > 0
                    && wheels[j].wheel == wheels[j - 1].wheel
                    && wheels[j].contact_stiffness == wheels[j - 1].contact_stiffness
            })
            .collect();
        Ok(TrainTransfer {
            mean_speed,
            wheels,
            track,
            position,
            entries,
            index,
            stations,
            repeats,
            receptance_step,
            table: None,
        })
    }

    /// The wheels' contacts, front first.
    pub fn wheels(&self) -> &[TrainContact] {
        &self.wheels
    }

    /// V, m/s.
    pub fn mean_speed(&self) -> f64 {
        self.mean_speed
    }

    /// The same train at another mean speed (m/s, > 0): the phases
    /// e^{-i k s_j} and the filters move with k = w / V, the receptances do
    /// not.
    pub fn with_mean_speed(mut self, mean_speed: f64) -> Result<Self> {
        require_positive("mean_speed", mean_speed)?;
        self.mean_speed = mean_speed;
        Ok(self)
    }

    /// The largest K_b,j (the scale of the quadrature's tolerance).
    pub fn wear_gain(&self) -> f64 {
        self.wheels
            .iter()
            .map(|w| w.wear_gain.abs())
            .fold(0.0, f64::max)
    }

    /// The distance from the first wheel to the last, m.
    pub fn length(&self) -> f64 {
        self.wheels.last().map_or(0.0, |w| w.offset)
    }

    /// The grid step in ln w that resolves both the receptances and the
    /// interference of the wheels: the phase k (s_j - s_l) turns by
    /// w (s_N - s_1) / V per unit ln w, so at most `omega_max` the step is
    /// held to 1/8 radian of it (about 50 points per turn), and never
    /// above the receptance's step.
    pub fn grid_step(&self, omega_max: f64) -> f64 {
        let phase_rate = omega_max * self.length() / self.mean_speed;
        if phase_rate > 0.0 {
            self.receptance_step.min(0.125 / phase_rate)
        } else {
            self.receptance_step
        }
    }

    /// The ln-f step of one wheel's receptances.
    pub fn receptance_step(&self) -> f64 {
        self.receptance_step
    }

    /// Distinct entries of the rail's matrix.
    pub fn entries(&self) -> usize {
        self.entries.len()
    }

    /// The rail's entry `e` at `frequency_hz` (>= 0), evaluated directly.
    fn entry_at(&self, e: Entry, frequency_hz: f64) -> Complex64 {
        let t = &self.track;
        match e {
            Entry::Distance(d) => t.receptance(0.0, d, frequency_hz),
            Entry::Pair { response, load } => t.receptance(load, response - load, frequency_hz),
            Entry::PointAverage => bay_average(t, frequency_hz, 1),
            Entry::PairAverage { response, load } => pair_average(t, response, load, frequency_hz),
        }
    }

    /// Every entry at `frequency_hz`: the table where it covers the
    /// frequency, else direct.
    fn rail_at(&self, frequency_hz: f64, out: &mut Vec<Complex64>, direct: bool) {
        out.clear();
        if !direct
            && let Some(t) = &self.table
            && let Some((k, w)) = cubic_weights(t.ln_f0, t.step, t.values.len(), frequency_hz)
        {
            let v = &t.values[k..k + 4];
            out.extend(
                (0..self.entries.len())
                    .map(|e| v[0][e] * w[0] + v[1][e] * w[1] + v[2][e] * w[2] + v[3][e] * w[3]),
            );
            return;
        }
        self.entries_at(frequency_hz, out);
    }

    /// Every entry at `frequency_hz`, evaluated directly (on discrete
    /// supports at one position all together, [`Track::receptance_pairs`]).
    fn entries_at(&self, frequency_hz: f64, out: &mut Vec<Complex64>) {
        match &self.stations {
            Some((points, pairs)) => {
                self.track
                    .receptance_pairs(points, pairs, frequency_hz, out);
            }
            None => {
                out.clear();
                out.extend(self.entries.iter().map(|&e| self.entry_at(e, frequency_hz)));
            }
        }
    }

    /// Tabulates every entry on [f_lo, f_hi] (wheel Hz) at `step` in ln f,
    /// checked at the midpoints of every 8th interval.
    pub fn tabulate(&mut self, f_lo: f64, f_hi: f64, step: f64) -> Result<TrainTabulation> {
        use crate::numeric::par;
        require_positive("f_lo", f_lo)?;
        require_positive("step", step)?;
        if !(f_hi > f_lo && f_hi.is_finite()) {
            return Err(Error::invalid(
                "f_hi",
                f_hi,
                format!("must exceed f_lo = {f_lo}"),
            ));
        }
        let n = (((f_hi / f_lo).ln() / step).ceil() as usize).max(3) + 3;
        let ln_f0 = f_lo.ln() - step;
        let this = &*self;
        let node = |j: usize| {
            let f = (ln_f0 + step * j as f64).exp();
            let mut out = Vec::with_capacity(this.entries.len());
            this.entries_at(f, &mut out);
            out
        };
        let values: Vec<Vec<Complex64>> = par::map(n, &node);
        let table = EntryTable {
            ln_f0,
            step,
            values,
        };
        let checked: Vec<usize> = (1..n - 2).step_by(8).collect();
        // The largest gap, folded in order (max: the same in any order).
        let worst = par::map(checked.len(), &|i| {
            let j = checked[i];
            let f = (ln_f0 + step * (j as f64 + 0.5)).exp();
            let (k, w) = cubic_weights(ln_f0, step, n, f).expect("inside the table");
            let v = &table.values[k..k + 4];
            let mut direct = Vec::with_capacity(this.entries.len());
            this.entries_at(f, &mut direct);
            let scale = direct.iter().map(|g| g.norm()).fold(0.0, f64::max);
            (0..direct.len())
                .map(|e| {
                    let interp = v[0][e] * w[0] + v[1][e] * w[1] + v[2][e] * w[2] + v[3][e] * w[3];
                    (interp - direct[e]).norm() / scale
                })
                .fold(0.0, f64::max)
        })
        .into_iter()
        .fold(0.0, f64::max);
        self.table = Some(table);
        Ok(TrainTabulation {
            band_hz: (f_lo, f_hi),
            step,
            points: n,
            entries: self.entries.len(),
            interpolation_error: worst,
        })
    }

    /// The contact forces per unit profile height p (N/m) of the pass at
    /// `omega` (rad/s at mean speed) and speed ratio `speed_ratio`, with
    /// the coupled matrix (row-major) and the rail entries used; `None` at
    /// a wheel frequency of 0 (every force 0).
    fn forces(
        &self,
        omega: f64,
        speed_ratio: f64,
        rail: &mut Vec<Complex64>,
    ) -> Option<(Vec<Complex64>, Vec<Complex64>)> {
        self.forces_on(omega, speed_ratio, rail, false)
    }

    /// [`TrainTransfer::forces`], the rail's entries evaluated directly
    /// (not from the table) where `direct`.
    fn forces_on(
        &self,
        omega: f64,
        speed_ratio: f64,
        rail: &mut Vec<Complex64>,
        direct: bool,
    ) -> Option<(Vec<Complex64>, Vec<Complex64>)> {
        let mut m = self.matrix(speed_ratio * omega, rail, direct)?;
        let k = omega / self.mean_speed;
        let mut p: Vec<Complex64> = self
            .wheels
            .iter()
            .map(|c| Complex64::from_polar(c.filter.gain(k), -k * c.offset))
            .collect();
        let matrix = m.clone();
        solve(&mut m, &mut p, self.wheels.len());
        Some((p, matrix))
    }

    /// M = diag(1/k_c,j + G_w,j) + G_r at the wheel's angular frequency
    /// `wheel_omega` (row-major, n x n), the rail's entries left in `rail`;
    /// `None` at 0 rad/s.
    fn matrix(
        &self,
        wheel_omega: f64,
        rail: &mut Vec<Complex64>,
        direct: bool,
    ) -> Option<Vec<Complex64>> {
        let mut m = Vec::with_capacity(self.index.len());
        self.matrix_into(wheel_omega, rail, &mut m, direct)
            .then_some(m)
    }

    /// [`TrainTransfer::matrix`] into `m`; false (and `m` untouched) at
    /// 0 rad/s.
    fn matrix_into(
        &self,
        wheel_omega: f64,
        rail: &mut Vec<Complex64>,
        m: &mut Vec<Complex64>,
        direct: bool,
    ) -> bool {
        let w = wheel_omega.abs();
        if w == 0.0 {
            return false;
        }
        let f = w / std::f64::consts::TAU;
        self.rail_at(f, rail, direct);
        self.fill_matrix(w, f, rail, m);
        true
    }

    /// M = diag(1/k_c,j + G_w,j) + G_r into `m` (row-major, n x n) at the
    /// wheel's angular frequency `w` > 0 (rad/s) and `f` = w / 2 pi (Hz),
    /// the rail's entries `rail` given.
    fn fill_matrix(&self, w: f64, f: f64, rail: &[Complex64], m: &mut Vec<Complex64>) {
        let n = self.wheels.len();
        m.clear();
        m.extend(self.index.iter().map(|&e| rail[e]));
        // Equal wheels follow one another: the diagonal term once per run
        // of them (the same value, bit for bit).
        let mut last = Complex64::new(0.0, 0.0);
        for (j, c) in self.wheels.iter().enumerate() {
            let d = match self.repeats[j] {
                true => last,
                false => {
                    let g_w = match &c.wheel {
                        WheelReceptance::Rigid { mass } => {
                            Complex64::new(-1.0 / (mass * w * w), 0.0)
                        }
                        WheelReceptance::Measured(r) => {
                            r.at(f).unwrap_or(Complex64::new(f64::NAN, f64::NAN))
                        }
                    };
                    g_w + 1.0 / c.contact_stiffness
                }
            };
            last = d;
            m[j * n + j] += d;
        }
    }

    /// E_x[M(x w)^{-1}] (row-major) over the weighted speed ratios `nodes`
    /// at `omega` (rad/s at mean speed), and E_x[(sum_jl c_j
    /// |(M^{-1})_jl|)^2] with c_j = |K_b,j| / k_c,j (a bound of E|w|^2: H <= 1).
    /// (|v| as sqrt(|v|^2): no hypot), the matrices formed and inverted
    /// in buffers shared by the nodes.
    fn mean_inverse(&self, nodes: &[(f64, f64)], omega: f64) -> (Vec<Complex64>, f64) {
        let n = self.wheels.len();
        let gain: Vec<f64> = self
            .wheels
            .iter()
            .map(|c| c.wear_gain.abs() / c.contact_stiffness)
            .collect();
        let mut rail = Vec::with_capacity(self.entries.len());
        let mut m = Vec::with_capacity(n * n);
        let mut inv = vec![Complex64::new(0.0, 0.0); n * n];
        let mut mean = vec![Complex64::new(0.0, 0.0); n * n];
        let mut bound = 0.0;
        for &(x, weight) in nodes {
            if !self.matrix_into(x * omega, &mut rail, &mut m, false) {
                continue;
            }
            invert_into(&mut m, &mut inv, n);
            let mut s = 0.0;
            for (e, v) in inv.iter().enumerate() {
                mean[e] += v * weight;
                s += gain[e / n] * v.norm_sqr().sqrt();
            }
            bound += weight * s * s;
        }
        (mean, bound)
    }

    /// The fast scan of the growth search ([`crate::growth::receptance::LogGain::fast_scan`]):
    /// E[ln|A_train|] ~ E[Re w] = Re sum_jl phi_jl(k) E[(M^{-1})_jl(x w)]
    /// with phi_jl(k) = e^{i k (s_j - s_l)} K_b,j H_j H_l / k_c,j (p = M^{-1} b,
    /// w = sum_jl phi_jl (M^{-1})_jl),
    /// the phases (fixed by the wavelength) outside the speed average. The
    /// average, smooth in ln w, is taken on a coarse grid (`smooth_step`,
    /// at least the receptance's step) and
    /// interpolated by cubics to the fine `grid` (ln w). Each value's bound
    /// against the scan of ln|A|: |ln|1 + w| - Re w| <= |w|^2 (|w| <= 1/2),
    /// twice the largest neighbouring E|w|^2 bound, plus the interpolation's
    /// error (measured at the midpoints of every 8th coarse interval).
    pub fn fast_scan(
        &self,
        nodes: &[(f64, f64)],
        grid: &[f64],
        smooth_step: f64,
    ) -> Result<Vec<(f64, f64)>> {
        let Some(c) = self.coarse(nodes, grid, smooth_step)? else {
            return Ok(Vec::new());
        };
        Ok(self.values_of(&c, grid))
    }

    /// Every scanned value on `grid` with its bound from the coarse
    /// averages `c` ([`TrainTransfer::fast_scan`]).
    fn values_of(&self, c: &scan::Coarse, grid: &[f64]) -> Vec<(f64, f64)> {
        use crate::numeric::par;
        let n = self.wheels.len();
        par::map_init(grid.len(), &|| scan::Point::new(n), &|p, i| {
            self.scan_point(c, grid[i], p, true)
        })
    }

    /// The increment A - 1 of the train's pass (module documentation).
    pub fn increment_at(&self, omega: f64, speed_ratio: f64) -> Complex64 {
        let mut rail = Vec::with_capacity(self.entries.len());
        let Some((p, _)) = self.forces(omega, speed_ratio, &mut rail) else {
            return Complex64::new(0.0, 0.0);
        };
        let k = omega / self.mean_speed;
        self.wheels
            .iter()
            .zip(&p)
            .map(|(c, &pj)| {
                let h = c.filter.gain(k);
                pj * Complex64::from_polar(c.wear_gain * h / c.contact_stiffness, k * c.offset)
            })
            .sum()
    }

    /// ln|A_train(i omega; a)| = 0.5 log1p(2 Re w + |w|^2) of the increment.
    pub fn log_gain(&self, omega: f64, speed_ratio: f64) -> f64 {
        let w = self.increment_at(omega, speed_ratio);
        0.5 * ln_1p_small(2.0 * w.re + w.norm_sqr())
    }

    /// |p_j| / k_c,j for every wheel: the contact compression per unit
    /// profile amplitude (the linear limit's gain of each wheel).
    pub fn compression_gains(&self, omega: f64, speed_ratio: f64) -> Vec<f64> {
        let mut rail = Vec::with_capacity(self.entries.len());
        match self.forces(omega, speed_ratio, &mut rail) {
            Some((p, _)) => self
                .wheels
                .iter()
                .zip(&p)
                .map(|(c, pj)| pj.norm() / c.contact_stiffness)
                .collect(),
            None => vec![0.0; self.wheels.len()],
        }
    }

    /// A bound on the change of ln|A| that a relative error `eps` in every
    /// rail entry makes (the table's error): with M p = b and w = c^T p,
    /// dw = -q^T dG p with M q = c (M symmetric: reciprocity), so
    /// |dw| <= eps sum_jl |q_j| |G_jl| |p_l|, the entries evaluated
    /// directly.
    pub fn table_error(&self, omega: f64, speed_ratio: f64, eps: f64) -> f64 {
        let n = self.wheels.len();
        let mut rail = Vec::new();
        let Some((p, mut m)) = self.forces_on(omega, speed_ratio, &mut rail, true) else {
            return 0.0;
        };
        let k = omega / self.mean_speed;
        let mut q: Vec<Complex64> = self
            .wheels
            .iter()
            .map(|c| {
                let scale = c.wear_gain * c.filter.gain(k) / c.contact_stiffness;
                Complex64::from_polar(scale, k * c.offset)
            })
            .collect();
        solve(&mut m, &mut q, n);
        let mut sum = 0.0;
        for (j, qj) in q.iter().enumerate() {
            for (l, pl) in p.iter().enumerate() {
                sum += qj.norm() * rail[self.index[j * n + l]].norm() * pl.norm();
            }
        }
        eps * sum
    }
}

/// Offsets finite, the first 0 and increasing; k_c, masses > 0; |K_b| < 1.
fn check_wheels(wheels: &[TrainContact]) -> Result<()> {
    if wheels.is_empty() {
        return Err(Error::refused("a train needs at least one wheel"));
    }
    for (j, c) in wheels.iter().enumerate() {
        let field = |k: &str| format!("wheel[{}].{k}", j + 1);
        let before = if j == 0 {
            None
        } else {
            Some(wheels[j - 1].offset)
        };
        let ok = c.offset.is_finite() && before.map_or(c.offset == 0.0, |b| c.offset > b);
        if !ok {
            return Err(Error::invalid(
                field("offset"),
                c.offset,
                "offsets start at 0 and increase strictly",
            ));
        }
        require_positive(&field("contact_stiffness"), c.contact_stiffness)?;
        if !(c.wear_gain.is_finite() && c.wear_gain.abs() < 1.0) {
            return Err(Error::invalid(
                field("wear_gain"),
                c.wear_gain,
                "must be finite with |K_b| < 1",
            ));
        }
        if let WheelReceptance::Rigid { mass } = c.wheel {
            require_positive(&field("mass"), mass)?;
        }
    }
    Ok(())
}

/// The distinct entries of G_r and the index of each (j, l): by distance on
/// a continuous support; by pair (j <= l: reciprocity) on discrete ones.
fn entries_of(
    wheels: &[TrainContact],
    track: &Track,
    position: TrainPosition,
) -> (Vec<Entry>, Vec<usize>) {
    let n = wheels.len();
    let mut entries: Vec<Entry> = Vec::new();
    let mut index = vec![0; n * n];
    for j in 0..n {
        for l in j..n {
            let (sj, sl) = (wheels[j].offset, wheels[l].offset);
            let e = match (track.kind, position) {
                (SupportKind::Continuous, _) => Entry::Distance(sl - sj),
                (SupportKind::Discrete, TrainPosition::At(x1)) => Entry::Pair {
                    response: x1 - sj,
                    load: x1 - sl,
                },
                (SupportKind::Discrete, TrainPosition::Average) if j == l => Entry::PointAverage,
                (SupportKind::Discrete, TrainPosition::Average) => Entry::PairAverage {
                    response: -sj,
                    load: -sl,
                },
            };
            let at = match entries.iter().position(|&x| x == e) {
                Some(i) => i,
                None => {
                    entries.push(e);
                    entries.len() - 1
                }
            };
            index[j * n + l] = at;
            index[l * n + j] = at;
        }
    }
    (entries, index)
}

/// The wheels' positions along the rail (m) and the (response, load)
/// wheels of each entry of the rail's matrix.
type Stations = (Vec<f64>, Vec<(usize, usize)>);

/// On discrete supports at one position ([`TrainPosition::At`]): the
/// wheels' positions x_1 - s_j and, for each entry of `index`, the first
/// (response j, load l) that uses it; `None` otherwise.
fn stations_of(
    wheels: &[TrainContact],
    track: &Track,
    position: TrainPosition,
    index: &[usize],
) -> Option<Stations> {
    let (SupportKind::Discrete, TrainPosition::At(x1)) = (track.kind, position) else {
        return None;
    };
    let n = wheels.len();
    let points = wheels.iter().map(|w| x1 - w.offset).collect();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for j in 0..n {
        for l in j..n {
            if index[j * n + l] == pairs.len() {
                pairs.push((j, l));
            }
        }
    }
    Some((points, pairs))
}

/// (1/L) int_0^L G(u + response, u + load) du: the 7-point Gauss rule on
/// each piece of the bay between the shifts u where either point stands
/// over a sleeper (the kinks of G).
fn pair_average(track: &Track, response: f64, load: f64, frequency_hz: f64) -> Complex64 {
    let l = track.sleeper_spacing;
    let mut cuts: Vec<f64> = [0.0, (-response).rem_euclid(l), (-load).rem_euclid(l), l]
        .into_iter()
        .filter(|c| *c <= l)
        .collect();
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() < 1e-12 * l);
    let mut sum = Complex64::new(0.0, 0.0);
    for piece in cuts.windows(2) {
        let (a, b) = (piece[0], piece[1]);
        let (c, h) = (0.5 * (a + b), 0.5 * (b - a));
        for (x, w) in BAY_GAUSS {
            let u = c + h * x;
            sum += track.receptance(u + load, response - load, frequency_hz) * (w * h);
        }
    }
    sum / l
}

/// The row at or below `col` (of the n x n row-major `m`) with the largest
/// |m[row][col]|: the pivot of partial pivoting.
fn pivot_row(m: &[Complex64], n: usize, col: usize) -> usize {
    (col..n)
        .max_by(|&a, &c| {
            m[a * n + col]
                .norm_sqr()
                .total_cmp(&m[c * n + col].norm_sqr())
        })
        .expect("a row")
}

/// Solves M x = b in place (M n x n row-major, destroyed; b becomes x) by
/// Gaussian elimination with partial pivoting. A singular M gives NaN.
fn solve(m: &mut [Complex64], b: &mut [Complex64], n: usize) {
    for col in 0..n {
        let pivot = pivot_row(m, n, col);
        if pivot != col {
            for k in 0..n {
                m.swap(col * n + k, pivot * n + k);
            }
            b.swap(col, pivot);
        }
        let d = m[col * n + col];
        for r in col + 1..n {
            let factor = m[r * n + col] / d;
            if factor == Complex64::new(0.0, 0.0) {
                continue;
            }
            for k in col..n {
                let v = m[col * n + k];
                m[r * n + k] -= factor * v;
            }
            let v = b[col];
            b[r] -= factor * v;
        }
    }
    for col in (0..n).rev() {
        let mut s = b[col];
        for k in col + 1..n {
            s -= m[col * n + k] * b[k];
        }
        b[col] = s / m[col * n + col];
    }
}

/// The coarse averages (entries, bound) at `omega` by the cubic through the
/// four nearest nodes (ln w from `ln0` at `step`); the bound the largest of
/// the four nodes'.
fn interpolate(
    coarse: &[(Vec<Complex64>, f64)],
    ln0: f64,
    step: f64,
    omega: f64,
) -> (Vec<Complex64>, f64) {
    let (k, w) = cubic_weights(ln0, step, coarse.len(), omega).unwrap_or_else(|| {
        let last = coarse.len().saturating_sub(4);
        (
            if omega.ln() < ln0 { 0 } else { last },
            [0.0, 1.0, 0.0, 0.0],
        )
    });
    let v = &coarse[k..k + 4];
    let e = (0..v[0].0.len())
        .map(|i| v[0].0[i] * w[0] + v[1].0[i] * w[1] + v[2].0[i] * w[2] + v[3].0[i] * w[3])
        .collect();
    let b = v.iter().map(|x| x.1).fold(0.0, f64::max);
    (e, b)
}

/// max_i |a_i - b_i| / max_i |b_i|.
fn relative_gap(a: &[Complex64], b: &[Complex64]) -> f64 {
    let scale = b.iter().map(|v| v.norm()).fold(0.0, f64::max);
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).norm())
        .fold(0.0, f64::max)
        / scale
}

/// M^{-1} (row-major, n x n) into `inv` by Gauss-Jordan elimination with
/// partial pivoting on [M | I] (`m` destroyed).
fn invert_into(m: &mut [Complex64], inv: &mut [Complex64], n: usize) {
    // The common sizes with n a constant of the inlined body (unrolled).
    match n {
        1 => gauss_jordan(m, inv, 1),
        2 => gauss_jordan(m, inv, 2),
        3 => gauss_jordan(m, inv, 3),
        4 => gauss_jordan(m, inv, 4),
        _ => gauss_jordan(m, inv, n),
    }
}

/// The elimination of [`invert_into`]. Column `col` of `m` is read only
/// up to its own step (the pivot and the factors), so the row operations
/// on `m` start right of it: the same inverse, bit for bit, as operating
/// on whole rows.
#[inline(always)]
fn gauss_jordan(m: &mut [Complex64], inv: &mut [Complex64], n: usize) {
    let zero = Complex64::new(0.0, 0.0);
    inv.fill(zero);
    for j in 0..n {
        inv[j * n + j] = Complex64::new(1.0, 0.0);
    }
    for col in 0..n {
        let pivot = pivot_row(m, n, col);
        if pivot != col {
            for k in 0..n {
                m.swap(col * n + k, pivot * n + k);
                inv.swap(col * n + k, pivot * n + k);
            }
        }
        let d = 1.0 / m[col * n + col];
        for k in col + 1..n {
            m[col * n + k] *= d;
        }
        for k in 0..n {
            inv[col * n + k] *= d;
        }
        for r in 0..n {
            let factor = m[r * n + col];
            if r == col || factor == zero {
                continue;
            }
            for k in col + 1..n {
                let a = m[col * n + k];
                m[r * n + k] -= factor * a;
            }
            for k in 0..n {
                let b = inv[col * n + k];
                inv[r * n + k] -= factor * b;
            }
        }
    }
}
