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
    let (a, b) = (a.min(b), a.max(b));
    let x = a + golden * (b - a);
    let fx = g(x);
    let mut s = BrentState {
        a,
        b,
        x,
        fx,
        w: x,
        fw: fx,
        v: x,
        fv: fx,
        d: 0.0,
        e: 0.0,
    };
    let mut evaluations = 1;
    let tol2 = 2.0 * tol;
    for _ in 0..MAX_ITERATIONS {
        let m = 0.5 * (s.a + s.b);
        if (s.x - m).abs() <= tol2 - 0.5 * (s.b - s.a) {
            break;
        }
        let u = s.next_point(m, tol, golden);
        let fu = g(u);
        evaluations += 1;
        s.accept(u, fu);
    }
    Maximum {
        x: s.x,
        value: -s.fx,
        evaluations,
    }
}

/// The state of Brent's minimisation of g = -f in [`maximize`]: the
/// bracket [a, b]; x the best point, w the second best, v the previous w,
/// with their values g; d the last step, e the step before it.
struct BrentState {
    a: f64,
    b: f64,
    x: f64,
    fx: f64,
    w: f64,
    fw: f64,
    v: f64,
    fv: f64,
    d: f64,
    e: f64,
}

impl BrentState {
    /// The next point to evaluate, given the bracket's midpoint `m`: the
    /// parabolic step when it is acceptable, else the golden-section step
    /// (fraction `golden` = (3 - sqrt 5) / 2 of the larger part); never
    /// closer than `tol` to x.
    fn next_point(&mut self, m: f64, tol: f64, golden: f64) -> f64 {
        let golden_step = !(self.e.abs() > tol && self.parabolic_step(m, tol));
        if golden_step {
            self.e = if self.x >= m {
                self.a - self.x
            } else {
                self.b - self.x
            };
            self.d = golden * self.e;
        }
        if self.d.abs() >= tol {
            self.x + self.d
        } else if self.d > 0.0 {
            self.x + tol
        } else {
            self.x - tol
        }
    }

    /// Brent's parabolic step: the vertex x + p / q of the parabola through
    /// (x, fx), (w, fw), (v, fv), taken as the step d (true) when it lies
    /// inside the bracket and is less than half the step before last; e
    /// becomes the last step either way.
    fn parabolic_step(&mut self, m: f64, tol: f64) -> bool {
        let (a, b, x) = (self.a, self.b, self.x);
        let tol2 = 2.0 * tol;
        let r = (x - self.w) * (self.fx - self.fv);
        let mut q = (x - self.v) * (self.fx - self.fw);
        let mut p = (x - self.v) * q - (x - self.w) * r;
        q = 2.0 * (q - r);
        if q > 0.0 {
            p = -p;
        }
        q = q.abs();
        let e_before = self.e;
        self.e = self.d;
        if p.abs() < (0.5 * q * e_before).abs() && p > q * (a - x) && p < q * (b - x) {
            self.d = p / q;
            let u = x + self.d;
            // Never evaluate within tol of an end of the bracket.
            if u - a < tol2 || b - u < tol2 {
                self.d = if m >= x { tol } else { -tol };
            }
            return true;
        }
        false
    }

    /// The bracket and the three best points updated with g(u) = `fu`.
    fn accept(&mut self, u: f64, fu: f64) {
        if fu <= self.fx {
            if u >= self.x {
                self.a = self.x;
            } else {
                self.b = self.x;
            }
            (self.v, self.fv) = (self.w, self.fw);
            (self.w, self.fw) = (self.x, self.fx);
            (self.x, self.fx) = (u, fu);
        } else {
            if u < self.x {
                self.a = u;
            } else {
                self.b = u;
            }
            if fu <= self.fw || self.w == self.x {
                (self.v, self.fv) = (self.w, self.fw);
                (self.w, self.fw) = (u, fu);
            } else if fu <= self.fv || self.v == self.x || self.v == self.w {
                (self.v, self.fv) = (u, fu);
            }
        }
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
