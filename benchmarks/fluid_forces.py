"""Fluid-force extraction benchmark: lazy patch reading against reading every patch.

A Stokeslet body in a domain of several body lengths, each level split into many patches, so
that the body's surface touches a small part of the hierarchy. The lazy path (fishbeam) opens
only the patches that some sample point's stencil needs and differentiates only around the
sample points; the baseline is the whole-field algorithm (load every patch of the dump, form the
gradient fields on all of it, then interpolate to the surface). Both compute the same forces
(asserted), with the same code apart from those two choices (``Sampler(read_all=True)``).

Best of 3 CPU times per path. Last line: ``speedup <baseline time / lazy time>``.
Run: .venv/bin/python benchmarks/fluid_forces.py
"""

import tempfile
import time
from pathlib import Path

import numpy as np

from fishbeam.fluid.ibamr.extraction import CFDUnits, ControlVolume, IBAMRCase, SurfaceParameters, extract_fluid_forces
from fishbeam.fluid.ibamr.reader import VisItDump
from fishbeam.validation.reference.stokeslet_body import StokesletBody
from _record import recorded  # noqa: E402  (benchmarks/_record.py: the docs' benchmark page)


def main():
    body = StokesletBody(cells_across=16, domain_lengths=10.0, patches_per_level=8, wake_lengths=4.0)
    folder = Path(tempfile.mkdtemp()) / "visit_dump.00000"
    t0 = time.process_time()
    body.write_dump(folder)
    print(f"dump written in {time.process_time() - t0:.1f} s CPU")
    kin, morph = body.kinematics([-1e-3, 1e-3]), body.morphology()
    surface = SurfaceParameters()

    with VisItDump.open(folder) as d:
        total_patches = len(d.patches)
    runs = {}
    for name, read_all in (("lazy", False), ("baseline", True)):
        best = np.inf
        for _ in range(3):
            t0 = time.process_time()
            ff = extract_fluid_forces(
                [folder],
                kin,
                morph,
                IBAMRCase(
                    1000.0, body.viscosity, units=CFDUnits(), surface=surface, control=ControlVolume(enabled=False)
                ),
                read_all=read_all,
            )
            best = min(best, time.process_time() - t0)
        runs[name] = (best, ff)
    t_lazy, lazy = runs["lazy"]
    t_base, base = runs["baseline"]
    assert np.allclose(lazy.total_force.values, base.total_force.values, rtol=1e-12, atol=0)
    err = np.linalg.norm(lazy.total_force.values[0] - body.net_force()) / np.linalg.norm(body.net_force())
    print(f"hierarchy: {total_patches} patches; both paths give the same forces")
    print(
        f"lazy:      {t_lazy:.3f} s per dump, {int(lazy.patches_read[0])} patches, "
        f"{int(lazy.bytes_read[0]) / 1e6:.2f} MB read; net-force error {100 * err:.3f} %"
    )
    print(
        f"baseline:  {t_base:.3f} s per dump, {int(base.patches_read[0])} patches, "
        f"{int(base.bytes_read[0]) / 1e6:.2f} MB read (every patch)"
    )
    print(f"speedup {t_base / t_lazy:.1f}")


if __name__ == "__main__":
    with recorded(__file__):
        main()
