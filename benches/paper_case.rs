//! The paper's simulation case, shared by the library's simulate bench and
//! the command line's end-to-end bench: 6 m at 0.2 mm (30,000 points), the
//! two-mode model, a normal 5 % spread of speeds.

use corrugation::modal::{ModalModel, ModalModelParts, Mode};
use corrugation::multipass::sequence_speeds;
use corrugation::profile::{Grid, bump};
use corrugation::speed::{Family, SpeedDistribution, Spread};

pub const LENGTH: f64 = 6.0;
pub const DX: f64 = 2e-4;

pub fn paper_model() -> ModalModel {
    ModalModel::from_parts(ModalModelParts {
        name: None,
        mean_speed: 22.22,
        contact_stiffness: 1.254e9,
        wheel_load: None,
        wear_gain: 1e-7,
        wear_acceleration: 1.0,
        contact_filter: None,
        contact_semi_axis: None,
        fit_band_hz: None,
        fit_error: None,
        fit_sections: Vec::new(),
        modes: vec![
            Mode {
                frequency_hz: 297.53,
                damping_ratio: 0.0021,
                modal_mass: 580763.7,
                wheel_participation: 40.733,
            },
            Mode {
                frequency_hz: 5095.9,
                damping_ratio: 0.01,
                modal_mass: 50.004,
                wheel_participation: -0.003507,
            },
        ],
    })
    .expect("the paper's model is valid")
}

pub fn inputs(passes: usize) -> (ModalModel, Vec<f64>, Vec<f64>) {
    let grid = Grid::from_length(LENGTH, DX).unwrap();
    let z = bump(grid, 1e-6, 1e-3, 0.1).unwrap();
    let dist = SpeedDistribution::symmetric(Family::Normal, Spread::Std(0.05)).unwrap();
    let speeds = sequence_speeds(&dist, 1, 0, passes);
    (paper_model(), z, speeds)
}
