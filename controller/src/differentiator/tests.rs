//! Accuracy of the discrete differentiator on known signals.
use super::*;

#[test]
fn non_recursive_coefficients_match_the_published_order_3_set() {
    // Published (Levant's non-recursive form, n = 3): 1.1, 3.06, 4.16, 3 (two decimals).
    let c = coefficients(3);
    for (got, want) in c.iter().zip([1.1, 3.06, 4.16, 3.0]) {
        approx::assert_abs_diff_eq!(*got, want, epsilon = 5e-3);
    }
    // n = 1 is the super-twisting differentiator: 1.1 and 1.5.
    assert_eq!(&coefficients(1)[..2], &[1.1, 1.5]);
}

/// A test signal with its derivatives up to order 6.
trait Signal {
    fn derivatives(&self, t: f64) -> [f64; MAX_ORDER + 2];
}

/// `A sin(ωt)`, `|f^(k)| ≤ A ω^k`.
struct Sine {
    amplitude: f64,
    omega: f64,
}

impl Signal for Sine {
    fn derivatives(&self, t: f64) -> [f64; MAX_ORDER + 2] {
        let mut d = [0.0; MAX_ORDER + 2];
        for (k, dk) in d.iter_mut().enumerate() {
            let phase = k as f64 * core::f64::consts::FRAC_PI_2;
            *dk = self.amplitude
                * libm::pow(self.omega, k as f64)
                * libm::sin(self.omega * t + phase);
        }
        d
    }
}

/// A polynomial `Σ c_k t^k` (degree ≤ 6).
struct Poly([f64; 7]);

impl Signal for Poly {
    fn derivatives(&self, t: f64) -> [f64; MAX_ORDER + 2] {
        let mut d = [0.0; MAX_ORDER + 2];
        let mut c = self.0;
        for dk in d.iter_mut() {
            *dk = c.iter().rev().fold(0.0, |acc, &ck| acc * t + ck);
            for k in 0..6 {
                c[k] = c[k + 1] * (k + 1) as f64;
            }
            c[6] = 0.0;
        }
        d
    }
}

/// `sup_t |z_i(t) − f^(i)(t)|` over `[t_settle, t_end]`, starting from zero estimates.
fn errors(
    signal: &dyn Signal,
    order: usize,
    lipschitz: f64,
    tau: f64,
    t_settle: f64,
    t_end: f64,
) -> [f64; MAX_ORDER + 1] {
    let mut d = Differentiator::<f64>::new(order, lipschitz, tau);
    let mut sup = [0.0f64; MAX_ORDER + 1];
    let steps = libm::round(t_end / tau) as usize;
    for j in 0..=steps {
        let t = j as f64 * tau;
        let f = signal.derivatives(t);
        if t >= t_settle {
            for i in 0..=order {
                sup[i] = sup[i].max((d.estimates()[i] - f[i]).abs());
            }
        }
        d.update(f[0]);
    }
    sup
}

/// Per derivative i, the observed order `log2(err(τ)/err(τ/4))/2` against the theory `n − i + 1`.
/// The constant μ_i of `μ_i L τ^(n−i+1)` depends on where the sampled chattering lands, so the
/// observed order wanders (measured: within 0.12 of theory for n = 1..3 and 5, down to 0.64 for
/// z4 at n = 4); the band ±0.5 still tells order k from k ± 1, and an Euler discretization (no
/// Taylor terms) would show order ≈ 1 for every z_i.
fn check_orders(
    name: &str,
    signal: &dyn Signal,
    order: usize,
    lipschitz: f64,
    tau: f64,
    band: f64,
) {
    let coarse = errors(signal, order, lipschitz, tau, 10.0, 20.0);
    let fine = errors(signal, order, lipschitz, tau / 4.0, 10.0, 20.0);
    for i in 0..=order {
        let observed = 0.5 * libm::log2(coarse[i] / fine[i]);
        let theory = (order - i + 1) as f64;
        // Quoted in controller/README.md (visible with --nocapture).
        std::println!("{name}, n = {order}, z{i}: observed order {observed:.2}, theory {theory}");
        assert!(
            (observed - theory).abs() < band,
            "{name}, n = {order}, z{i}: observed order {observed}, theory {theory}"
        );
    }
}

#[test]
fn accuracy_has_the_theoretical_order_on_sinusoids() {
    // |f^(n+1)| ≤ ω^(n+1) = 1 for sin t; L = 2 leaves the usual margin. τ = 0.02 … 0.005.
    let sine = Sine {
        amplitude: 1.0,
        omega: 1.0,
    };
    for order in [1, 2, 3, 4, 5] {
        check_orders("sin", &sine, order, 2.0, 0.02, 0.5);
    }
}

#[test]
fn accuracy_has_the_theoretical_order_on_polynomials() {
    // f = t⁴/24 − t³: f⁗ = 1 (n = 3: |f⁗'| = 0 ≤ L; n = 2: |f⁽³⁾| grows, so use order ≥ 3).
    let poly = Poly([0.3, -0.5, 0.2, -0.1, 1.0 / 24.0, 0.0, 0.0]);
    for order in [3, 4, 5] {
        check_orders("poly", &poly, order, 2.0, 0.02, 0.5);
    }
}

/// The known input: on a polynomial of degree n + 1 whose `f^(n+1) = c` is given as the input,
/// the differentiator started on the exact derivatives stays on them up to its own sampled
/// chattering (z_n moves by τ λ̃_0 L = 5.5e-4 per sample), with an L = 0.5 a hundredth of c; told
/// nothing (input 0) with the same L it leaves the signal (z_3 follows c at 0.55 per second).
#[test]
fn known_input_makes_a_degree_n_plus_1_polynomial_exact() {
    let (order, tau, c) = (3, 1e-3, 50.0);
    // f = c t⁴/24 + t and its derivatives up to the third; the fourth is c.
    let f = |t: f64| {
        [
            c * t.powi(4) / 24.0 + t,
            c * t.powi(3) / 6.0 + 1.0,
            c * t * t / 2.0,
            c * t,
        ]
    };
    let run = |input: f64| {
        let mut d = Differentiator::new(order, 0.5, tau);
        let mut init = [0.0; MAX_ORDER + 1];
        init[..4].copy_from_slice(&f(0.0));
        d.set(&init);
        let mut worst = 0.0f64;
        for j in 0..2000 {
            let t = j as f64 * tau;
            let exact = f(t);
            for i in 0..=order {
                worst = worst.max((d.estimates()[i] - exact[i]).abs());
            }
            d.update_with_input(exact[0], input);
        }
        worst
    };
    let aided = run(c);
    assert!(aided < 2e-3, "{aided}");
    let plain = run(0.0);
    assert!(plain > 1.0, "{plain}");
}
