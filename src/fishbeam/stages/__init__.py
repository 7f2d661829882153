"""One module per workflow stage, each composing only the library modules its stage uses (the
workflow scripts read inputs, call one of these functions and write outputs; a rule's code hash
follows exactly these imports, so editing the AMR sampler does not re-run the head-frame stage).

- ``trial``: :func:`~fishbeam.stages.trial.open_trial`: kinematics and morphology, checked together
- ``frames``: :func:`~fishbeam.stages.frames.fictitious`: head frame and fictitious forces
- ``ibamr``: :func:`~fishbeam.stages.ibamr.fluid_chunk`: per-dump fluid-force terms of a chunk
  (:func:`~fishbeam.stages.ibamr.fluid_chunks`: at several offsets in one pass)
- ``inverse``: :func:`~fishbeam.stages.inverse.internal_forces`: N, Q, M (inverse dynamics)
- ``power``: :func:`~fishbeam.stages.power.power`: power, kinetic energy and its rate
- ``uncertainty``: :func:`~fishbeam.stages.uncertainty.trial_uncertainty`: the bands of N, Q, M

Nothing is imported here: importing one stage does not load the others.
"""
