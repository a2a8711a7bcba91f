//! The singularities of W(s) Z_0(s) and their grouping into confluent
//! clusters.
//!
//! An *atom* is one distinct pole location: root `k` of the modal
//! denominators (q_k = w_i(-zeta_i +- sqrt(zeta_i^2 - 1)), two per mode) seen
//! at one distinct speed ratio u_j, so at s = q_k / u_j, with order equal to
//! the number of passes at that speed; or a pole of the initial profile
//! (s = 0 for a step, s = +-ib for a sine), of order 1.
//!
//! Atoms closer than `group_tolerance` x |s| (single linkage) form one group.
//! Two pass poles are also joined where they are within each other's *reach*
//! so far that their residues would be inflated and cancel: a pass's factor
//! |A(s; u)| ~ 1 + rho / |s - p| near its pole p (rho = |K_b| K_ci / (u^2
//! |p - p'|), the *reach*), so the residue at a pole b meets
//! (1 + rho_a / d)^{ord a} from a pole a at distance d, and the two are
//! joined where ord_a ln(1 + rho_a / d) + ord_b ln(1 + rho_b / d) > 6.9
//! (a factor 1e3: 20 passes at one speed and one 3.4e-4 away at K_b = 1e-2
//! inflate each other by ~1e23). Merely neighbouring simple poles
//! (d ~ rho) are *not* joined: a group must stay narrow, because its
//! expansion is a series in powers of r t (r ~ half the distance to the
//! nearest outside pole) whose round-off grows like e^{r t}, whereas
//! separate simple residues cost nothing at large t. A group formed by
//! the reach rule is kept only if it is tight (sum of order x distance from
//! the centre <= 1.5 r, so the expansion cancels by at most ~e^1.5);
//! otherwise its atoms are grouped by the relative tolerance alone
//! ([`group_by_tolerance`] gives that grouping outright; `mod.rs` falls
//! back to it where the first is not accurate enough). A group is then
//! grown until its spread is at most an eighth of the distance from its
//! centre to the nearest atom outside it, so that the confluent expansion
//! of `residues.rs` converges fast. All grouping decisions are made in
//! double precision; the residues themselves are computed in the working
//! precision.

use num_complex::Complex64;

use super::dynamics::RootTable;
use separate::{Sorted, UnionFind, separate};

mod separate;

/// Which Laplace transform of a unit initial profile (t-domain).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum UnitProfile {
    /// Z_0 = 1 (a unit impulse in t).
    Impulse,
    /// Z_0 = 1 / s (a unit step).
    Step,
    /// Z_0 = b / (s^2 + b^2) with b = 2 pi V / L (1/s).
    Sine {
        /// Wavelength L, m.
        wavelength: f64,
        /// Mean speed V, m/s.
        mean_speed: f64,
    },
}

/// Where an atom comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum AtomKind {
    /// Root `root` of the modal denominators at distinct speed `speed`.
    Pass { speed: usize, root: usize },
    /// Pole `index` of Z_0 (0: s = 0 or s = +ib; 1: s = -ib).
    Profile { index: usize },
}

/// One distinct pole location.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Atom {
    pub kind: AtomKind,
    pub order: usize,
    /// Its position in double precision (for grouping only).
    pub value: Complex64,
    /// The distance within which this pass's factor A(s; u) exceeds 1 in
    /// modulus (the pole-zero offset of its mode, |K_b| K_ci / (u^2 |p - p'|),
    /// p' the mode's other pole), 1/s; 0 for a profile pole. Another pass's
    /// pole that close meets a factor |A| > 1, raised to this atom's
    /// multiplicity: a cancelling residue pair unless the two are grouped.
    pub reach: f64,
}

/// A cluster of atoms treated as one confluent pole.
#[derive(Debug, Clone)]
pub(crate) struct Group {
    pub atoms: Vec<usize>,
    /// Distance (double) from the group's centre to the nearest atom outside
    /// it; infinite when there is none.
    pub outer_distance: f64,
    /// 2 for a group whose mirror image (complex conjugate) is another group
    /// that is skipped; 1 for a self-conjugate group.
    pub weight: f64,
}

/// The profile's poles in double precision.
pub(crate) fn profile_poles(unit: UnitProfile) -> Vec<Complex64> {
    match unit {
        UnitProfile::Impulse => vec![],
        UnitProfile::Step => vec![Complex64::new(0.0, 0.0)],
        UnitProfile::Sine {
            wavelength,
            mean_speed,
        } => {
            let b = std::f64::consts::TAU * mean_speed / wavelength;
            vec![Complex64::new(0.0, b), Complex64::new(0.0, -b)]
        }
    }
}

/// All atoms: every root of `roots` at every distinct speed, then the
/// profile's poles.
pub(crate) fn atoms(roots: &RootTable, speeds: &[(f64, usize)], unit: UnitProfile) -> Vec<Atom> {
    let mut out = Vec::with_capacity(speeds.len() * roots.len() + 2);
    for (j, &(u, mult)) in speeds.iter().enumerate() {
        for (k, q) in roots.value.iter().enumerate() {
            out.push(Atom {
                kind: AtomKind::Pass { speed: j, root: k },
                order: mult,
                value: q / u,
                reach: roots.reach(k, u),
            });
        }
    }
    for (i, p) in profile_poles(unit).into_iter().enumerate() {
        out.push(Atom {
            kind: AtomKind::Profile { index: i },
            order: 1,
            value: p,
            reach: 0.0,
        });
    }
    out
}

/// Double-double's unit round-off, the accuracy the wide grouping is for.
const DOUBLE_DOUBLE_EPSILON: f64 = 7.9e-31;

/// Whether the nearly-confluent expansion of a group of total order m and
/// scaled spread d converges within the term cap to 1e-3 of the unit
/// round-off `epsilon`.
fn expansion_converges(m: usize, d: f64, max_terms: usize, epsilon: f64) -> bool {
    if d == 0.0 {
        return true;
    }
    let target = 1e-3 * epsilon;
    let mut b = 1.0f64;
    for j in 1..=max_terms {
        b *= (m + j - 1) as f64 / j as f64 * d;
        if b <= target {
            return true;
        }
        if !b.is_finite() {
            return false;
        }
    }
    false
}

/// What the confluent expansion of a group depends on: its total order m,
/// its centre c, its spread max |p - c| (1/s) and the expansion radius r
/// (half the distance to the nearest outside pole, or max(|c|, 1) for a
/// lone group), rounded down to a power of two as the expansion rounds it.
struct GroupShape {
    order: usize,
    centre: Complex64,
    spread: f64,
    radius: f64,
}

impl GroupShape {
    fn of(atoms: &[Atom], g: &Group) -> Self {
        let order = g.atoms.iter().map(|&i| atoms[i].order).sum();
        let centre = centre(atoms, &g.atoms);
        let spread = g
            .atoms
            .iter()
            .map(|&i| (atoms[i].value - centre).norm())
            .fold(0.0, f64::max);
        let r = if g.outer_distance.is_finite() {
            g.outer_distance / 2.0
        } else {
            centre.norm().max(1.0)
        };
        GroupShape {
            order,
            centre,
            spread,
            radius: 2f64.powi(r.log2().floor() as i32),
        }
    }
}

/// Groups the atoms (see the module doc): first joining pass poles that
/// inflate each other's residues by more than e^[`REACH_AMPLIFICATION_LN`]
/// as well (no cancelling pairs of huge residues), and, if that makes a
/// group too wide for the confluent expansion, by the relative tolerance
/// alone.
pub(crate) fn group(atoms: &[Atom], tolerance: f64, conj: &[usize]) -> Vec<Group> {
    let tight = |g: &Group| {
        let shape = GroupShape::of(atoms, g);
        let r = shape.radius;
        // The eta-sum cancels by up to about e^{sum ord |delta| / r}.
        let s1: f64 = g
            .atoms
            .iter()
            .map(|&i| atoms[i].order as f64 * (atoms[i].value - shape.centre).norm() / r)
            .sum();
        s1 <= 1.5
            && expansion_converges(
                shape.order,
                shape.spread / r,
                WIDE_GROUP_TERMS,
                DOUBLE_DOUBLE_EPSILON,
            )
    };
    let wide = group_with(atoms, tolerance, true);
    if wide.iter().all(&tight) {
        return mirror_filter(atoms, wide, conj);
    }
    // Keep the tight wide groups; split the others by the relative
    // tolerance alone, where that gives a partition.
    let narrow = group_with(atoms, tolerance, false);
    let mut covered = vec![false; atoms.len()];
    let mut chosen: Vec<Group> = Vec::new();
    for g in wide.into_iter().filter(|g| tight(g)) {
        for &i in &g.atoms {
            covered[i] = true;
        }
        chosen.push(g);
    }
    let mut rest: Vec<Group> = Vec::new();
    for g in narrow.iter() {
        let n_cov = g.atoms.iter().filter(|&&i| covered[i]).count();
        if n_cov == 0 {
            rest.push(g.clone());
        } else if n_cov != g.atoms.len() {
            return mirror_filter(atoms, narrow, conj);
        }
    }
    let all = chosen
        .iter()
        .chain(&rest)
        .map(|g| g.atoms.len())
        .sum::<usize>();
    if all != atoms.len() {
        return mirror_filter(atoms, narrow, conj);
    }
    chosen.extend(rest);
    mirror_filter(atoms, chosen, conj)
}

/// A group of `groups` whose nearly-confluent expansion cannot converge
/// even in double precision (the most lenient: the fewest terms) within
/// `max_terms`, judged with a margin of 4 on the scaled spread d (the
/// grouping's double-precision centre differs a little from the one the
/// expansion uses): such a group is refused in every precision by
/// `residues::extra_terms`, so the work can be refused before it starts.
/// Returns (total order m, centre, spread in 1/s) of the first one.
pub(crate) fn infeasible_group(
    atoms: &[Atom],
    groups: &[Group],
    max_terms: usize,
) -> Option<(usize, Complex64, f64)> {
    groups.iter().filter(|g| g.atoms.len() > 1).find_map(|g| {
        let shape = GroupShape::of(atoms, g);
        let d = 0.25 * shape.spread / shape.radius;
        let feasible = expansion_converges(shape.order, d, max_terms, f64::EPSILON / 2.0);
        (!feasible).then_some((shape.order, shape.centre, shape.spread))
    })
}

/// Groups the atoms by the relative tolerance alone (no reach rule): the
/// alternative tried where the grouping of [`group`] is not accurate enough.
pub(crate) fn group_by_tolerance(atoms: &[Atom], tolerance: f64, conj: &[usize]) -> Vec<Group> {
    mirror_filter(atoms, group_with(atoms, tolerance, false), conj)
}

/// The term cap for a group formed by the reach rule (a tight group).
const WIDE_GROUP_TERMS: usize = 100;

/// The order-weighted mean position of a set of atoms (double).
pub(super) fn centre(atoms: &[Atom], members: &[usize]) -> Complex64 {
    let mut sum = Complex64::new(0.0, 0.0);
    let mut w = 0.0;
    for &i in members {
        sum += atoms[i].value * atoms[i].order as f64;
        w += atoms[i].order as f64;
    }
    sum / w
}

/// ln of the residue amplification above which two pass poles are joined
/// by the reach rule: e^6.9 ~ 1e3, three digits of cancellation.
const REACH_AMPLIFICATION_LN: f64 = 6.9;

/// ln of how much two pass poles a distance `d` apart inflate each other's
/// residues: the residue at b meets |A(p_b; u_a)|^{ord a} ~
/// (1 + reach_a / d)^{ord a}, and the other way round. 0 if either is a
/// profile pole (reach 0): those join by the relative tolerance only.
fn pair_amplification_ln(a: &Atom, b: &Atom, d: f64) -> f64 {
    if a.reach == 0.0 || b.reach == 0.0 {
        return 0.0;
    }
    a.order as f64 * (a.reach / d).ln_1p() + b.order as f64 * (b.reach / d).ln_1p()
}

/// The distance within which an atom can take part in a pair amplified
/// beyond [`REACH_AMPLIFICATION_LN`] on its own account: one of the two
/// terms of [`pair_amplification_ln`] must exceed half of it, so a pair
/// joined by the reach rule is closer than the larger of the two radii.
fn reach_radius(a: &Atom) -> f64 {
    if a.reach == 0.0 {
        0.0
    } else {
        a.reach / (REACH_AMPLIFICATION_LN / (2.0 * a.order as f64)).exp_m1()
    }
}

/// Groups the atoms. `tolerance` is the relative distance below which two
/// atoms are joined; with `by_reach`, two pass poles whose residues would
/// inflate each other by more than e^[`REACH_AMPLIFICATION_LN`] are joined
/// too. The group is then grown until its spread is <= 1/8 of the distance
/// to the nearest outside atom.
fn group_with(atoms: &[Atom], tolerance: f64, by_reach: bool) -> Vec<Group> {
    let n = atoms.len();
    let mut uf = UnionFind((0..n).collect());
    let sorted = Sorted::new(atoms);
    // Single linkage: |p - q| <= tol max(|p|, |q|); with |q| <= |p| / (1 - tol)
    // the imaginary parts differ by at most tol |p| / (1 - tol).
    let tol = tolerance.clamp(0.0, 0.5);
    for a in 0..n {
        let (im_a, i) = sorted.by_im[a];
        let pa = atoms[i].value;
        let rho = if by_reach {
            reach_radius(&atoms[i])
        } else {
            0.0
        };
        let window = (tol * pa.norm() / (1.0 - tol)).max(rho);
        let joined = |j: usize| {
            let pb = atoms[j].value;
            let d = (pa - pb).norm();
            d <= tol * pa.norm().max(pb.norm())
                || (by_reach
                    && d <= rho.max(reach_radius(&atoms[j]))
                    && pair_amplification_ln(&atoms[i], &atoms[j], d) > REACH_AMPLIFICATION_LN)
        };
        for b in a + 1..n {
            let (im_b, j) = sorted.by_im[b];
            if im_b - im_a > window {
                break;
            }
            if joined(j) {
                uf.union(i, j);
            }
        }
        // Downwards only within this atom's reach radius: a pair is found
        // from the atom with the larger radius.
        for b in (0..a).rev() {
            let (im_b, j) = sorted.by_im[b];
            if im_a - im_b > rho {
                break;
            }
            if joined(j) {
                uf.union(i, j);
            }
        }
    }
    separate(atoms, &sorted, uf)
}

/// Conjugate symmetry: keeps one of each mirror pair of groups (the one with
/// the larger mean imaginary part) at weight 2, self-conjugate groups at 1.
fn mirror_filter(atoms: &[Atom], groups: Vec<Group>, conj: &[usize]) -> Vec<Group> {
    let mut owner = vec![usize::MAX; atoms.len()];
    for (g, grp) in groups.iter().enumerate() {
        for &i in &grp.atoms {
            owner[i] = g;
        }
    }
    let centres: Vec<Complex64> = groups.iter().map(|g| centre(atoms, &g.atoms)).collect();
    let mut keep = Vec::with_capacity(groups.len());
    for (g, grp) in groups.into_iter().enumerate() {
        let self_conj = grp.atoms.iter().all(|&i| owner[conj[i]] == g);
        if self_conj {
            keep.push(grp);
        } else {
            let mirror = owner[conj[grp.atoms[0]]];
            let (c, cm) = (centres[g], centres[mirror]);
            if c.im > cm.im || (c.im == cm.im && g < mirror) {
                keep.push(Group { weight: 2.0, ..grp });
            }
        }
    }
    keep
}

/// The index of each atom's complex conjugate.
pub(crate) fn conjugates(atoms: &[Atom], roots: &RootTable) -> Vec<usize> {
    let n_roots = roots.len();
    let n_pass = atoms
        .iter()
        .filter(|a| matches!(a.kind, AtomKind::Pass { .. }))
        .count();
    atoms
        .iter()
        .enumerate()
        .map(|(i, a)| match a.kind {
            AtomKind::Pass { speed, root } => speed * n_roots + roots.conj[root],
            AtomKind::Profile { index } => {
                if a.value.im == 0.0 {
                    i
                } else {
                    n_pass + (index ^ 1)
                }
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::super::dynamics::{ModeData, Term};
    use super::*;

    /// One mode of `frequency_hz` and `damping_ratio` with K_b K_c = `kbk`
    /// (K_b = 1 for the grouping, K_c = kbk).
    fn one_mode(frequency_hz: f64, damping_ratio: f64, kbk: f64) -> RootTable {
        let m = ModeData {
            frequency_hz,
            damping_ratio,
            modal_mass: 1.0,
            wheel_participation: 0.0,
            force_gain: kbk,
        };
        RootTable::new(&[Term::Mode(m)], 1.0)
    }

    fn modes() -> RootTable {
        one_mode(300.0, 0.002, 1e-6)
    }

    #[test]
    fn equal_and_nearly_equal_speeds_group_and_distinct_ones_do_not() {
        let m = modes();
        let speeds = vec![(1.0, 3), (1.0 + 1e-9, 1), (1.1, 2)];
        let at = atoms(&m, &speeds, UnitProfile::Step);
        assert_eq!(at.len(), 7);
        let conj = conjugates(&at, &m);
        let g = group(&at, 1e-6, &conj);
        // upper poles: {1.0, 1+1e-9} and {1.1}; lower mirrors skipped; 0 alone.
        assert_eq!(g.len(), 3, "{g:?}");
        let sizes: Vec<usize> = g.iter().map(|x| x.atoms.len()).collect();
        assert!(sizes.contains(&2));
        assert_eq!(g.iter().filter(|x| x.weight == 2.0).count(), 2);
        assert_eq!(g.iter().filter(|x| x.weight == 1.0).count(), 1);
    }

    #[test]
    fn spread_is_small_against_outer_distance() {
        // A chain of atoms each just inside the tolerance of the next.
        let m = modes();
        let speeds: Vec<(f64, usize)> = (0..30).map(|k| (1.0 + 0.9e-6 * k as f64, 1)).collect();
        let at = atoms(&m, &speeds, UnitProfile::Impulse);
        let conj = conjugates(&at, &m);
        for g in group(&at, 1e-6, &conj) {
            let c = centre(&at, &g.atoms);
            let spread = g
                .atoms
                .iter()
                .map(|&i| (at[i].value - c).norm())
                .fold(0.0, f64::max);
            assert!(spread <= g.outer_distance / 8.0);
        }
    }

    /// A one-mode model like the 298 Hz mode of Table 1, K_b K_c = `kbk`.
    fn reach_atoms(kbk: f64, speeds: &[(f64, usize)]) -> Vec<Atom> {
        atoms(&one_mode(297.6, 0.0021, kbk), speeds, UnitProfile::Step)
    }

    fn upper_groups(at: &[Atom]) -> Vec<Vec<usize>> {
        // The conjugates do not depend on K_b K_c.
        let conj = conjugates(at, &one_mode(297.6, 0.0021, 1.0));
        group(at, 1e-6, &conj)
            .into_iter()
            .filter(|g| g.weight == 2.0)
            .map(|g| g.atoms)
            .collect()
    }

    #[test]
    fn strongly_inflated_pairs_join_and_mere_neighbours_do_not() {
        // K_b K_c = 677 1/s^2 (Table 1, wear accelerated 1000 times): reach
        // 677 / (2 w) = 0.18 1/s at u = 1.
        let kbk = 677.0;
        let w = std::f64::consts::TAU * 297.6;
        // Simple poles 0.1 and 0.05 1/s apart (about reach / 2 and reach / 4):
        // they inflate each other by (1 + 2)(1 + 4) at most, far below 1e3,
        // so they stay apart.
        let speeds: Vec<(f64, usize)> = [0.0, 0.1, 0.15]
            .iter()
            .map(|&d| (1.0 / (1.0 + d / w), 1))
            .collect();
        let at = reach_atoms(kbk, &speeds);
        assert!(at[0].reach > 0.17 && at[0].reach < 0.19, "{}", at[0].reach);
        let g = upper_groups(&at);
        assert_eq!(g.len(), 3, "{g:?}");
        // 20 passes at one speed and one pass 0.3 1/s away: (1 + 0.6)^20
        // ~ 1.2e4 > 1e3: one group. The relative distance 1.6e-4 is far
        // beyond the tolerance 1e-6.
        let speeds = vec![(1.0 / (1.0 + 0.3 / w), 1), (1.0, 20)];
        let at = reach_atoms(kbk, &speeds);
        let g = upper_groups(&at);
        assert_eq!(g.len(), 1, "{g:?}");
        assert_eq!(g[0].len(), 2);
        // The same pair with one pass at each speed: (1.6)(1.6), apart.
        let speeds = vec![(1.0 / (1.0 + 0.3 / w), 1), (1.0, 1)];
        let g = upper_groups(&reach_atoms(kbk, &speeds));
        assert_eq!(g.len(), 2, "{g:?}");
        // Two simple poles 1e-3 1/s apart: (1 + 180)^2 ~ 3e4 > 1e3, joined.
        let speeds = vec![(1.0 / (1.0 + 1e-3 / w), 1), (1.0, 1)];
        let g = upper_groups(&reach_atoms(kbk, &speeds));
        assert_eq!(g.len(), 1, "{g:?}");
    }

    #[test]
    fn a_chain_of_neighbouring_simple_poles_does_not_become_one_group() {
        // 30 simple poles 0.1 1/s apart (reach 0.18): the regression of
        // bd17047 joined them by reach and grew the group over all 30.
        let w = std::f64::consts::TAU * 297.6;
        let speeds: Vec<(f64, usize)> = (0..30)
            .map(|k| (1.0 / (1.0 + 0.1 * k as f64 / w), 1))
            .rev()
            .collect();
        let at = reach_atoms(677.0, &speeds);
        let g = upper_groups(&at);
        assert_eq!(g.len(), 30, "{g:?}");
    }
}
