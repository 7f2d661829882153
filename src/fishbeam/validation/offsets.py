"""The surface-offset and grid studies (Fig. S4) on the Stokeslet body, whose net force is exact."""

from __future__ import annotations

import warnings

import numpy as np

from fishbeam.fluid.ibamr.extraction import ControlVolume, IBAMRCase, SurfaceParameters, extract_fluid_forces
from fishbeam.units import CFDUnits
from fishbeam.validation.reference.stokeslet_body import StokesletBody


def steady_case(viscosity, surface=SurfaceParameters(), *, fluid_density=1000.0, units=CFDUnits()):
    """The case of one dump of a steady flow (SI units by default): the traction on the offset
    surface as the force (no control volume: nothing to differentiate in time)."""
    return IBAMRCase(fluid_density, viscosity, units=units, surface=surface, control=ControlVolume(enabled=False))


def offset_study(body, offsets, chosen, folder, surface_kw=None, *, bar_percent: float):
    """Method Fig. S4A on the Stokeslet body: net-force error against surface offset.

    ``body.interior = "rest"`` gives the field the non-physical interior of an immersed-boundary
    solution (fluid at rest inside the skin), so that surfaces whose sampling stencils reach
    into the body are penalised as in the method.
    """

    dump = body.write_dump(folder)
    kin, morph = body.kinematics([-1e-3, 1e-3]), body.morphology()
    exact = body.net_force()
    table = []
    for off in sorted(set(list(offsets) + [chosen])):
        sp = SurfaceParameters(offset=off, offset_unit="m", **(surface_kw or {}))
        with warnings.catch_warnings():  # the study sweeps offsets below 1.5 cells on purpose
            warnings.simplefilter("ignore", UserWarning)
            ff = extract_fluid_forces([dump], kin, morph, steady_case(body.viscosity, sp))
        F = ff.total_force.values[0]
        table.append(
            {
                "offset": off,
                "error_percent": float(100 * np.linalg.norm(F - exact) / np.linalg.norm(exact)),
                "force": F.tolist(),
            }
        )
    fine_dx = float(body.max_width / body.cells_across)
    summary = {
        "exact_force": exact.tolist(),
        "table": table,
        "chosen_offset": chosen,
        "finest_cell": fine_dx,
        "interior": body.interior,
        "chosen_error_percent": next(r["error_percent"] for r in table if r["offset"] == chosen),
        "bar_percent": bar_percent,
    }
    return summary


def grid_study(cells_across, offset, folder, surface_kw=None):
    """Method Fig. S4B analogue: net-force error of the Stokeslet body (smooth interior) against
    the finest cell size, at a fixed surface offset and a fine surface mesh."""
    from pathlib import Path

    table = []
    for c in cells_across:
        body = StokesletBody(cells_across=c)
        dump = body.write_dump(Path(folder) / f"cells{c}" / "visit_dump.00000")
        with warnings.catch_warnings():  # coarse grids of the study put the offset under 1.5 cells
            warnings.simplefilter("ignore", UserWarning)
            sp = SurfaceParameters(offset=offset, offset_unit="m", **(surface_kw or {}))
            ff = extract_fluid_forces(
                [dump], body.kinematics([-1e-3, 1e-3]), body.morphology(), steady_case(body.viscosity, sp)
            )
        exact = body.net_force()
        err = np.linalg.norm(ff.total_force.values[0] - exact) / np.linalg.norm(exact)
        table.append({"cells_across": c, "finest_cell": body.max_width / c, "error_percent": float(100 * err)})
    return table
