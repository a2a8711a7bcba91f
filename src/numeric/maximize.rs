//! The crate's one 1-D maximiser: Brent's method (golden section with
//! parabolic steps).
//!
//! [`maximize`] finds a local maximum of `f` on [a, b] by Brent's
//! `localmin` (R. P. Brent, *Algorithms for Minimization without
//! Derivatives*, 1973, ch. 5) applied to -f. Every step either fits a
//! parabola through the three best points and jumps to its vertex (when
//! that vertex lies inside the bracket and the step is less than half the
//! step before last), or takes a golden-section step into the larger part
//! of the bracket. So it converges superlinearly on a smooth maximum and
//! never worse than the golden section on a rough one.
//!
//! Tolerance: the search stops when the bracket around the best point x
//! satisfies max(x - a, b - x) <= 2 `tol`: for an f unimodal on [a, b], x
//! is then within 2 `tol` of the maximiser. No step is shorter than
//! `tol`, so points closer than that are never compared. The argument
//! tolerance is absolute (callers search in a logarithmic variable, where
//! absolute is relative).
//!
//! Cost: one evaluation of f per iteration, plus the first; at most
//! [`MAX_ITERATIONS`] iterations.

/// The most iterations (evaluations after the first) of [`maximize`].
pub(crate) const MAX_ITERATIONS: usize = 200;

/// A local maximum found by [`maximize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Maximum {
    /// The maximiser: the best point evaluated.
    pub x: f64,
    /// f(x), the largest value seen.
    pub value: f64,
    /// Evaluations of f spent.
    pub evaluations: usize,
}

/// Brent's maximisation of `f` on [a, b] (in either order) to the absolute
/// argument tolerance `tol` > 0 (module documentation). A NaN or
/// -infinity from `f` counts as a value below every other, so a caller can
/// report a failed evaluation that way and stop afterwards.
pub(crate) fn maximize<F: FnMut(f64) -> f64>(mut f: F, a: f64, b: f64, tol: f64) -> Maximum {
    // Minimise g = -f (negation is exact: the comparisons are f's own).
    let mut g = |x: f64| {
        let v = f(x);
        if v.is_nan() { f64::INFINITY } else { -v }
    };
    let golden = 0.5 * (3.0 - 5f64.sqrt());
    let (mut a, mut b) = (a.min(b), a.max(b));
    let mut x = a + golden * (b - a);
    let (mut w, mut v) = (x, x);
    let mut fx = g(x);
    let (mut fw, mut fv) = (fx, fx);
    let mut evaluations = 1;
    // d: the last step; e: the step before it.
    let mut d: f64 = 0.0;
    let mut e: f64 = 0.0;
    let tol2 = 2.0 * tol;
    for _ in 0..MAX_ITERATIONS {
        let m = 0.5 * (a + b);
        if (x - m).abs() <= tol2 - 0.5 * (b - a) {
            break;
        }
        let mut golden_step = true;
        if e.abs() > tol {
            // The parabola through (x, fx), (w, fw), (v, fv): its vertex is
            // at x + p / q.
            let r = (x - w) * (fx - fv);
            let mut q = (x - v) * (fx - fw);
            let mut p = (x - v) * q - (x - w) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            let e_before = e;
            e = d;
            if p.abs() < (0.5 * q * e_before).abs() && p > q * (a - x) && p < q * (b - x) {
                d = p / q;
                let u = x + d;
                // Never evaluate within tol of an end of the bracket.
                if u - a < tol2 || b - u < tol2 {
                    d = if m >= x { tol } else { -tol };
                }
                golden_step = false;
            }
        }
        if golden_step {
            e = if x >= m { a - x } else { b - x };
            d = golden * e;
        }
        let u = if d.abs() >= tol {
            x + d
        } else if d > 0.0 {
            x + tol
        } else {
            x - tol
        };
        let fu = g(u);
        evaluations += 1;
        if fu <= fx {
            if u >= x {
                a = x;
            } else {
                b = x;
            }
            (v, fv) = (w, fw);
            (w, fw) = (x, fx);
            (x, fx) = (u, fu);
        } else {
            if u < x {
                a = u;
            } else {
                b = u;
            }
            if fu <= fw || w == x {
                (v, fv) = (w, fw);
                (w, fw) = (u, fu);
            } else if fu <= fv || v == x || v == w {
                (v, fv) = (u, fu);
            }
        }
    }
    Maximum {
        x,
        value: -fx,
        evaluations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_parabola_vertex_and_a_sine_peak() {
        let m = maximize(|x| 2.0 - (x - 0.3).powi(2), 0.0, 1.0, 1e-10);
        assert!((m.x - 0.3).abs() < 1e-8, "{m:?}");
        assert!((m.value - 2.0).abs() < 1e-15);
        // The parabolic steps beat the golden section, which needs 47 steps
        // to shrink [0, 1] to 4e-10.
        assert!(m.evaluations < 40, "{m:?}");
        let m = maximize(f64::sin, 3.0, 0.0, 1e-10);
        assert!((m.x - std::f64::consts::FRAC_PI_2).abs() < 1e-8, "{m:?}");
    }

    #[test]
    fn stops_at_the_stated_tolerance() {
        // |x - x*| is not smooth: the golden section does the work, and the
        // result is within 2 tol of the maximiser.
        for tol in [1e-3, 1e-6, 1e-9] {
            let m = maximize(|x: f64| -(x - 0.123_456_7).abs(), -1.0, 2.0, tol);
            assert!((m.x - 0.123_456_7).abs() <= 2.0 * tol, "{tol}: {m:?}");
            assert!(m.evaluations <= MAX_ITERATIONS + 1);
        }
    }

    #[test]
    fn a_monotone_function_ends_at_the_upper_end() {
        let m = maximize(|x| x, 0.0, 1.0, 1e-9);
        assert!(m.x > 1.0 - 3e-9 && m.x < 1.0, "{m:?}");
    }

    #[test]
    fn nan_and_minus_infinity_lose_every_comparison() {
        let m = maximize(
            |x| {
                if x < 0.5 {
                    f64::NAN
                } else {
                    -(x - 0.7).powi(2)
                }
            },
            0.0,
            1.0,
            1e-9,
        );
        assert!((m.x - 0.7).abs() < 1e-8, "{m:?}");
        let m = maximize(
            |x| {
                if x > 0.5 {
                    f64::NEG_INFINITY
                } else {
                    -(x - 0.2).powi(2)
                }
            },
            0.0,
            1.0,
            1e-9,
        );
        assert!((m.x - 0.2).abs() < 1e-8, "{m:?}");
    }
}
