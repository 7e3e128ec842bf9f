//! The principal branch of `s^mu`, stated once: `arg s` in `(-pi, pi]`, so
//! `(j omega)^mu = omega^mu e^{j pi mu / 2}` for `omega > 0`.

use num_complex::Complex64;

/// `s^mu` on the principal branch (`0^mu = 0`).
pub fn principal_pow(s: Complex64, mu: f64) -> Complex64 {
    if s == Complex64::new(0.0, 0.0) {
        return s;
    }
    Complex64::from_polar(s.norm().powf(mu), mu * s.arg())
}

/// `(j omega)^mu = omega^mu e^{j pi mu / 2}` for `omega >= 0`, without forming `j omega`.
pub fn jw_pow(omega: f64, mu: f64) -> Complex64 {
    Complex64::from_polar(omega.powf(mu), mu * std::f64::consts::FRAC_PI_2)
}

/// `e^{j k pi / (2q)}` with the quarter turns exact (`cos(pi/2)` is `6e-17` in floating point,
/// which would leave spurious tiny terms in polynomials that must cancel exactly).
pub fn quarter_turn_polar(k: i64, q: u32) -> Complex64 {
    let period = 4 * q as i64;
    let r = k.rem_euclid(period);
    let q = q as i64;
    match r {
        0 => Complex64::new(1.0, 0.0),
        _ if r == q => Complex64::new(0.0, 1.0),
        _ if r == 2 * q => Complex64::new(-1.0, 0.0),
        _ if r == 3 * q => Complex64::new(0.0, -1.0),
        _ => Complex64::from_polar(1.0, k as f64 * std::f64::consts::PI / (2.0 * q as f64)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quarter_turns_are_exact() {
        use super::quarter_turn_polar as e;
        assert_eq!(e(5, 5), Complex64::new(0.0, 1.0));
        assert_eq!(e(-10, 5), Complex64::new(-1.0, 0.0));
        assert_eq!(e(15, 5), Complex64::new(0.0, -1.0));
        assert_eq!(e(40, 5), Complex64::new(1.0, 0.0));
        assert!((e(1, 5) - Complex64::from_polar(1.0, std::f64::consts::PI / 10.0)).norm() < 1e-16);
    }

    #[test]
    fn imaginary_axis_forms_agree() {
        for &(w, mu) in &[(1e-3, 0.3), (1.0, 0.8), (400.0, 0.6), (1e6, 1.7)] {
            let a = principal_pow(Complex64::new(0.0, w), mu);
            let b = jw_pow(w, mu);
            assert!((a - b).norm() <= 4.0 * f64::EPSILON * b.norm(), "{w} {mu}");
        }
        // Lower half-plane: the conjugate.
        let s = Complex64::new(-2.0, -3.0);
        let p = principal_pow(s, 0.5);
        assert!((p - principal_pow(s.conj(), 0.5).conj()).norm() < 1e-15);
        assert_eq!(principal_pow(Complex64::new(0.0, 0.0), 0.7).norm(), 0.0);
    }
}
