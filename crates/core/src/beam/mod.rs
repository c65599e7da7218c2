//! Euler–Bernoulli modal model of a flexible bar carrying rotor modules (RVM paper, Sec. III).
