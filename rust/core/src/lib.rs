//! flexcraft-core: the modal physical model of branched flexible spacecraft.
//!
//! Data flows one way: a flat [`Description`] (element kinds and their parameters,
//! as the Python package validates and flattens them) → per-element mass and
//! stiffness blocks ([`elements`]) → static condensation ([`condense`]) → the
//! assembled Lagrange model ([`assembly`]) → the modal physical model ([`modal`]):
//! unconstrained frequencies ω_i and excitability coefficients k_i (the paper's
//! eq. 13).
//!
//! ```
//! use flexcraft_core::{Description, ElementKind, Translation, modal::ModalSolution};
//! // A hub (10 kg·m² about z) with one point-like hinged panel on a 1 m arm.
//! let hub = [100.0, 10.0, 0.0, 0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 10.0];
//! let panel = [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 2.0,
//!              0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 50.0];
//! let desc = Description::from_parts(
//!     Translation::Locked,
//!     vec![ElementKind::Hub, ElementKind::HingedPanel],
//!     &[&hub[..], &panel[..]],
//! ).unwrap();
//! let sol = ModalSolution::compute(&desc, &Default::default()).unwrap();
//! let z = sol.axis(2);
//! // Closed form: k = m R² / J0 = 2 · 2² / 10.
//! assert!((z.k[0] - 0.8).abs() < 1e-12);
//! ```

// `!(x > 0.0)` is how a check here rejects NaN along with the out-of-range values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod assembly;
pub mod brent;
pub mod condense;
pub mod constrained;
pub mod control;
pub mod description;
pub mod elements;
pub mod error;
pub mod linalg;
pub mod loop_analysis;
pub mod modal;
pub mod phase;
pub mod portrait;
pub mod soft_modes;
pub mod structured;
pub mod transfer;

pub use description::{Description, ElementKind, Translation};
pub use error::{CoreError, Result};
