//! The ring of a causal track (`damping = "causal"`, eq (D2)): each part's
//! law fitted by relaxation terms over the ring's band (eq (MW15),
//! [`RelaxationLaw`]) and the kept modes of every Bloch wave coupled by
//! the parts' frequency-dependent stiffness (eq (MW16)):
//!
//! ```text
//! (sum_e P_e F_e(s) + s^2) q = f,   P_e = U^H K_e U,
//! ```
//!
//! U the wave's kept undamped modes (M-orthonormal), K_e the bay's
//! stiffness of part e (the rail, the pad, the ballast) and F_e its fitted
//! law (`docs/model.md`, "Damping in the time domain"). Unlike the modes
//! damped one by one (eq (MW4)), the loss couples the modes of a wave, as
//! the track's non-proportional loss does.

use num_complex::Complex64;

use super::relaxation::RelaxationLaw;
use super::{Group, Ring, RingOptions, solve};
use crate::track::{DampingLaw, Track};
use crate::{Error, Result};

type C = Complex64;

/// The parts' weights in the bay's stiffness ([`Ring::stiffness`]): the
/// rail, the pad, the ballast, each alone.
pub(super) const PARTS: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The relative tolerance of each part's relaxation fit over the band.
pub const CAUSAL_FIT_TOLERANCE: f64 = 5e-3;

/// A causal ring's damping: each part's law fitted over the band.
#[derive(Debug, Clone, PartialEq)]
pub struct CausalDamping {
    /// The band the laws are fitted over, Hz.
    band_hz: [f64; 2],
    /// The rail's, the pad's and the ballast's.
    laws: [RelaxationLaw; 3],
}

impl CausalDamping {
    /// The band the laws follow (D2) over, Hz.
    pub fn band_hz(&self) -> [f64; 2] {
        self.band_hz
    }

    /// The fitted laws of the rail, the pad and the ballast.
    pub fn laws(&self) -> &[RelaxationLaw; 3] {
        &self.laws
    }
}

impl Ring {
    /// The ring of a causal `track` (`damping = "causal"`): [`Ring::new`]'s
    /// modes, and each part's law (D2) fitted by relaxation terms (eq
    /// (MW15)) to [`CAUSAL_FIT_TOLERANCE`] over `low_hz` to the cutoff.
    ///
    /// # Example
    /// ```
    /// use corrugation::track::{DampingLaw, Track, moving::{Ring, RingOptions}};
    /// let t = Track { damping: DampingLaw::Causal { reference_hz: 100.0 }, ..Track::example() };
    /// let o = RingOptions { bays: 16, elements_per_bay: 6, cutoff_hz: 3000.0 };
    /// let ring = Ring::causal(&t, o, 50.0).unwrap();
    /// assert!(ring.causal_damping().unwrap().laws().iter().all(|l| l.error() <= 5e-3));
    /// ```
    pub fn causal(track: &Track, options: RingOptions, low_hz: f64) -> Result<Ring> {
        if track.damping == DampingLaw::Hysteretic {
            return Err(Error::invalid(
                "track.damping",
                track.damping.name(),
                "Ring::causal takes a causal track (the hysteretic law is not causal)",
            ));
        }
        if !(low_hz > 0.0 && low_hz < options.cutoff_hz) {
            return Err(Error::invalid(
                "band low (Hz)",
                low_hz,
                format!("must lie in (0, the cutoff {} Hz)", options.cutoff_hz),
            ));
        }
        track.validate()?;
        let tau = std::f64::consts::TAU;
        let band = [tau * low_hz, tau * options.cutoff_hz];
        let eta = Ring::floored_losses(track);
        let fit = |e: f64| RelaxationLaw::fit(track.damping, e, band, CAUSAL_FIT_TOLERANCE);
        let laws = [fit(eta[0])?, fit(eta[1])?, fit(eta[2])?];
        let damping = CausalDamping {
            band_hz: [low_hz, options.cutoff_hz],
            laws,
        };
        Ring::build(track, options, Some(damping))
    }

    /// The dynamic stiffness of a group's kept modes at `w` rad/s (eq
    /// (MW16)), the inertia left out: sum over the pad and the ballast of
    /// P_e F_e(i w) with their fitted laws, plus the rail's P_rail with its
    /// law's departure from 1 on the diagonal, each mode m's at its own
    /// frequency w_m, P_rail,mm (Re F_r(i w_m) - 1 + i (w / w_m) Im F_r(i
    /// w_m)) (the rail's loss, eta 0.02, is a spring and a dashpot per
    /// mode: eq (MW16b)).
    fn group_stiffness(&self, causal: &CausalDamping, group: &Group, w: f64) -> Vec<Vec<C>> {
        let c = group.count;
        let mut d = vec![vec![C::new(0.0, 0.0); c]; c];
        let pad = causal.laws[1].factor(w);
        let ballast = causal.laws[2].factor(w);
        for (p, f) in group.parts.iter().zip([C::new(1.0, 0.0), pad, ballast]) {
            for (dr, pr) in d.iter_mut().zip(p) {
                for (v, k) in dr.iter_mut().zip(pr) {
                    *v += k * f;
                }
            }
        }
        for m in 0..c {
            let (shift, loss) = self.rail_departure(group, m);
            d[m][m] += group.parts[0][m][m] * C::new(shift, loss * w);
        }
        d
    }

    /// The rail's law at kept mode m of `group`'s own frequency w_m (eq
    /// (MW16b)): Re F_r(i w_m) - 1 and Im F_r(i w_m) / w_m (s/rad).
    pub(super) fn rail_departure(&self, group: &Group, m: usize) -> (f64, f64) {
        let wm = std::f64::consts::TAU * self.modes[group.first + m].frequency_hz;
        let f = self.track.damping.factor(self.losses()[0], wm);
        (f.re - 1.0, f.im / wm)
    }

    /// The ring of `track` whatever its damping law: [`Ring::new`] for the
    /// hysteretic law, [`Ring::causal`] (fitted from `low_hz` to the
    /// cutoff) for the causal one.
    pub fn of_track(track: &Track, options: RingOptions, low_hz: f64) -> Result<Ring> {
        match track.damping {
            DampingLaw::Hysteretic => Ring::new(track, options),
            DampingLaw::Causal { .. } => Ring::causal(track, options, low_hz),
        }
    }

    /// The driving-point receptance at `x` of the model the moving pass
    /// integrates (m/N): [`Ring::receptance`] (the modes damped one by one,
    /// eq (MW4)) on a hysteretic ring, [`Ring::causal_receptance`] (eq
    /// (MW16)) on a causal one.
    pub fn pass_receptance(&self, x: f64, frequency_hz: f64) -> C {
        match self.causal.as_deref() {
            Some(causal) => self.causal_sum(causal, x, frequency_hz),
            None => self.receptance(x, frequency_hz),
        }
    }

    /// A causal ring's damping; `None` for a hysteretic track.
    pub fn causal_damping(&self) -> Option<&CausalDamping> {
        self.causal.as_deref()
    }

    /// The driving-point receptance at `x` (m/N) of a causal ring's modal
    /// model at `frequency_hz` (eq (MW16)): per Bloch wave a^T (sum_e P_e
    /// F_e(i w) - w^2)^-1 conj(a), a the kept modes' values at x, with the
    /// fitted laws F_e, plus the residual flexibility. What the causal
    /// ring's time-domain model gives; refused for a hysteretic ring.
    pub fn causal_receptance(&self, x: f64, frequency_hz: f64) -> Result<C> {
        let Some(causal) = self.causal.as_deref() else {
            return Err(Error::invalid(
                "ring",
                "hysteretic",
                "has no causal model (built by Ring::new)",
            ));
        };
        Ok(self.causal_sum(causal, x, frequency_hz))
    }

    /// [`Ring::causal_receptance`] of `causal`, this ring's damping.
    fn causal_sum(&self, causal: &CausalDamping, x: f64, frequency_hz: f64) -> C {
        let (_, e, xi) = self.locate(x);
        let n = self.shape_functions(xi);
        let w = std::f64::consts::TAU * frequency_hz;
        let mut g = C::new(self.residual_at(e, &n, xi), 0.0);
        for group in &self.groups {
            let c = group.count;
            let mut d = self.group_stiffness(causal, group, w);
            for (r, row) in d.iter_mut().enumerate() {
                row[r] -= w * w;
            }
            let a: Vec<C> = (0..c)
                .map(|i| self.local_value(group.first + i, e, &n))
                .collect();
            let u = solve(d, a.iter().map(|v| v.conj()).collect());
            let weight = if self.modes[group.first].paired {
                2.0
            } else {
                1.0
            };
            g += weight * a.iter().zip(&u).map(|(p, q)| p * q).sum::<C>();
        }
        g
    }
}

/// One Bloch wave of a causal ring in its complex modes (eq (MW17)): the
/// state y = (q, v, rho) of the wave's kept modes q, their velocities v
/// and the relaxation variables rho_e,j of the pad and the ballast (one
/// per term and per rank of P_e = B_e B_e^H),
///
/// ```text
/// q' = v,
/// v' = f - K_0 q - C_r v - sum_e,j a_e,j B_e rho_e,j,
/// rho_e,j' = B_e^H v - p_e,j rho_e,j,
/// ```
///
/// K_0 = P_rail (1 + the rail's shift on the diagonal) + sum_e a_e,0 P_e
/// and C_r the rail's dashpots (eq (MW16b)), written y' = A y + [0; f; 0]
/// and diagonalised, A = V diag(lambda) W^H. Its transfer from the modal
/// force f to q is (eq (MW16)) sum_m V_q,m W^H_m,v / (s - lambda_m).
#[derive(Debug, Clone, PartialEq)]
pub struct WaveModes {
    /// The Bloch index j.
    pub wave: usize,
    /// The kept modes' first index in [`Ring::modes`] and their count c.
    pub first: usize,
    /// c.
    pub count: usize,
    /// lambda_m, rad/s.
    pub values: Vec<C>,
    /// V_q: per kept mode (c rows), its share of each complex mode.
    pub output: Vec<Vec<C>>,
    /// W^H restricted to the velocity rows: per complex mode, its weight
    /// on each kept mode's force (c values).
    pub input: Vec<Vec<C>>,
    /// Per complex mode, its whole state vector V_m = (q, v, rho) (for
    /// the energy of a state, [`WaveModes::energy`]).
    pub states: Vec<Vec<C>>,
    /// K_0 of eq (MW17), c x c, rad^2/s^2.
    pub stiffness: Vec<Vec<C>>,
    /// The rail's dashpots C_r (diagonal), rad/s.
    pub dashpots: Vec<f64>,
    /// Per relaxation variable rho (in the state's order after q and v):
    /// its term's weight a (rad^2/s^2) and pole p (rad/s).
    pub relaxation: Vec<(f64, f64)>,
}

impl WaveModes {
    /// The state y = sum_m eta_m V_m of the complex modes' coordinates
    /// `eta`.
    pub fn state(&self, eta: &[C]) -> Vec<C> {
        let n = self.values.len();
        let mut y = vec![C::new(0.0, 0.0); n];
        for (v, e) in self.states.iter().zip(eta) {
            for (yi, vi) in y.iter_mut().zip(v) {
                *yi += vi * e;
            }
        }
        y
    }

    /// The energy of the wave's state y per unit modal mass (eq (MW17)):
    /// (|v|^2 + q^H K_0 q + sum a |rho|^2) / 2 (the static springs and
    /// the Maxwell elements' springs), and what it dissipates per second,
    /// v^H C_r v + sum a p |rho|^2 (the dashpots).
    pub fn energy(&self, y: &[C]) -> (f64, f64) {
        let c = self.count;
        let (q, v, rho) = (&y[..c], &y[c..2 * c], &y[2 * c..]);
        let mut stored: f64 = v.iter().map(|x| x.norm_sqr()).sum();
        for (r, row) in self.stiffness.iter().enumerate() {
            let kq: C = row.iter().zip(q).map(|(k, x)| k * x).sum();
            stored += (q[r].conj() * kq).re;
        }
        let mut lost: f64 = (self.dashpots.iter().zip(v))
            .map(|(d, x)| d * x.norm_sqr())
            .sum();
        for (&(a, p), x) in self.relaxation.iter().zip(rho) {
            stored += a * x.norm_sqr();
            lost += a * p * x.norm_sqr();
        }
        (0.5 * stored, lost)
    }
}

/// A wave's state matrix (row-major), its size, K_0, the rail's dashpots
/// and each relaxation variable's (a, p) ([`Ring::state_matrix`]).
type StateMatrix = (Vec<C>, usize, Vec<Vec<C>>, Vec<f64>, Vec<(f64, f64)>);

/// The relative eigenvalue below which a part's P_e has no rank there.
const RANK_TOLERANCE: f64 = 1e-12;

impl Ring {
    /// Each Bloch wave of a causal ring in its complex modes (eq (MW17));
    /// refused for a hysteretic ring, or where a wave's decomposition is
    /// not to be trusted (its residuals, `schur::decompose`: docs/model.md).
    pub fn wave_modes(&self) -> Result<Vec<WaveModes>> {
        let Some(causal) = self.causal.as_deref() else {
            return Err(Error::invalid(
                "ring",
                "hysteretic",
                "has no complex modes (built by Ring::new)",
            ));
        };
        use crate::numeric::par;
        par::try_map(self.groups.len(), &|g| {
            self.wave_modes_of(causal, &self.groups[g])
        })
    }

    /// [`Ring::wave_modes`] of one group.
    fn wave_modes_of(&self, causal: &CausalDamping, group: &Group) -> Result<WaveModes> {
        let (a, n, stiffness, dashpots, relaxation) = self.state_matrix(causal, group)?;
        let d = super::schur::decompose(&a, n)?;
        let c = group.count;
        let output = (0..c)
            .map(|i| d.right.iter().map(|v| v[i]).collect())
            .collect();
        let input = (d.left.iter())
            .map(|w| (0..c).map(|i| w[c + i].conj()).collect())
            .collect();
        Ok(WaveModes {
            wave: group.wave,
            first: group.first,
            count: c,
            values: d.values,
            output,
            input,
            states: d.right,
            stiffness,
            dashpots,
            relaxation,
        })
    }

    /// The state matrix A of eq (MW17) (row-major), its size, K_0, the
    /// rail's dashpots and each relaxation variable's (a, p).
    fn state_matrix(&self, causal: &CausalDamping, group: &Group) -> Result<StateMatrix> {
        let c = group.count;
        let zero = C::new(0.0, 0.0);
        // Per relaxation term: (its part's B_e columns, p, a).
        let mut terms: Vec<(Vec<Vec<C>>, f64, f64)> = Vec::new();
        let mut k0 = group.parts[0].clone();
        for (e, law) in [(1, &causal.laws[1]), (2, &causal.laws[2])] {
            let p = &group.parts[e];
            for (r, row) in k0.iter_mut().enumerate() {
                for (q, v) in row.iter_mut().enumerate() {
                    *v += law.static_factor() * p[r][q];
                }
            }
            let b = factor(p)?;
            for &(pole, weight) in law.terms() {
                terms.push((b.clone(), pole, weight));
            }
        }
        let ranks: usize = terms.iter().map(|t| t.0.len()).sum();
        let n = 2 * c + ranks;
        let mut a = vec![zero; n * n];
        let mut dashpots = vec![0.0; c];
        for m in 0..c {
            a[m * n + c + m] = C::new(1.0, 0.0);
            let (shift, loss) = self.rail_departure(group, m);
            k0[m][m] += group.parts[0][m][m] * shift;
            dashpots[m] = (group.parts[0][m][m] * loss).re;
            a[(c + m) * n + c + m] = -group.parts[0][m][m] * loss;
            for q in 0..c {
                a[(c + m) * n + q] -= k0[m][q];
            }
        }
        let mut at = 2 * c;
        let mut relaxation = Vec::with_capacity(ranks);
        for (b, pole, weight) in &terms {
            for col in b {
                relaxation.push((*weight, *pole));
                for m in 0..c {
                    a[(c + m) * n + at] = -weight * col[m];
                    a[at * n + c + m] = col[m].conj();
                }
                a[at * n + at] = C::new(-pole, 0.0);
                at += 1;
            }
        }
        Ok((a, n, k0, dashpots, relaxation))
    }
}

/// B with P = B B^H (P Hermitian positive semi-definite, c x c): the
/// columns sqrt(mu) u of its eigenpairs with mu above [`RANK_TOLERANCE`]
/// of the largest.
fn factor(p: &[Vec<C>]) -> Result<Vec<Vec<C>>> {
    let c = p.len();
    let identity: Vec<Vec<C>> = (0..c)
        .map(|i| (0..c).map(|q| C::new((i == q) as u8 as f64, 0.0)).collect())
        .collect();
    let (values, vectors) = super::eigen::hermitian(p, &identity)?;
    let top = values.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    Ok(values
        .iter()
        .zip(vectors)
        .filter(|(mu, _)| **mu > RANK_TOLERANCE * top)
        .map(|(mu, u)| u.into_iter().map(|x| x * mu.sqrt()).collect())
        .collect())
}

impl Ring {
    /// The driving-point receptance at `x` (m/N) of a causal ring's
    /// complex modes `modes` ([`Ring::wave_modes`]) at `frequency_hz`: per
    /// wave a^T (sum_m V_q,m W^H_m,v / (i w - lambda_m)) conj(a) (eq
    /// (MW17)), plus the residual flexibility. The same model as
    /// [`Ring::causal_receptance`] by its residues.
    pub fn complex_mode_receptance(&self, modes: &[WaveModes], x: f64, frequency_hz: f64) -> C {
        let (_, e, xi) = self.locate(x);
        let n = self.shape_functions(xi);
        let s = C::new(0.0, std::f64::consts::TAU * frequency_hz);
        let mut g = C::new(self.residual_at(e, &n, xi), 0.0);
        for wave in modes {
            let a: Vec<C> = (0..wave.count)
                .map(|i| self.local_value(wave.first + i, e, &n))
                .collect();
            let weight = if self.modes[wave.first].paired {
                2.0
            } else {
                1.0
            };
            for (m, lambda) in wave.values.iter().enumerate() {
                let out: C = (0..wave.count).map(|i| a[i] * wave.output[i][m]).sum();
                let inp: C = (wave.input[m].iter().zip(&a))
                    .map(|(w, v)| w * v.conj())
                    .sum();
                g += weight * out * inp / (s - lambda);
            }
        }
        g
    }
}
