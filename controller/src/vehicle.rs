//! The vehicle description: what the design rule ([`crate::design()`]) and the rotor allocation read
//! of a quadrotor — mass, inertia, the rotors' positions and spin directions, their thrust and
//! reaction-moment curves (quadratic with a linear term), speed limits, motor time constants and
//! rotor drag. One struct, one schema: the `[vehicle]` table of a scenario file (feature
//! `schema`) and `quadflat.Vehicle` in Python are this struct, key for key.
//!
//! Conventions (RotorPy's, `rotorpy/vehicles/multirotor.py`): body frame x forward, z along the
//! thrust; rotor i at `rotor_positions[i]` produces the thrust `F(ω) = c₂ ω² + c₁ ω` along z_B and
//! the reaction moment `rotor_directions[i] · M(ω)` about z_B (`M(ω) = k₂ ω² + k₁ ω`), so its
//! contribution to the body torque u2 of model (1) is `F (r × e3) + dᵢ M e3`. The rotor speed
//! follows its command with a first-order lag (`motor_time_constant`, spin-up; spin-down
//! `motor_time_constant_down` where it differs). Rotor drag is RotorPy's `H = −ω diag(k_d, k_d,
//! k_z) v` per rotor (`rotor_drag = [k_d, k_z]`).
//!
//! Keys with a physical default, used when absent and listed by [`Vehicle::defaults`]:
//! `gravity` (9.81 m/s²), `motor_time_constant_down` (the spin-up constant), `rotor_drag` (none).
use core::fmt;

use crate::config::{Params, RotorDrag};
use crate::design::VehicleAuthority;

/// Rotors of a quadrotor (model (1)).
pub const ROTORS: usize = 4;

/// Gravity where [`Vehicle::gravity`] is not given \[m/s²\] (RotorPy's `Multirotor.g`).
pub const STANDARD_GRAVITY: f64 = 9.81;

/// `quadratic · ω² + linear · ω`: a rotor's thrust \[N\] or reaction moment \[N m\] at speed ω
/// \[rad/s\]. In files an array `[quadratic, linear]`.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(from = "[f64; 2]", into = "[f64; 2]")
)]
pub struct SpeedCurve {
    /// Coefficient of ω² (RotorPy's `k_eta` for the thrust, `k_m` for the moment).
    pub quadratic: f64,
    /// Coefficient of ω.
    pub linear: f64,
}

impl From<[f64; 2]> for SpeedCurve {
    fn from([quadratic, linear]: [f64; 2]) -> Self {
        SpeedCurve { quadratic, linear }
    }
}

impl From<SpeedCurve> for [f64; 2] {
    fn from(c: SpeedCurve) -> Self {
        [c.quadratic, c.linear]
    }
}

impl SpeedCurve {
    /// The curve at speed ω.
    pub fn at(&self, speed: f64) -> f64 {
        self.quadratic * (speed * speed) + self.linear * speed
    }

    /// The speed ω ≥ 0 at which the curve equals `value` ≥ 0 (its positive root; for the pure
    /// quadratic `√(value / quadratic)`, one rounding fewer than the general root, which is
    /// written `2 value / (linear + √(linear² + 4 quadratic value))` so that it does not cancel).
    /// Requires a curve that [`Vehicle::validate`] accepts as a thrust curve.
    pub fn speed_for(&self, value: f64) -> f64 {
        if self.linear == 0.0 {
            libm::sqrt(value / self.quadratic)
        } else if self.quadratic == 0.0 {
            value / self.linear
        } else {
            let root = libm::sqrt(self.linear * self.linear + 4.0 * self.quadratic * value);
            2.0 * value / (self.linear + root)
        }
    }

    /// dF/dω at speed ω.
    pub fn slope(&self, speed: f64) -> f64 {
        2.0 * self.quadratic * speed + self.linear
    }
}

/// A rotor speed command and whether the speed range clipped it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedCommand {
    /// \[rad/s\], within [`Vehicle::rotor_speed_range`].
    pub speed: f64,
    /// Whether the speed that gives the thrust was outside the range.
    pub saturated: bool,
}

/// A quadrotor, as the design rule and the allocation see it (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Vehicle {
    /// Mass \[kg\].
    pub mass: f64,
    /// Gravity \[m/s²\] (default [`STANDARD_GRAVITY`]).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub gravity: Option<f64>,
    /// Principal moments of inertia Ixx, Iyy, Izz in the body frame \[kg m²\] (model (1) has a
    /// diagonal inertia).
    pub inertia: [f64; 3],
    /// Rotor hub positions in the body frame \[m\], rotors 1..4.
    pub rotor_positions: [[f64; 3]; ROTORS],
    /// Spin directions, +1 or −1: the sign of each rotor's reaction moment about z_B.
    pub rotor_directions: [f64; ROTORS],
    /// Thrust `F(ω)` \[N\] of one rotor.
    pub thrust_curve: SpeedCurve,
    /// Reaction moment `M(ω)` \[N m\] of one rotor.
    pub moment_curve: SpeedCurve,
    /// `[ω_min, ω_max]` \[rad/s\] of the rotor speed command.
    pub rotor_speed_range: [f64; 2],
    /// Time constant of the rotor speed's first-order response \[s\] (spin-up; spin-down too
    /// unless [`Vehicle::motor_time_constant_down`] is given); 0: no lag.
    pub motor_time_constant: f64,
    /// Spin-down time constant \[s\] (default: [`Vehicle::motor_time_constant`]).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub motor_time_constant_down: Option<f64>,
    /// `[k_d, k_z]` of RotorPy's per-rotor drag `H = −ω diag(k_d, k_d, k_z) v` \[N s/(m rad)\]
    /// (default: no rotor drag).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub rotor_drag: Option<[f64; 2]>,
}

/// A vehicle field outside its admissible set, named as in the `[vehicle]` table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VehicleError {
    /// The key, e.g. `"rotor_speed_range"`.
    pub field: &'static str,
    /// The offending value (the first offending component of an array).
    pub value: f64,
    /// What was expected.
    pub expected: &'static str,
}

impl fmt::Display for VehicleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let VehicleError {
            field,
            value,
            expected,
        } = self;
        write!(f, "{field} = {value}: expected {expected}")
    }
}

impl core::error::Error for VehicleError {}

fn require(
    ok: bool,
    field: &'static str,
    value: f64,
    expected: &'static str,
) -> Result<(), VehicleError> {
    if ok {
        Ok(())
    } else {
        Err(VehicleError {
            field,
            value,
            expected,
        })
    }
}

fn positive(field: &'static str, value: f64) -> Result<(), VehicleError> {
    require(
        value.is_finite() && value > 0.0,
        field,
        value,
        "a finite value > 0",
    )
}

fn non_negative(field: &'static str, value: f64) -> Result<(), VehicleError> {
    require(
        value.is_finite() && value >= 0.0,
        field,
        value,
        "a finite value >= 0",
    )
}

/// The 4 × 4 matrix `m` is invertible (its determinant is not 0 relative to its scale): by
/// Gaussian elimination with partial pivoting.
fn invertible(mut m: [[f64; ROTORS]; ROTORS]) -> bool {
    let scale = m
        .iter()
        .flatten()
        .fold(0.0_f64, |s, x| s.max(libm::fabs(*x)));
    if scale.is_nan() || scale <= 0.0 {
        return false;
    }
    for col in 0..ROTORS {
        let pivot = (col..ROTORS)
            .max_by(|&a, &b| libm::fabs(m[a][col]).total_cmp(&libm::fabs(m[b][col])))
            .unwrap_or(col);
        if libm::fabs(m[pivot][col]).is_nan() || libm::fabs(m[pivot][col]) <= 1e-9 * scale {
            return false;
        }
        m.swap(col, pivot);
        for row in col + 1..ROTORS {
            let factor = m[row][col] / m[col][col];
            for k in col..ROTORS {
                m[row][k] -= factor * m[col][k];
            }
        }
    }
    true
}

/// RotorPy's `0.70710678118` (the X layout's cos 45°), as RotorPy writes it (not 1/√2 exactly).
#[allow(clippy::approx_constant)]
const ROTORPY_DIAGONAL: f64 = 0.707_106_781_18;

/// RotorPy's Crazyflie arm length \[m\] along each diagonal.
const ROTORPY_CRAZYFLIE_ARM: f64 = 0.043 * ROTORPY_DIAGONAL;

impl Vehicle {
    /// The Crazyflie 2.x of RotorPy (`rotorpy/vehicles/crazyflie_params.py`, RotorPy 3.0.0), key
    /// for key as `quadflat.rotorpy.vehicle_from_rotorpy` reads it: mass, Ixx, Iyy, Izz,
    /// `rotor_pos` r1..r4, `rotor_directions`, `k_eta`, `k_m` (no linear term),
    /// `rotor_speed_min`/`_max`, `tau_m`, `k_d`, `k_z`; no gravity key (the standard one).
    pub const ROTORPY_CRAZYFLIE: Vehicle = Vehicle {
        mass: 0.03,
        gravity: None,
        inertia: [1.43e-5, 1.43e-5, 2.89e-5],
        rotor_positions: [
            [ROTORPY_CRAZYFLIE_ARM, ROTORPY_CRAZYFLIE_ARM, 0.0],
            [ROTORPY_CRAZYFLIE_ARM, -ROTORPY_CRAZYFLIE_ARM, 0.0],
            [-ROTORPY_CRAZYFLIE_ARM, -ROTORPY_CRAZYFLIE_ARM, 0.0],
            [-ROTORPY_CRAZYFLIE_ARM, ROTORPY_CRAZYFLIE_ARM, 0.0],
        ],
        rotor_directions: [1.0, -1.0, 1.0, -1.0],
        thrust_curve: SpeedCurve {
            quadratic: 2.3e-8,
            linear: 0.0,
        },
        moment_curve: SpeedCurve {
            quadratic: 7.8e-10,
            linear: 0.0,
        },
        rotor_speed_range: [0.0, 2500.0],
        motor_time_constant: 0.072,
        motor_time_constant_down: None,
        rotor_drag: Some([10.2506e-7, 7.553e-7]),
    };

    /// Gravity \[m/s²\], given or [`STANDARD_GRAVITY`].
    pub fn gravity(&self) -> f64 {
        self.gravity.unwrap_or(STANDARD_GRAVITY)
    }

    /// Spin-down time constant \[s\], given or the spin-up one.
    pub fn motor_time_constant_down(&self) -> f64 {
        self.motor_time_constant_down
            .unwrap_or(self.motor_time_constant)
    }

    /// `[k_d, k_z]`, given or `[0, 0]`.
    pub fn rotor_drag_coefficients(&self) -> [f64; 2] {
        self.rotor_drag.unwrap_or([0.0; 2])
    }

    /// The keys left to their physical default, with the value used (module doc).
    pub fn defaults(&self) -> impl Iterator<Item = (&'static str, f64)> {
        let gravity = self
            .gravity
            .is_none()
            .then_some(("gravity", STANDARD_GRAVITY));
        let down = self
            .motor_time_constant_down
            .is_none()
            .then_some(("motor_time_constant_down", self.motor_time_constant));
        let drag = self.rotor_drag.is_none().then_some(("rotor_drag", 0.0));
        [gravity, down, drag].into_iter().flatten()
    }

    /// Checks every field (the error names the first offending key) and that the vehicle can
    /// hover: the hover thrust per rotor `m g / 4` within the thrust range, and rotors whose
    /// thrusts and moments can produce any (u1, u2) (the allocation matrix is invertible).
    pub fn validate(&self) -> Result<(), VehicleError> {
        positive("mass", self.mass)?;
        positive("gravity", self.gravity())?;
        for &i in &self.inertia {
            positive("inertia", i)?;
        }
        for p in self.rotor_positions.iter().flatten() {
            require(p.is_finite(), "rotor_positions", *p, "finite numbers")?;
        }
        for &d in &self.rotor_directions {
            require(d == 1.0 || d == -1.0, "rotor_directions", d, "+1 or -1")?;
        }
        let [low, high] = self.rotor_speed_range;
        non_negative("rotor_speed_range", low)?;
        require(
            high.is_finite() && high > low,
            "rotor_speed_range",
            high,
            "a finite maximum > the minimum",
        )?;
        for (field, curve) in [
            ("thrust_curve", self.thrust_curve),
            ("moment_curve", self.moment_curve),
        ] {
            non_negative(field, curve.quadratic)?;
            require(
                curve.linear.is_finite(),
                field,
                curve.linear,
                "finite coefficients",
            )?;
            // Increasing and not negative over the speed range.
            require(
                curve.at(low) >= 0.0 && curve.slope(low) >= 0.0 && curve.slope(high) > 0.0,
                field,
                curve.linear,
                "a curve >= 0 and increasing over rotor_speed_range",
            )?;
        }
        non_negative("motor_time_constant", self.motor_time_constant)?;
        non_negative("motor_time_constant_down", self.motor_time_constant_down())?;
        for &k in &self.rotor_drag_coefficients() {
            non_negative("rotor_drag", k)?;
        }
        let [f_min, f_max] = self.rotor_thrust_range();
        let hover = self.hover_rotor_thrust();
        require(
            f_min < hover && hover < f_max,
            "mass",
            self.mass,
            "a hover thrust per rotor m g / 4 strictly inside the rotors' thrust range",
        )?;
        require(
            invertible(self.allocation()),
            "rotor_positions",
            self.rotor_positions[0][0],
            "rotors whose thrusts and moments span (u1, u2) (an invertible allocation)",
        )
    }

    /// m, g, I: the controller's model (1).
    pub fn params(&self) -> Params {
        Params {
            mass: self.mass,
            gravity: self.gravity(),
            inertia: self.inertia,
        }
    }

    /// Thrust per rotor at hover, `m g / 4` \[N\].
    pub fn hover_rotor_thrust(&self) -> f64 {
        self.mass * self.gravity() / 4.0
    }

    /// Rotor speed at hover \[rad/s\].
    pub fn hover_speed(&self) -> f64 {
        self.thrust_curve.speed_for(self.hover_rotor_thrust())
    }

    /// `[F(ω_min), F(ω_max)]` \[N\] per rotor.
    pub fn rotor_thrust_range(&self) -> [f64; 2] {
        self.rotor_speed_range.map(|w| self.thrust_curve.at(w))
    }

    /// The speed command for one rotor's thrust `thrust` \[N\]: the thrust curve inverted exactly
    /// ([`SpeedCurve::speed_for`]; for RotorPy's `F = k_eta ω²` its own `√(F / k_eta)`) within
    /// [`Vehicle::rotor_speed_range`], a thrust below `F(ω_min)` (a negative one included) at
    /// `ω_min` — what RotorPy's `Multirotor` makes of a thrust command — and whether the range
    /// clipped it (issue 20: the one inversion of the thrust curve).
    pub fn rotor_speed_command(&self, thrust: f64) -> SpeedCommand {
        let [low, high] = self.rotor_speed_range;
        let [f_min, f_max] = self.rotor_thrust_range();
        if thrust < f_min {
            SpeedCommand {
                speed: low,
                saturated: true,
            }
        } else if thrust > f_max {
            SpeedCommand {
                speed: high,
                saturated: true,
            }
        } else {
            SpeedCommand {
                // Rounding may put the root of F(ω_max) a hair above ω_max.
                speed: self.thrust_curve.speed_for(thrust).clamp(low, high),
                saturated: false,
            }
        }
    }

    /// Reaction moment per unit thrust of a rotor near hover, `M'(ω_h) / F'(ω_h)` \[m\]
    /// (written `(k₂ + k₁ / 2ω_h) / (c₂ + c₁ / 2ω_h)`, so that the pure quadratics give `k₂ /
    /// c₂` exactly, RotorPy's `k_m / k_eta`).
    pub fn moment_per_thrust(&self) -> f64 {
        let two_speed = 2.0 * self.hover_speed();
        let (m, f) = (self.moment_curve, self.thrust_curve);
        (m.quadratic + m.linear / two_speed) / (f.quadratic + f.linear / two_speed)
    }

    /// The allocation near hover: row 0 the total thrust, rows 1–3 the body torques per unit
    /// thrust of each rotor (column), `[1, y_r, −x_r, d_r · M'/F']` (module doc).
    pub fn allocation(&self) -> [[f64; ROTORS]; ROTORS] {
        let yaw = self.moment_per_thrust();
        let mut a = [[0.0; ROTORS]; ROTORS];
        for (r, (p, d)) in self
            .rotor_positions
            .iter()
            .zip(&self.rotor_directions)
            .enumerate()
        {
            a[0][r] = 1.0;
            a[1][r] = p[1];
            a[2][r] = -p[0];
            a[3][r] = yaw * d;
        }
        a
    }

    /// What the design rule reads: m, g, I; the largest torque per body axis that keeps the
    /// hover thrust, `τ_i = Σ_r |a_ri| ΔF` with `ΔF = min(F_max − F_h, F_h − F_min)`
    /// ([`Vehicle::allocation`]'s torque rows); the slower of the two motor time constants.
    pub fn authority(&self) -> VehicleAuthority {
        let hover = self.hover_rotor_thrust();
        let [f_min, f_max] = self.rotor_thrust_range();
        let margin = (f_max - hover).min(hover - f_min);
        let a = self.allocation();
        let torque = core::array::from_fn(|i| {
            a[1 + i].iter().fold(0.0, |sum, x| sum + libm::fabs(*x)) * margin
        });
        VehicleAuthority {
            params: self.params(),
            torque,
            motor_time_constant: self
                .motor_time_constant
                .max(self.motor_time_constant_down()),
            rotor_thrust: Some(self.rotor_thrust_range()),
        }
    }

    /// RotorPy's rotor drag linearized at hover, per unit mass: every rotor at ω_h and the hubs'
    /// `ω × r_i` velocities summing to zero (Σ r_i = 0), `−diag(d_xy, d_xy, d_z) Rᵀ v` with
    /// `d_xy = 4 k_d ω_h / m`, `d_z = 4 k_z ω_h / m` — the model of quadflat's `drag_*` maps.
    pub fn rotor_drag(&self) -> RotorDrag {
        let [k_d, k_z] = self.rotor_drag_coefficients();
        let speed = self.hover_speed();
        RotorDrag {
            horizontal: 4.0 * k_d * speed / self.mass,
            vertical: 4.0 * k_z * speed / self.mass,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// RotorPy's arm factor 0.70710678118 (its value of 1/√2, as its file writes it).
    #[allow(clippy::approx_constant)]
    const ROTORPY_HALF_SQRT_2: f64 = 0.707_106_781_18;

    #[test]
    fn crazyflie_by_hand() {
        let v = Vehicle::ROTORPY_CRAZYFLIE;
        assert_eq!(v.validate(), Ok(()));
        // F_max = 2.3e-8 · 2500² = 0.14375 N < 2 F_h = 0.14715 N: the upper margin binds.
        let hover = 0.03 * 9.81 / 4.0;
        assert_eq!(v.rotor_thrust_range(), [0.0, 2.3e-8 * (2500.0 * 2500.0)]);
        let margin = 0.14375 - hover;
        let a = v.authority();
        let d = 0.043 * ROTORPY_HALF_SQRT_2;
        assert!((a.torque[0] - 4.0 * d * margin).abs() < 1e-15);
        assert!((a.torque[2] - 4.0 * (7.8e-10 / 2.3e-8) * margin).abs() < 1e-16);
        assert_eq!(a.motor_time_constant, 0.072);
        // Hover speed √(F_h / k_eta), and the drag per unit mass 4 k_d ω_h / m.
        let w = libm::sqrt(hover / 2.3e-8);
        assert!((v.hover_speed() - w).abs() < 1e-9);
        assert!((v.rotor_drag().horizontal - 4.0 * 10.2506e-07 * w / 0.03).abs() < 1e-12);
        assert_eq!(
            v.defaults().collect::<std::vec::Vec<_>>(),
            [("gravity", 9.81), ("motor_time_constant_down", 0.072)]
        );
    }

    /// With a linear term the hover speed solves c₂ ω² + c₁ ω = F_h, and M'/F' is the slope
    /// ratio at hover.
    #[test]
    fn a_linear_term_moves_the_hover_speed_and_the_yaw_ratio() {
        let mut v = Vehicle::ROTORPY_CRAZYFLIE;
        v.thrust_curve = SpeedCurve::from([1.5e-8, 2.0e-5]);
        v.moment_curve = SpeedCurve::from([5e-10, 1e-7]);
        assert_eq!(v.validate(), Ok(()));
        let w = v.hover_speed();
        assert!((v.thrust_curve.at(w) - v.hover_rotor_thrust()).abs() < 1e-15);
        let ratio = (2.0 * 5e-10 * w + 1e-7) / (2.0 * 1.5e-8 * w + 2.0e-5);
        assert!((v.moment_per_thrust() - ratio).abs() < 1e-15 * ratio.abs().max(1.0));
        // The general root, the linear-only curve and the pure quadratic agree with `at`.
        for c in [[1.5e-8, 2.0e-5], [0.0, 3e-5], [2.3e-8, 0.0]] {
            let c = SpeedCurve::from(c);
            for f in [1e-3, 0.05, 0.2] {
                let w = c.speed_for(f);
                assert!((c.at(w) - f).abs() <= 1e-14 * f, "{c:?} {f}");
            }
        }
    }

    /// The speed command inverts the thrust curve exactly inside the range (RotorPy's own
    /// `sqrt(F / k_eta)`, bit for bit, and the general root with a linear term) and clips outside
    /// it, a negative thrust to the minimum speed, reporting the clip.
    #[test]
    fn speed_commands_invert_the_thrust_curve_within_the_range() {
        let v = Vehicle::ROTORPY_CRAZYFLIE;
        for thrust in [0.0, 0.0736, 0.14375] {
            let c = v.rotor_speed_command(thrust);
            assert_eq!(c.speed, (thrust / 2.3e-8_f64).sqrt());
            assert!(!c.saturated);
        }
        for (thrust, speed) in [(-0.01, 0.0), (0.2, 2500.0)] {
            let c = v.rotor_speed_command(thrust);
            assert_eq!((c.speed, c.saturated), (speed, true));
        }
        let mut linear = Vehicle::ROTORPY_CRAZYFLIE;
        linear.thrust_curve = SpeedCurve::from([1.5e-8, 2.0e-5]);
        linear.rotor_speed_range = [100.0, 2500.0];
        for w in [100.0, 1234.5, 2500.0] {
            let c = linear.rotor_speed_command(linear.thrust_curve.at(w));
            assert!((c.speed - w).abs() < 1e-9 && !c.saturated, "{c:?}");
        }
        assert_eq!(linear.rotor_speed_command(0.0).speed, 100.0);
    }

    #[test]
    fn bad_fields_are_named() {
        let field = |edit: fn(&mut Vehicle)| {
            let mut v = Vehicle::ROTORPY_CRAZYFLIE;
            edit(&mut v);
            v.validate().unwrap_err().field
        };
        assert_eq!(field(|v| v.mass = 0.0), "mass");
        assert_eq!(field(|v| v.inertia[1] = f64::NAN), "inertia");
        assert_eq!(field(|v| v.rotor_directions[2] = 0.5), "rotor_directions");
        assert_eq!(
            field(|v| v.rotor_speed_range = [10.0, 5.0]),
            "rotor_speed_range"
        );
        assert_eq!(field(|v| v.thrust_curve.quadratic = -1e-8), "thrust_curve");
        // Decreasing at the low end of the range.
        assert_eq!(
            field(|v| v.thrust_curve = SpeedCurve::from([1e-8, -1e-4])),
            "thrust_curve"
        );
        assert_eq!(
            field(|v| v.motor_time_constant = -0.1),
            "motor_time_constant"
        );
        assert_eq!(field(|v| v.rotor_drag = Some([0.0, -1.0])), "rotor_drag");
        // Too heavy to hover: F_h = 0.1 · 9.81 / 4 > F_max = 0.14375 N.
        assert_eq!(field(|v| v.mass = 0.1), "mass");
        // All rotors on one point: no torque.
        assert_eq!(
            field(|v| v.rotor_positions = [[0.01, 0.0, 0.0]; ROTORS]),
            "rotor_positions"
        );
        let e = {
            let mut v = Vehicle::ROTORPY_CRAZYFLIE;
            v.rotor_directions[0] = 2.0;
            v.validate().unwrap_err()
        };
        assert_eq!(
            std::format!("{e}"),
            "rotor_directions = 2: expected +1 or -1"
        );
    }
}
