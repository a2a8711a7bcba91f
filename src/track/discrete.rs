//! The rail on point supports every L along an infinite rail, solved
//! exactly by the periodic-structure (Floquet) method (`docs/model.md`,
//! "Track models", eq (T8)-(T12)).
//!
//! The state of the Timoshenko rail, y = (w, psi, M, Q) (displacement,
//! rotation of the section, bending moment, shear force), obeys
//! y' = A(w) y between supports; a support adds Z w to the shear force, the
//! unit load subtracts 1 N. One bay, from just past a support to just past
//! the next, maps y by T = P exp(A L). T has reciprocal eigenvalue pairs
//! (mu, 1/mu), the Floquet multipliers; |mu| < 1 are the waves decaying to
//! the right. On an infinite rail the state past the load's bay lies in the
//! decaying subspace of T, the state before it in the growing one; the two
//! conditions and the load's jump are four equations for four
//! coefficients. Every receptance is then one 4x4 solve, a few 4x4 matrix
//! exponentials and a 2x2 matrix power for the bays between load and
//! response: O(1) in the number of sleepers.
//!
//! Variables are scaled to the same order of magnitude (see [`Cell`]), so
//! the exponentials are accurate; the static case (w = 0) needs no special
//! treatment.

use num_complex::Complex64;

use super::timoshenko::Beam;

type C = Complex64;
type M4 = [[C; 4]; 4];
type V4 = [C; 4];
type M2 = [[C; 2]; 2];

const ZERO: C = C::new(0.0, 0.0);
const ONE: C = C::new(1.0, 0.0);

/// One bay of the track at one frequency, in scaled variables
/// (w, l psi, l^2 M / EI, l^3 Q / EI) with the length scale l (`scale`)
/// and EI the real part of the bending stiffness.
struct Cell {
    /// d y / dx = a y, 1/m.
    a: M4,
    /// The support's jump of the scaled shear force per scaled displacement.
    support: C,
    /// The jump of the scaled shear force from a unit load (-l^3 / EI).
    load: C,
    /// Sleeper spacing, m.
    spacing: f64,
}

impl Cell {
    fn new(beam: &Beam, seat: C, spacing: f64, omega: f64) -> Cell {
        let ei0 = beam.bending_stiffness.re;
        let w2 = omega * omega;
        let free_length = (ei0 / (beam.mass_per_length * w2)).powf(0.25);
        let l = spacing.min(free_length);
        let l3 = l * l * l;
        let mut a = [[ZERO; 4]; 4];
        a[0][1] = C::new(1.0 / l, 0.0);
        a[0][3] = ei0 / (beam.shear_stiffness * l3);
        a[1][2] = ei0 / (beam.bending_stiffness * l);
        a[2][1] = C::new(-beam.rotary_inertia * w2 * l / ei0, 0.0);
        a[2][3] = C::new(-1.0 / l, 0.0);
        a[3][0] = C::new(-beam.mass_per_length * w2 * l3 / ei0, 0.0);
        Cell {
            a,
            support: seat * (l3 / ei0),
            load: C::new(-l3 / ei0, 0.0),
            spacing,
        }
    }

    /// exp(A x), the transfer over a free length x of rail.
    fn field(&self, x: f64) -> M4 {
        expm(&scale(&self.a, x))
    }

    /// exp(A x) for every x of `lengths` (m, >= 0): [`expm`]'s scaling and
    /// squaring with the Taylor terms of the longest, shared. With B =
    /// A x_max / 2^s (|B|_1 <= 1/2) and T_k = B^k / k!, exp(A x / 2^s) =
    /// sum_k (x / x_max)^k T_k, squared s times: one product per term for
    /// all lengths, not one per length (the longest's is [`expm`]'s own,
    /// bit for bit; the others equal theirs to rounding).
    fn fields(&self, lengths: &[f64]) -> Vec<M4> {
        let x_max = lengths.iter().copied().fold(0.0, f64::max);
        if lengths.len() < 2 || x_max == 0.0 {
            return lengths.iter().map(|&x| self.field(x)).collect();
        }
        let m = scale(&self.a, x_max);
        let n = norm1(&m);
        let squarings = if n > 0.5 {
            (n / 0.5).log2().ceil() as i32
        } else {
            0
        };
        let b = scale(&m, 0.5f64.powi(squarings));
        let ratios: Vec<f64> = lengths.iter().map(|&x| x / x_max).collect();
        let mut sums = vec![[[ZERO; 4]; 4]; lengths.len()];
        let mut powers = vec![1.0; lengths.len()];
        let mut term = [[ZERO; 4]; 4];
        for i in 0..4 {
            term[i][i] = ONE;
            for s in sums.iter_mut() {
                s[i][i] = ONE;
            }
        }
        let longest = ratios.iter().position(|&r| r == 1.0).expect("x_max");
        for k in 1..40 {
            term = scale(&mul(&term, &b), 1.0 / k as f64);
            for ((s, p), &r) in sums.iter_mut().zip(powers.iter_mut()).zip(&ratios) {
                *p *= r;
                for i in 0..4 {
                    for j in 0..4 {
                        s[i][j] += term[i][j] * *p;
                    }
                }
            }
            if norm1_l1(&term) <= 1e-17 * norm1_l1(&sums[longest]) {
                break;
            }
        }
        for s in sums.iter_mut() {
            for _ in 0..squarings {
                *s = mul(s, s);
            }
        }
        sums
    }

    /// P M: the support's jump applied after `m`.
    fn supported(&self, m: &M4) -> M4 {
        let mut out = *m;
        for j in 0..4 {
            out[3][j] += self.support * m[0][j];
        }
        out
    }
}

/// The Floquet waves of one bay: multipliers and the decaying and growing
/// subspaces, with T acting on each.
struct Waves {
    transfer: M4,
    decaying: [V4; 2],
    growing: [V4; 2],
    /// T on the decaying subspace, in its basis.
    step_right: M2,
    /// T^{-1} on the growing subspace, in its basis.
    step_left: M2,
    /// The two multipliers with |mu| < 1.
    multipliers: [C; 2],
}

impl Waves {
    fn new(cell: &Cell) -> Waves {
        Waves::of_transfer(cell.supported(&cell.field(cell.spacing)))
    }

    /// The waves of the bay transfer T = P exp(A L).
    fn of_transfer(transfer: M4) -> Waves {
        let multipliers = decaying_multipliers(&transfer);
        let growing_mu = [ONE / multipliers[0], ONE / multipliers[1]];
        let decaying = range2(&annihilator(&transfer, growing_mu));
        let growing = range2(&annihilator(&transfer, multipliers));
        let step_right = restrict(&transfer, &decaying);
        let step_left = inverse2(&restrict(&transfer, &growing));
        Waves {
            transfer,
            decaying,
            growing,
            step_right,
            step_left,
            multipliers,
        }
    }
}

/// The receptance (m/N) at `load + distance` for a unit force at `load`
/// (0 <= load < L) on the rail `beam` with seats of dynamic stiffness `seat`
/// (N/m) every `spacing` m, at `omega` (rad/s).
pub(super) fn receptance(
    beam: &Beam,
    seat: C,
    spacing: f64,
    omega: f64,
    load: f64,
    distance: f64,
) -> C {
    let cell = Cell::new(beam, seat, spacing, omega);
    // The bay's field matrices share one exponential where they can:
    // E(L) = E(L - x0) E(x0) (the group property of exp(A x)), one
    // exponential at midspan (E(L/2) twice) or above a sleeper (E(0) = I).
    let before = cell.field(load);
    let after = if 2.0 * load == spacing {
        before
    } else {
        cell.field(spacing - load)
    };
    let bay = if load == 0.0 {
        after
    } else {
        mul(&after, &before)
    };
    let waves = Waves::of_transfer(cell.supported(&bay));
    let (cd, cg) = load_coefficients(&cell, &waves, &after);
    let x = load + distance;
    let (bay, offset) = locate(x, spacing);
    let state = if bay >= 1 {
        combine(
            &waves.decaying,
            &mul2_v(&pow2(&waves.step_right, bay - 1), &cd),
        )
    } else if bay <= -1 {
        combine(&waves.growing, &mul2_v(&pow2(&waves.step_left, -bay), &cg))
    } else {
        let y0 = combine(&waves.growing, &cg);
        if offset < load {
            return first_row(&cell.field(offset), &y0);
        }
        let mut past = mul_v(&before, &y0);
        past[3] += cell.load;
        if offset == load {
            return past[0];
        }
        return first_row(&cell.field(offset - load), &past);
    };
    first_row(&cell.field(offset), &state)
}

/// Positions closer than this (relative to the sleeper spacing) stand at the
/// same place in their bays for [`receptance_pairs`]: one shift of 1e-12 L
/// changes a receptance by far less than its rounding in the bay solve.
const SAME_OFFSET: f64 = 1e-12;

/// Where the points of [`receptance_pairs`] stand: for each point its bay
/// and the index of its offset in `offsets` (the distinct offsets, those
/// within [`SAME_OFFSET`] L of an earlier one merged into it; an offset
/// that close to L is 0 in the next bay).
struct Stations {
    bays: Vec<i64>,
    at: Vec<usize>,
    offsets: Vec<f64>,
}

impl Stations {
    fn new(points: &[f64], spacing: f64) -> Stations {
        let tol = SAME_OFFSET * spacing;
        let mut st = Stations {
            bays: Vec::with_capacity(points.len()),
            at: Vec::with_capacity(points.len()),
            offsets: Vec::new(),
        };
        for &x in points {
            let (mut bay, mut offset) = locate(x, spacing);
            if offset >= spacing - tol {
                bay += 1;
                offset = 0.0;
            }
            let at = match st.offsets.iter().position(|o| (o - offset).abs() <= tol) {
                Some(i) => i,
                None => {
                    st.offsets.push(offset);
                    st.offsets.len() - 1
                }
            };
            st.bays.push(bay);
            st.at.push(at);
        }
        st
    }
}

/// The receptances (m/N) at points[r] for a unit force at points[l], for
/// every (r, l) of `pairs` (indices into `points`, absolute positions along
/// the rail, m), on the rail of [`receptance`] at `omega` (rad/s), written
/// to `out`: the same solution (eq (T8)-(T12)) with the frequency's work
/// shared: one bay and its Floquet waves, the field matrices once per
/// distinct offset in the bay, one 4x4 solve per distinct load offset. Each
/// value is [`receptance`]'s at (load offset, distance) to rounding, the
/// offsets merged within [`SAME_OFFSET`] L.
pub(super) fn receptance_pairs(
    beam: &Beam,
    seat: C,
    spacing: f64,
    omega: f64,
    points: &[f64],
    pairs: &[(usize, usize)],
    out: &mut Vec<C>,
) {
    out.clear();
    let cell = Cell::new(beam, seat, spacing, omega);
    let st = Stations::new(points, spacing);
    // The lengths exp(A x) is needed for: every offset, then L - offset
    // where it differs from the offset itself.
    let mut lengths = st.offsets.clone();
    let mirror: Vec<Option<usize>> = st
        .offsets
        .iter()
        .map(|&o| {
            (2.0 * o != spacing).then(|| {
                lengths.push(spacing - o);
                lengths.len() - 1
            })
        })
        .collect();
    let fields = cell.fields(&lengths);
    let before: Vec<M4> = fields[..st.offsets.len()].to_vec();
    let after: Vec<M4> = (0..st.offsets.len())
        .map(|k| mirror[k].map_or(before[k], |i| fields[i]))
        .collect();
    let Some(&(_, first_load)) = pairs.first() else {
        return;
    };
    let k0 = st.at[first_load];
    let bay = if st.offsets[k0] == 0.0 {
        after[k0]
    } else {
        mul(&after[k0], &before[k0])
    };
    let waves = Waves::of_transfer(cell.supported(&bay));
    let mut loads: Vec<Option<([C; 2], [C; 2])>> = vec![None; st.offsets.len()];
    for &(r, l) in pairs {
        let kl = st.at[l];
        let (cd, cg) =
            *loads[kl].get_or_insert_with(|| load_coefficients(&cell, &waves, &after[kl]));
        let kr = st.at[r];
        let n = st.bays[r] - st.bays[l];
        let value = if n >= 1 {
            let state = combine(
                &waves.decaying,
                &mul2_v(&pow2(&waves.step_right, n - 1), &cd),
            );
            first_row(&before[kr], &state)
        } else if n <= -1 {
            let state = combine(&waves.growing, &mul2_v(&pow2(&waves.step_left, -n), &cg));
            first_row(&before[kr], &state)
        } else {
            let (load, offset) = (st.offsets[kl], st.offsets[kr]);
            in_load_bay(&cell, &waves, &cg, &before[kl], load, offset, &before[kr])
        };
        out.push(value);
    }
}

/// The coefficients (decaying, growing) of the solution of a unit load at
/// the offset whose field to the bay's end is `after` (eq (T11): y1 =
/// T y0 + P E(L - x0) j, y1 decaying, y0 growing).
fn load_coefficients(cell: &Cell, waves: &Waves, after: &M4) -> ([C; 2], [C; 2]) {
    let jump = [ZERO, ZERO, ZERO, cell.load];
    let rhs = mul_v(&cell.supported(after), &jump);
    let tg = [
        mul_v(&waves.transfer, &waves.growing[0]),
        mul_v(&waves.transfer, &waves.growing[1]),
    ];
    let mut m = [[ZERO; 4]; 4];
    for i in 0..4 {
        m[i] = [
            waves.decaying[0][i],
            waves.decaying[1][i],
            -tg[0][i],
            -tg[1][i],
        ];
    }
    let c = solve4(m, rhs);
    ([c[0], c[1]], [c[2], c[3]])
}

/// The displacement at the offset `offset` of the load's own bay (the load
/// at `load`, `before` its field from the bay's start, `cg` its growing
/// coefficients; `field_at` the field from the bay's start to `offset`):
/// the growing solution before the load, past it the load's jump added.
fn in_load_bay(
    cell: &Cell,
    waves: &Waves,
    cg: &[C; 2],
    before: &M4,
    load: f64,
    offset: f64,
    field_at: &M4,
) -> C {
    let y0 = combine(&waves.growing, cg);
    if offset < load {
        return first_row(field_at, &y0);
    }
    let mut past = mul_v(before, &y0);
    past[3] += cell.load;
    if offset == load {
        return past[0];
    }
    first_row(&cell.field(offset - load), &past)
}

/// The decay rate of the least-decaying Floquet wave, dB/m:
/// -20 log10 |mu| / L (eq (T12)).
pub(super) fn decay_db_per_m(beam: &Beam, seat: C, spacing: f64, omega: f64) -> f64 {
    let cell = Cell::new(beam, seat, spacing, omega);
    let waves = Waves::new(&cell);
    let largest = waves.multipliers[0].norm().max(waves.multipliers[1].norm());
    -20.0 * largest.log10() / spacing
}

/// The bay index n = floor(x / L) and the offset x - n L in [0, L).
fn locate(x: f64, spacing: f64) -> (i64, f64) {
    let n = (x / spacing).floor();
    let offset = (x - n * spacing).clamp(0.0, spacing);
    (n as i64, offset)
}

/// The two Floquet multipliers with |mu| <= 1 of a bay transfer matrix with
/// reciprocal spectrum: with s = mu + 1/mu, s^2 - t1 s + (t2 - 2) = 0, where
/// t1 = trace T and t2 the sum of its principal 2x2 minors (eq (T10)).
fn decaying_multipliers(t: &M4) -> [C; 2] {
    let t1 = t[0][0] + t[1][1] + t[2][2] + t[3][3];
    let mut t2 = ZERO;
    for i in 0..4 {
        for j in i + 1..4 {
            t2 += t[i][i] * t[j][j] - t[i][j] * t[j][i];
        }
    }
    let [s1, s2] = quadratic_roots(-t1, t2 - 2.0);
    [small_multiplier(s1), small_multiplier(s2)]
}

/// The roots of x^2 + b x + c = 0, by the stable formula.
fn quadratic_roots(b: C, c: C) -> [C; 2] {
    let root = (b * b - 4.0 * c).sqrt();
    let q = if (b.conj() * root).re >= 0.0 {
        -(b + root) / 2.0
    } else {
        -(b - root) / 2.0
    };
    if q == ZERO { [ZERO, ZERO] } else { [q, c / q] }
}

/// The root of mu^2 - s mu + 1 = 0 with |mu| <= 1: 1 / (the larger root).
fn small_multiplier(s: C) -> C {
    let [a, b] = quadratic_roots(-s, ONE);
    let big = if a.norm_sqr() >= b.norm_sqr() { a } else { b };
    ONE / big
}

/// (T - m0 I)(T - m1 I): zero on the eigenvectors of m0 and m1, so its
/// range is the invariant subspace of the other two multipliers.
fn annihilator(t: &M4, mu: [C; 2]) -> M4 {
    let mut a = *t;
    let mut b = *t;
    for i in 0..4 {
        a[i][i] -= mu[0];
        b[i][i] -= mu[1];
    }
    mul(&a, &b)
}

/// An orthonormal basis of the (rank-2) column space of `m`: the largest
/// column, then the largest remainder after projecting it out (twice, for
/// orthogonality to rounding).
fn range2(m: &M4) -> [V4; 2] {
    let cols: [V4; 4] = std::array::from_fn(|j| [m[0][j], m[1][j], m[2][j], m[3][j]]);
    let first = normalized(
        *cols
            .iter()
            .max_by(|a, b| norm(a).total_cmp(&norm(b)))
            .unwrap_or(&cols[0]),
    );
    let rest: [V4; 4] = cols.map(|c| project_out(&project_out(&c, &first), &first));
    let second = *rest
        .iter()
        .max_by(|a, b| norm(a).total_cmp(&norm(b)))
        .unwrap_or(&rest[0]);
    [first, normalized(project_out(&second, &first))]
}

/// V^H T V for an orthonormal pair V spanning an invariant subspace of T.
fn restrict(t: &M4, v: &[V4; 2]) -> M2 {
    let tv = [mul_v(t, &v[0]), mul_v(t, &v[1])];
    let mut out = [[ZERO; 2]; 2];
    for (i, vi) in v.iter().enumerate() {
        for (j, tvj) in tv.iter().enumerate() {
            out[i][j] = dot(vi, tvj);
        }
    }
    out
}

/// y = c0 v0 + c1 v1.
fn combine(v: &[V4; 2], c: &[C; 2]) -> V4 {
    let mut y = [ZERO; 4];
    for i in 0..4 {
        y[i] = v[0][i] * c[0] + v[1][i] * c[1];
    }
    y
}

/// The displacement, the first entry of m y.
fn first_row(m: &M4, y: &V4) -> C {
    (0..4).map(|j| m[0][j] * y[j]).sum()
}

fn norm(v: &V4) -> f64 {
    v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt()
}

fn normalized(v: V4) -> V4 {
    let n = norm(&v);
    if n == 0.0 { v } else { v.map(|x| x / n) }
}

/// u^H v.
fn dot(u: &V4, v: &V4) -> C {
    (0..4).map(|i| u[i].conj() * v[i]).sum()
}

fn project_out(v: &V4, unit: &V4) -> V4 {
    let p = dot(unit, v);
    let mut out = *v;
    for i in 0..4 {
        out[i] -= p * unit[i];
    }
    out
}

fn scale(m: &M4, x: f64) -> M4 {
    m.map(|row| row.map(|e| e * x))
}

fn mul(a: &M4, b: &M4) -> M4 {
    let mut out = [[ZERO; 4]; 4];
    for i in 0..4 {
        for k in 0..4 {
            let aik = a[i][k];
            for j in 0..4 {
                out[i][j] += aik * b[k][j];
            }
        }
    }
    out
}

fn mul_v(a: &M4, v: &V4) -> V4 {
    let mut out = [ZERO; 4];
    for i in 0..4 {
        out[i] = (0..4).map(|j| a[i][j] * v[j]).sum();
    }
    out
}

fn norm1(m: &M4) -> f64 {
    (0..4)
        .map(|j| (0..4).map(|i| m[i][j].norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The 1-norm with |z| replaced by |Re z| + |Im z|.
fn norm1_l1(m: &M4) -> f64 {
    (0..4)
        .map(|j| (0..4).map(|i| m[i][j].l1_norm()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// The matrix exponential by scaling and squaring of a Taylor series: the
/// matrix is halved until its 1-norm is below 1/2, the series summed until
/// a term falls below 1e-17 of the sum, and the result squared back.
fn expm(m: &M4) -> M4 {
    let n = norm1(m);
    let squarings = if n > 0.5 {
        (n / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let b = scale(m, 0.5f64.powi(squarings));
    let mut sum = [[ZERO; 4]; 4];
    let mut term = [[ZERO; 4]; 4];
    for i in 0..4 {
        sum[i][i] = ONE;
        term[i][i] = ONE;
    }
    for k in 1..40 {
        term = scale(&mul(&term, &b), 1.0 / k as f64);
        for i in 0..4 {
            for j in 0..4 {
                sum[i][j] += term[i][j];
            }
        }
        // The stopping test in the cheaper norm max_j sum_i (|Re| + |Im|),
        // within a factor sqrt 2 of the 1-norm (no hypot per entry).
        if norm1_l1(&term) <= 1e-17 * norm1_l1(&sum) {
            break;
        }
    }
    for _ in 0..squarings {
        sum = mul(&sum, &sum);
    }
    sum
}

/// Solves m x = rhs by Gaussian elimination with partial pivoting.
fn solve4(mut m: M4, mut rhs: V4) -> V4 {
    for k in 0..4 {
        let p = (k..4)
            .max_by(|&a, &b| m[a][k].norm_sqr().total_cmp(&m[b][k].norm_sqr()))
            .unwrap_or(k);
        m.swap(k, p);
        rhs.swap(k, p);
        let (pivot_row, pivot_rhs) = (m[k], rhs[k]);
        for i in k + 1..4 {
            let f = m[i][k] / pivot_row[k];
            for (e, p) in m[i].iter_mut().zip(&pivot_row).skip(k) {
                *e -= f * p;
            }
            rhs[i] -= f * pivot_rhs;
        }
    }
    let mut x = [ZERO; 4];
    for k in (0..4).rev() {
        let s: C = (k + 1..4).map(|j| m[k][j] * x[j]).sum();
        x[k] = (rhs[k] - s) / m[k][k];
    }
    x
}

fn mul2(a: &M2, b: &M2) -> M2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

fn mul2_v(a: &M2, v: &[C; 2]) -> [C; 2] {
    [
        a[0][0] * v[0] + a[0][1] * v[1],
        a[1][0] * v[0] + a[1][1] * v[1],
    ]
}

fn inverse2(a: &M2) -> M2 {
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    [
        [a[1][1] / det, -a[0][1] / det],
        [-a[1][0] / det, a[0][0] / det],
    ]
}

/// a^n by repeated squaring, n >= 0.
fn pow2(a: &M2, mut n: i64) -> M2 {
    let mut result = [[ONE, ZERO], [ZERO, ONE]];
    let mut base = *a;
    while n > 0 {
        if n & 1 == 1 {
            result = mul2(&result, &base);
        }
        base = mul2(&base, &base);
        n >>= 1;
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expm_of_a_rotation_generator_is_the_rotation() {
        // exp([[0, -t], [t, 0]]) = [[cos t, -sin t], [sin t, cos t]], t = 7.
        let mut m = [[ZERO; 4]; 4];
        m[0][1] = C::new(-7.0, 0.0);
        m[1][0] = C::new(7.0, 0.0);
        let e = expm(&m);
        assert!((e[0][0] - C::new(7f64.cos(), 0.0)).norm() < 1e-13);
        assert!((e[1][0] - C::new(7f64.sin(), 0.0)).norm() < 1e-13);
        assert!((e[2][2] - ONE).norm() < 1e-15);
    }
}
