"""Stability monitors evaluated at every output of a run.

Each monitor is an equal-style LAMMPS variable (defined by the templates) and a limit; the
driver evaluates them when a chunk of steps ends on an output step and stops the run when one
is not finite or exceeds its limit. The limits, with reasons:

* non-finite positions or velocities: any (the run has blown up);
* largest density deviation ``|rho/rho0 - 1|`` of the fluid: 0.1 (the sound speed is chosen for
  0.01; at ten times that the flow is no longer quasi-incompressible);
* largest fluid speed over the speed of sound: 0.5 (density variation ~ Ma^2 = 25 %);
* fluid particles inside a wall or a body: any; inside means a solid fraction (the share of
  the particle's kernel sum from solid neighbours) above 0.6: 0.25 next to a flat wall, 0.49
  alone in a film one particle thick between two solids, 0.63 on a site of a solid's
  outermost layer (fluid sweeping past a turning lattice body reaches ~0.4);
* particles of two bodies within half their spacing (overlapping bodies): any.
"""

from __future__ import annotations

from .plan import Plan

DENSITY_LIMIT = 0.1
MACH_LIMIT = 0.5
#: solid fraction above which a fluid particle is inside a wall or a body: on the simple cubic
#: lattice with R = 3.4 dx a fluid particle next to a flat wall has 0.25, one alone in a film
#: one particle thick between two solids 0.49, one that took a site of a solid's outermost
#: layer 0.63 and one a layer deeper 0.86
SOLID_FRACTION_LIMIT = 0.6


def monitors(plan: Plan) -> list[dict]:
    """Name, LAMMPS variable, limit and description of each monitor of a plan."""
    items = [
        {
            "name": "non-finite values",
            "variable": "monitor_nonfinite",
            "limit": 0.0,
            "what": "positions or velocities that are NaN or infinite",
        },
        {
            "name": "density deviation",
            "variable": "monitor_density",
            "limit": DENSITY_LIMIT,
            "what": "largest |rho/rho0 - 1| of the fluid",
        },
        {
            "name": "speed",
            "variable": "monitor_mach",
            "limit": MACH_LIMIT,
            "what": "largest fluid speed over the speed of sound",
        },
        {
            "name": "fluid in a solid",
            "variable": "monitor_in_solid",
            "limit": 0.0,
            "what": f"fluid particles inside a wall or a body (solid fraction above "
            f"{SOLID_FRACTION_LIMIT})",
        },
    ]
    if plan.geometry.bodies:
        items.append(
            {
                "name": "overlapping bodies",
                "variable": "monitor_overlap",
                "limit": 0.0,
                "what": "particles of two bodies within half their spacing",
            }
        )
    return items


def overlap_distance(plan: Plan) -> float:
    """Half the smallest particle spacing inside any body (lattice bodies: dx/2) [m]."""
    from scipy.spatial import cKDTree  # scipy comes with MDAnalysis

    spacing = plan.geometry.spacing
    for bg in plan.geometry.bodies:
        if bg.body.shape == "points" and bg.n_particles > 1:
            # each point's nearest other point (k = 2: the first is the point itself)
            distances, _ = cKDTree(bg.unwrapped).query(bg.unwrapped, k=2)
            spacing = min(spacing, float(distances[:, 1].min()))
    return 0.5 * spacing
