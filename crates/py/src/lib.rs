//! Python bindings of aerolink (pyo3 + numpy), built by maturin into the Python package
//! `aerolink` (`pip install ./crates/py`).
//!
//! The native module `aerolink._aerolink` holds the classes; the Python modules
//! `aerolink.dragon`, `aerolink.rvm` and `aerolink.sim` re-export them. Every binding calls the
//! same Rust structs the flight code, the simulator and the CLI use (`RobotModel`,
//! `FlightController`, `PoseController`, `Allocator`, `BarSpec`, `run_scenario`), so what Python
//! computes is what flies.
//!
//! Conventions: SI units, `f64`; inputs are float arrays (anything `numpy.asarray` turns into a
//! real array), checked for shape and finiteness; bad input raises `ValueError` (or `TypeError`
//! for a wrong dtype) naming the argument, a numerical failure `RuntimeError` with the core's
//! message. Nothing panics across the boundary: the core never panics, and shapes are checked
//! before any indexing.

pub mod arrays;
pub mod dragon;
#[cfg(feature = "ipc")]
pub mod ipc;
#[cfg(feature = "sim")]
pub mod rig;
pub mod rvm;
#[cfg(feature = "sim")]
pub mod sim;

use pyo3::prelude::*;

/// The native extension module `aerolink._aerolink`.
#[pymodule]
fn _aerolink(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    dragon::register(m)?;
    rvm::register(m)?;
    #[cfg(feature = "sim")]
    sim::register(m)?;
    #[cfg(feature = "sim")]
    rig::register(m)?;
    #[cfg(feature = "ipc")]
    ipc::register(m)?;
    Ok(())
}
