"""Analytic and synthetic reference problems (never used on production paths).

- ``beams``: static elastica, Euler-Bernoulli modes, the cantilever of method Fig. S2A
- ``swimmer``: the driven free-free 'swimmer' of method section 5.2 (S34-S36)
- ``flows``: flow fields with exact fluid forces (uniform, hydrostatic, Stokes sphere, Stokeslets)
- ``dumps``: a writer of IBAMR-format VisIt dumps on a multi-level hierarchy
- ``larva``: the bundled larva-like trial: travelling curvature wave kinematics
- ``production``: production-size dumps around the larva (l/250, hundreds to thousands of patches)
- ``stokeslet_body``, ``accelerating_sphere``, ``accelerated_spindle``: exact checks of the
  fluid-force extraction and the control volume
- ``_kernels``: the compiled Stokeslet sums of ``flows``
"""
