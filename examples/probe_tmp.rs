use foadrc::roots::*;
use foadrc::*;
use std::time::Instant;
fn main() {
    let cp = CharPoly::derive(Controller::Ifadrc, Order::parse("0.8").unwrap());
    let params = Params::paper();
    let n = 200_000;
    let mut poly = SparsePoly::default();
    let t = Instant::now();
    for _ in 0..n {
        cp.numeric_into(std::hint::black_box(&params), &mut poly);
    }
    println!("numeric: {:?}", t.elapsed() / n);
    let mut red = SparsePoly::default();
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(poly.reduce_into(&mut red));
    }
    println!("reduce: {:?}", t.elapsed() / n);
    let mut f = RootFinder::new();
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(f.roots(&red, Method::Sparse).roots.len());
    }
    println!("roots: {:?}", t.elapsed() / n);
    let mut starts = vec![];
    let (_, sp) = scale_polynomial(&red);
    let t = Instant::now();
    for _ in 0..n {
        upper_newton_polygon_starts(&sp, &mut starts);
    }
    println!("starts: {:?}", t.elapsed() / n);
    let z = num_complex::Complex64::new(0.5, 0.4);
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(sp.newton_correction(std::hint::black_box(z)));
    }
    println!("newton eval: {:?}", t.elapsed() / n);
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(sp.evaluate(std::hint::black_box(z)));
    }
    println!("full eval: {:?}", t.elapsed() / n);
    let mut s = stability::VerdictSolver::new(Controller::Ifadrc, Order::parse("0.8").unwrap());
    let t = Instant::now();
    for _ in 0..n {
        std::hint::black_box(s.verdict(&params).unwrap());
    }
    println!("verdict: {:?}", t.elapsed() / n);
    for z0 in &starts {
        let mut z = *z0;
        let mut it = 0;
        let mut last = false;
        for _ in 0..60 {
            let st = sp.halley_correction(z);
            z -= st;
            it += 1;
            let (a, b) = (st.norm_sqr(), z.norm_sqr());
            if last || a <= 16.0 * f64::EPSILON * f64::EPSILON * b {
                break;
            }
            last = a <= 1e-12 * b;
        }
        println!("{z0:.3} -> {z:.5} {it}");
    }
}
#[allow(dead_code)]
fn iters() {}
