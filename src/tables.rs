//! Writers of the command line's CSV tables (docs/formats.md, "Output
//! tables"): one implementation per table, beside the report it writes,
//! for every front end. Numbers are written in the shortest form that
//! reads back to the same double (Rust's `{:?}` for `f64`); an absent
//! value is an empty field.

use crate::analytic::AnalyticProfile;
use crate::growth::report::{GrowthReport, SweepReport};
use crate::growth::response::ResponseReport;
use crate::multipass::{BandPeak, BayCell};
use crate::spectrum::SpectrumBin;

/// `x` in the shortest form that reads back to the same double.
fn num(x: f64) -> String {
    format!("{x:?}")
}

/// An optional number: empty where absent.
fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// The CSV of `growth --format csv`: a header and one row (the growth
/// rate, 1/pass, and the peak of E[ln|A|]; docs/formats.md).
pub fn growth_csv(o: &GrowthReport) -> String {
    format!(
        "dist,std,width95,growth_rate,peak_frequency_hz,peak_wavelength_m,grind_interval_factor,log_gain_peak,error_estimate,baseline_growth_rate\n{},{},{},{},{},{},{},{},{},{}\n",
        o.dist,
        num(o.std),
        num(o.width95),
        num(o.growth_rate),
        num(o.peak_frequency_hz),
        num(o.peak_wavelength_m),
        opt(o.grind_interval_factor),
        num(o.log_gain_peak),
        num(o.error_estimate),
        num(o.baseline_growth_rate),
    )
}

/// The CSV of `sweep --format csv`: a header and one row per spread.
pub fn sweep_csv(s: &SweepReport) -> String {
    let mut t = String::from(
        "std,variance,width95,growth_rate,grind_interval_factor,peak_frequency_hz,peak_wavelength_m,log_gain_peak,error_estimate\n",
    );
    for k in 0..s.std.len() {
        t.push_str(&format!(
            "{},{},{},{},{},{},{},{},{}\n",
            num(s.std[k]),
            num(s.variance[k]),
            num(s.width95[k]),
            num(s.growth_rate[k]),
            opt(s.grind_interval_factor[k]),
            num(s.peak_frequency_hz[k]),
            num(s.peak_wavelength_m[k]),
            num(s.log_gain_peak[k]),
            num(s.error_estimate[k]),
        ));
    }
    t
}

/// The CSV of `simulate --moving --bay-map` (docs/model.md, "The bay
/// map"): `wavelength_m,frequency_hz,bay_position_m,growth_per_pass,
/// wear_re,wear_im,leakage,points`, one row per cell.
pub fn bay_map_csv(cells: &[BayCell]) -> String {
    let mut s = String::from(
        "wavelength_m,frequency_hz,bay_position_m,growth_per_pass,wear_re,wear_im,leakage,points\n",
    );
    for c in cells {
        let row = [
            c.wavelength_m,
            c.frequency_hz,
            c.bay_position_m,
            c.growth_per_pass,
            c.wear_per_profile.re,
            c.wear_per_profile.im,
            c.leakage,
        ];
        let row: Vec<String> = row.iter().map(|v| num(*v)).collect();
        s.push_str(&format!("{},{}\n", row.join(","), c.points));
    }
    s
}

/// The CSV of `analytic --format csv`: x (m), z_n(x) (m) and the error
/// estimate at x (m) per row.
pub fn analytic_profile_csv(r: &AnalyticProfile) -> String {
    let mut s = String::from("x_m,z_m,error_m\n");
    for i in 0..r.x.len() {
        s.push_str(&format!(
            "{},{},{}\n",
            num(r.x[i]),
            num(r.z[i]),
            num(r.point_error[i])
        ));
    }
    s
}

/// The CSV of `response --format csv`: frequency (Hz), wavelength (m)
/// and ln|A| per row.
pub fn response_csv(r: &ResponseReport) -> String {
    let mut s = String::from("frequency_hz,wavelength_m,log_gain\n");
    for k in 0..r.frequency_hz.len() {
        s.push_str(&format!(
            "{},{},{}\n",
            num(r.frequency_hz[k]),
            num(r.wavelength_m[k]),
            num(r.log_gain[k])
        ));
    }
    s
}

/// The CSV of a profile's amplitude spectrum (`simulate --spectrum`): the
/// frequency at mean speed (Hz), the wavelength (m) and the single-sided
/// amplitude (m) of every bin ([`crate::spectrum::amplitude_spectrum`]).
///
/// ```
/// use corrugation::spectrum::SpectrumBin;
/// let bin = SpectrumBin { frequency_hz: 300.0, wavelength_m: 0.1, amplitude: 1e-6 };
/// assert_eq!(
///     corrugation::tables::spectrum_csv(&[bin]),
///     "frequency_hz,wavelength_m,amplitude\n300.0,0.1,1e-6\n"
/// );
/// ```
pub fn spectrum_csv(bins: &[SpectrumBin]) -> String {
    let mut s = String::from("frequency_hz,wavelength_m,amplitude\n");
    for b in bins {
        s.push_str(&format!(
            "{},{},{}\n",
            num(b.frequency_hz),
            num(b.wavelength_m),
            num(b.amplitude)
        ));
    }
    s
}

/// The CSV of the band peaks of a simulation (`simulate --peak-out`):
/// the pass, the peak's frequency (Hz) and wavelength (m), ln of its
/// amplitude and the amplitude (m) per row.
pub fn band_peaks_csv(peaks: &[BandPeak]) -> String {
    let mut s = String::from("pass,frequency_hz,wavelength_m,ln_amplitude,amplitude\n");
    for r in peaks {
        s.push_str(&format!(
            "{},{},{},{},{}\n",
            r.pass,
            num(r.frequency_hz),
            num(r.wavelength_m),
            num(r.ln_amplitude),
            num(r.ln_amplitude.exp())
        ));
    }
    s
}

/// The CSV of each wheel's contact force over a pass (`simulate --moving
/// --force-out`): `x_m,wheel1_n,...`, the force (N) of every wheel at
/// every profile point x_j = j `dx` (m); `forces[k][j]` is wheel k+1's.
pub fn wheel_forces_csv(forces: &[Vec<f64>], dx: f64) -> String {
    let mut s = String::from("x_m");
    for k in 1..=forces.len() {
        s.push_str(&format!(",wheel{k}_n"));
    }
    s.push('\n');
    for j in 0..forces.first().map_or(0, Vec::len) {
        s.push_str(&num(j as f64 * dx));
        for f in forces {
            s.push(',');
            s.push_str(&num(f[j]));
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_to_the_same_doubles() {
        for x in [0.1, 1.0 / 3.0, 1e-300, -2.5e17, 0.0] {
            assert_eq!(num(x).parse::<f64>().unwrap(), x);
        }
        assert_eq!(opt(None), "");
    }

    #[test]
    fn the_force_table_has_a_column_per_wheel_and_a_row_per_point() {
        let csv = wheel_forces_csv(&[vec![1.0, 2.0, 3.0], vec![4.0, 5.0, 6.0]], 0.5);
        assert_eq!(
            csv,
            "x_m,wheel1_n,wheel2_n\n0.0,1.0,4.0\n0.5,2.0,5.0\n1.0,3.0,6.0\n"
        );
        assert_eq!(wheel_forces_csv(&[], 0.5), "x_m\n");
    }

    #[test]
    fn band_peaks_give_the_amplitude_of_its_log() {
        let p = BandPeak {
            pass: 3,
            frequency_hz: 250.0,
            wavelength_m: 0.1,
            ln_amplitude: 2f64.ln(),
        };
        let csv = band_peaks_csv(&[p]);
        let row: Vec<f64> = csv
            .lines()
            .nth(1)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(row[0], 3.0);
        assert!((row[4] - 2.0).abs() < 1e-15);
    }
}
