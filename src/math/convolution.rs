//! Online (causal) convolution in `O(N log^2 N)`: divide and conquer with FFT products.
//!
//! A simulation step `n` needs `past_c(n) = sum_{k<n} x_c[k] kernel_c[n-k]` for each channel `c`
//! before it can produce the new inputs `x_c[n]`. The recursion over `[l, r)` first completes the
//! left half, then adds the left half's contribution to every output of the right half with one
//! FFT product, then recurses into the right half; every pair `k < n` meets at exactly one node.
//! Leaves (and small products) are computed directly. Cost: `O(N log^2 N)` per channel instead of
//! the `O(N^2)` of the direct sum; memory `O(N)`.
//!
//! **Reuse.** A node's product needs the spectrum of a leading segment of the kernel, the same
//! for every node of a level; the spectra are computed once per kernel and remembered across
//! runs with the same kernel (a design search simulates the same plant and the same
//! Grünwald–Letnikov weights for every candidate), and the FFT plans once per thread. Both give
//! the very numbers a fresh computation would (the same operations on the same inputs).

use rustfft::num_complex::Complex64 as C;
use rustfft::FftPlanner;
use std::cell::RefCell;
use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Mutex};

/// The spectra of one kernel's leading segments by `(segment length, FFT size)`.
type Spectra = HashMap<(usize, usize), Arc<Vec<C>>>;

/// Kernels whose spectra are remembered (the oldest dropped first), and the longest one.
const SPECTRA_ENTRIES: usize = 16;
const SPECTRA_SAMPLES: usize = 1 << 16;

/// Remembered spectra: `(kernel, spectra)`, compared by the kernel's values.
static SPECTRA: Mutex<VecDeque<(Arc<Vec<f64>>, Spectra)>> = Mutex::new(VecDeque::new());

thread_local! {
    /// FFT plans of this thread (twiddles computed once per size).
    static PLANNER: RefCell<FftPlanner<f64>> = RefCell::new(FftPlanner::new());
}

/// The remembered spectra of `kernel` (empty if none).
fn remembered(kernel: &[f64]) -> Spectra {
    let memo = SPECTRA.lock().unwrap_or_else(|e| e.into_inner());
    memo.iter()
        .find(|(k, _)| k.as_slice() == kernel)
        .map(|(_, s)| s.clone())
        .unwrap_or_default()
}

/// Remember `spectra` of `kernel` (merged with what is there).
fn remember(kernel: &[f64], spectra: Spectra) {
    if spectra.is_empty() || kernel.len() > SPECTRA_SAMPLES {
        return;
    }
    let mut memo = SPECTRA.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, s)) = memo.iter_mut().find(|(k, _)| k.as_slice() == kernel) {
        s.extend(spectra);
        return;
    }
    if memo.len() >= SPECTRA_ENTRIES {
        memo.pop_front();
    }
    memo.push_back((Arc::new(kernel.to_vec()), spectra));
}

/// Leaf size: below it the direct sum is faster than FFTs.
const LEAF: usize = 64;
/// Products with fewer than this many multiply-adds are done directly.
const DIRECT_WORK: usize = 1 << 14;

/// Run `n_steps` steps of an online simulation with `kernels.len()` convolution channels.
///
/// `step(n, past, x_new)` receives `past[c] = sum_{k<n} x_c[k] kernels[c][n-k]` and must write
/// the channel inputs of step `n` into `x_new`. Kernels need `n_steps` entries (index 0 unused).
pub fn run_online(
    n_steps: usize,
    kernels: &[Vec<f64>],
    mut step: impl FnMut(usize, &[f64], &mut [f64]),
) -> Vec<Vec<f64>> {
    let m = kernels.len();
    for k in kernels {
        assert!(k.len() >= n_steps, "kernel shorter than the horizon");
    }
    let spectra: Vec<Spectra> = kernels.iter().map(|k| remembered(k)).collect();
    let known: Vec<usize> = spectra.iter().map(HashMap::len).collect();
    let mut state = State {
        kernels,
        x: vec![vec![0.0; n_steps]; m],
        acc: vec![vec![0.0; n_steps]; m],
        spectra,
        past: vec![0.0; m],
        x_new: vec![0.0; m],
    };
    state.solve(0, n_steps, &mut step);
    for ((k, s), before) in kernels.iter().zip(state.spectra).zip(known) {
        if s.len() > before {
            remember(k, s);
        }
    }
    state.x
}

struct State<'a> {
    kernels: &'a [Vec<f64>],
    x: Vec<Vec<f64>>,
    acc: Vec<Vec<f64>>,
    /// Per channel, the kernel segments' spectra.
    spectra: Vec<Spectra>,
    past: Vec<f64>,
    x_new: Vec<f64>,
}

impl State<'_> {
    fn solve(&mut self, l: usize, r: usize, step: &mut impl FnMut(usize, &[f64], &mut [f64])) {
        if r - l <= LEAF {
            for n in l..r {
                for c in 0..self.kernels.len() {
                    let h = &self.kernels[c];
                    let x = &self.x[c];
                    let mut s = self.acc[c][n];
                    for k in l..n {
                        s += x[k] * h[n - k];
                    }
                    self.past[c] = s;
                }
                step(n, &self.past, &mut self.x_new);
                for c in 0..self.kernels.len() {
                    self.x[c][n] = self.x_new[c];
                }
            }
            return;
        }
        let mid = l + (r - l) / 2;
        self.solve(l, mid, step);
        for c in 0..self.kernels.len() {
            self.cross(c, l, mid, r);
        }
        self.solve(mid, r, step);
    }

    /// `acc[n] += sum_{k in [l, mid)} x[k] h[n - k]` for `n in [mid, r)`.
    fn cross(&mut self, c: usize, l: usize, mid: usize, r: usize) {
        let h = &self.kernels[c];
        let (la, lb) = (mid - l, r - l); // a = x[l..mid], b = h[1..r-l]
        if la * (r - mid) <= DIRECT_WORK {
            for n in mid..r {
                let mut s = 0.0;
                for k in l..mid {
                    s += self.x[c][k] * h[n - k];
                }
                self.acc[c][n] += s;
            }
            return;
        }
        let size = (la + lb).next_power_of_two();
        let (fft, ifft) = PLANNER.with(|p| {
            let mut p = p.borrow_mut();
            (p.plan_fft_forward(size), p.plan_fft_inverse(size))
        });
        let mut a: Vec<C> = vec![C::new(0.0, 0.0); size];
        for (ai, &xv) in a.iter_mut().zip(&self.x[c][l..mid]) {
            *ai = C::new(xv, 0.0);
        }
        let b = self.spectra[c]
            .entry((lb, size))
            .or_insert_with(|| {
                let mut b: Vec<C> = vec![C::new(0.0, 0.0); size];
                for (bj, &hv) in b.iter_mut().zip(&h[1..lb]) {
                    *bj = C::new(hv, 0.0);
                }
                fft.process(&mut b);
                Arc::new(b)
            })
            .clone();
        fft.process(&mut a);
        for (ai, bi) in a.iter_mut().zip(b.iter()) {
            *ai *= bi;
        }
        ifft.process(&mut a);
        let scale = 1.0 / size as f64;
        // n = l + i + (j + 1)  =>  index i + j = n - l - 1
        for n in mid..r {
            self.acc[c][n] += a[n - l - 1].re * scale;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_direct_sum_on_a_feedback_recursion() {
        // x[n] depends on the past sums (a feedback loop), as in a simulation.
        let n = 5000;
        let k1: Vec<f64> = (0..n).map(|j| 1.0 / (1.0 + j as f64).powf(1.3)).collect();
        let k2: Vec<f64> = (0..n)
            .map(|j| (-(j as f64) * 1e-3).exp() * (j as f64 * 0.01).sin())
            .collect();
        let f = |n: usize, p: &[f64], out: &mut [f64]| {
            out[0] = (n as f64 * 0.37).sin() - 0.5 * p[0] + 0.1 * p[1];
            out[1] = 0.3 * p[0] - 0.2 * p[1] + if n == 0 { 1.0 } else { 0.0 };
        };
        let fast = run_online(n, &[k1.clone(), k2.clone()], f);
        // Direct O(N^2) reference.
        let mut x = vec![vec![0.0; n]; 2];
        for i in 0..n {
            let mut p = [0.0; 2];
            for (c, k) in [&k1, &k2].iter().enumerate() {
                p[c] = (0..i).map(|j| x[c][j] * k[i - j]).sum();
            }
            let mut out = [0.0; 2];
            f(i, &p, &mut out);
            x[0][i] = out[0];
            x[1][i] = out[1];
        }
        for c in 0..2 {
            let scale = x[c].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                assert!(
                    (fast[c][i] - x[c][i]).abs() <= 1e-11 * scale,
                    "channel {c} step {i}"
                );
            }
        }
    }
}
