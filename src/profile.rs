//! Initial rail profiles on the simulation's uniform grid x_j = j dx,
//! j = 0..N-1 (m), and the parsers of profile, speed and spectrum files.
//!
//! The simulation takes the profile as zero before x = 0 and every pass starts
//! with the modes at rest at x = 0, so a profile with z(0) != 0 (a measured
//! profile, random roughness) also carries a step of height z(0) at x = 0.
//!
//! Parsers take the text and return errors naming the line and the value;
//! the command line adds the file name.

// Index loops mirror the equations (lanes, modes, matrix entries).
#![allow(clippy::needless_range_loop)]

use num_complex::Complex64;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use realfft::RealFftPlanner;

use crate::error::{Error, Result, require_finite, require_positive};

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

    /// x_j, m.
    pub fn x(&self, j: usize) -> f64 {
        j as f64 * self.dx
    }
}

/// A sinusoid z = amplitude sin(2 pi x / wavelength) (eq 14's sinusoidal profile).
pub fn sine(grid: Grid, amplitude: f64, wavelength: f64) -> Result<Vec<f64>> {
    require_finite("amplitude", amplitude)?;
    require_positive("wavelength", wavelength)?;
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
    let ifft = RealFftPlanner::<f64>::new().plan_fft_inverse(n);
    let mut out = ifft.make_output_vec();
    ifft.process(&mut spectrum, &mut out)
        .map_err(|e| Error::invalid("roughness", "ifft", e.to_string()))?;
    Ok(out)
}

fn parse_number(what: &str, line: usize, cell: &str) -> Result<f64> {
    let t = cell.trim();
    let v: f64 = t.parse().map_err(|_| {
        Error::parse(
            format!("line {line}"),
            format!("{what} = {t:?}: not a number"),
        )
    })?;
    if !v.is_finite() {
        return Err(Error::parse(
            format!("line {line}"),
            format!("{what} = {t:?}: must be finite"),
        ));
    }
    Ok(v)
}

/// Parses a measured profile: CSV with a header naming columns `x` and `z`
/// (m), x uniform from 0 (each x_j within 1e-6 dx of j dx, dx = x_{N-1}/(N-1)),
/// at least two rows. Returns (dx, z).
pub fn parse_profile_csv(text: &str) -> Result<(f64, Vec<f64>)> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| Error::parse("line 1", e.to_string()))?
        .clone();
    if headers.is_empty() || text.trim().is_empty() {
        return Err(Error::parse(
            "line 1",
            "the file is empty (need a header x,z)",
        ));
    }
    let col = |name: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            Error::parse(
                "line 1",
                format!(
                    "missing column {name:?} (header is {:?})",
                    headers.iter().collect::<Vec<_>>()
                ),
            )
        })
    };
    let (cx, cz) = (col("x")?, col("z")?);
    let mut xs = Vec::new();
    let mut zs = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            Error::parse(format!("line {line}"), e.to_string())
        })?;
        let line = rec.position().map_or(0, |p| p.line()) as usize;
        let get = |c: usize, name: &str| {
            rec.get(c).ok_or_else(|| {
                Error::parse(
                    format!("line {line}"),
                    format!("no value in column {name:?}"),
                )
            })
        };
        let x = parse_number("x", line, get(cx, "x")?)?;
        let z = parse_number("z", line, get(cz, "z")?)?;
        if let Some(&px) = xs.last()
            && x <= px
        {
            return Err(Error::parse(
                format!("line {line}"),
                format!("x = {x}: x must increase (previous x = {px})"),
            ));
        }
        xs.push(x);
        zs.push(z);
    }
    if xs.len() < 2 {
        return Err(Error::parse(
            "profile",
            format!("{} data rows; need at least 2", xs.len()),
        ));
    }
    let n = xs.len();
    let dx = xs[n - 1] / (n - 1) as f64;
    for (j, &x) in xs.iter().enumerate() {
        if (x - j as f64 * dx).abs() > 1e-6 * dx {
            return Err(Error::parse(
                format!("line {}", j + 2),
                format!(
                    "x = {x}: the grid must be uniform from x = 0 (expected {} for dx = {dx})",
                    j as f64 * dx
                ),
            ));
        }
    }
    Ok((dx, zs))
}

/// Parses a speed file: one speed ratio a > 0 per line, one line per pass, in
/// order (blank lines only at the end).
pub fn parse_speed_ratios(text: &str) -> Result<Vec<f64>> {
    let lines: Vec<&str> = text.lines().collect();
    let used = lines
        .iter()
        .rposition(|l| !l.trim().is_empty())
        .map_or(0, |k| k + 1);
    if used == 0 {
        return Err(Error::parse(
            "speeds",
            "the file is empty (one speed ratio per line)",
        ));
    }
    let mut out = Vec::with_capacity(used);
    for (k, l) in lines[..used].iter().enumerate() {
        let line = k + 1;
        if l.trim().is_empty() {
            return Err(Error::parse(
                format!("line {line}"),
                "blank line (one speed ratio per line)",
            ));
        }
        let v = parse_number("speed ratio", line, l)?;
        if v <= 0.0 {
            return Err(Error::parse(
                format!("line {line}"),
                format!("speed ratio = {v}: must be > 0"),
            ));
        }
        out.push(v);
    }
    Ok(out)
}

/// Parses a one-third-octave roughness spectrum: CSV with header columns
/// `wavelength_m` (band centre, m) and `level_db` (dB re 1 um).
pub fn parse_third_octave_csv(text: &str) -> Result<Vec<RoughnessBand>> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let headers = rdr
        .headers()
        .map_err(|e| Error::parse("line 1", e.to_string()))?
        .clone();
    let col = |name: &str| {
        headers.iter().position(|h| h == name).ok_or_else(|| {
            Error::parse(
                "line 1",
                format!("missing column {name:?} (need wavelength_m,level_db)"),
            )
        })
    };
    let (cw, cl) = (col("wavelength_m")?, col("level_db")?);
    let mut out = Vec::new();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| Error::parse("spectrum", e.to_string()))?;
        let line = rec.position().map_or(0, |p| p.line()) as usize;
        let w = parse_number("wavelength_m", line, rec.get(cw).unwrap_or(""))?;
        let l = parse_number("level_db", line, rec.get(cl).unwrap_or(""))?;
        if w <= 0.0 {
            return Err(Error::parse(
                format!("line {line}"),
                format!("wavelength_m = {w}: must be > 0"),
            ));
        }
        out.push(RoughnessBand {
            wavelength: w,
            level_db: l,
        });
    }
    if out.is_empty() {
        return Err(Error::parse("spectrum", "no bands"));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn profile_csv_accepts_uniform_and_refuses_bad_rows() {
        let (dx, z) = parse_profile_csv("x,z\n0,1\n0.001,2\n0.002,3\n").unwrap();
        assert!((dx - 0.001).abs() < 1e-18);
        assert_eq!(z, vec![1.0, 2.0, 3.0]);
        let e = parse_profile_csv("x,z\n0,1\n0.001,abc\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 3") && e.contains("abc"), "{e}");
        let e = parse_profile_csv("x,z\n0,1\n0.002,2\n0.001,3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 4") && e.contains("increase"), "{e}");
        let e = parse_profile_csv("x,z\n0,1\n0.001,2\n0.0035,3\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("uniform"), "{e}");
        let e = parse_profile_csv("x,y\n0,1\n1,2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("\"z\""), "{e}");
        assert!(parse_profile_csv("").is_err());
        assert!(parse_profile_csv("x,z\n0,NaN\n1,2\n").is_err());
        let e = parse_profile_csv("x,z\n0.5,1\n1,2\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("line 2"), "{e}");
    }

    #[test]
    fn speeds_parse_and_refuse() {
        assert_eq!(
            parse_speed_ratios("1\n0.95\n1.05\n\n").unwrap(),
            vec![1.0, 0.95, 1.05]
        );
        for (bad, line) in [
            ("1\n0\n", 2),
            ("1\n-1\n", 2),
            ("nan\n", 1),
            ("1\nfast\n", 2),
            ("1\n\n2\n", 2),
        ] {
            let e = parse_speed_ratios(bad).unwrap_err().to_string();
            assert!(e.contains(&format!("line {line}")), "{bad:?}: {e}");
        }
        assert!(parse_speed_ratios("  \n").is_err());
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
