//! Certified roots of sparse polynomials.
//!
//! Two root finders share one certificate:
//! - [`Method::Companion`]: eigenvalues of the balanced companion matrix with faer (the reference);
//! - [`Method::Sparse`]: Newton-polygon starting points refined by Halley's method on the sparse
//!   polynomial; roots lost on the way (two starts on one root, real starts where a complex pair
//!   is) searched again one by one with the found ones deflated; Aberth–Ehrlich on all roots
//!   if that does not certify either (the fast path for sweeps).
//!
//! Both work on the *scaled* polynomial `P(c y)` with `c` a power of two (exact scaling) near
//! the geometric mean of the root moduli, and both polish on the original sparse coefficients.
//!
//! **Certificate.** For an approximation `z` of a root of a degree-`n` polynomial, the disc
//! `|x - z| <= n |P(z)| / |P'(z)|` contains at least one root (from `P'/P = sum 1/(z - x_k)`).
//! Rounding is accounted for: `|P(z)|` is replaced by `|P~(z)| + E` and `|P'(z)|` by
//! `|P~'(z)| - E'` with `E = kappa u sum mag_k |z|^k` ([`SparsePoly::rounding_factor`]). When all
//! `n` discs are pairwise disjoint, each holds exactly one root: the whole root set is certified.

pub(crate) use super::root_starts::modulus;
use super::root_starts::{aberth, companion_eigenvalues, upper_newton_polygon_starts, within};
use crate::math::wpoly::SparsePoly;
use num_complex::Complex64;

type C = Complex64;

/// Which root finder to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Companion-matrix eigenvalues with faer (balanced), Newton-polished.
    Companion,
    /// Newton-polygon starts + Newton + Aberth on the sparse polynomial.
    Sparse,
    /// No roots: a count by the argument principle (a loop with delay, a quasi-polynomial).
    /// [`RootFinder::roots`] treats it as [`Method::Companion`].
    ArgumentPrinciple,
}

/// Roots of a polynomial with nonzero constant term, with inclusion radii.
#[derive(Debug, Clone, PartialEq)]
pub struct RootSet {
    /// Root approximations.
    pub roots: Vec<C>,
    /// Inclusion radius of each root (`f64::INFINITY` when no bound could be proven).
    pub radii: Vec<f64>,
    /// True when all discs are pairwise disjoint: each holds exactly one root.
    pub certified: bool,
    /// Clusters of overlapping discs certified as a whole: `(centre, radius, roots inside)`, the
    /// count proven by the argument principle on the circle. Their members' radii are widened to
    /// `radius + |z_i - centre|`, so each member's disc contains the whole cluster.
    pub clusters: Vec<(C, f64, u32)>,
    /// The method that produced the roots.
    pub method: Method,
}

/// A root finder that keeps its buffers between calls (for sweeps).
#[derive(Debug, Clone)]
pub struct RootFinder {
    scaled: SparsePoly,
    set: RootSet,
    starts: Vec<C>,
    order: Vec<usize>,
    /// The Halley iterates, kept for Aberth while a recovery is tried.
    kept: Vec<C>,
    /// Did the Halley iteration from each start converge?
    converged: Vec<bool>,
}

impl Default for RootFinder {
    fn default() -> Self {
        RootFinder {
            scaled: SparsePoly::default(),
            set: RootSet {
                roots: vec![],
                radii: vec![],
                certified: true,
                clusters: vec![],
                method: Method::Sparse,
            },
            starts: vec![],
            order: vec![],
            kept: vec![],
            converged: vec![],
        }
    }
}

/// Choose `c = 2^k` near `(|a_0| / |a_n|)^(1/n)`, and return `P(c y)` (exact: powers of two).
pub fn scale_polynomial(p: &SparsePoly) -> (f64, SparsePoly) {
    let mut out = SparsePoly::default();
    let c = scale_polynomial_into(p, &mut out);
    (c, out)
}

/// Like [`scale_polynomial`], writing into `out`; returns `c`.
pub(crate) fn scale_polynomial_into(p: &SparsePoly, out: &mut SparsePoly) -> f64 {
    out.clear();
    if p.degree() == 0 {
        for ((e, c), &m) in p.terms().zip(p.magnitudes()) {
            out.push_term(e, c, m);
        }
        return 1.0;
    }
    let (log2c, norm) = scaling_of(p);
    apply_scaling(p, log2c, norm, out);
    ldexp(1.0, log2c)
}

/// The scaling [`scale_polynomial`] uses (degree >= 1): `c = 2^log2c` and the normalisation
/// `2^norm` that brings the largest scaled coefficient to ~1.
pub(crate) fn scaling_of(p: &SparsePoly) -> (i32, i32) {
    let n = p.degree();
    let coefs = p.coefficients();
    let (a0, an) = (coefs[0].abs(), coefs[coefs.len() - 1].abs());
    let log2c = ((a0.log2() - an.log2()) / n as f64).round();
    let log2c = log2c.clamp(-900.0, 900.0) as i32;
    // Normalise the largest scaled coefficient to ~1 (again a power of two).
    let mut max_log2 = f64::NEG_INFINITY;
    for (e, c) in p.terms() {
        max_log2 = max_log2.max(c.abs().log2() + e as f64 * log2c as f64);
    }
    (log2c, -(max_log2.round() as i32))
}

/// `2^norm P(2^log2c y)` into `out` (exact: powers of two).
pub(crate) fn apply_scaling(p: &SparsePoly, log2c: i32, norm: i32, out: &mut SparsePoly) {
    out.clear();
    for ((e, c), &m) in p.terms().zip(p.magnitudes()) {
        let k = e as i32 * log2c + norm;
        out.push_term(e, ldexp(c, k), ldexp(m, k));
    }
}

/// `x * 2^k` without intermediate overflow for moderate `k`.
pub(crate) fn ldexp(x: f64, k: i32) -> f64 {
    let mut x = x;
    let mut k = k;
    while k > 1000 {
        x *= 2f64.powi(1000);
        k -= 1000;
    }
    while k < -1000 {
        x *= 2f64.powi(-1000);
        k += 1000;
    }
    x * 2f64.powi(k)
}

/// Inclusion radius `n (|P| + E) / (|P'| - E')` at `z`, with the rounding factor `kappa` of `P`
/// ([`SparsePoly::rounding_factor`]) computed once by the caller.
fn inclusion_radius_with(p: &SparsePoly, z: C, kappa: f64) -> f64 {
    let n = p.degree() as f64;
    let ev = p.evaluate(z);
    let num = ev.value.norm() + kappa * ev.abs_sum;
    let den = ev.derivative.norm() - kappa * ev.abs_sum_derivative;
    if !(num.is_finite() && den.is_finite()) || den <= 0.0 {
        return f64::INFINITY;
    }
    n * num / den
}

impl RootFinder {
    /// A new finder with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// All roots of `p` (nonzero constant term required) by the given method.
    ///
    /// [`Method::Sparse`] falls back to [`Method::Companion`] when it cannot certify its roots;
    /// the returned [`RootSet::method`] says which one produced them. The set lives in the
    /// finder's buffers until the next call.
    pub fn roots(&mut self, p: &SparsePoly, method: Method) -> &RootSet {
        assert!(p.low_degree() == 0, "divide out w = 0 roots first");
        let n = p.degree() as usize;
        self.set.roots.clear();
        self.set.radii.clear();
        self.set.certified = true;
        self.set.method = method;
        if n == 0 {
            return &self.set;
        }
        let c = scale_polynomial_into(p, &mut self.scaled);
        if method == Method::Sparse && self.sparse(c) {
            return &self.set;
        }
        let scaled = &self.scaled;
        self.set.roots = companion_eigenvalues(scaled)
            .into_iter()
            .map(|z| polish(scaled, z, 4))
            .collect();
        self.set.method = Method::Companion;
        self.certify(c, None, true);
        &self.set
    }

    /// Compute radii of `set.roots` (in the scaled variable), check disjointness, then unscale.
    /// `conjugate_pairs`: the roots are `[real..., complex (im > 0)..., their conjugates...]`
    /// with this many complex ones, so each conjugate reuses its partner's radius.
    fn certify(&mut self, c: f64, conjugate_pairs: Option<usize>, allow_clusters: bool) {
        let n = self.set.roots.len();
        let kappa = self.scaled.rounding_factor();
        self.set.radii.clear();
        match conjugate_pairs {
            Some(m) => {
                let first_conj = n - m;
                for k in 0..first_conj {
                    let r = inclusion_radius_with(&self.scaled, self.set.roots[k], kappa);
                    self.set.radii.push(r);
                }
                for k in first_conj..n {
                    let r = self.set.radii[k - m];
                    self.set.radii.push(r);
                }
            }
            None => {
                for k in 0..n {
                    let r = inclusion_radius_with(&self.scaled, self.set.roots[k], kappa);
                    self.set.radii.push(r);
                }
            }
        }
        self.set.clusters.clear();
        self.set.certified = disjoint(&self.set.roots, &self.set.radii, &mut self.order);
        if !self.set.certified && allow_clusters {
            self.set.certified = certify_clusters(
                &self.scaled,
                &self.set.roots,
                &mut self.set.radii,
                &mut self.set.clusters,
            );
            for cl in self.set.clusters.iter_mut() {
                cl.0 *= c;
                cl.1 *= c;
            }
        }
        for z in self.set.roots.iter_mut() {
            *z *= c;
        }
        for r in self.set.radii.iter_mut() {
            *r *= c;
        }
    }

    /// The fast path: `true` when it produced a certified root set.
    fn sparse(&mut self, c: f64) -> bool {
        const CONVERGED: f64 = 1e-6;
        let n = self.scaled.degree() as usize;
        upper_newton_polygon_starts(&self.scaled, &mut self.starts);
        // Real starts first (imaginary part exactly 0), then the upper half plane.
        let roots = &mut self.set.roots;
        roots.clear();
        self.converged.clear();
        let mut complex = 0usize;
        for &z0 in &self.starts {
            if z0.im == 0.0 {
                let mut x = z0.re;
                let mut converged = false;
                for _ in 0..60 {
                    let step = self.scaled.halley_correction_real(x);
                    if !step.is_finite() {
                        break; // leave it to the certificate (and Aberth)
                    }
                    x -= step;
                    // Cubic convergence: after a step of 1e-6 relative the error is at rounding
                    // level (and the inclusion radius, computed honestly, says so either way).
                    if step.abs() <= CONVERGED * x.abs() {
                        converged = true;
                        break;
                    }
                }
                roots.push(C::new(x, 0.0));
                self.converged.push(converged);
            }
        }
        for &z0 in &self.starts {
            if z0.im != 0.0 {
                let mut z = z0;
                let mut converged = false;
                for _ in 0..60 {
                    let step = self.scaled.halley_correction(z);
                    if !(step.re.is_finite() && step.im.is_finite()) {
                        break; // leave it to the certificate (and Aberth)
                    }
                    z -= step;
                    if step.norm_sqr() <= CONVERGED * CONVERGED * z.norm_sqr() {
                        converged = true;
                        break;
                    }
                }
                roots.push(z);
                self.converged.push(converged);
                complex += 1;
            }
        }
        if roots.len() + complex != n {
            return false;
        }
        // The fast path accepts only a fully separated root set; clusters go to the reference.
        if self.certify_pairs(c, complex) {
            return true;
        }
        // Lost roots (two starts on one root, a pair where real starts sat): search them again
        // with the others deflated; the Halley iterates stay as they were for Aberth otherwise.
        self.kept.clone_from(&self.set.roots);
        self.set.roots.truncate(n - complex);
        let (p, starts, converged) = (&self.scaled, &self.starts, &self.converged);
        if let Some(k) = recover_lost_roots(p, starts, converged, &mut self.set.roots, complex) {
            if self.certify_pairs(c, k) {
                return true;
            }
        }
        self.set.roots.clone_from(&self.kept);
        self.aberth_fallback(c)
    }

    /// Append the conjugates of the last `complex` roots, certify, and unscale by `c` if the
    /// discs are separated (`true`); left scaled otherwise.
    fn certify_pairs(&mut self, c: f64, complex: usize) -> bool {
        let roots = &mut self.set.roots;
        let first_complex = roots.len() - complex;
        for k in first_complex..first_complex + complex {
            let conj = roots[k].conj();
            roots.push(conj);
        }
        self.certify(1.0, Some(complex), false);
        if self.set.certified {
            for z in self.set.roots.iter_mut() {
                *z *= c;
            }
            for r in self.set.radii.iter_mut() {
                *r *= c;
            }
        }
        self.set.certified
    }

    /// When the Halley set does not certify and cannot be recovered: Aberth on all roots, which keeps
    /// approximations apart, started slightly off the axis so that it can find complex pairs.
    fn aberth_fallback(&mut self, c: f64) -> bool {
        separate_duplicates(&mut self.set.roots);
        let n_roots = self.set.roots.len().max(1) as f64;
        for (k, z) in self.set.roots.iter_mut().enumerate() {
            *z *= C::from_polar(1.0 + 1e-3, 0.05 + 0.1 * k as f64 / n_roots);
        }
        aberth(&self.scaled, &mut self.set.roots, 100);
        self.certify(c, None, false);
        self.set.certified
    }
}

/// Two approximations closer than this (relative) are taken for one root.
const SAME_ROOT: f64 = 1e-8;

/// Halley from the Newton polygon's starts can send two starts to one root, and real starts
/// cannot reach a complex pair that sits where the polygon predicted two real roots. `roots`
/// holds the real iterates (from the real starts, in order) then the complex ones; when two
/// agree (or one did not converge, flagged in `converged`) the later one is lost, and each lost root
/// is searched again with every root found so far deflated (the Ehrlich correction
/// `N / (1 - N sum 1/(z - r))`, `N = P/P'`, one root at a time), then polished by plain Halley:
/// two lost real starts seed a complex pair between them, a lost complex start restarts where it
/// began. Returns the number of complex (upper half-plane) roots, with `roots` rebuilt as
/// `[real..., complex...]`, or `None` (and `roots` untouched) when nothing was lost or the count
/// cannot be completed.
fn recover_lost_roots(
    p: &SparsePoly,
    starts: &[C],
    converged: &[bool],
    roots: &mut Vec<C>,
    complex: usize,
) -> Option<usize> {
    let n_real = roots.len() - complex;
    let real_starts = starts.iter().filter(|z| z.im == 0.0).map(|z| z.re);
    let complex_starts = starts.iter().filter(|z| z.im != 0.0);
    let mut reals: Vec<f64> = Vec::new();
    let mut lost_real: Vec<f64> = Vec::new();
    let real_iterates = roots[..n_real]
        .iter()
        .map(|z| z.re)
        .zip(&converged[..n_real]);
    for ((x, &ok), x0) in real_iterates.zip(real_starts) {
        let seen = reals.iter().any(|&r| (x - r).abs() <= SAME_ROOT * x.abs());
        if ok && x.is_finite() && !seen {
            reals.push(x);
        } else {
            lost_real.push(x0);
        }
    }
    let mut pairs: Vec<C> = Vec::new();
    let mut seeds: Vec<C> = Vec::new();
    let complex_iterates = roots[n_real..].iter().zip(&converged[n_real..]);
    for ((z, &ok), z0) in complex_iterates.zip(complex_starts) {
        if ok && is_new_pair(*z, &reals, &pairs) {
            pairs.push(if z.im < 0.0 { z.conj() } else { *z });
        } else {
            seeds.push(C::new(z0.re, z0.im.abs()));
        }
    }
    if lost_real.is_empty() && seeds.is_empty() {
        return None; // nothing lost: recovery cannot help
    }
    lost_real.sort_by(f64::total_cmp);
    for two in lost_real.chunks_exact(2) {
        let mid = 0.5 * (two[0] + two[1]);
        let half = (0.5 * (two[1] - two[0])).max(0.1 * mid.abs());
        seeds.push(C::new(mid, half));
    }
    let n = p.degree() as usize;
    let mut missing = n.checked_sub(reals.len() + 2 * pairs.len())?;
    for &seed in &seeds {
        if missing < 2 {
            break;
        }
        let z = deflated_root(p, seed, &reals, &pairs)?;
        if is_new_pair(z, &reals, &pairs) {
            pairs.push(if z.im < 0.0 { z.conj() } else { z });
            missing -= 2;
        }
    }
    if missing == 1 {
        let x0 = lost_real
            .last()
            .copied()
            .or_else(|| seeds.first().map(|z| z.re))?;
        let x = deflated_root(p, C::new(x0, 0.0), &reals, &pairs)?.re;
        if reals.iter().any(|&r| (x - r).abs() <= SAME_ROOT * x.abs()) {
            return None;
        }
        reals.push(x);
        missing = 0;
    }
    if missing != 0 {
        return None;
    }
    roots.clear();
    roots.extend(reals.iter().map(|&x| C::new(x, 0.0)));
    roots.extend(pairs.iter().copied());
    Some(pairs.len())
}

/// A finite, clearly complex approximation that is neither a known pair nor a real root.
fn is_new_pair(z: C, reals: &[f64], pairs: &[C]) -> bool {
    let z = if z.im < 0.0 { z.conj() } else { z };
    let tol = SAME_ROOT * modulus(z);
    z.re.is_finite()
        && z.im.is_finite()
        && z.im > tol
        && !pairs.iter().any(|&w| within(z - w, tol))
        && !reals.iter().any(|&r| within(z - r, tol))
}

/// One root from `z0` (real iterations if `z0` is real) with `reals` and the pairs `pairs` (and
/// their conjugates) deflated, polished by plain Halley; `None` if it does not converge.
fn deflated_root(p: &SparsePoly, z0: C, reals: &[f64], pairs: &[C]) -> Option<C> {
    const CONVERGED: f64 = 1e-6;
    let real = z0.im == 0.0;
    let mut z = z0;
    let mut converged = false;
    for _ in 0..100 {
        let ev = p.evaluate(z);
        let newton = ev.value / ev.derivative;
        let mut sum: C = reals.iter().map(|&r| (z - r).inv()).sum();
        for &w in pairs {
            sum += (z - w).inv() + (z - w.conj()).inv();
        }
        let mut step = newton / (1.0 - newton * sum);
        if real {
            step.im = 0.0;
        }
        if !(step.re.is_finite() && step.im.is_finite()) {
            return None;
        }
        z -= step;
        if within(step, CONVERGED * modulus(z)) {
            converged = true;
            break;
        }
    }
    if !converged {
        return None;
    }
    for _ in 0..60 {
        let step = if real {
            C::new(p.halley_correction_real(z.re), 0.0)
        } else {
            p.halley_correction(z)
        };
        if !(step.re.is_finite() && step.im.is_finite()) {
            return None;
        }
        z -= step;
        if within(step, CONVERGED * modulus(z)) {
            return Some(z);
        }
    }
    None
}

/// Largest cluster circle accepted, relative to the distance of its centre from 0.
pub(crate) const MAX_CLUSTER_RELATIVE_RADIUS: f64 = 1e-3;

/// Certify clusters of overlapping discs: for each connected component of `k >= 2` discs, a
/// circle around it must hold exactly `k` roots (argument principle, [`count_in_circle`]) and be
/// disjoint from every other disc and circle. Then, with the `n - (cluster members)` singleton
/// discs holding at least one root each, every region holds exactly its count. On success the
/// members' radii are widened to cover their circle and `true` is returned.
fn certify_clusters(
    p: &SparsePoly,
    roots: &[C],
    radii: &mut [f64],
    clusters: &mut Vec<(C, f64, u32)>,
) -> bool {
    let n = roots.len();
    if radii.iter().any(|r| !r.is_finite()) {
        return false;
    }
    // Union-find over overlapping pairs.
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], i: usize) -> usize {
        let mut i = i;
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if (roots[i] - roots[j]).norm() <= radii[i] + radii[j] {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j));
                parent[a] = b;
            }
        }
    }
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for i in 0..n {
        let r = find(&mut parent, i);
        members.entry(r).or_default().push(i);
    }
    // Regions: (centre, radius, members).
    let mut regions: Vec<(C, f64, Vec<usize>)> = Vec::new();
    for (_, m) in members {
        if m.len() == 1 {
            regions.push((roots[m[0]], radii[m[0]], m));
            continue;
        }
        let centre = m.iter().map(|&i| roots[i]).sum::<C>() / m.len() as f64;
        let r0 = m
            .iter()
            .map(|&i| (roots[i] - centre).norm() + radii[i])
            .fold(0.0, f64::max);
        let radius = 2.0 * r0;
        // A cluster must be tight (a multiple or nearly multiple root), not a cloud of poor
        // approximations: larger ones are left uncertified.
        if radius > MAX_CLUSTER_RELATIVE_RADIUS * centre.norm() {
            return false;
        }
        match count_in_circle(p, centre, radius) {
            Some(k) if k as usize == m.len() => regions.push((centre, radius, m)),
            _ => return false,
        }
    }
    for a in 0..regions.len() {
        for b in a + 1..regions.len() {
            if (regions[a].0 - regions[b].0).norm() <= regions[a].1 + regions[b].1 {
                return false;
            }
        }
    }
    for (centre, radius, m) in regions {
        if m.len() > 1 {
            for &i in &m {
                radii[i] = radius + (roots[i] - centre).norm();
            }
            clusters.push((centre, radius, m.len() as u32));
        }
    }
    true
}

/// The number of roots of `p` inside the circle `|z - centre| = radius`, by the argument
/// principle on the Taylor expansion `Q(u) = sum_j b_j u^j = P(centre + u)`.
///
/// The shift is computed in floating point; its error (and that of evaluating `Q`) is bounded by
/// `S = 8 (n + 2) u sum_j |b|_j R^j`, where `|b|_j` is the same shift applied to the coefficient
/// magnitudes and `|centre|`. A step from `u1` to `u2` on the circle is taken only when
/// `sum_j j |b_j| R^(j-1) |u2 - u1| + 2 S < |Q(u1)|`: then `Q` and `P` stay in a disc excluding 0
/// on that arc, so (Rouché) both wind alike and the summed principal arguments are exact.
/// Expanding about the centre keeps the step bound tight near clustered roots, where `P'` nearly
/// vanishes. `None` if a root is (within rounding) on the circle or the step budget runs out.
pub(crate) fn count_in_circle(p: &SparsePoly, centre: C, radius: f64) -> Option<u32> {
    if !(radius > 0.0 && radius.is_finite()) || p.is_empty() {
        return None;
    }
    let n = p.degree() as usize;
    let mut b: Vec<C> = vec![C::new(0.0, 0.0); n + 1];
    let mut bm: Vec<f64> = vec![0.0; n + 1];
    for ((e, c), &m) in p.terms().zip(p.magnitudes()) {
        b[e as usize] = C::new(c, 0.0);
        bm[e as usize] = m;
    }
    let cabs = centre.norm();
    for i in 0..n {
        for k in (i..n).rev() {
            let next = b[k + 1];
            b[k] += centre * next;
            bm[k] += cabs * bm[k + 1];
        }
    }
    let mut slack = 0.0;
    let mut lipschitz = 0.0;
    let mut rj = 1.0;
    for j in 0..=n {
        slack += bm[j] * rj;
        if j < n {
            lipschitz += (j + 1) as f64 * b[j + 1].norm() * rj;
        }
        rj *= radius;
    }
    let slack = 8.0 * (n as f64 + 2.0) * f64::EPSILON * slack;
    if !(slack.is_finite() && lipschitz.is_finite()) {
        return None;
    }
    let q_at = |t: f64| -> (C, C) {
        let u = C::from_polar(radius, t);
        let mut acc = C::new(0.0, 0.0);
        for coef in b.iter().rev() {
            acc = acc * u + coef;
        }
        (u, acc)
    };
    let two_pi = 2.0 * std::f64::consts::PI;
    let (mut u1, mut q1) = q_at(0.0);
    let mut t = 0.0;
    let mut h = two_pi / 64.0;
    let mut total = 0.0;
    let mut steps = 0;
    while t < two_pi {
        steps += 1;
        if steps > 1_000_000 || q1.norm() <= 2.0 * slack {
            return None;
        }
        let t2 = (t + h).min(two_pi);
        let (u2, q2) = q_at(t2);
        if lipschitz * (u2 - u1).norm() + 2.0 * slack < q1.norm() {
            total += (q2 / q1).arg();
            (t, u1, q1) = (t2, u2, q2);
            h = (h * 2.0).min(two_pi / 16.0);
        } else {
            h *= 0.5;
            if h < 1e-12 {
                return None;
            }
        }
    }
    let count = total / two_pi;
    let rounded = count.round();
    ((count - rounded).abs() < 1e-6 && rounded >= 0.0).then_some(rounded as u32)
}

/// Are the discs pairwise disjoint? Sweep over real parts: `O(n log n)` for small radii.
fn disjoint(roots: &[C], radii: &[f64], order: &mut Vec<usize>) -> bool {
    if radii.iter().any(|r| !r.is_finite()) {
        return false;
    }
    let rmax = radii.iter().cloned().fold(0.0, f64::max);
    order.clear();
    order.extend(0..roots.len());
    order.sort_unstable_by(|&a, &b| roots[a].re.total_cmp(&roots[b].re));
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if roots[j].re - roots[i].re > radii[i] + rmax {
                break;
            }
            if within(roots[i] - roots[j], radii[i] + radii[j]) {
                return false;
            }
        }
    }
    true
}

/// Newton steps while they reduce `|P|`.
fn polish(p: &SparsePoly, z: C, steps: usize) -> C {
    let mut z = z;
    let mut best = p.evaluate(z);
    for _ in 0..steps {
        if best.value.norm() == 0.0 {
            break;
        }
        let cand = z - best.value / best.derivative;
        let ev = p.evaluate(cand);
        // (NaN compares false: a non-finite candidate is rejected too.)
        let improved = ev.value.norm() < best.value.norm();
        if !improved {
            break;
        }
        z = cand;
        best = ev;
    }
    z
}

fn separate_duplicates(roots: &mut [C]) {
    for i in 0..roots.len() {
        for j in 0..i {
            if within(roots[i] - roots[j], 1e-10 * modulus(roots[i]).max(1e-300)) {
                roots[i] *= C::from_polar(1.0 + 1e-3, 1e-2);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn from_roots(roots: &[C]) -> SparsePoly {
        // Real polynomial from conjugate-closed roots.
        let mut coefs = vec![C::new(1.0, 0.0)];
        for &r in roots {
            let mut next = vec![C::new(0.0, 0.0); coefs.len() + 1];
            for (k, &c) in coefs.iter().enumerate() {
                next[k + 1] += c;
                next[k] -= c * r;
            }
            coefs = next;
        }
        SparsePoly::from_dense(&coefs.iter().map(|c| c.re).collect::<Vec<_>>())
    }

    /// An IFADRC polynomial of the 400 x 400 sweep (mu = 4/5, a0 = -10, scaled) where Halley from
    /// the Newton polygon sends the real starts -1.33 and -1.65 to the real roots 0.55 and 1.73
    /// (found already from other starts), while the truth has a complex pair at -1.487 +- 0.159i.
    fn two_starts_on_one_root() -> SparsePoly {
        SparsePoly::new([
            (0, 0.049585109292134937),
            (5, -0.9714692157831315),
            (9, 0.03125),
            (10, -0.23377174165830372),
            (14, 0.03125),
        ])
    }

    #[test]
    fn lost_roots_are_recovered_by_deflation() {
        let p = two_starts_on_one_root();
        let mut starts = Vec::new();
        upper_newton_polygon_starts(&p, &mut starts);
        // The Halley iterates (as `sparse` leaves them): reals in start order, then the complex.
        let mut roots = vec![
            C::new(0.5505546469391938, 0.0),
            C::new(0.5505546469391938, 0.0),
            C::new(1.7278821785390817, 0.0),
            C::new(1.7278821785390817, 0.0),
            C::new(0.1703606403212687, 0.5232893812666713),
            C::new(-0.4448061484289962, 0.3234106351931461),
            C::new(1.0201087674276446, 0.7726412897802493),
            C::new(-0.4810229465985714, 1.2286255828183845),
            C::new(0.0828591839190562, 1.6882399398661787),
        ];
        assert_eq!(starts.iter().filter(|z| z.im == 0.0).count(), 4);
        let converged = vec![true; roots.len()];
        let complex = recover_lost_roots(&p, &starts, &converged, &mut roots, 5).unwrap();
        assert_eq!((complex, roots.len()), (6, 8), "2 real roots and 6 pairs");
        // The lost pair, against numpy.roots on the same coefficients.
        let pair = C::new(-1.4867179093795415, 0.15919780782514417);
        assert!(roots.iter().any(|z| (z - pair).norm() < 1e-13), "{roots:?}");
        // Nothing lost: no recovery, the iterates untouched.
        let mut found = roots.clone();
        assert_eq!(
            recover_lost_roots(&p, &starts, &converged, &mut found, 6),
            None
        );
        assert_eq!(found, roots);
        // A start that did not converge is lost too.
        let mut flagged = roots.clone();
        let mut not_converged = vec![true; flagged.len()];
        not_converged[2] = false;
        assert!(recover_lost_roots(&p, &starts, &not_converged, &mut flagged, 6).is_none());
    }

    #[test]
    fn recovered_sets_certify_and_match_the_companion_roots() {
        let p = two_starts_on_one_root();
        let mut finder = RootFinder::new();
        let sparse = finder.roots(&p, Method::Sparse).clone();
        assert!(sparse.certified && sparse.method == Method::Sparse);
        let companion = RootFinder::new().roots(&p, Method::Companion).clone();
        assert!(companion.certified);
        for z in &companion.roots {
            let d = sparse
                .roots
                .iter()
                .map(|w| (w - z).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-13, "{z} missing from the sparse set (nearest {d:e})");
        }
    }

    #[test]
    fn known_roots_are_found_and_certified_by_both_methods() {
        let truth = [
            C::new(-1.0, 2.0),
            C::new(-1.0, -2.0),
            C::new(3.0, 0.0),
            C::new(0.5, 0.25),
            C::new(0.5, -0.25),
            C::new(-7.0, 0.0),
        ];
        let p = from_roots(&truth);
        let mut f = RootFinder::new();
        for m in [Method::Companion, Method::Sparse] {
            let set = f.roots(&p, m);
            assert!(set.certified, "{m:?}");
            assert_eq!(
                set.method, m,
                "the fast path must not need its fallback here"
            );
            for t in truth {
                let (k, d) = set
                    .roots
                    .iter()
                    .enumerate()
                    .map(|(k, z)| (k, (z - t).norm()))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                    .unwrap();
                assert!(
                    d <= set.radii[k],
                    "{m:?}: root {t} off by {d} > radius {}",
                    set.radii[k]
                );
                assert!(d < 1e-12 * t.norm().max(1.0));
            }
        }
    }

    #[test]
    fn double_root_is_certified_as_a_cluster() {
        let p = from_roots(&[C::new(2.0, 0.0), C::new(2.0, 0.0), C::new(-1.0, 0.0)]);
        let mut finder = RootFinder::new();
        let set = finder.roots(&p, Method::Companion);
        assert!(set.certified);
        assert_eq!(set.clusters.len(), 1);
        let (centre, radius, k) = set.clusters[0];
        assert_eq!(k, 2);
        assert!((centre - C::new(2.0, 0.0)).norm() <= radius && radius < 1e-5);
    }

    #[test]
    fn circle_counts_match_known_roots() {
        let p = from_roots(&[
            C::new(1.0, 1.0),
            C::new(1.0, -1.0),
            C::new(3.0, 0.0),
            C::new(-2.0, 0.0),
        ]);
        assert_eq!(count_in_circle(&p, C::new(0.0, 0.0), 2.5), Some(3));
        assert_eq!(count_in_circle(&p, C::new(0.0, 0.0), 1.0), Some(0));
        assert_eq!(count_in_circle(&p, C::new(3.0, 0.0), 0.5), Some(1));
        assert_eq!(count_in_circle(&p, C::new(0.0, 0.0), 10.0), Some(4));
        // A root on the circle: undecided, not a wrong count.
        assert_eq!(count_in_circle(&p, C::new(0.0, 0.0), 3.0), None);
    }

    #[test]
    fn balancing_preserves_eigenvalues_and_scales_is_exact() {
        let p = SparsePoly::new([(0, 1e-8), (3, 1e4), (7, 1.0)]);
        let (c, s) = scale_polynomial(&p);
        assert_eq!(c.log2().fract(), 0.0);
        let z = C::new(0.3, 0.2);
        let direct = p.eval(z * c);
        let via = s.eval(z);
        let ratio = direct / via;
        assert!((ratio - C::new(ratio.re, 0.0)).norm() < 1e-15 * ratio.norm());
    }
}
