//! Python bindings of aerolink (pyo3 + maturin); this crate links the Rust crates the Python
//! package will expose. The bindings themselves land with the Python issue.

pub use aerolink_sim as sim;
