//! The documented domain of the flat maps ([`crate::maps`]), checked before evaluating one: the
//! maps contain no guards, and outside their domain some of their results are finite but
//! meaningless (an upside-down attitude for a downward reference acceleration, a negative thrust
//! from the drag model). One implementation for every caller that evaluates a map on data it did
//! not produce itself: `examples/eval_maps.rs` (JSON Lines) and the Python binding (`quadflat`'s
//! maps on numpy arrays).
//!
//! The domain, per input port of a [`Map`] (ports found by their names, components by the
//! layouts of [`crate::maps::layout`]):
//! - every input finite;
//! - `params`: m, g, Ixx, Iyy, Izz > 0;
//! - `drag` (the `drag_*` maps): d_xy, d_z ≥ 0;
//! - `jet` and `z` (the reference's or the Brunovsky state's acceleration q̈ and velocity q̇):
//!   the thrust direction α = q̈ + g e3 + d_xy q̇ (Eq. 4; d_xy = 0 for the paper's maps) has a
//!   positive vertical part α3 > 0 — then |φ| < 90° (φ = atan2(h1, α3), Eq. 4) and |θ| < 90°
//!   follow — and, with drag, the drag model's thrust per mass |α| + (d_z − d_xy) α·q̇ / |α| is
//!   positive;
//! - `chi`: |φ|, |θ| < 90°;
//! - `xi` (the thrust u1 of `state_to_flat`): ξ > 0.
//!
//! ```
//! use quadflat::domain::{check, DomainError};
//! use quadflat::maps::{layout, Map};
//!
//! // Hover: inside. Free fall (z'' = -g): zero thrust, outside.
//! let params = [0.5, 9.81, 1.5e-3, 1.5e-3, 2.8e-3];
//! let mut inputs = [0.0; layout::jet::LEN + layout::params::LEN];
//! inputs[layout::jet::LEN..].copy_from_slice(&params);
//! assert_eq!(check(Map::FlatToState, &inputs), Ok(()));
//! inputs[layout::jet::Z_D2] = -9.81;
//! let error = check(Map::FlatToState, &inputs).unwrap_err();
//! assert!(matches!(error, DomainError::Vertical { port: "jet", .. }));
//! ```

use core::fmt;

use crate::maps::{layout, Map};

/// Why an input is outside the maps' domain (module documentation). The texts name the port and
/// the component, by the layouts' names.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum DomainError {
    /// The inputs are not the map's length ([`Map::input_len`]).
    Length {
        /// [`Map::input_len`].
        expected: usize,
        /// What was given.
        got: usize,
    },
    /// A component is NaN or infinite.
    NonFinite {
        /// The input port.
        port: &'static str,
        /// The component's name.
        component: &'static str,
        /// Its value.
        value: f64,
    },
    /// A model parameter (`params`: m, g, Ixx, Iyy, Izz) is not > 0.
    Parameter {
        /// The component's name.
        component: &'static str,
        /// Its value.
        value: f64,
    },
    /// A drag coefficient (`drag`: d_xy, d_z) is negative.
    Drag {
        /// The component's name.
        component: &'static str,
        /// Its value.
        value: f64,
    },
    /// The thrust direction's vertical part α3 = z̈ + g (+ d_xy ż with drag) is not > 0.
    Vertical {
        /// `jet` or `z`.
        port: &'static str,
        /// α3.
        value: f64,
        /// Whether the map has the drag term.
        drag: bool,
    },
    /// The drag model's thrust per mass |α| + (d_z − d_xy) α·q̇/|α| is not > 0 (α3 > 0).
    DragThrust {
        /// `jet` or `z`.
        port: &'static str,
        /// The thrust per mass.
        value: f64,
    },
    /// |φ| or |θ| of `chi` is at least 90°.
    Tilt {
        /// `phi` or `theta`.
        component: &'static str,
        /// The angle \[rad\].
        value: f64,
    },
    /// The thrust ξ of `state_to_flat` is not > 0.
    Thrust {
        /// ξ.
        value: f64,
    },
}

impl fmt::Display for DomainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            DomainError::Length { expected, got } => {
                write!(f, "{got} input values for a map that takes {expected}")
            }
            DomainError::NonFinite {
                port,
                component,
                value,
            } => write!(
                f,
                "{port} `{component}` = {value} is outside the domain (must be finite)"
            ),
            DomainError::Parameter { component, value } => write!(
                f,
                "params `{component}` = {value} is outside the domain (must be > 0)"
            ),
            DomainError::Drag { component, value } => write!(
                f,
                "drag `{component}` = {value} is outside the domain (must be >= 0)"
            ),
            DomainError::Vertical { port, value, drag } => write!(
                f,
                "{port}: {} = {value} is outside the domain (must be > 0: positive thrust, \
                 |phi|, |theta| < 90 deg)",
                if drag { "z'' + g + d_xy z'" } else { "z'' + g" }
            ),
            DomainError::DragThrust { port, value } => write!(
                f,
                "{port}: the drag model's thrust per mass |alpha| + (d_z - d_xy) z_B.q' = \
                 {value} is outside the domain (must be > 0)"
            ),
            DomainError::Tilt { component, value } => write!(
                f,
                "chi `{component}` = {value} rad is outside the domain (|{component}| < 90 deg)"
            ),
            DomainError::Thrust { value } => {
                write!(f, "xi = {value} is outside the domain (thrust must be > 0)")
            }
        }
    }
}

impl core::error::Error for DomainError {}

/// The offset of input `port` in the concatenated inputs of `map`, if the map has that port.
fn offset_of(map: Map, port: &str) -> Option<usize> {
    let mut offset = 0;
    for p in map.inputs() {
        if p.name == port {
            return Some(offset);
        }
        offset += p.len;
    }
    None
}

/// The acceleration and velocity (x, y, z) of a chained layout (`jet` or `z`), whose chains
/// start at `chain_start`.
fn motion(values: &[f64], chain_start: &[usize; 4]) -> ([f64; 3], [f64; 3]) {
    let at = |order: usize| core::array::from_fn(|axis| values[chain_start[axis] + order]);
    (at(2), at(1))
}

/// The domain of one map, its ports located once ([`Domain::of`]) for checking many points
/// ([`Domain::check`]; [`check`] is `Domain::of(map).check(inputs)`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Domain {
    map: Map,
    /// Offsets of the ports the domain reads in the concatenated inputs.
    params: Option<usize>,
    drag: Option<usize>,
    jet: Option<usize>,
    z: Option<usize>,
    chi: Option<usize>,
    xi: Option<usize>,
}

impl Domain {
    /// The domain of `map`, its ports found by their names.
    #[must_use]
    pub fn of(map: Map) -> Domain {
        Domain {
            map,
            params: offset_of(map, "params"),
            drag: offset_of(map, "drag"),
            jet: offset_of(map, "jet"),
            z: offset_of(map, "z"),
            chi: offset_of(map, "chi"),
            xi: offset_of(map, "xi"),
        }
    }

    /// [`check`] for this domain's map.
    ///
    /// # Errors
    /// [`DomainError`]: the port, the component and the value outside the domain.
    pub fn check(&self, inputs: &[f64]) -> Result<(), DomainError> {
        let map = self.map;
        if inputs.len() != map.input_len() {
            return Err(DomainError::Length {
                expected: map.input_len(),
                got: inputs.len(),
            });
        }
        // One pass without branches; the offending component is located only on failure.
        if !inputs.iter().fold(true, |finite, v| finite & v.is_finite()) {
            return Err(first_non_finite(map, inputs));
        }
        let slice = |offset: Option<usize>, len: usize| offset.map(|o| &inputs[o..o + len]);
        let Some(params) = slice(self.params, layout::params::LEN) else {
            return Ok(());
        };
        for (&value, component) in params.iter().zip(layout::params::NAMES) {
            if value <= 0.0 {
                return Err(DomainError::Parameter { component, value });
            }
        }
        let gravity = params[layout::params::G];
        // The drag maps' coefficients (none: the paper's maps, d = 0).
        let drag = slice(self.drag, layout::drag::LEN);
        if let Some(drag) = drag {
            for (&value, component) in drag.iter().zip(layout::drag::NAMES) {
                if value < 0.0 {
                    return Err(DomainError::Drag { component, value });
                }
            }
        }
        let [d_xy, d_z] = drag.map_or([0.0, 0.0], |d| {
            [d[layout::drag::D_XY], d[layout::drag::D_Z]]
        });
        // Thrust direction α = q̈ + g e3 + d_xy q̇; with drag, thrust per mass |α| + (d_z −
        // d_xy) α·q̇/|α| (the inputs are finite, so with α3 > 0 it is a number).
        let thrust_axis = |port: &'static str, (acceleration, velocity): ([f64; 3], [f64; 3])| {
            let alpha: [f64; 3] = core::array::from_fn(|i| {
                acceleration[i] + d_xy * velocity[i] + if i == 2 { gravity } else { 0.0 }
            });
            if alpha[2] <= 0.0 || alpha[2].is_nan() {
                return Err(DomainError::Vertical {
                    port,
                    value: alpha[2],
                    drag: drag.is_some(),
                });
            }
            if drag.is_none() {
                // Model (1): the thrust m |α| is positive with α3.
                return Ok(());
            }
            let norm = libm::sqrt(alpha.iter().map(|a| a * a).sum::<f64>());
            let along = alpha.iter().zip(&velocity).map(|(a, v)| a * v).sum::<f64>();
            let thrust = norm + (d_z - d_xy) * along / norm;
            if thrust > 0.0 {
                Ok(())
            } else {
                Err(DomainError::DragThrust {
                    port,
                    value: thrust,
                })
            }
        };
        if let Some(jet) = slice(self.jet, layout::jet::LEN) {
            thrust_axis("jet", motion(jet, &layout::jet::CHAIN_START))?;
        }
        if let Some(z) = slice(self.z, layout::z::LEN) {
            thrust_axis("z", motion(z, &layout::z::CHAIN_START))?;
        }
        if let Some(chi) = slice(self.chi, layout::chi::LEN) {
            let right = core::f64::consts::FRAC_PI_2;
            for (index, component) in [(layout::chi::PHI, "phi"), (layout::chi::THETA, "theta")] {
                if chi[index].abs() >= right {
                    return Err(DomainError::Tilt {
                        component,
                        value: chi[index],
                    });
                }
            }
        }
        if let Some(xi) = slice(self.xi, 1) {
            if xi[0] <= 0.0 {
                return Err(DomainError::Thrust { value: xi[0] });
            }
        }
        Ok(())
    }
}

/// The first non-finite component of `inputs` (some is), by port and component name.
fn first_non_finite(map: Map, inputs: &[f64]) -> DomainError {
    let mut offset = 0;
    for port in map.inputs() {
        let values = &inputs[offset..offset + port.len];
        offset += port.len;
        if let Some((k, &value)) = values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return DomainError::NonFinite {
                port: port.name,
                component: port.components[k],
                value,
            };
        }
    }
    DomainError::Length {
        expected: map.input_len(),
        got: inputs.len(),
    }
}

/// Checks that `inputs` — the inputs of `map` concatenated in the order of [`Map::inputs`], as
/// [`Map::evaluate`] takes them — lie in the maps' documented domain (module documentation).
/// The first violation is returned, in port order (finiteness first). To check many points of
/// one map, locate its ports once with [`Domain::of`].
///
/// # Errors
/// [`DomainError`]: the port, the component and the value outside the domain.
pub fn check(map: Map, inputs: &[f64]) -> Result<(), DomainError> {
    Domain::of(map).check(inputs)
}

#[cfg(test)]
mod tests {
    use super::*;

    const PARAMS: [f64; 5] = [0.5, 9.81, 1.5e-3, 1.5e-3, 2.8e-3];

    /// The inputs of `map` with every port zero except `params` (and `xi` = 1 where present).
    fn zero_inputs(map: Map) -> [f64; Map::MAX_INPUT_LEN] {
        let mut inputs = [0.0; Map::MAX_INPUT_LEN];
        let mut offset = 0;
        for port in map.inputs() {
            match port.name {
                "params" => inputs[offset..offset + port.len].copy_from_slice(&PARAMS),
                "xi" => inputs[offset] = 1.0,
                _ => {}
            }
            offset += port.len;
        }
        inputs
    }

    /// At rest every map's inputs are inside; a wrong length is refused, never indexed.
    #[test]
    fn rest_is_inside_for_every_map_and_lengths_are_checked() {
        for map in Map::ALL {
            let inputs = zero_inputs(map);
            assert_eq!(check(map, &inputs[..map.input_len()]), Ok(()), "{map:?}");
            assert!(matches!(
                check(map, &inputs[..map.input_len() - 1]),
                Err(DomainError::Length { .. })
            ));
        }
    }

    /// The boundary values themselves are outside (strict inequalities), just inside is inside.
    #[test]
    fn boundaries_are_strict() {
        let map = Map::StateToFlat;
        let mut inputs = zero_inputs(map);
        let inputs = &mut inputs[..map.input_len()];
        let xi = layout::chi::LEN;
        inputs[xi] = 0.0;
        assert_eq!(check(map, inputs), Err(DomainError::Thrust { value: 0.0 }));
        inputs[xi] = f64::MIN_POSITIVE;
        assert_eq!(check(map, inputs), Ok(()));
        let right = core::f64::consts::FRAC_PI_2;
        inputs[layout::chi::THETA] = -right;
        assert!(matches!(
            check(map, inputs),
            Err(DomainError::Tilt {
                component: "theta",
                ..
            })
        ));
        inputs[layout::chi::THETA] = -1.5707963267948963; // the next double towards 0
        assert_eq!(check(map, inputs), Ok(()));
        inputs[layout::chi::X] = f64::NAN;
        assert!(matches!(
            check(map, inputs),
            Err(DomainError::NonFinite {
                port: "chi",
                component: "x",
                ..
            })
        ));
    }

    /// α3 = z̈ + g + d_xy ż with drag: falling at 20 m/s with d_xy = 0.5 is outside (α3 =
    /// g − 10), at 19 m/s inside; d_z alone can make the thrust negative with α3 = g.
    #[test]
    fn the_drag_term_enters_the_vertical_part_and_the_thrust() {
        let map = Map::DragFlatToInput;
        let mut inputs = zero_inputs(map);
        let inputs = &mut inputs[..map.input_len()];
        let drag = layout::jet::LEN + layout::params::LEN;
        inputs[drag..drag + 2].copy_from_slice(&[0.5, 0.5]);
        inputs[layout::jet::Z_D1] = -20.0;
        assert!(matches!(
            check(map, inputs),
            Err(DomainError::Vertical {
                port: "jet",
                drag: true,
                ..
            })
        ));
        inputs[layout::jet::Z_D1] = -19.0;
        assert_eq!(check(map, inputs), Ok(()));
        // d_z = 2 at 5 m/s downwards: thrust per mass g − 2·5·g/g = −0.19 with α = g e3.
        inputs[drag..drag + 2].copy_from_slice(&[0.0, 2.0]);
        inputs[layout::jet::Z_D1] = -5.0;
        let Err(DomainError::DragThrust { value, .. }) = check(map, inputs) else {
            panic!("{:?}", check(map, inputs));
        };
        assert!((value - (9.81 - 10.0)).abs() < 1e-12, "{value}");
    }
}
