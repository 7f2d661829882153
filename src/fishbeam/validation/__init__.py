"""Validation: the studies of sections 5 and 6 and the reference problems they run on, one
module per study so that a validation target's code hash covers only what it runs.

- ``beams``: the cantilever against the elastica (Fig. S2A); the reference swimmer
  reconstructed by the inverse (Figs. S2B-E, S3)
- ``offsets``: surface-offset and grid studies on the Stokeslet body (Fig. S4)
- ``comparisons``: differences between two trials' maps (larva against its known forces, RFT, EBT)
- ``eel3d``: IBAMR's eel3d against IBAMR's own force and power, and against N, Q, M straight
  from its flow
- ``reference``: analytic and synthetic problems (elastica, modes, swimmer, exact flows, IBAMR
  dump writer, the bundled larva)

Nothing is imported here.
"""
