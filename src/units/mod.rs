//! Units and dimensional analysis.
//!
//! Every parameter and variable of a model declares a unit; numbers in model files and on the
//! command line may carry one (`"10.5 deg"`, `"1620 rpm"`, `"45.5 in"`, `"164 km/h"`) and are
//! converted to SI when loaded, so the rest of the engine computes in coherent SI only. Equations
//! are checked for dimensional consistency at load ([`check`]), and an error names the two
//! dimensions that disagree.
//!
//! - [`dimension`]: [`Dimension`], exponents over the seven SI base dimensions (rational, so
//!   `sqrt` is exact).
//! - [`unit`](mod@unit): [`Unit`] (scale, offset, dimension) and [`parse_unit`] for `kg*m^2`, `km/h`, …;
//!   the symbol table with its sources lives in `table.rs`.
//! - [`quantity`]: [`parse_quantity`] and [`quantity_in`] for `"<number> <unit>"` strings.
//! - [`check`]: dimension inference over expressions of the arena.
//!
//! # Angles are dimensionless
//!
//! As in the SI, `rad = 1`: `deg` is the pure number π/180, `rev` is 2π and `rpm` is
//! 2π/60 · 1/s. So `"90 deg"` parses to 1.5708 with dimension [`Dimension::NONE`], an angular
//! velocity has dimension `1/s` (the same as `Hz`), and a torque in `N*m` and a torsional
//! stiffness in `N*m/rad` have the *same* dimension. The checker therefore cannot catch a missing
//! `/rad`, but neither does it reject the correct `tau = k * phi`, and `sin(phi)` accepts an angle
//! without ceremony. Conversions are always right: `"1 rev"` is 2π whatever the context.
//!
//! # Bare numbers
//!
//! [`quantity_in`] takes a number without a unit to be in SI already (the command line says "a
//! bare number means SI"); [`quantity_in_unit`] takes it to be in a declared unit instead.

pub mod check;
pub mod dimension;
mod error;
pub mod quantity;
mod table;
pub mod unit;

pub use check::{check_equation, infer, Dim, DimChecker, DimContext, DimError};
pub use dimension::Dimension;
pub use error::UnitError;
pub use quantity::{parse_quantity, quantity_in, quantity_in_unit, Quantity};
pub use unit::{parse_unit, Unit};
