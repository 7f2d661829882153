"""The fish as a 2-D large-deformation beam: its equations and the solvers that use them.

- ``beam``: the beam equations S6, S10-S12, S16, S20-S22 (used by both solvers)
- ``splines``: control-point spline bases
- ``inverse``: fit of N, Q, M to the balances (section 3)
- ``power``: S17-S19
- ``uncertainty``: uncertainty bands on N, Q and M (tracking noise, surface offset, spline basis)
- ``forward``: backward Euler + scaled Newton-Raphson on ``beam`` (section 4): the method's
  finite volumes and fourth-order Hermite elements (``forward.hermite``)

Nothing is imported here.
"""
