"""The forces of the fluid on the body, from any source, as ``fluid_forces.nc``.

- ``dataset``: the fluid_forces.nc contract: its one constructor, the sources
- ``precomputed``: forces computed elsewhere, read and checked
- ``reduced_order``: resistive-force and elongated-body theory from the kinematics
- ``regrid``: fluid forces on the kinematics' grid and into the head frame
- ``ibamr``: the IBAMR source: dumps to forces per unit length (its own package)

Nothing is imported here.
"""
