//! Integration tests of aerolink-ipc (one test binary).

mod round_trip;
