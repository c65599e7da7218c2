"""Rotor vibration-suppression modules (RVMs) on a flexible bar (RVM paper).

* :class:`Bar` -- the clamped Euler-Bernoulli bar with modules in its boundary conditions:
  ``modes(n)`` (Sec. III-A, eq. 5-9), ``state_space()`` (eq. 10), ``gramian()`` (eq. 12-15,
  Theorem 2), ``placement_map()`` (Fig. 4), ``place()``, ``lqr(q, r)`` (Sec. IV-D),
  ``feedforward()`` (Sec. IV-A).
* :func:`design_module` -- the module design optimisation of eq. 1-4.
"""

from ._aerolink import Bar, Feedforward, Lqr, Modes, ModuleDesign, Placement, design_module

__all__ = ["Bar", "Feedforward", "Lqr", "Modes", "ModuleDesign", "Placement", "design_module"]
