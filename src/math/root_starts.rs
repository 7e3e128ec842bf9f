//! What the certified finder ([`super::roots`]) starts from and refines: the balanced companion
//! matrix's eigenvalues (faer), Newton-polygon starting points and the Aberth–Ehrlich iteration,
//! with the modulus helpers they share.

use crate::math::wpoly::SparsePoly;
use num_complex::Complex64;

type C = Complex64;

/// `|z|` without `hypot` where the square neither overflows nor underflows (then it is within
/// an ulp of `z.norm()`); for tests and flags only, never for a reported number.
#[inline]
pub(crate) fn modulus(z: C) -> f64 {
    let m = z.norm_sqr();
    if m.is_normal() && m < f64::MAX {
        m.sqrt()
    } else {
        z.norm()
    }
}

/// `|z| <= r`, compared on squares where they are representable (a tie within rounding can go
/// either way, as it can with `hypot`).
#[inline]
pub(crate) fn within(z: C, r: f64) -> bool {
    let (m, rr) = (z.norm_sqr(), r * r);
    if m.is_normal() && rr.is_normal() && m < f64::MAX && rr < f64::MAX {
        m <= rr
    } else {
        z.norm() <= r
    }
}

/// Aberth–Ehrlich iteration (Gauss–Seidel form) in place.
pub(crate) fn aberth(p: &SparsePoly, roots: &mut [C], max_iter: usize) {
    let n = roots.len();
    let kappa = p.rounding_factor();
    for _ in 0..max_iter {
        let mut moved = false;
        for i in 0..n {
            let ev = p.evaluate(roots[i]);
            if within(ev.value, kappa * ev.abs_sum) {
                continue;
            }
            let newton = ev.value / ev.derivative;
            let zi = roots[i];
            let mut sum = C::new(0.0, 0.0);
            for (j, &zj) in roots.iter().enumerate() {
                if j != i {
                    sum += (zi - zj).inv();
                }
            }
            let step = newton / (C::new(1.0, 0.0) - newton * sum);
            if step.re.is_finite() && step.im.is_finite() {
                roots[i] = zi - step;
                if !within(step, 4.0 * f64::EPSILON * modulus(zi)) {
                    moved = true;
                }
            }
        }
        if !moved {
            break;
        }
    }
}

/// Starting points from the upper convex hull of `(k, log|a_k|)` with `im >= 0` (the
/// polynomial is real: the rest are their conjugates; real ones have `im` exactly 0). Each hull
/// edge `(i, j)` gives the roots of the two-term polynomial `a_i w^i + a_j w^j` on a circle.
pub(crate) fn upper_newton_polygon_starts(p: &SparsePoly, out: &mut Vec<C>) {
    out.clear();
    let pts: Vec<(f64, f64, f64)> = p
        .terms()
        .map(|(e, c)| (e as f64, c.abs().ln(), c))
        .collect();
    // Upper hull by monotone chain (points already sorted by exponent).
    let mut hull: Vec<usize> = Vec::with_capacity(pts.len());
    for k in 0..pts.len() {
        while hull.len() >= 2 {
            let (a, b) = (pts[hull[hull.len() - 2]], pts[hull[hull.len() - 1]]);
            let cross = (b.0 - a.0) * (pts[k].1 - a.1) - (b.1 - a.1) * (pts[k].0 - a.0);
            if cross >= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(k);
    }
    for w in hull.windows(2) {
        let (i, j) = (pts[w[0]], pts[w[1]]);
        let d = (j.0 - i.0) as usize;
        let radius = ((i.1 - j.1) / d as f64).exp();
        let base = -i.2 / j.2; // w^d = base
                               // Angles (phase0 + 2 pi k) / d in [0, pi]: phase0 = 0 (base > 0) or pi (base < 0).
                               // As multiples of pi/d: 2k or 2k + 1, up to d.
        let odd = base < 0.0;
        // Successive angles differ by 2 pi / d: rotate instead of calling sin/cos per start.
        let step = C::from_polar(1.0, 2.0 * std::f64::consts::PI / d as f64);
        let mut z = C::from_polar(
            radius,
            if odd {
                std::f64::consts::PI / d as f64
            } else {
                0.0
            },
        );
        let mut j = odd as usize;
        while j <= d {
            if j == 0 {
                out.push(C::new(radius, 0.0));
            } else if j == d {
                out.push(C::new(-radius, 0.0));
            } else {
                out.push(z);
            }
            z *= step;
            j += 2;
        }
    }
}

/// Eigenvalues of the balanced companion matrix of `p` (monic-normalised) with faer.
pub(crate) fn companion_eigenvalues(p: &SparsePoly) -> Vec<C> {
    let dense = p.to_dense();
    let n = dense.len() - 1;
    if n == 1 {
        return vec![C::new(-dense[0] / dense[1], 0.0)];
    }
    let lead = dense[n];
    let mut a = vec![0.0; n * n]; // row-major
    for j in 0..n {
        a[j] = -dense[n - 1 - j] / lead;
    }
    for i in 1..n {
        a[i * n + i - 1] = 1.0;
    }
    balance(&mut a, n);
    let m = faer::Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j]);
    // Sequential on purpose: at these sizes faer's threads only cost, and sweeps parallelise
    // over parameter points instead (parallelism passed explicitly, not taken from a global).
    use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
    let par = faer::Par::Seq;
    let mut s_re = faer::diag::Diag::<f64>::zeros(n);
    let mut s_im = faer::diag::Diag::<f64>::zeros(n);
    let mut buf = faer::dyn_stack::MemBuffer::new(evd_scratch::<f64>(
        n,
        ComputeEigenvectors::No,
        ComputeEigenvectors::No,
        par,
        Default::default(),
    ));
    let stack = faer::dyn_stack::MemStack::new(&mut buf);
    match evd_real(
        m.as_ref(),
        s_re.as_mut(),
        s_im.as_mut(),
        None,
        None,
        par,
        stack,
        Default::default(),
    ) {
        Ok(()) => s_re
            .column_vector()
            .iter()
            .zip(s_im.column_vector().iter())
            .map(|(&re, &im)| C::new(re, im))
            .collect(),
        Err(_) => vec![C::new(f64::NAN, f64::NAN); n],
    }
}

/// Parlett–Reinsch balancing (EISPACK `balanc`, radix 2, no permutations), in place.
pub(crate) fn balance(a: &mut [f64], n: usize) {
    const RADIX: f64 = 2.0;
    let mut converged = false;
    let mut sweeps = 0;
    while !converged && sweeps < 100 {
        converged = true;
        sweeps += 1;
        for i in 0..n {
            let mut c = 0.0;
            let mut r = 0.0;
            for j in 0..n {
                if j != i {
                    c += a[j * n + i].abs();
                    r += a[i * n + j].abs();
                }
            }
            if c == 0.0 || r == 0.0 {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let mut g = r / RADIX;
            while c < g {
                f *= RADIX;
                c *= RADIX * RADIX;
            }
            g = r * RADIX;
            while c >= g {
                f /= RADIX;
                c /= RADIX * RADIX;
            }
            if (c + r) / f < 0.95 * s {
                converged = false;
                let ginv = 1.0 / f;
                for j in 0..n {
                    a[i * n + j] *= ginv;
                    a[j * n + i] *= f;
                }
            }
        }
    }
}
