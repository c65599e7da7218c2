//! Flexible bar with rotor modules (RVM paper): gramians, LQR, placement, module design.
