//! Initial rail profiles on the simulation's uniform grid x_j = j dx,
//! j = 0..N-1 (m). The files a simulation reads (profiles, speed ratios,
//! one-third-octave spectra) are parsed in [`crate::formats`].
//!
//! The simulation takes the profile as zero before x = 0 and every pass starts
//! with the modes at rest at x = 0, so a profile with z(0) != 0 (a measured
//! profile, random roughness) also carries a step of height z(0) at x = 0.

// Index loops mirror the equations (lanes, modes, matrix entries).
#![allow(clippy::needless_range_loop)]

use num_complex::Complex64;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Field, Result, require_finite, require_positive};
use crate::plausible::{PROFILE_LENGTH, Plausibility};

/// A uniform grid x_j = j dx, j = 0..points-1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Spacing dx, m.
    pub dx: f64,
    /// Number of points N.
    pub points: usize,
}

impl Grid {
    /// A grid of spacing `dx` covering a track of length `length` (m):
    /// N = round(length / dx) points (the paper's 6 m at 0.2 mm: 30,000).
    pub fn from_length(length: f64, dx: f64) -> Result<Self> {
        require_positive("length", length)?;
        require_positive("dx", dx)?;
        let n = (length / dx).round();
        if !(2.0..=1e9).contains(&n) {
            return Err(Error::invalid(
                "length",
                length,
                format!("length / dx = {n} points; need 2 to 1e9"),
            ));
        }
        Ok(Grid {
            dx,
            points: n as usize,
        })
    }

    /// [`Grid::from_length`] for a generated profile, its length first
    /// checked against [`crate::plausible::PROFILE_LENGTH`] (0.01 to 1e7 m)
    /// by `plausibility`: a length of 1e300 m is refused as absurd before
    /// the count of points.
    ///
    /// # Example
    ///
    /// ```
    /// use corrugation::plausible::Plausibility;
    /// use corrugation::profile::Grid;
    ///
    /// let mut p = Plausibility::strict();
    /// assert_eq!(Grid::generated(6.0, 2e-4, &mut p).unwrap().points, 30_000);
    /// let e = Grid::generated(1e300, 2e-4, &mut p).unwrap_err().to_string();
    /// assert!(e.contains("plausible range"), "{e}");
    /// ```
    pub fn generated(length: f64, dx: f64, plausibility: &mut Plausibility) -> Result<Self> {
        require_positive("length", length)?;
        plausibility.check(&PROFILE_LENGTH, "length", length)?;
        Self::from_length(length, dx)
    }

    /// The track's length N dx, m.
    pub fn length(&self) -> f64 {
        self.points as f64 * self.dx
    }

    /// x_j, m.
    pub fn x(&self, j: usize) -> f64 {
        j as f64 * self.dx
    }
}

/// A sinusoid z = amplitude sin(2 pi x / wavelength) (eq 14's sinusoidal
/// profile). Refused: a wavelength shorter than two grid steps (2 dx, the
/// shortest the grid holds: a shorter one is aliased to a longer one) and
/// one longer than the track N dx (it holds less than one wavelength).
///
/// # Example
///
/// Table 1's 6 m track on a 0.2 mm grid: 30,000 points; a 1 um sine of
/// 25 mm wavelength is 1 um a quarter wavelength in.
///
/// ```
/// use corrugation::profile::{Grid, sine};
/// let grid = Grid::from_length(6.0, 2e-4).unwrap();
/// assert_eq!(grid.points, 30_000);
/// let z = sine(grid, 1e-6, 0.025).unwrap();
/// let quarter = (0.025 / 4.0 / 2e-4) as usize; // 31.25 -> the sample at 6.2 mm
/// assert!((z[quarter] - 1e-6 * (std::f64::consts::TAU * grid.x(quarter) / 0.025).sin()).abs() < 1e-21);
/// assert!(z.iter().all(|v| v.abs() <= 1e-6));
/// ```
pub fn sine(grid: Grid, amplitude: f64, wavelength: f64) -> Result<Vec<f64>> {
    require_finite("amplitude", amplitude)?;
    require_positive("wavelength", wavelength)?;
    if wavelength < 2.0 * grid.dx {
        return Err(Error::invalid(
            "wavelength",
            wavelength,
            format!(
                "shorter than two grid steps, 2 dx = {:e} m (dx = {:e} m): the grid would alias \
                 it to a longer wavelength (a finer dx or a longer wavelength)",
                2.0 * grid.dx,
                grid.dx
            ),
        ));
    }
    if wavelength > grid.length() {
        return Err(Error::invalid(
            "wavelength",
            wavelength,
            format!(
                "longer than the track, {} m: the profile would hold less than one wavelength \
                 (a longer track or a shorter wavelength)",
                grid.length()
            ),
        ));
    }
    Ok((0..grid.points)
        .map(|j| amplitude * (std::f64::consts::TAU * grid.x(j) / wavelength).sin())
        .collect())
}

/// A step of `height` (m) at `position` (m): z = height for x_j >= position.
pub fn step(grid: Grid, height: f64, position: f64) -> Result<Vec<f64>> {
    require_finite("height", height)?;
    require_finite("position", position)?;
    Ok((0..grid.points)
        .map(|j| if grid.x(j) >= position { height } else { 0.0 })
        .collect())
}

/// A rectangular bump (the paper's impulse profile: 1 mm long, 1 um high):
/// z = height for position <= x_j < position + length.
pub fn bump(grid: Grid, height: f64, length: f64, position: f64) -> Result<Vec<f64>> {
    require_finite("height", height)?;
    require_positive("length", length)?;
    require_finite("position", position)?;
    let z: Vec<f64> = (0..grid.points)
        .map(|j| {
            let x = grid.x(j);
            if x >= position && x < position + length {
                height
            } else {
                0.0
            }
        })
        .collect();
    if z.iter().all(|&v| v == 0.0) && height != 0.0 {
        return Err(Error::invalid(
            "length",
            length,
            "the bump covers no grid point (make it longer than dx or move it onto the track)",
        ));
    }
    Ok(z)
}

/// One one-third-octave band of a roughness spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RoughnessBand {
    /// Centre wavelength, m.
    pub wavelength: f64,
    /// Level L = 20 log10(r_rms / 1 um), dB re 1 um (EN 15610 convention).
    pub level_db: f64,
}

impl RoughnessBand {
    /// The rms roughness of the band, m.
    pub fn rms(&self) -> f64 {
        1e-6 * 10f64.powf(self.level_db / 20.0)
    }
}

/// Random roughness with the given one-third-octave spectrum: every DFT bin
/// whose wavenumber k / (N dx) lies in a band [c 2^-1/6, c 2^1/6) (c = 1 /
/// centre wavelength) gets a sinusoid of random phase (ChaCha8, `seed`), all
/// of one amplitude so that the band's rms is `band.rms()`. Refuses a band
/// with no bin on this grid (too long for the track, or shorter than 2 dx).
pub fn roughness(grid: Grid, bands: &[RoughnessBand], seed: u64) -> Result<Vec<f64>> {
    let n = grid.points;
    if bands.is_empty() {
        return Err(Error::invalid("bands", "[]", "no one-third-octave band"));
    }
    let length = n as f64 * grid.dx;
    let mut spectrum = vec![Complex64::new(0.0, 0.0); n / 2 + 1];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let edge = 2f64.powf(1.0 / 6.0);
    for (b, band) in bands.iter().enumerate() {
        require_positive(&format!("band[{}].wavelength", b + 1), band.wavelength)?;
        require_finite(&format!("band[{}].level_db", b + 1), band.level_db)?;
        let centre = 1.0 / band.wavelength;
        let (lo, hi) = (centre / edge, centre * edge);
        // Bins k with lo <= k / length < hi, k in 1..n/2 (the Nyquist bin,
        // which must be real, is left out).
        let k_lo = ((lo * length).ceil() as usize).max(1);
        let k_hi_excl = ((hi * length).ceil() as usize).min(n.div_ceil(2));
        if k_lo >= k_hi_excl {
            return Err(Error::invalid(
                format!("band[{}].wavelength", b + 1),
                band.wavelength,
                format!(
                    "no DFT bin of this grid ({n} points at {} m) falls in the band",
                    grid.dx
                ),
            ));
        }
        let count = (k_hi_excl - k_lo) as f64;
        let amp = band.rms() * (2.0 / count).sqrt();
        for k in k_lo..k_hi_excl {
            let phase = std::f64::consts::TAU * rng.random::<f64>();
            // c2r gives z_j = sum_k X_k e^{2 pi i k j / N} + conj: X_k = A/2 e^{i phi}.
            spectrum[k] += Complex64::from_polar(amp / 2.0, phase);
        }
    }
    let ifft = corrugation_fft::real_inverse(n);
    let mut out = ifft.make_output_vec();
    ifft.process(&mut spectrum, &mut out)
        .map_err(|e| Error::invalid("roughness", "ifft", e.to_string()))?;
    Ok(out)
}

/// The kinds of a generated initial profile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProfileKind {
    /// amplitude sin(2 pi x / wavelength) ([`sine`]).
    Sine,
    /// height for x >= position ([`step`]).
    Step,
    /// height on [position, position + length) ([`bump`]).
    Bump,
    /// Random roughness of a one-third-octave spectrum ([`roughness`]).
    Roughness,
}

impl ProfileKind {
    /// The kind's name (`sine`, `step`, `bump`, `roughness`).
    pub fn name(self) -> &'static str {
        match self {
            ProfileKind::Sine => "sine",
            ProfileKind::Step => "step",
            ProfileKind::Bump => "bump",
            ProfileKind::Roughness => "roughness",
        }
    }
}

/// The fields of [`ProfileFlags`] as messages name them.
pub mod fields {
    use crate::error::Field;

    /// [`super::ProfileFlags::kind`].
    pub const PROFILE: Field = Field::named("profile");
    /// [`super::ProfileFlags::measured`]: a measured profile's file.
    pub const PROFILE_CSV: Field = Field::named("profile_csv");
    /// [`super::ProfileFlags::amplitude`].
    pub const AMPLITUDE: Field = Field::named("amplitude");
    /// [`super::ProfileFlags::wavelength`].
    pub const WAVELENGTH: Field = Field::named("wavelength");
    /// [`super::ProfileFlags::height`].
    pub const HEIGHT: Field = Field::named("height");
    /// [`super::ProfileFlags::position`].
    pub const POSITION: Field = Field::named("position");
    /// [`super::ProfileFlags::bump_length`].
    pub const BUMP_LENGTH: Field = Field::named("bump_length");
    /// [`super::ProfileFlags::roughness_spectrum`].
    pub const ROUGHNESS_SPECTRUM: Field = Field::named("roughness_spectrum");
    /// [`super::ProfileFlags::roughness_seed`].
    pub const ROUGHNESS_SEED: Field = Field::named("roughness_seed");
    /// [`super::ProfileFlags::length`]: the generated track's length.
    pub const LENGTH: Field = Field::named("length");
    /// [`super::ProfileFlags::dx`]: the generated grid's spacing.
    pub const DX: Field = Field::named("dx");
}

/// Default [`ProfileFlags::length`] of a generated profile, m (the paper's track).
pub const DEFAULT_LENGTH: f64 = 6.0;

/// Default [`ProfileFlags::dx`] of a generated profile, m.
pub const DEFAULT_DX: f64 = 2e-4;

/// Default wavelength of a generated sine, m.
pub const DEFAULT_SINE_WAVELENGTH: f64 = 0.074;

/// The initial profile of a run as a front end takes it: a measured one,
/// or a generated kind with the parameters given for it (`None`, `false`:
/// not given).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProfileFlags {
    /// The generated kind, where one is asked for.
    pub kind: Option<ProfileKind>,
    /// A measured profile is given (a file).
    pub measured: bool,
    /// A sine's amplitude, m.
    pub amplitude: Option<f64>,
    /// A sine's wavelength, m (default [`DEFAULT_SINE_WAVELENGTH`]).
    pub wavelength: Option<f64>,
    /// A step's or a bump's height, m.
    pub height: Option<f64>,
    /// A step's or a bump's position, m.
    pub position: Option<f64>,
    /// A bump's length, m.
    pub bump_length: Option<f64>,
    /// A roughness spectrum is given (a file).
    pub roughness_spectrum: bool,
    /// The seed of the roughness's phases.
    pub roughness_seed: Option<u64>,
    /// A generated profile's track length, m (default [`DEFAULT_LENGTH`]).
    pub length: Option<f64>,
    /// A generated profile's grid spacing, m (default [`DEFAULT_DX`]).
    pub dx: Option<f64>,
}

impl ProfileFlags {
    /// Refuses a run without an initial profile, and a parameter the kind
    /// would ignore (an amplitude but for a sine, a height but for a step
    /// or a bump, ...); a measured profile takes none of them.
    ///
    /// # Example
    /// ```
    /// use corrugation::profile::{ProfileFlags, ProfileKind};
    /// let bump = ProfileFlags { kind: Some(ProfileKind::Bump), height: Some(1e-6), ..ProfileFlags::default() };
    /// assert!(bump.check().is_ok());
    /// let sine = ProfileFlags { kind: Some(ProfileKind::Sine), ..bump };
    /// assert_eq!(
    ///     sine.check().unwrap_err().to_string(),
    ///     "height applies to profile step or bump only, not to profile sine"
    /// );
    /// ```
    pub fn check(&self) -> Result<()> {
        use ProfileKind::{Bump, Roughness, Sine, Step};
        let kind = match (self.kind, self.measured) {
            (Some(k), _) => k,
            (None, true) => return Ok(()),
            (None, false) => {
                return Err(Error::refused(crate::message![
                    "give an initial profile: ",
                    fields::PROFILE_CSV,
                    " FILE or ",
                    fields::PROFILE,
                    " KIND"
                ]));
            }
        };
        let given: [(Field, bool, &[ProfileKind]); 7] = [
            (fields::AMPLITUDE, self.amplitude.is_some(), &[Sine]),
            (fields::WAVELENGTH, self.wavelength.is_some(), &[Sine]),
            (fields::HEIGHT, self.height.is_some(), &[Step, Bump]),
            (fields::POSITION, self.position.is_some(), &[Step, Bump]),
            (fields::BUMP_LENGTH, self.bump_length.is_some(), &[Bump]),
            (
                fields::ROUGHNESS_SPECTRUM,
                self.roughness_spectrum,
                &[Roughness],
            ),
            (
                fields::ROUGHNESS_SEED,
                self.roughness_seed.is_some(),
                &[Roughness],
            ),
        ];
        for (field, given, kinds) in given {
            if given && !kinds.contains(&kind) {
                let names: Vec<&str> = kinds.iter().map(|k| k.name()).collect();
                return Err(Error::refused(crate::message![
                    field,
                    " applies to ",
                    fields::PROFILE,
                    format!(" {} only, not to ", names.join(" or ")),
                    fields::PROFILE,
                    format!(" {}", kind.name())
                ]));
            }
        }
        Ok(())
    }

    /// The grid of a generated profile, N = round(length / dx) points
    /// ([`Grid::from_length`]), refused with its fields named: a length or
    /// a dx (m) not finite and > 0, fewer than 2 or more than 1e9 points,
    /// and a length outside [`PROFILE_LENGTH`] (0.01 to 1e7 m; checked by
    /// `plausibility` under the name `length_name`, the front end's, which
    /// a kept warning quotes) after the count's lower bound and before its
    /// upper one.
    ///
    /// # Example
    /// ```
    /// use corrugation::plausible::Plausibility;
    /// use corrugation::profile::ProfileFlags;
    /// let mut p = Plausibility::strict();
    /// let f = ProfileFlags { length: Some(0.5), dx: Some(1e-3), ..ProfileFlags::default() };
    /// assert_eq!(f.grid(&mut p, "length").unwrap().points, 500);
    /// assert_eq!(ProfileFlags::default().grid(&mut p, "length").unwrap().points, 30_000);
    /// let short = ProfileFlags { length: Some(1e-3), dx: Some(1e-3), ..f };
    /// assert_eq!(
    ///     short.grid(&mut p, "length").unwrap_err().to_string(),
    ///     "length 0.001 / dx 0.001 = 1e0 grid points: need 2 to 1e9"
    /// );
    /// ```
    pub fn grid(&self, plausibility: &mut Plausibility, length_name: &str) -> Result<Grid> {
        let length = self.length.unwrap_or(DEFAULT_LENGTH);
        let dx = self.dx.unwrap_or(DEFAULT_DX);
        let metres = "must be a finite number of metres > 0";
        if !(length.is_finite() && length > 0.0) {
            return Err(Error::invalid(fields::LENGTH, length, metres));
        }
        if !(dx.is_finite() && dx > 0.0) {
            return Err(Error::invalid(fields::DX, dx, metres));
        }
        let n = (length / dx).round();
        let points = || {
            Error::refused(crate::message![
                fields::LENGTH,
                format!(" {length} / "),
                fields::DX,
                format!(" {dx} = {n:e} grid points: need 2 to 1e9")
            ])
        };
        if n < 2.0 {
            return Err(points());
        }
        plausibility.check(&PROFILE_LENGTH, length_name, length)?;
        if !(2.0..=1e9).contains(&n) {
            return Err(points());
        }
        Grid::from_length(length, dx)
    }

    /// The generated profile of the kind on `grid`, m: [`sine`] (amplitude
    /// default 1e-6 m, wavelength [`DEFAULT_SINE_WAVELENGTH`]), [`step`]
    /// and [`bump`] (height 1e-6 m at position 0.1 m, a bump 1e-3 m long),
    /// or [`roughness`] of `bands` (seed default 0). The generators'
    /// refusals name their own fields (`length` is the bump's); no kind, a
    /// measured profile, or roughness without `bands` is refused.
    ///
    /// # Example
    /// ```
    /// use corrugation::profile::{Grid, ProfileFlags, ProfileKind, bump};
    /// let grid = Grid::from_length(0.5, 1e-3).unwrap();
    /// let f = ProfileFlags { kind: Some(ProfileKind::Bump), ..ProfileFlags::default() };
    /// assert_eq!(f.generate(grid, None).unwrap(), bump(grid, 1e-6, 1e-3, 0.1).unwrap());
    /// ```
    pub fn generate(&self, grid: Grid, bands: Option<&[RoughnessBand]>) -> Result<Vec<f64>> {
        let height = self.height.unwrap_or(1e-6);
        let position = self.position.unwrap_or(0.1);
        match (self.kind, self.measured) {
            (Some(ProfileKind::Sine), false) => sine(
                grid,
                self.amplitude.unwrap_or(1e-6),
                self.wavelength.unwrap_or(DEFAULT_SINE_WAVELENGTH),
            ),
            (Some(ProfileKind::Step), false) => step(grid, height, position),
            (Some(ProfileKind::Bump), false) => {
                bump(grid, height, self.bump_length.unwrap_or(1e-3), position)
            }
            (Some(ProfileKind::Roughness), false) => match bands {
                Some(b) => roughness(grid, b, self.roughness_seed.unwrap_or(0)),
                None => Err(Error::refused(crate::message![
                    fields::PROFILE,
                    " roughness needs ",
                    fields::ROUGHNESS_SPECTRUM,
                    " FILE"
                ])),
            },
            _ => Err(Error::refused(crate::message![
                "a generated profile needs ",
                fields::PROFILE,
                " KIND (a measured one is read, not generated)"
            ])),
        }
    }

    /// The wavelengths (m) the profile holds, for the band checks of a
    /// fitted model and of the moving pass: a generated sine's own, else
    /// those of a grid of `points` at `dx`, [2 dx, points dx].
    ///
    /// # Example
    /// ```
    /// use corrugation::profile::{ProfileFlags, ProfileKind};
    /// let sine = ProfileFlags { kind: Some(ProfileKind::Sine), ..ProfileFlags::default() };
    /// assert_eq!(sine.wavelengths(1e-3, 500), [0.074, 0.074]);
    /// let bump = ProfileFlags { kind: Some(ProfileKind::Bump), ..sine };
    /// assert_eq!(bump.wavelengths(1e-3, 500), [2e-3, 0.5]);
    /// ```
    pub fn wavelengths(&self, dx: f64, points: usize) -> [f64; 2] {
        match (self.kind, self.measured) {
            (Some(ProfileKind::Sine), false) => {
                let l = self.wavelength.unwrap_or(DEFAULT_SINE_WAVELENGTH);
                [l, l]
            }
            _ => [2.0 * dx, points as f64 * dx],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_flags_grid_and_profile_are_the_generators() {
        let mut p = Plausibility::strict();
        for (length, dx) in [(0.5, 1e-3), (6.0, 2e-4), (1.5, 2e-3)] {
            let f = ProfileFlags {
                length: Some(length),
                dx: Some(dx),
                ..ProfileFlags::default()
            };
            let grid = f.grid(&mut p, "length").unwrap();
            assert_eq!(grid, Grid::from_length(length, dx).unwrap());
            let sine_flags = ProfileFlags {
                kind: Some(ProfileKind::Sine),
                wavelength: Some(0.05),
                ..f
            };
            let z = sine_flags.generate(grid, None).unwrap();
            assert_eq!(z, sine(grid, 1e-6, 0.05).unwrap());
            let stepped = ProfileFlags {
                kind: Some(ProfileKind::Step),
                height: Some(2e-6),
                position: Some(0.2),
                ..f
            };
            assert_eq!(
                stepped.generate(grid, None).unwrap(),
                step(grid, 2e-6, 0.2).unwrap()
            );
        }
        // Out of range: each bound, the field named.
        let bad = |length: f64, dx: f64| {
            let f = ProfileFlags {
                length: Some(length),
                dx: Some(dx),
                ..ProfileFlags::default()
            };
            f.grid(&mut Plausibility::strict(), "length").unwrap_err()
        };
        assert_eq!(bad(-1.0, 1e-3).fields()[0].as_str(), "length");
        assert_eq!(bad(1.0, f64::NAN).fields()[0].as_str(), "dx");
        assert!(bad(1e6, 1e-4).to_string().contains("1e10 grid points"));
        assert!(bad(1e9, 1e-3).to_string().contains("plausible range"));
        // A kept implausible length is a warning under the front end's name.
        let mut allow = Plausibility::new(true);
        let f = ProfileFlags {
            length: Some(2e7),
            dx: Some(1e2),
            ..ProfileFlags::default()
        };
        assert_eq!(f.grid(&mut allow, "--length").unwrap().points, 200_000);
        assert!(allow.warnings()[0].contains("--length"));
        let rough = ProfileFlags {
            kind: Some(ProfileKind::Roughness),
            ..ProfileFlags::default()
        };
        let grid = Grid::from_length(0.5, 1e-3).unwrap();
        assert_eq!(
            rough.generate(grid, None).unwrap_err().fields()[0].as_str(),
            "profile"
        );
    }

    #[test]
    fn roughness_has_the_band_rms() {
        // One band at 50 mm, 10 dB re 1 um: rms = 3.162 um. Parseval: the
        // profile's rms over the track equals the band rms (sinusoids at
        // distinct bins are orthogonal), up to rounding.
        let grid = Grid::from_length(6.0, 2e-4).unwrap();
        let band = RoughnessBand {
            wavelength: 0.05,
            level_db: 10.0,
        };
        let z = roughness(grid, &[band], 7).unwrap();
        let rms = (z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64).sqrt();
        assert!((rms / band.rms() - 1.0).abs() < 1e-12, "{rms}");
        let too_long = RoughnessBand {
            wavelength: 100.0,
            level_db: 0.0,
        };
        assert!(roughness(grid, &[too_long], 7).is_err());
        // Deterministic per seed.
        assert_eq!(z, roughness(grid, &[band], 7).unwrap());
    }

    #[test]
    fn generators() {
        let g = Grid::from_length(6.0, 2e-4).unwrap();
        assert_eq!(g.points, 30_000);
        let b = bump(g, 1e-6, 1e-3, 0.1).unwrap();
        assert_eq!(b.iter().filter(|&&v| v != 0.0).count(), 5);
        let s = step(g, 2.0, 0.99999).unwrap();
        assert_eq!(s.iter().filter(|&&v| v == 2.0).count(), 25_000);
        let w = sine(g, 1.0, 0.074).unwrap();
        assert!((w[(0.074 / 4.0 / 2e-4) as usize] - 1.0).abs() < 0.01);
    }
}
