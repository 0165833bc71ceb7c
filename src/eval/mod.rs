//! The compiled evaluator: compile a reduced system once, evaluate it many times without
//! allocating.
//!
//! The reducer hands over expressions over a fixed layout (`Var(i)` = `y[i]`, `Der(i)` = `yp[i]`,
//! `Param(k)` = `p[k]`, `Time` = `t`). [`CompiledDae::compile`] turns the residuals, their
//! Jacobian, the root functions and the outputs into flat tapes of compact instructions over a
//! register file (module `tape`); the compiled object is immutable and `Send + Sync`, and all scratch
//! lives in a [`Workspace`] made once per thread. Parameters are runtime inputs, never baked in,
//! so one compiled system serves every parameter vector an optimizer tries.
//!
//! Two backends evaluate the tapes ([`Backend`]): the interpreter (module `tape`, the
//! reference) and machine code made from the same tapes with Cranelift on a background thread
//! when the system is compiled (module `native`, through the `fairway_native` crate, the
//! default: the interpreter runs until the machine code is ready); both give the same bits.
//!
//! Stages: [`spec`] (inputs and errors) → `events` (numbering event conditions) → `compile`
//! (arena → tape) → `tape` (interpreter) → `jacobian` (pattern and partials) → `system`
//! (tapes + workspace) → [`Compiled`] (what both forms share) → [`CompiledDae`] / [`CompiledOde`]
//! (how each form is compiled, and its main function and Jacobian).

mod compile;
mod compiled;
mod dae;
mod events;
mod jacobian;
mod native;
mod ode;
mod params;
pub mod spec;
mod system;
mod tape;
mod validate;

#[cfg(test)]
mod tests;

pub use compiled::{Compiled, Explicit, Implicit};
pub use dae::CompiledDae;
pub use native::{default_backend, native_supported, set_default_backend, Backend};
pub use ode::CompiledOde;
pub use params::ParamPrograms;
pub use spec::{DaeSpec, EvalError, Location, OdeSpec, Point, TapeSize, TapeStats};
pub use system::Workspace;

// Both compiled systems are shared across optimizer threads.
const _: () = {
    const fn assert_send_sync<T: Send + Sync + Clone>() {}
    assert_send_sync::<CompiledDae>();
    assert_send_sync::<CompiledOde>();
    assert_send_sync::<Workspace>();
};
