//! The last step of the pole grouping (`poles.rs`): groups are grown until
//! each one is well separated from every atom outside it, its spread at most
//! 1/8 of the distance from its centre to the nearest outside atom.
//!
//! Many distinct but nearly equal speeds put their poles in long chains, and
//! a chain grows one neighbour per round: thousands of rounds for thousands
//! of speeds. Each round must therefore cost what changed, not all atoms:
//!
//! * only the groups made in the round before are examined (a group that
//!   did not change has the same members, centre and nearest outside atom,
//!   so the same verdict);
//! * a group's centre is its order-weighted sum carried along the merges;
//!   its spread is bracketed by bounds carried along the merges and
//!   recomputed exactly only where the bounds do not decide;
//! * the nearest outside atom is searched in the atoms sorted by imaginary
//!   part, jumping over runs of the group's own members.
//!
//! Every verdict is the one the exact spread gives, so the groups are those
//! of the plain round-by-round definition. Groups of fewer than
//! [`EXACT_BELOW`] atoms have their centre summed over their members in
//! ascending order, as a fresh grouping sums it.

use num_complex::Complex64;

use super::{Atom, Group, centre};

/// Union-find over atom indices (`union` makes the smaller index the root).
pub(super) struct UnionFind(pub(super) Vec<usize>);

impl UnionFind {
    pub(super) fn find(&mut self, mut i: usize) -> usize {
        while self.0[i] != i {
            self.0[i] = self.0[self.0[i]];
            i = self.0[i];
        }
        i
    }

    pub(super) fn union(&mut self, a: usize, b: usize) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.0[hi] = lo;
        }
    }
}

/// Atoms sorted by imaginary part, for nearest-neighbour searches.
pub(super) struct Sorted {
    /// (imaginary part, atom index), ascending.
    pub(super) by_im: Vec<(f64, usize)>,
}

impl Sorted {
    pub(super) fn new(atoms: &[Atom]) -> Self {
        let mut by_im: Vec<(f64, usize)> = atoms
            .iter()
            .enumerate()
            .map(|(i, a)| (a.value.im, i))
            .collect();
        by_im.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        Sorted { by_im }
    }
}

/// Groups below this size have their centre recomputed from the members.
const EXACT_BELOW: usize = 64;

/// What a group carries along the merges.
struct Tally {
    members: Vec<usize>,
    /// sum of order * value, and sum of order.
    sum: Complex64,
    weight: f64,
    centre: Complex64,
    /// An upper bound on the spread max |p - centre|, and the member
    /// farthest from the centre known (a lower bound, |far - centre|).
    spread_above: f64,
    far: usize,
    outer: f64,
}

impl Tally {
    fn single(atoms: &[Atom], members: Vec<usize>) -> Self {
        let (sum, weight) = sums(atoms, &members);
        let mut t = Tally {
            members,
            sum,
            weight,
            centre: Complex64::new(0.0, 0.0),
            spread_above: f64::INFINITY,
            far: 0,
            outer: f64::INFINITY,
        };
        t.recentre(atoms);
        t.exact_spread(atoms);
        t
    }

    fn recentre(&mut self, atoms: &[Atom]) {
        self.centre = if self.members.len() < EXACT_BELOW {
            self.members.sort_unstable();
            centre(atoms, &self.members)
        } else {
            self.sum / self.weight
        };
    }

    fn exact_spread(&mut self, atoms: &[Atom]) {
        let (mut s, mut far) = (0.0, self.members[0]);
        for &i in &self.members {
            let d = (atoms[i].value - self.centre).norm();
            if d > s {
                (s, far) = (d, i);
            }
        }
        (self.spread_above, self.far) = (s, far);
    }

    /// Joins `other` into `self`: bounds carried, centre renewed.
    fn absorb(&mut self, atoms: &[Atom], mut other: Tally) {
        let (c_a, c_b) = (self.centre, other.centre);
        if other.members.len() > self.members.len() {
            std::mem::swap(&mut self.members, &mut other.members);
        }
        self.members.append(&mut other.members);
        self.sum += other.sum;
        self.weight += other.weight;
        self.recentre(atoms);
        let c = self.centre;
        self.spread_above =
            (self.spread_above + (c_a - c).norm()).max(other.spread_above + (c_b - c).norm());
        let (fa, fb) = (self.far, other.far);
        self.far = if (atoms[fa].value - c).norm() >= (atoms[fb].value - c).norm() {
            fa
        } else {
            fb
        };
    }

    /// Whether the spread exceeds `limit`, exactly (bounds first).
    fn wider_than(&mut self, atoms: &[Atom], limit: f64) -> bool {
        if (atoms[self.far].value - self.centre).norm() > limit {
            return true;
        }
        if self.spread_above <= limit {
            return false;
        }
        self.exact_spread(atoms);
        self.spread_above > limit
    }
}

fn sums(atoms: &[Atom], members: &[usize]) -> (Complex64, f64) {
    members
        .iter()
        .fold((Complex64::new(0.0, 0.0), 0.0), |(s, w), &i| {
            let o = atoms[i].order as f64;
            (s + atoms[i].value * o, w + o)
        })
}

/// Grows the groups of `uf` until each is separated (see the module doc).
/// The groups come out in ascending order of their smallest atom, each with
/// its atoms ascending.
pub(super) fn separate(atoms: &[Atom], sorted: &Sorted, mut uf: UnionFind) -> Vec<Group> {
    let n = atoms.len();
    let mut owner: Vec<usize> = (0..n).map(|i| uf.find(i)).collect();
    let mut lists: Vec<Vec<usize>> = vec![Vec::new(); n];
    for (i, &r) in owner.iter().enumerate() {
        lists[r].push(i);
    }
    let mut tally: Vec<Option<Tally>> = lists
        .into_iter()
        .map(|m| (!m.is_empty()).then(|| Tally::single(atoms, m)))
        .collect();
    let mut runs = Runs::new(sorted);
    let mut changed: Vec<usize> = (0..n).filter(|&r| tally[r].is_some()).collect();
    while !changed.is_empty() {
        let mut joins: Vec<(usize, usize)> = Vec::new();
        for &g in &changed {
            let t = tally[g].as_mut().expect("a changed group exists");
            let near = runs.nearest_outside(atoms, sorted, &owner, &t.members, t.centre, g);
            t.outer = near.map_or(f64::INFINITY, |(d, _)| d);
            if let Some((d, i)) = near
                && t.wider_than(atoms, d / 8.0)
            {
                joins.push((g, i));
            }
        }
        let mut next: Vec<usize> = Vec::with_capacity(joins.len());
        for (g, i) in joins {
            let (a, b) = (uf.find(g), uf.find(i));
            if a == b {
                continue;
            }
            // The larger group keeps its id: only the smaller is relabelled.
            let size = |r: usize| tally[r].as_ref().map_or(0, |t| t.members.len());
            let (keep, gone) = if size(a) >= size(b) { (a, b) } else { (b, a) };
            uf.0[gone] = keep;
            let moved = tally[gone].take().expect("a root has its tally");
            for &k in &moved.members {
                owner[k] = keep;
            }
            tally[keep]
                .as_mut()
                .expect("a root has its tally")
                .absorb(atoms, moved);
            next.push(keep);
        }
        for r in next.iter_mut() {
            *r = uf.find(*r);
        }
        next.sort_unstable();
        next.dedup();
        changed = next;
    }
    let mut groups: Vec<Group> = tally
        .into_iter()
        .flatten()
        .map(|mut t| {
            t.members.sort_unstable();
            Group {
                atoms: t.members,
                outer_distance: t.outer,
                weight: 1.0,
            }
        })
        .collect();
    groups.sort_unstable_by_key(|g| g.atoms[0]);
    groups
}

/// Jumps over runs of atoms with the same owner along a sequence of atoms.
/// `next[k]` is a position > k such that every position strictly between
/// has the owner of position k: merges only join owners, so a jump once
/// valid stays valid.
struct Skipper {
    atom_at: Vec<usize>,
    next: Vec<usize>,
}

impl Skipper {
    fn new(atom_at: Vec<usize>) -> Self {
        let n = atom_at.len();
        Skipper {
            atom_at,
            next: (1..=n).collect(),
        }
    }

    /// The first position >= k whose atom is not owned by `g` (the length
    /// if none), compressing the jumps it took.
    fn skip(&mut self, owner: &[usize], k: usize, g: usize) -> usize {
        let n = self.atom_at.len();
        let mut p = k;
        while p < n && owner[self.atom_at[p]] == g {
            p = self.next[p];
        }
        let mut q = k;
        while q < p {
            let after = self.next[q];
            self.next[q] = p;
            q = after;
        }
        p
    }
}

/// The atoms in ascending and in descending imaginary part, each with its
/// jumps over runs of one group's members.
struct Runs {
    up: Skipper,
    down: Skipper,
    /// Each atom's position in the ascending order.
    position: Vec<usize>,
}

impl Runs {
    fn new(sorted: &Sorted) -> Self {
        let asc: Vec<usize> = sorted.by_im.iter().map(|&(_, i)| i).collect();
        let desc: Vec<usize> = asc.iter().rev().copied().collect();
        let mut position = vec![0; asc.len()];
        for (k, &i) in asc.iter().enumerate() {
            position[i] = k;
        }
        Runs {
            position,
            up: Skipper::new(asc),
            down: Skipper::new(desc),
        }
    }

    /// The nearest atom to `c` not owned by `g`: (distance, atom index),
    /// ties to the smaller index; the scan runs outwards from `c.im` and
    /// stops where the imaginary part alone is farther than the best.
    fn nearest_outside(
        &mut self,
        atoms: &[Atom],
        sorted: &Sorted,
        owner: &[usize],
        members: &[usize],
        c: Complex64,
        g: usize,
    ) -> Option<(f64, usize)> {
        let n = sorted.by_im.len();
        // The first position with im >= c.im, galloping from a member's
        // position (the members lie near their centre).
        let start = gallop(&sorted.by_im, self.position[members[0]], c.im);
        let mut best: Option<(f64, usize)> = None;
        let consider = |k: usize, best: &mut Option<(f64, usize)>| -> bool {
            let (im, i) = sorted.by_im[k];
            if best.is_some_and(|(d, _)| (im - c.im).abs() > d) {
                return false;
            }
            let d = (atoms[i].value - c).norm();
            if best.is_none_or(|(bd, bi)| d < bd || (d == bd && i < bi)) {
                *best = Some((d, i));
            }
            true
        };
        let mut k = self.up.skip(owner, start, g);
        while k < n && consider(k, &mut best) {
            k = self.up.skip(owner, k + 1, g);
        }
        // Descending position j is ascending position n - 1 - j.
        let mut j = self.down.skip(owner, n - start, g);
        while j < n && consider(n - 1 - j, &mut best) {
            j = self.down.skip(owner, j + 1, g);
        }
        best
    }
}

/// The first position of `by_im` whose imaginary part is >= `im` (the
/// partition point), found by galloping outwards from `hint`: the cost is
/// the logarithm of the distance from the hint, not of the length.
fn gallop(by_im: &[(f64, usize)], hint: usize, im: f64) -> usize {
    let n = by_im.len();
    let below = |k: usize| by_im[k].0 < im;
    let (mut lo, mut hi);
    if hint < n && below(hint) {
        // The answer is above hint: find hi with !below(hi) or n.
        (lo, hi) = (hint + 1, hint + 1);
        let mut step = 1;
        while hi < n && below(hi) {
            lo = hi + 1;
            hi = (hi + step).min(n);
            step *= 2;
        }
    } else {
        // The answer is at or below hint.
        (lo, hi) = (hint.min(n), hint.min(n));
        let mut step = 1;
        while lo > 0 && !below(lo - 1) {
            hi = lo - 1;
            lo = lo.saturating_sub(step);
            step *= 2;
        }
    }
    lo + by_im[lo..hi].partition_point(|&(v, _)| v < im)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analytic::poles::AtomKind;
    use rand::{RngExt, SeedableRng};

    fn atom(value: Complex64, order: usize) -> Atom {
        Atom {
            kind: AtomKind::Pass { speed: 0, root: 0 },
            order,
            value,
            reach: 0.0,
        }
    }

    /// The plain definition, round by round over every group, by brute
    /// force: the reference the fast separation must reproduce.
    fn separate_plainly(atoms: &[Atom], mut uf: UnionFind) -> Vec<(Vec<usize>, f64)> {
        let n = atoms.len();
        loop {
            let mut groups: Vec<Vec<usize>> = vec![Vec::new(); n];
            for i in 0..n {
                let r = uf.find(i);
                groups[r].push(i);
            }
            let groups: Vec<Vec<usize>> = groups.into_iter().filter(|g| !g.is_empty()).collect();
            // Each atom's group at the round's start (`g.contains(i)` in O(1)).
            let mut group_of = vec![0; n];
            for (k, g) in groups.iter().enumerate() {
                for &i in g {
                    group_of[i] = k;
                }
            }
            let mut merged = false;
            let mut out = Vec::new();
            for (k, g) in groups.iter().enumerate() {
                let c = centre(atoms, g);
                let spread = g
                    .iter()
                    .map(|&i| (atoms[i].value - c).norm())
                    .fold(0.0, f64::max);
                let near = (0..n)
                    .filter(|&i| group_of[i] != k)
                    .map(|i| ((atoms[i].value - c).norm(), i))
                    .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                if let Some((d, i)) = near
                    && spread > d / 8.0
                {
                    uf.union(g[0], i);
                    merged = true;
                }
                out.push((g.clone(), near.map_or(f64::INFINITY, |(d, _)| d)));
            }
            if !merged {
                return out;
            }
        }
    }

    /// The fast separation against the plain definition on the random
    /// cases `cases` (case c: 20 + 7 c atoms, its own seed); the size of
    /// the largest group found.
    fn fast_equals_plain(cases: impl Iterator<Item = usize>) -> usize {
        let mut biggest = 0;
        for case in cases {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7 + case as u64);
            // Chains of nearly equal poles (a speed spread on a few rays),
            // some denser than others, plus scattered ones.
            let n = 20 + case * 7;
            let mut atoms = Vec::with_capacity(n);
            for k in 0..n {
                let ray = Complex64::from_polar(100.0, [0.3, 1.2, -1.2, 2.8][k % 4]);
                let u: f64 = 1.0 + rng.random_range(-0.05..0.05) * (1 + case % 5) as f64 / 3.0;
                let jitter =
                    Complex64::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
                atoms.push(atom(ray / u + jitter, 1 + k % 3));
            }
            let mut uf = UnionFind((0..n).collect());
            // A few pairs joined up front, as the linkage step does.
            for _ in 0..n / 10 {
                let (a, b) = (rng.random_range(0..n), rng.random_range(0..n));
                uf.union(a, b);
            }
            let reference = separate_plainly(&atoms, UnionFind(uf.0.clone()));
            let fast = separate(&atoms, &Sorted::new(&atoms), uf);
            assert_eq!(fast.len(), reference.len(), "case {case}");
            biggest = fast.iter().map(|g| g.atoms.len()).fold(biggest, usize::max);
            for (g, (atoms_ref, outer_ref)) in fast.iter().zip(&reference) {
                assert_eq!(&g.atoms, atoms_ref, "case {case}");
                // The same nearest atom; its distance from a centre summed
                // in another order (groups of 64 or more) may differ in the
                // last bits.
                let same = g.outer_distance == *outer_ref
                    || (g.outer_distance - outer_ref).abs() <= 1e-12 * outer_ref;
                assert!(same, "case {case}: {} vs {outer_ref}", g.outer_distance);
            }
        }
        biggest
    }

    /// The even cases of 60 (two tests, so that the harness runs the two
    /// halves at once).
    #[test]
    fn the_fast_separation_gives_the_groups_of_the_plain_definition() {
        let biggest = fast_equals_plain((0..60).step_by(2));
        // The cases reach groups whose centre is carried along the merges.
        assert!(biggest >= EXACT_BELOW, "largest group {biggest}");
    }

    /// The odd cases of 60.
    #[test]
    fn the_fast_separation_gives_the_groups_of_the_plain_definition_odd_cases() {
        let biggest = fast_equals_plain((1..60).step_by(2));
        assert!(biggest >= EXACT_BELOW, "largest group {biggest}");
    }
}
