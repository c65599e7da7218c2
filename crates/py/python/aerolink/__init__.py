"""aerolink: flight control and simulation for distributed-rotor robots.

Submodules
----------
dragon
    DRAGON-type articulated aerial robots (Zhao, Okada, Inaba, IJRR 2022): kinematics and the
    wrench matrix Q (eq. 1-4), allocation (eq. 31-32, 45-76), feasibility (eq. 5-10, 77-81),
    pose control (eq. 23-30, 40-44) and the full control step.
rvm
    Rotor vibration-suppression modules on a flexible bar: modes (Sec. III-A), state space
    (eq. 10), gramians and placement maps (Theorem 2, Fig. 4), feed-forward, LQR, module
    design (eq. 1-4).
sim
    The rapier3d flight simulator with the core controller: scenarios, metrics, time series,
    MCAP logs.
sweep
    Studies: a function of one parameter point over a grid or a seeded Monte Carlo sample, on a
    local process pool or on Ray, with retries, Parquet output and resume (``import
    aerolink.sweep``; not imported here).

All quantities are SI, float64 numpy arrays in and out.
"""

from . import _aerolink
from . import dragon, rvm

__version__: str = _aerolink.__version__

try:  # the simulator is an optional part of the build (Cargo feature "sim", on by default)
    from . import sim
except ImportError:  # pragma: no cover
    sim = None  # type: ignore[assignment]

__all__ = ["__version__", "dragon", "rvm", "sim"]
