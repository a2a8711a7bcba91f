//! Stages II-III of figure 1, linearised: creepage at a fixed traction
//! (Carter's law), frictional-work (T gamma) wear, and the wear gain K_b of
//! eq (6).
//!
//! * Traction T = q mu P0 (q the traction ratio, mu the friction coefficient,
//!   P0 the wheel load).
//! * Creepage by Carter's law (Johnson 1985 §8.3, 2-D rolling with traction),
//!   used with the 3-D Hertz semi-axis a along the rail and the wheel radius R:
//!   xi = (mu a / R)(1 - sqrt(1 - q)).
//! * T gamma wear: the mass worn per metre of rail per pass is k_w T xi
//!   (k_w in kg/(N m) = kg/J, the frictional work per metre being T xi);
//!   spread over the band 2b and divided by the density rho it is the steady
//!   wear depth per pass dz0 = k_w T xi / (rho 2 b).
//! * Load sensitivity at fixed traction, c = d ln dz0 / d ln P |_T. At fixed
//!   geometry a and b both scale as P^(1/3); q = T / (mu P) scales as 1/P.
//!   With s = sqrt(1 - q) and f(q) = 1 - s (so q f'(q) / f(q) = (1 + s)/(2 s)):
//!   d ln xi / d ln P = 1/3 - (1 + s)/(2 s), d ln (2b) / d ln P = 1/3, hence
//!   c = -(1 + s) / (2 s), between -1 (q -> 0) and -infinity (q -> 1).
//! * Wear gain (docs/model.md, "The sign of the wear gain"): with z the rail height
//!   and dP the contact-force variation, the depth worn is dz0 (1 + c dP/P0);
//!   the height therefore changes by -c dz0 dP / P0 beyond the mean wear, and
//!   with dP = k_c x (bracket of eq 4), K_b = -c k_c dz0 / P0 > 0. The paper's
//!   eq (6) writes K_b = C_xi k_c dz0 / P0, so its creep coefficient is
//!   C_xi = -c > 0.

use crate::error::{Error, Result, require_positive};

/// Carter's creepage xi = (mu a / R)(1 - sqrt(1 - q)) at traction ratio
/// 0 <= q < 1, formed as (mu a / R) q / (1 + sqrt(1 - q)) (no cancellation
/// at small q). `semi_axis_rolling` a and `wheel_radius` R in m.
pub fn carter_creepage(
    friction_coefficient: f64,
    semi_axis_rolling: f64,
    wheel_radius: f64,
    traction_ratio: f64,
) -> f64 {
    let s = (1.0 - traction_ratio).sqrt();
    friction_coefficient * semi_axis_rolling / wheel_radius * traction_ratio / (1.0 + s)
}

/// The load sensitivity c = d ln dz0 / d ln P at fixed traction of T gamma
/// wear with Carter creepage and Hertz semi-axes (a, b proportional to
/// P^(1/3)): c = -(1 + s)/(2 s), s = sqrt(1 - q). Dimensionless, < 0.
pub fn load_sensitivity(traction_ratio: f64) -> f64 {
    let s = (1.0 - traction_ratio).sqrt();
    -(1.0 + s) / (2.0 * s)
}

/// Steady wear depth per pass dz0 = k_w T xi / (rho 2 b), m.
pub fn steady_wear_depth(
    wear_coefficient: f64,
    traction_force: f64,
    creepage: f64,
    rail_density: f64,
    semi_axis_lateral: f64,
) -> f64 {
    wear_coefficient * traction_force * creepage / (rail_density * 2.0 * semi_axis_lateral)
}

/// The linearised wear quantities of one nominal operating point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrictionalWear {
    /// Traction ratio q = T / (mu P0).
    pub traction_ratio: f64,
    /// Longitudinal traction T = q mu P0, N.
    pub traction_force: f64,
    /// Longitudinal creepage xi (Carter), dimensionless.
    pub creepage: f64,
    /// Frictional work per metre of rail per pass, T xi, J/m.
    pub frictional_work: f64,
    /// Steady wear depth per real pass dz0, m.
    pub steady_wear_per_pass: f64,
    /// c = d ln dz0 / d ln P at fixed traction (< 0).
    pub load_sensitivity: f64,
    /// The paper's creep coefficient C_xi = -c of eq (6) (> 0).
    pub creep_coefficient: f64,
    /// K_b = -c k_c dz0 / P0 = C_xi k_c dz0 / P0 per real pass, eq (6).
    pub wear_gain: f64,
}

impl FrictionalWear {
    /// Evaluates the wear chain at load P0 = `wheel_load` (N) for a contact
    /// with semi-axes `semi_axis_rolling`, `semi_axis_lateral` (m) and
    /// stiffness `contact_stiffness` (N/m); `wear_coefficient` k_w is for
    /// real passes, kg/(N m).
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        wheel_load: f64,
        friction_coefficient: f64,
        traction_ratio: f64,
        wheel_radius: f64,
        semi_axis_rolling: f64,
        semi_axis_lateral: f64,
        contact_stiffness: f64,
        wear_coefficient: f64,
        rail_density: f64,
    ) -> Result<Self> {
        require_positive("wheel_load", wheel_load)?;
        require_positive("friction_coefficient", friction_coefficient)?;
        if !(traction_ratio > 0.0 && traction_ratio < 1.0) {
            return Err(Error::invalid(
                "traction_ratio",
                traction_ratio,
                "must be in (0, 1): q = 0 does no frictional work, q >= 1 is full slip",
            ));
        }
        require_positive("wheel_radius", wheel_radius)?;
        require_positive("semi_axis_rolling", semi_axis_rolling)?;
        require_positive("semi_axis_lateral", semi_axis_lateral)?;
        require_positive("contact_stiffness", contact_stiffness)?;
        require_positive("wear_coefficient", wear_coefficient)?;
        require_positive("rail_density", rail_density)?;
        let traction_force = traction_ratio * friction_coefficient * wheel_load;
        let creepage = carter_creepage(
            friction_coefficient,
            semi_axis_rolling,
            wheel_radius,
            traction_ratio,
        );
        let steady = steady_wear_depth(
            wear_coefficient,
            traction_force,
            creepage,
            rail_density,
            semi_axis_lateral,
        );
        let c = load_sensitivity(traction_ratio);
        Ok(FrictionalWear {
            traction_ratio,
            traction_force,
            creepage,
            frictional_work: traction_force * creepage,
            steady_wear_per_pass: steady,
            load_sensitivity: c,
            creep_coefficient: -c,
            wear_gain: -c * contact_stiffness * steady / wheel_load,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cancellation-free form equals the textbook one where the latter is
    /// accurate (q not small), to 1e-14.
    #[test]
    fn carter_forms_agree() {
        for q in [0.1_f64, 0.3, 0.5, 0.9, 0.999] {
            let direct = 0.4 * 6e-3 / 0.46 * (1.0 - (1.0 - q).sqrt());
            let ours = carter_creepage(0.4, 6e-3, 0.46, q);
            assert!((direct - ours).abs() < 1e-14 * ours, "{q}");
        }
        // Small q: linear creep xi = mu a q / (2 R), relative error q/4.
        let q = 1e-9;
        let lin = 0.4 * 6e-3 * q / (2.0 * 0.46);
        assert!((carter_creepage(0.4, 6e-3, 0.46, q) - lin).abs() < 1e-9 * lin);
    }

    /// Literature.md §1.4 table, Carter row: xi(q = 0.1) = 2.78e-4 with
    /// mu a / R = 5.42e-3, and §1.5: T xi = 0.73 J/m at q = 0.1 (to the quoted
    /// digits).
    #[test]
    fn literature_numbers() {
        let xi = carter_creepage(0.4, 6.235e-3, 0.46, 0.1);
        assert!((xi - 2.78e-4).abs() < 0.005e-4, "{xi}");
        let w = FrictionalWear::compute(
            66e3, 0.4, 0.1, 0.46, 6.235e-3, 4.690e-3, 1.254e9, 1e-9, 7700.0,
        )
        .unwrap();
        assert!(
            (w.frictional_work - 0.73).abs() < 0.005,
            "{}",
            w.frictional_work
        );
        assert!((w.steady_wear_per_pass - 1.0e-11).abs() < 0.05e-11);
        assert!(w.wear_gain > 0.0 && w.creep_coefficient > 0.0);
    }

    /// c(q) against a central difference of ln(q f(q)) form: at fixed T,
    /// ln dz0 = const + ln f(q) (the a and 2b factors cancel) with
    /// q = q0 e^(-u), u = ln(P/P0); d/du by a central difference with step
    /// 1e-5 (truncation 1e-10, rounding 1e-11): tolerance 1e-8.
    #[test]
    fn load_sensitivity_matches_a_difference() {
        for &q0 in &[0.01, 0.1, 0.5, 0.9] {
            let h = 1e-5;
            let g = |u: f64| {
                let q = q0 * (-u).exp();
                (1.0 - (1.0 - q).sqrt()).ln()
            };
            let fd = (g(h) - g(-h)) / (2.0 * h);
            assert!((fd - load_sensitivity(q0)).abs() < 1e-8, "{q0}: {fd}");
        }
        assert!((load_sensitivity(1e-12) + 1.0).abs() < 1e-12);
    }

    #[test]
    fn refuses_bad_traction() {
        for q in [0.0, 1.0, -0.1, f64::NAN] {
            let r = FrictionalWear::compute(
                66e3, 0.4, q, 0.46, 6.235e-3, 4.690e-3, 1.254e9, 1e-9, 7700.0,
            );
            assert!(
                matches!(r, Err(Error::InvalidParameter { ref field, .. }) if field == "traction_ratio")
            );
        }
    }
}
