"""The IBAMR fluid source: VisIt dumps to fluid forces per unit length along the body.

- ``reader``: IBAMR VisIt dumps (SAMRAI HDF5), read lazily, patch by patch
- ``bricks``: one level's data in bricks of grid points, where the stencils reach
  (``_brick_kernels``: which bricks, and the copy of a patch into them, compiled)
- ``sampler``: sampling an AMR hierarchy in bricks: finest covering level, interpolation,
  gradients (``_kernels``: its compiled inner loops)
- ``surface``: the offset body surface from centreline and sections
- ``traction``: S1-S3 on faces, grouped into forces per unit length
- ``quadrature``: the rules of the volume inside the offset surface and of the annular faces
- ``controlvolume``: the force on the body: momentum flux, enclosed and body momentum, rates
  (``_volume_kernels``: the enclosed rule, its sums and the surface's offset curves, compiled)
- ``case``: an IBAMR trial's fluid, surface, control volume, pressure reference and grid checks
- ``interior``: the fluid inside the body: does it follow the body, are kinematics and dumps in step
- ``extraction``: per dump and per chunk of dumps (the checks of grid against body)
- ``chunk``: a chunk's per-dump rows as one dataset
- ``gather``: chunks into fluid_forces.nc, with the control volume's time derivatives
- ``flowroute``: N, Q, M straight from the flow (immersed-boundary force density), to validate

Nothing is imported here.
"""
