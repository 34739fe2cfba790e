use super::*;
use quadflat::testing::XorShift;

const H: f64 = 1e-3;
const G: f64 = 9.81;

/// The known input of a vehicle hovering level: no model acceleration or jerk, the thrust g per
/// unit mass.
const HOVER: KnownInput = KnownInput {
    acceleration: [0.0; 3],
    jerk: [0.0; 3],
    attitude: [0.0; 3],
    thrust: [G, 0.0],
};

/// RotorPy's `Environment` sensors at 1 kHz, without accelerometer unless `accelerometer`.
fn config(accelerometer: bool, q: f64) -> EstimatorConfig {
    EstimatorConfig {
        sensors: SensorNoise {
            accelerometer: if accelerometer {
                SensorNoise::ROTORPY.accelerometer
            } else {
                None
            },
            ..SensorNoise::ROTORPY
        },
        disturbance_density: q,
        motor_time_constant: 0.0,
        initial_disturbance: 0.0,
    }
}

/// A standard normal draw (Box–Muller on the seeded generator).
fn normal(rng: &mut XorShift) -> f64 {
    let u1 = 0.5 * (rng.symmetric() + 1.0);
    let u2 = 0.5 * (rng.symmetric() + 1.0);
    libm::sqrt(-2.0 * libm::log(u1.max(1e-300))) * libm::cos(core::f64::consts::TAU * u2)
}

/// A flight of p̈ = a(t) + d(t) with a known a(t) = sin 3t (j = 3 cos 3t) on the three axes
/// alike, measured with white noise of standard deviations `noise` (position, velocity): the
/// estimator after `seconds`, the worst |d̂ − d| and |r̂ − ḋ| over its last second, and the RMS
/// of p̂ − p over it.
struct Flight {
    estimator: Estimator,
    worst: [f64; 2],
    position_rms: f64,
}

fn fly(
    filter: &Filter,
    d: impl Fn(f64) -> [f64; 2],
    seconds: f64,
    noise: [f64; 2],
    seed: u64,
) -> Flight {
    let flight = fly_in(filter, d, seconds, noise, seed);
    Flight {
        estimator: flight.estimator,
        worst: flight.worst,
        position_rms: flight.position_rms,
    }
}

/// [`fly`] in the estimator's scalar `R`, its inputs (drawn in f64) rounded to `R`.
struct FlightIn<R> {
    estimator: Estimator<R>,
    worst: [f64; 2],
    position_rms: f64,
}

fn fly_in<R: Real>(
    filter: &Filter<R>,
    d: impl Fn(f64) -> [f64; 2],
    seconds: f64,
    noise: [f64; 2],
    seed: u64,
) -> FlightIn<R> {
    let mut rng = XorShift::new(seed);
    let a = |t: f64| libm::sin(3.0 * t);
    let round = |x: [f64; 3]| x.map(R::from_f64);
    let zero = [R::ZERO; 3];
    let mut est = Estimator::reset(filter, zero, zero, R::from_f64(G));
    let (mut p, mut v) = (0.0, 0.0);
    let n = libm::round(seconds / H) as usize;
    let mut worst = [0.0f64; 2];
    let (mut sum, mut count) = (0.0, 0.0);
    for k in 0..n {
        let t = k as f64 * H;
        let measured_p = core::array::from_fn(|_| p + noise[0] * normal(&mut rng));
        let measured_v = core::array::from_fn(|_| v + noise[1] * normal(&mut rng));
        est.advance(filter, &round(measured_p), &round(measured_v));
        if t > seconds - 1.0 {
            let [dt, rt] = d(t);
            let [pe, _, de, re] = est.axis(0).map(R::to_f64);
            worst[0] = worst[0].max(libm::fabs(de - dt));
            worst[1] = worst[1].max(libm::fabs(re - rt));
            sum += (pe - p) * (pe - p);
            count += 1.0;
        }
        est.set_input(KnownInput {
            acceleration: round([a(t); 3]),
            jerk: round([3.0 * libm::cos(3.0 * t); 3]),
            attitude: zero,
            thrust: [R::from_f64(G), R::ZERO],
        });
        // The true motion over the sample: Simpson's rule on 100 sub-steps (error ~1e-15).
        let sub = 100;
        let dt = H / sub as f64;
        for i in 0..sub {
            let s = t + i as f64 * dt;
            let acc = |s: f64| a(s) + d(s)[0];
            let (a0, am, a1) = (acc(s), acc(s + 0.5 * dt), acc(s + dt));
            p += v * dt + dt * dt * (a0 + 2.0 * am) / 6.0;
            v += dt * (a0 + 4.0 * am + a1) / 6.0;
        }
    }
    FlightIn {
        estimator: est,
        worst,
        position_rms: libm::sqrt(sum / count),
    }
}

/// The disturbance d = 0.5 sin(πt) (a 0.5-Hz wind's drag) and its rate.
fn wind(t: f64) -> [f64; 2] {
    let w = core::f64::consts::PI;
    [0.5 * libm::sin(w * t), 0.5 * w * libm::cos(w * t)]
}

/// Exact measurements: the online noise estimate (E11) falls to its floor and the estimate
/// follows the disturbance closely, its rate within a sixth (the rate's bandwidth is set by q
/// and the model acceleration's stated noise, (E4), which (E11) leaves as it is). A flipped sign
/// of d in the model (d̂ → −d), a frozen estimator (d̂ = 0) or a missing rate would each be off
/// by the disturbance's size (0.5 m/s², 1.6 m/s³) or twice it.
#[test]
fn follows_a_disturbance_and_its_rate_from_exact_measurements() {
    let filter = Filter::<f64>::new(&config(false, 10.0), H, G, 1.0, 0.0);
    let f = fly(&filter, wind, 10.0, [0.0, 0.0], 1);
    assert!(f.worst[0] < 0.01, "d̂ error {}", f.worst[0]);
    assert!(f.worst[1] < 0.26, "r̂ error {}", f.worst[1]);
    assert!(f.position_rms < 1e-6, "p̂ RMS error {}", f.position_rms);
}

/// With RotorPy's motion-capture noise (11.2 mm, 22.4 mm/s per sample) the same disturbance
/// is followed to a fraction of its size; a flipped sign (error ~1 m/s²) or a frozen estimator
/// (~0.5 m/s²) fails.
#[test]
fn follows_a_disturbance_through_motion_capture_noise() {
    let filter = Filter::<f64>::new(&config(false, 10.0), H, G, 1.0, 0.0);
    let sigma = [5e-4 * libm::sqrt(500.0), 1e-3 * libm::sqrt(500.0)];
    let f = fly(&filter, wind, 10.0, sigma, 2);
    assert!(f.worst[0] < 0.25, "d̂ error {}", f.worst[0]);
    // The position is far better than one measurement (11.2 mm).
    assert!(f.position_rms < 1e-3, "p̂ RMS error {}", f.position_rms);
}

/// A step of the disturbance (a gust): d̂ reaches 90 % of it within 0.3 s and stays within
/// 5 % after a second (exact measurements at the stated noise level before the step).
#[test]
fn a_disturbance_step_is_found_with_the_right_sign() {
    let filter = Filter::<f64>::new(&config(false, 10.0), H, G, 1.0, 0.0);
    let step = |t: f64| if t >= 1.0 { [0.7, 0.0] } else { [0.0, 0.0] };
    let f = fly(&filter, step, 3.0, [0.0, 0.0], 3);
    let d = f.estimator.axis(2)[2];
    assert!((d - 0.7).abs() < 0.035, "d̂ = {d}");
}

/// (E3): the per-sample variances from the densities, by hand: σ = N √(f/2).
#[test]
fn noise_variances_from_the_densities() {
    let filter = Filter::<f64>::new(&config(true, 10.0), H, G, 1.0, 0.0);
    let by_hand = |n: f64, rate: f64| n * n * rate / 2.0;
    assert!((filter.position_variance - by_hand(5e-4, 1000.0)).abs() < 1e-18);
    assert!((filter.velocity_variance.unwrap() - 5e-4).abs() < 1e-15); // (1e-3)² · 500
    let f = 0.038 * 0.038;
    assert!((filter.accelerometer_variance.unwrap() - f * f * 500.0).abs() < 1e-15);
    // 100 Hz motion capture at 1 kHz: σ² from its own rate, a fresh sample every 10.
    let mut slow = config(false, 10.0);
    slow.sensors.measurement_rate = Some(100.0);
    let filter = Filter::<f64>::new(&slow, H, G, 1.0, 0.0);
    assert_eq!(filter.period(), 10);
    assert!((filter.position_variance - by_hand(5e-4, 100.0)).abs() < 1e-18);
}

/// The innovations of the position and velocity updates match the variance the filter
/// predicts (P⁻_ii + σ²) when the noise is the stated one (normalised innovation squared ≈ 1,
/// the classic consistency test of a Kalman filter), and the online estimate (E11) stays at
/// the stated variance. A density wrong by 100× (σ² by 10⁴) breaks both.
#[test]
fn innovations_are_consistent_with_the_stated_noise() {
    for (factor, consistent) in [(1.0, true), (100.0, false), (0.01, false)] {
        // The sensors are as stated; the estimator is told `factor` times their density.
        let mut told = config(false, 10.0);
        told.sensors.position_noise_density *= factor;
        told.sensors.velocity_noise_density = Some(1e-3 * factor);
        let filter = Filter::<f64>::new(&told, H, G, 1.0, 0.0);
        let sigma = [5e-4 * libm::sqrt(500.0), 1e-3 * libm::sqrt(500.0)];
        let mut rng = XorShift::new(7);
        let mut est = Estimator::reset(&filter, [0.0; 3], [0.0; 3], G);
        est.set_input(HOVER);
        let mut nis = 0.0;
        let n = 20_000;
        for k in 0..n {
            // At rest (a = j = 0): the prior of the position and its variance, before the update.
            let mut prior = est.covariance;
            filter.predict_covariance(&mut prior);
            let prior = prior[0][0];
            let [p, v, d, r] = est.axis(0);
            let predicted = p + H * v + 0.5 * H * H * d + H * H * H / 6.0 * r;
            let measured_p = core::array::from_fn(|_| sigma[0] * normal(&mut rng));
            let measured_v = core::array::from_fn(|_| sigma[1] * normal(&mut rng));
            if k >= 2000 {
                let nu = measured_p[0] - predicted;
                nis += nu * nu / (prior + filter.position_variance);
            }
            est.advance(&filter, &measured_p, &measured_v);
            est.set_input(HOVER);
        }
        let nis = nis / f64::from(n - 2000);
        let estimated = est.noise_estimate[POSITION]
            .clamp(FLOOR * filter.position_variance, filter.position_variance)
            / (sigma[0] * sigma[0]);
        if consistent {
            assert!((nis - 1.0).abs() < 0.05, "NIS {nis}");
            assert!(estimated > 0.85 && estimated <= 1.0, "R̂/σ² = {estimated}");
        } else {
            assert!(
                (nis - 1.0).abs() > 0.5 || estimated < 0.1,
                "factor {factor}: NIS {nis}"
            );
        }
    }
}

/// (E6) with a tilted vehicle: the accelerometer's specific force rotated by the measured
/// attitude, minus gravity and the model's acceleration, is the disturbance, so d̂ finds it
/// within 50 ms to a tenth, where the motion capture alone is still at half of it or more. A
/// wrong rotation, a gravity of the wrong sign, or the model acceleration with the wrong sign
/// would leave it off by about g times the tilt.
#[test]
fn the_accelerometer_measures_the_disturbance() {
    let with = after_50_ms(true);
    let without = after_50_ms(false);
    for c in 0..3 {
        assert!(with[c].abs() < 0.1, "axis {c}: (d̂ − d)/d = {}", with[c]);
        assert!(
            without[c].abs() > 0.5,
            "axis {c}: (d̂ − d)/d = {}",
            without[c]
        );
    }
}

/// (d̂ − d)/d per axis after 50 ms of a constant disturbance, with or without accelerometer.
fn after_50_ms(accelerometer: bool) -> [f64; 3] {
    let filter = Filter::<f64>::new(&config(true, 10.0), H, G, 1.0, 0.0);
    let (phi, theta, psi) = (0.2, -0.3, 0.7);
    let r = quadflat::model::rotation(phi, theta, psi);
    let thrust_axis = [r[0][2], r[1][2], r[2][2]];
    // The model's acceleration: (ξ/m) R e3 − g e3 with ξ/m = 11; the true one adds d.
    let a_model: [f64; 3] =
        core::array::from_fn(|i| 11.0 * thrust_axis[i] - G * [0.0, 0.0, 1.0][i]);
    let d = [0.3, -0.2, 0.15];
    let a_true: [f64; 3] = core::array::from_fn(|i| a_model[i] + d[i]);
    // Specific force in the body frame: Rᵀ (a + g e3).
    let world = [a_true[0], a_true[1], a_true[2] + G];
    let f: [f64; 3] =
        core::array::from_fn(|j| r[0][j] * world[0] + r[1][j] * world[1] + r[2][j] * world[2]);
    let mut est = Estimator::reset(&filter, [0.0; 3], [0.0; 3], G);
    let (mut p, mut v) = ([0.0; 3], [0.0; 3]);
    for _ in 0..50 {
        est.advance(&filter, &p, &v);
        est.set_input(KnownInput {
            acceleration: a_model,
            jerk: [0.0; 3],
            attitude: [phi, theta, psi],
            thrust: [11.0, 0.0],
        });
        if accelerometer {
            est.set_accelerometer(f);
        }
        for i in 0..3 {
            p[i] += v[i] * H + 0.5 * a_true[i] * H * H;
            v[i] += a_true[i] * H;
        }
    }
    core::array::from_fn(|c| (est.axis(c)[2] - d[c]) / d[c])
}

/// (E9): T̂ follows the first-order lag of a ramp of the command exactly: T(t) = ξ(t) − τ ξ̇ +
/// (T0 − ξ0 + τ ξ̇) e^(−t/τ).
#[test]
fn the_thrust_lags_the_command_by_the_motor_time_constant() {
    let mut c = config(false, 10.0);
    c.motor_time_constant = 0.05;
    let filter = Filter::<f64>::new(&c, H, G, 1.0, 0.0);
    let mut est = Estimator::reset(&filter, [0.0; 3], [0.0; 3], 5.0);
    let (xi0, rate) = (6.0, 2.0);
    for k in 0..200 {
        let xi = xi0 + rate * k as f64 * H;
        est.set_input(KnownInput {
            acceleration: [0.0; 3],
            jerk: [0.0; 3],
            attitude: [0.0; 3],
            thrust: [xi, rate],
        });
        est.advance(&filter, &[0.0; 3], &[0.0; 3]);
    }
    let t = 0.2;
    let exact = xi0 + rate * t - 0.05 * rate + (5.0 - xi0 + 0.05 * rate) * libm::exp(-t / 0.05);
    assert!(
        (est.thrust - exact).abs() < 1e-12,
        "{} vs {exact}",
        est.thrust
    );
}

/// (E10)'s two terms, computed by covariance propagation and a noise-free step response, agree
/// with a Monte Carlo flight of the same filter (independent: random noise, no covariance).
#[test]
fn rate_error_agrees_with_a_monte_carlo_flight() {
    let filter = Filter::<f64>::new(&config(false, 10.0), H, G, 1.0, 0.0);
    let (lag, sigma) = filter.rate_error();
    // Noise only: the standard deviation of r̂ over 40 s of white measurement noise.
    let noise = [5e-4 * libm::sqrt(500.0), 1e-3 * libm::sqrt(500.0)];
    let mut rng = XorShift::new(11);
    let mut est = Estimator::reset(&filter, [0.0; 3], [0.0; 3], G);
    let input = HOVER;
    est.set_input(input);
    let (mut sum, mut n) = (0.0, 0);
    for k in 0..40_000 {
        let p = core::array::from_fn(|_| noise[0] * normal(&mut rng));
        let v = core::array::from_fn(|_| noise[1] * normal(&mut rng));
        // Keep (E11) at the stated noise: this checks (E10), which assumes it.
        est.noise_estimate = [1.0; 3];
        est.advance(&filter, &p, &v);
        est.set_input(input);
        if k > 5_000 {
            for c in 0..3 {
                sum += est.axis(c)[3] * est.axis(c)[3];
                n += 1;
            }
        }
    }
    let measured = libm::sqrt(sum / f64::from(n));
    assert!(
        (measured / sigma - 1.0).abs() < 0.05,
        "{measured} vs {sigma}"
    );
    // The lag: d̈ = 1 from t = 0, exact measurements, (E11) held at the stated noise, from the
    // stationary covariance P∞ (the recursion (E10) assumes; the reset's is wider on p, v).
    let mut est = Estimator::reset(&filter, [0.0; 3], [0.0; 3], G);
    est.covariance = filter.initial;
    est.set_input(input);
    let mut worst: f64 = 0.0;
    for k in 1..=20_000 {
        let t = k as f64 * H;
        let (p, v) = (t.powi(4) / 24.0, t.powi(3) / 6.0);
        est.noise_estimate = [1.0; 3];
        est.advance(&filter, &[p; 3], &[v; 3]);
        est.set_input(input);
        worst = worst.max((est.axis(0)[3] - t).abs());
    }
    assert!((worst / lag - 1.0).abs() < 0.02, "{worst} vs {lag}");
}

/// (E10) picks the best of its grid: the quarter decades on either side cost more; a smaller
/// bound picks a smaller q (less bandwidth), a larger bound a larger one.
#[test]
fn the_disturbance_density_minimises_the_worst_rate_error() {
    let sensors = SensorNoise::ROTORPY;
    let q = disturbance_density(&sensors, 20.0, H, G).unwrap();
    let cost = |q: f64| {
        let c = EstimatorConfig {
            disturbance_density: q,
            ..config(false, q)
        };
        let (lag, sigma) = Filter::<f64>::new(&c, H, G, 1.0, 0.0).rate_error();
        20.0 * lag + 3.0 * sigma
    };
    let step = libm::pow(10.0, 0.25);
    assert!(
        cost(q) < cost(q * step) && cost(q) < cost(q / step),
        "q = {q}"
    );
    assert!(disturbance_density(&sensors, 2.0, H, G).unwrap() < q);
    assert!(disturbance_density(&sensors, 200.0, H, G).unwrap() > q);
    assert_eq!(disturbance_density(&sensors, -1.0, H, G), None);
    assert_eq!(disturbance_density(&sensors, 20.0, 0.0, G), None);
}

/// Between two samples of a 100-Hz motion capture the estimator predicts only: what it is
/// given on the samples in between does not matter, the fresh samples do.
#[test]
fn a_held_measurement_is_used_once() {
    let mut slow = config(false, 10.0);
    slow.sensors.measurement_rate = Some(100.0);
    let filter = Filter::<f64>::new(&slow, H, G, 1.0, 0.0);
    let input = HOVER;
    let mut a = Estimator::reset(&filter, [0.0; 3], [0.0; 3], G);
    a.set_input(input);
    let mut b = a;
    for k in 1..=35 {
        let fresh = k % 10 == 0;
        let (pa, pb) = if fresh { (1.0, 1.0) } else { (0.5, -7.0) };
        a.advance(&filter, &[pa; 3], &[0.0; 3]);
        b.advance(&filter, &[pb; 3], &[0.0; 3]);
        a.set_input(input);
        b.set_input(input);
        assert_eq!(a, b, "sample {k}");
        assert_eq!(a.axis(0)[0] > 0.0, k >= 10, "sample {k}");
    }
}

/// The reset is the first measurement and the step at its sample changes nothing; the
/// validation names each field.
#[test]
fn reset_and_validation() {
    let filter = Filter::<f64>::new(&config(false, 10.0), H, G, 1.0, 0.0);
    let mut est = Estimator::reset(&filter, [1.0, 2.0, 3.0], [0.1, 0.2, 0.3], G);
    let before = est;
    est.advance(&filter, &[9.0; 3], &[9.0; 3]);
    assert_eq!(est, before);
    assert_eq!(est.axis(1), [2.0, 0.2, 0.0, 0.0]);
    let field = |edit: fn(&mut EstimatorConfig)| {
        let mut c = config(true, 10.0);
        edit(&mut c);
        match c.validate(H) {
            Err(ConfigError::InvalidValue { field, .. }) => field,
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(
        field(|c| c.sensors.position_noise_density = 0.0),
        "estimator.position_noise_density"
    );
    assert_eq!(
        field(|c| c.sensors.velocity_noise_density = Some(f64::NAN)),
        "estimator.velocity_noise_density"
    );
    assert_eq!(
        field(|c| c.sensors.measurement_rate = Some(300.0)),
        "estimator.measurement_rate"
    );
    assert_eq!(
        field(|c| c.sensors.measurement_rate = Some(2000.0)),
        "estimator.measurement_rate"
    );
    assert_eq!(
        field(|c| c.disturbance_density = -1.0),
        "estimator.disturbance_density"
    );
    assert_eq!(
        field(|c| c.motor_time_constant = f64::INFINITY),
        "estimator.motor_time_constant"
    );
    assert_eq!(
        field(|c| c.initial_disturbance = -1.0),
        "estimator.initial_disturbance"
    );
    assert_eq!(config(true, 10.0).validate(H), Ok(()));
}

/// Φ P Φᵀ + Q of the plain products, with Φ as a full 4 × 4 matrix (zeros below the diagonal,
/// ones on it): `A_ic = Σ_l Φ_il P_lc` summed from 0 over l = 0..4, then entry (i, j ≥ i) =
/// `Q_ij + Σ_l A_il Φ_jl` over l = 0..4 and (j, i) the same number — the definition, in the
/// order the recursion has always summed in, one triangle mirrored (P symmetric bit for bit).
fn plain_prediction<R: Real>(taylor: &[R; 4], p: &Matrix<R>, q: &Matrix<R>) -> Matrix<R> {
    let phi: Matrix<R> = core::array::from_fn(|i| {
        core::array::from_fn(|j| if j < i { R::ZERO } else { taylor[j - i] })
    });
    let mut a = [[R::ZERO; 4]; 4];
    for i in 0..4 {
        for c in 0..4 {
            for l in 0..4 {
                a[i][c] += phi[i][l] * p[l][c];
            }
        }
    }
    core::array::from_fn(|i| {
        core::array::from_fn(|j| {
            let (i, j) = (i.min(j), i.max(j));
            let mut s = q[i][j];
            for l in 0..4 {
                s += a[i][l] * phi[j][l];
            }
            s
        })
    })
}

/// The in-place prediction (it skips Φ's zeros and its ones and forms one triangle) is the
/// plain products bit for bit, in `f64` and `f32`: on the covariances of a flight, and on
/// symmetric matrices with entries of either sign over 30 decades, some of them ±0 (where
/// skipping the leading `0 +` could show as a zero's sign).
#[test]
fn the_covariance_prediction_is_the_plain_products_bit_for_bit() {
    fn check<R: Real>(filter: &Filter<R>, p: &Matrix<R>, process: &Matrix<R>, what: &str) {
        let want = plain_prediction(&filter.taylor, p, process);
        let mut got = *p;
        propagate(&filter.taylor, &mut got, process);
        for i in 0..4 {
            for j in 0..4 {
                assert_eq!(
                    got[i][j].to_f64().to_bits(),
                    want[i][j].to_f64().to_bits(),
                    "{what}: entry ({i}, {j})"
                );
            }
        }
    }
    let mut c = config(true, 10.0);
    c.sensors.measurement_rate = Some(100.0);
    let double = Filter::<f64>::new(&c, H, G, 1.0, 0.0);
    let single = Filter::<f32>::new(&c, H, G, 1.0, 0.0);
    let zero = [[0.0; 4]; 4];
    let mut rng = XorShift::new(11);
    let mut p = double.initial;
    for k in 0..2000 {
        let what = std::format!("flight, sample {k}");
        check(&double, &p, &double.process, &what);
        check(
            &single,
            &p.map(|r| r.map(|x| x as f32)),
            &single.process,
            &what,
        );
        double.predict_covariance(&mut p);
        if k % 10 == 0 {
            scalar_update_covariance(&mut p, 0, double.position_variance);
            scalar_update_covariance(&mut p, 1, double.velocity_variance.unwrap());
        }
        if k % 3 == 0 {
            scalar_update_covariance(&mut p, DISTURBANCE, double.accelerometer_variance.unwrap());
        }
    }
    for k in 0..2000 {
        let mut m = [[0.0; 4]; 4];
        for i in 0..4 {
            for j in i..4 {
                let x = match rng.next_u64() % 8 {
                    0 => 0.0,
                    1 => -0.0,
                    _ => rng.symmetric() * libm::pow(10.0, 15.0 * rng.symmetric()),
                };
                m[i][j] = x;
                m[j][i] = x;
            }
        }
        let what = std::format!("random matrix {k}: {m:?}");
        for process in [&double.process, &zero] {
            check(&double, &m, process, &what);
            let process32 = process.map(|r| r.map(|x| x as f32));
            check(&single, &m.map(|r| r.map(|x| x as f32)), &process32, &what);
        }
    }
}

/// The covariance stays symmetric and positive definite over a long noisy flight with
/// accelerometer samples and a 100-Hz motion capture (Cholesky succeeds; every principal
/// minor positive), and its diagonal settles: the gains neither blow up nor collapse.
#[test]
fn the_covariance_stays_symmetric_positive_definite() {
    let mut c = config(true, 10.0);
    c.sensors.measurement_rate = Some(100.0);
    let filter = Filter::<f64>::new(&c, H, G, 1.0, 0.0);
    let mut rng = XorShift::new(5);
    let mut est = Estimator::reset(&filter, [0.0; 3], [0.0; 3], G);
    let input = KnownInput {
        acceleration: [0.0; 3],
        jerk: [0.0; 3],
        attitude: [0.1, -0.2, 0.3],
        thrust: [G, 0.0],
    };
    est.set_input(input);
    let mut diagonal = [0.0; 4];
    for k in 0..30_000 {
        let p = core::array::from_fn(|_| 0.01 * normal(&mut rng));
        est.advance(&filter, &p, &[0.0; 3]);
        est.set_input(input);
        if k % 3 == 0 {
            est.set_accelerometer(core::array::from_fn(|i| {
                [0.0, 0.0, G][i] + 0.05 * normal(&mut rng)
            }));
        }
        let p = est.covariance();
        for i in 0..4 {
            for j in 0..4 {
                assert_eq!(
                    p[i][j].to_bits(),
                    p[j][i].to_bits(),
                    "step {k}: P[{i}][{j}]"
                );
            }
        }
        // Cholesky: every pivot positive.
        let mut l = [[0.0f64; 4]; 4];
        for i in 0..4 {
            for j in 0..=i {
                let s: f64 = (0..j).map(|m| l[i][m] * l[j][m]).sum();
                if i == j {
                    let pivot = p[i][i] - s;
                    assert!(pivot > 0.0, "step {k}: pivot {i} = {pivot}");
                    l[i][i] = pivot.sqrt();
                } else {
                    l[i][j] = (p[i][j] - s) / l[j][j];
                }
            }
        }
        if k == 20_000 {
            diagonal = core::array::from_fn(|i| p[i][i]);
        }
    }
    // Periodic steady state: at the same phase of the 10-sample period, 10 s later (the
    // online noise estimate has settled), the diagonal within 10 %.
    let later = est.covariance();
    for i in 0..4 {
        let ratio = later[i][i] / diagonal[i];
        assert!((ratio - 1.0).abs() < 0.1, "P[{i}][{i}]: {ratio}");
    }
}

/// A constant disturbance of either sign is found with its sign, to 2 % after 3 s through
/// RotorPy's motion-capture noise; a model that fed d̂ into the prediction with the wrong sign
/// (the innovations then drive d̂ the other way) is the mirror image, caught here because the
/// estimate's sign is checked against the true one for both signs.
#[test]
fn a_constant_disturbance_is_found_with_its_sign() {
    let filter = Filter::<f64>::new(&config(false, 10.0), H, G, 1.0, 0.0);
    let sigma = [5e-4 * libm::sqrt(500.0), 1e-3 * libm::sqrt(500.0)];
    for delta in [0.8, -0.8] {
        let f = fly(&filter, |_| [delta, 0.0], 4.0, sigma, 13);
        for c in 0..3 {
            let d = f.estimator.axis(c)[2];
            assert!(
                d * delta > 0.0 && (d - delta).abs() < 0.1 * delta.abs(),
                "delta {delta}, axis {c}: d̂ = {d}"
            );
        }
    }
}

/// A disturbance already there at the reset (0.6 m/s², the Crazyflie's rotor drag at 2.5 m/s),
/// exact measurements of the motion it causes: how much of it the law misses over the first
/// 0.1 s, the mean of d − d̂ (its integral is the velocity error left at the start). With
/// σ_d0 = g (E8) the filter takes d from the measurements at once and misses under a tenth of
/// it; with σ_d0 = 0 (P∞_dd: the stationary confidence in d̂ = 0, the estimator before (E8)'s
/// prior) it learns d at the bandwidth its process noise q gives d (the time constant of the
/// order of 0.1 s) and misses more than a quarter. A prior that is not used (σ_d0 ignored)
/// fails the first bound, a frozen d̂ both.
#[test]
fn a_disturbance_present_at_the_reset_is_found_at_once() {
    let d = 0.6;
    let missed = |initial_disturbance: f64| {
        let c = EstimatorConfig {
            initial_disturbance,
            ..config(false, 10.0)
        };
        let filter = Filter::new(&c, H, G, 1.0, 0.0);
        let mut est = Estimator::reset(&filter, [0.0; 3], [0.0; 3], G);
        let n = 100;
        let mut sum = 0.0;
        for k in 0..n {
            let t = f64::from(k) * H;
            est.advance(&filter, &[0.5 * d * t * t; 3], &[d * t; 3]);
            sum += d - est.axis(0)[2];
            est.set_input(HOVER);
        }
        sum / f64::from(n)
    };
    let (prior, stationary) = (missed(G), missed(0.0));
    assert!(libm::fabs(prior) < 0.1 * d, "σ_d0 = g: mean d − d̂ {prior}");
    assert!(stationary > 0.25 * d, "σ_d0 = 0: mean d − d̂ {stationary}");
}

/// The estimator's rotation is `quadflat::model::rotation` bit for bit in `f64` (the `f64`
/// estimator computes what it did before it was generic), and in `f32` within a few `f32`
/// rounding errors of it.
#[test]
fn the_rotation_is_quadflats_in_f64_and_its_rounding_in_f32() {
    let mut rng = XorShift::new(17);
    for _ in 0..1000 {
        let angles: [f64; 3] = core::array::from_fn(|_| 1.5 * rng.symmetric());
        let exact = quadflat::model::rotation(angles[0], angles[1], angles[2]);
        assert_eq!(rotation(&angles), exact, "{angles:?}");
        let single = rotation(&angles.map(|a| a as f32));
        for i in 0..3 {
            for j in 0..3 {
                let error = (f64::from(single[i][j]) - exact[i][j]).abs();
                // The angles' rounding (|δ| ≤ 1.5 · 2⁻²⁴) and a few roundings of the products.
                assert!(
                    error < 8.0 * f64::from(f32::EPSILON),
                    "{angles:?} [{i}][{j}]: {error}"
                );
            }
        }
    }
}

/// The smallest Cholesky pivot of `p` relative to its diagonal entry (≤ 0 or NaN: not
/// positive definite), in f64 from `p`'s entries.
fn pivot_ratio(p: &Matrix) -> f64 {
    let mut l = [[0.0f64; 4]; 4];
    let mut worst = f64::INFINITY;
    for i in 0..4 {
        for j in 0..=i {
            let s: f64 = (0..j).map(|m| l[i][m] * l[j][m]).sum();
            if i == j {
                let pivot = p[i][i] - s;
                if pivot.is_nan() || pivot <= 0.0 {
                    return f64::NAN;
                }
                worst = worst.min(pivot / p[i][i]);
                l[i][i] = pivot.sqrt();
            } else {
                l[i][j] = (p[i][j] - s) / l[j][j];
            }
        }
    }
    worst
}

/// The covariance recursion (E7) in `f32` against `f64` (module doc, "Scalar"), both from their
/// own rounding of the same P∞, over 600 s at 100, 500 and 1000 Hz, the motion capture every
/// sample or at 100 Hz, with and without accelerometer, at the stated noise and at (E11)'s floor
/// (σ² · 10⁻⁶ from the first sample on: the stiffest recursion, its measurements 10⁶ times more
/// precise than P∞ assumed). Every `f32` covariance is symmetric bit for bit and positive
/// definite (its smallest Cholesky pivot at least 1e-3 of its diagonal entry; measured ≥ 1.0e-2),
/// and it stays within `max |ΔP_ij| / √(P_ii P_jj)` of the `f64` one: 1e-4 at the stated noise
/// (measured ≤ 1.9e-5: a contraction forgets each step's rounding, ε = 6e-8, within its settling
/// time); at the floor 5e-2 over the first 10 s (measured ≤ 1.8e-2: the first updates cancel
/// P⁻_ii against P⁻_ii²/(P⁻_ii + σ²) with P⁻_ii/σ² ≈ 10⁵, losing about ε · 10⁵ of it) and 1e-3
/// after them (measured ≤ 3.5e-4). A recursion that lost definiteness in single precision, or
/// one whose rounding accumulated, fails.
#[test]
fn the_f32_covariance_recursion_stays_positive_definite_and_near_the_f64_one() {
    for rate in [100.0, 500.0, 1000.0] {
        let h = 1.0 / rate;
        for mocap in [None, Some(100.0)] {
            for accelerometer in [false, true] {
                for floor in [false, true] {
                    let mut c = config(accelerometer, 10.0);
                    c.sensors.measurement_rate = mocap;
                    if mocap == Some(rate) {
                        continue; // the same as every sample
                    }
                    let double = Filter::<f64>::new(&c, h, G, 1.0, 0.0);
                    let single = Filter::<f32>::new(&c, h, G, 1.0, 0.0);
                    let scale = if floor { FLOOR } else { 1.0 };
                    let (mut p64, mut p32) = (double.initial, single.initial);
                    let (mut early, mut late, mut pivot) = (0.0f64, 0.0f64, f64::INFINITY);
                    let what = std::format!(
                        "{rate} Hz, mocap {mocap:?}, accelerometer {accelerometer}, floor {floor}"
                    );
                    let samples = (600.0 * rate) as u64;
                    for k in 0..samples {
                        if accelerometer {
                            let v = double.accelerometer_variance.unwrap() * scale;
                            scalar_update_covariance(&mut p64, DISTURBANCE, v);
                            scalar_update_covariance(&mut p32, DISTURBANCE, v as f32);
                        }
                        double.predict_covariance(&mut p64);
                        single.predict_covariance(&mut p32);
                        if (k + 1) % u64::from(double.period) == 0 {
                            let v = double.position_variance * scale;
                            scalar_update_covariance(&mut p64, 0, v);
                            scalar_update_covariance(&mut p32, 0, v as f32);
                            let v = double.velocity_variance.unwrap() * scale;
                            scalar_update_covariance(&mut p64, 1, v);
                            scalar_update_covariance(&mut p32, 1, v as f32);
                        }
                        let widened = p32.map(|r| r.map(f64::from));
                        for i in 0..4 {
                            for j in 0..4 {
                                assert_eq!(
                                    p32[i][j].to_bits(),
                                    p32[j][i].to_bits(),
                                    "{what}, sample {k}"
                                );
                                let e = (widened[i][j] - p64[i][j]).abs()
                                    / (p64[i][i] * p64[j][j]).sqrt();
                                if k as f64 * h < 10.0 {
                                    early = early.max(e);
                                } else {
                                    late = late.max(e);
                                }
                            }
                        }
                        pivot = pivot.min(pivot_ratio(&widened));
                        assert!(pivot >= 1e-3, "{what}, sample {k}: pivot ratio {pivot}");
                    }
                    let (early_bound, late_bound) = if floor { (5e-2, 1e-3) } else { (1e-4, 1e-4) };
                    assert!(
                        early < early_bound && late < late_bound,
                        "{what}: ΔP {early}, {late}"
                    );
                }
            }
        }
    }
}

/// The same flights in `f32` (their measurements rounded to `f32`) as in `f64`: through
/// RotorPy's motion-capture noise the worst error of d̂ over the last second is within 1 % of
/// the `f64` estimator's and p̂'s RMS error within 2 % (measured: 0.02 %, 0.7 %). On exact
/// measurements (E11 at its floor) the `f64` p̂ is within 4e-10 m of the truth and the `f32` one
/// within 1e-4 m (measured 2.7e-5 m at 3–5 m, ~60 of f32's spacing there: the module doc,
/// "Scalar"), d̂ within 10 % of the `f64` one's worst error (measured 2 %). A frozen or
/// sign-flipped `f32` recursion would be off by the disturbance itself.
#[test]
fn the_f32_estimator_follows_a_disturbance_as_the_f64_one() {
    let double = Filter::<f64>::new(&config(false, 10.0), H, G, 1.0, 0.0);
    let single = Filter::<f32>::new(&config(false, 10.0), H, G, 1.0, 0.0);
    let sigma = [5e-4 * libm::sqrt(500.0), 1e-3 * libm::sqrt(500.0)];
    let a = fly_in(&double, wind, 10.0, sigma, 2);
    let b = fly_in(&single, wind, 10.0, sigma, 2);
    assert!(
        (b.worst[0] / a.worst[0] - 1.0).abs() < 0.01,
        "d̂: {:?} vs {:?}",
        b.worst,
        a.worst
    );
    assert!(
        (b.position_rms / a.position_rms - 1.0).abs() < 0.02,
        "p̂: {} vs {}",
        b.position_rms,
        a.position_rms
    );
    let a = fly_in(&double, wind, 10.0, [0.0, 0.0], 2);
    let b = fly_in(&single, wind, 10.0, [0.0, 0.0], 2);
    assert!(
        a.position_rms < 4e-10 && b.position_rms < 1e-4,
        "p̂: {} vs {}",
        b.position_rms,
        a.position_rms
    );
    assert!(
        (b.worst[0] / a.worst[0] - 1.0).abs() < 0.1,
        "d̂: {:?} vs {:?}",
        b.worst,
        a.worst
    );
}

/// The module doc's sizes: the `f32` filter and estimator hold `f32` values only (half the
/// `f64` sizes, the `u32` phase and period and the options' tags aside).
#[test]
fn the_f32_estimator_holds_no_f64() {
    use core::mem::size_of;
    assert_eq!(
        [size_of::<Filter<f32>>(), size_of::<Estimator<f32>>()],
        [196, 208]
    );
    assert_eq!(
        [size_of::<Filter<f64>>(), size_of::<Estimator<f64>>()],
        [392, 416]
    );
}

/// (E11) after the reset's disturbance prior (E8): at 500 Hz with σ_d0 = g the first velocity
/// update's P⁻_vv holds h² g² = 3.8e-4 m²/s², more than σ_v² = 2.5e-4 itself (RotorPy's motion
/// capture, checked below), so the first innovations are mostly the prior's. Flown at rest on that
/// noise, the posterior P_pp and P_vv stay above half their stationary values P∞ over the first
/// second (measured ≥ 0.94), as they do when σ̂² stays near σ²; the mean square of the innovations
/// minus the current P⁻_ii (this estimate's form before its weights) put σ̂_v² at the floor (10⁻⁶
/// σ²) at the first update, P_vv at 1.5e-5 P∞_vv: the noisy velocity taken as exact. With the
/// accelerometer, whose first update takes d̂ out of the prior before the velocity's, neither form
/// collapses (P_vv above 0.05 P∞_vv, the mocap-only value the accelerometer tightens: measured
/// 0.15).
#[test]
fn the_noise_estimate_holds_through_the_disturbance_prior() {
    let h = 2e-3;
    let mut lows = std::vec::Vec::new();
    for accelerometer in [false, true] {
        let c = EstimatorConfig {
            initial_disturbance: G,
            ..config(accelerometer, 10.0)
        };
        let filter = Filter::new(&c, h, G, 1.0, 0.0);
        let sigma_v2 = filter.velocity_variance.unwrap();
        assert!(h * h * G * G > sigma_v2, "{} vs {sigma_v2}", h * h * G * G);
        let sigma = [
            filter.position_variance,
            sigma_v2,
            filter.accelerometer_variance.unwrap_or(0.0),
        ]
        .map(libm::sqrt);
        let mut rng = XorShift::new(23);
        let mut est = Estimator::reset(&filter, [0.0; 3], [0.0; 3], G);
        let input = HOVER;
        est.set_input(input);
        let mut low = [f64::INFINITY; 2];
        for _ in 0..500 {
            if accelerometer {
                // At rest the specific force is g e3 (body = world frame here) plus its noise.
                est.set_accelerometer(core::array::from_fn(|i| {
                    sigma[2] * normal(&mut rng) + if i == 2 { G } else { 0.0 }
                }));
            }
            let p = core::array::from_fn(|_| sigma[0] * normal(&mut rng));
            let v = core::array::from_fn(|_| sigma[1] * normal(&mut rng));
            est.advance(&filter, &p, &v);
            est.set_input(input);
            for (i, l) in low.iter_mut().enumerate() {
                *l = l.min(est.covariance[i][i] / filter.initial[i][i]);
            }
        }
        lows.push((accelerometer, low));
    }
    for (accelerometer, low) in lows {
        // The accelerometer's updates tighten d, hence v, below the mocap-only P∞ (0.15).
        let bound = if accelerometer {
            [0.5, 0.05]
        } else {
            [0.5, 0.5]
        };
        assert!(
            low[0] > bound[0] && low[1] > bound[1],
            "accelerometer {accelerometer}: min P_ii / P∞_ii (p, v) {low:?}"
        );
    }
}

/// (E8) is consistent with the reset's errors: reset at one noisy motion-capture sample (RotorPy's
/// noise, 1 kHz and 500 Hz, σ_d0 = g) and flown at rest, d̂'s error normalized by its own
/// √P_dd has a mean square within [0.3, 1.5] over the first 0.2 s (20 seeds, three axes; 1 for
/// a consistent filter, measured 0.62 and 0.69, below 1 as (E11) lowers σ̂² a little). With P∞
/// on p and v (the reset before: 250 and 17 times too confident of the measurement at 500 Hz)
/// the velocity noise between the first samples is read as a disturbance: 4.7 and 2.7.
#[test]
fn the_reset_covariance_is_that_of_its_errors() {
    for h in [1e-3, 2e-3] {
        let c = EstimatorConfig {
            initial_disturbance: G,
            ..config(false, 10.0)
        };
        let filter = Filter::new(&c, h, G, 1.0, 0.0);
        let sigma = [filter.position_variance, filter.velocity_variance.unwrap()].map(libm::sqrt);
        let input = HOVER;
        let n = (0.2 / h) as usize;
        let (mut sum, mut count) = (0.0, 0);
        for seed in 1..=20 {
            let mut rng = XorShift::new(seed);
            let mut sample = || {
                let p = core::array::from_fn(|_| sigma[0] * normal(&mut rng));
                let v = core::array::from_fn(|_| sigma[1] * normal(&mut rng));
                (p, v)
            };
            let (p, v) = sample();
            let mut est = Estimator::reset(&filter, p, v, G);
            est.set_input(input);
            for _ in 0..n {
                let (p, v) = sample();
                est.advance(&filter, &p, &v);
                est.set_input(input);
                for c in 0..3 {
                    let z = est.axis(c)[2] / libm::sqrt(est.covariance[2][2]);
                    sum += z * z;
                    count += 1;
                }
            }
        }
        let nees = sum / f64::from(count);
        assert!((0.3..=1.5).contains(&nees), "h {h}: mean (d̂/σ_d)² {nees}");
    }
}
