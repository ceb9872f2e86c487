"""What is integrated from a pressure field: film force, extreme values, friction, power loss, side flow.

Forces (docs/conventions.md): f_x = −∫∫ p cos θ R_i dθ dz, f_y = −∫∫ p sin θ R_i dθ dz on the rotor, of the
load-carrying pressure max(p − p_cav, 0) (a uniform p_cav gives no net force), integrated by
:mod:`hydrobearing.reynolds.quadrature` so that the force is smooth across the film-rupture line.

Friction uses the thin-film wall shear on the rotor, τ = μ U / h + (h / 2 R_i) ∂p/∂θ (Couette + Poiseuille),
over the whole circumference (the cavitated region is taken as full film, as Petroff does: an upper bound
of the Couette loss; a film-fraction model would need the Elrod/JFO mass-conserving formulation).
Side flow is the axial volume flow leaving both end planes, ∮ C2 ∂p/∂z dθ (C2 = −R h³/12μ in the thin-film
limit), with second-order one-sided derivatives at the ends. With Gumbel cavitation it is the flow of the
clipped field, which (like the Gumbel model itself) does not conserve mass where the film cavitates; with
Reynolds cavitation the discrete flow balances.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .film import film_coefficients
from .pressure import PressureSolution


@dataclass(frozen=True)
class FilmLoads:
    """Integrated results of a pressure field (SI; angles θ in rad, CCW from +x).

    force : (fx, fy) N on the rotor; force_radial / force_tangential : along the line of centres (positive
    from the stator centre towards the rotor centre) and across it (positive in the direction of rotation);
    max_pressure Pa at (max_pressure_theta, max_pressure_z); min_film m at (min_film_theta, min_film_z);
    friction_torque N·m (resisting the rotation); power_loss W; side_flow m³/s (leaving both ends).
    """

    force: tuple[float, float]
    force_radial: float
    force_tangential: float
    max_pressure: float
    max_pressure_theta: float
    max_pressure_z: float
    min_film: float
    min_film_theta: float
    min_film_z: float
    friction_torque: float
    power_loss: float
    side_flow: float

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["force"] = [float(self.force[0]), float(self.force[1])]
        d["max_pressure_angle_deg"] = math.degrees(self.max_pressure_theta)
        d["min_film_angle_deg"] = math.degrees(self.min_film_theta)
        return {k: (float(v) if not isinstance(v, list) else v) for k, v in d.items()}


def film_force(solution: PressureSolution) -> np.ndarray:
    """Film force (fx, fy) on the rotor, N."""
    return solution.force_gradient()[0].copy()


def film_loads(solution: PressureSolution) -> FilmLoads:
    """All integrated quantities of ``solution``."""
    grid, bearing = solution.grid, solution.bearing
    p, h = solution.pressure, solution.film_thickness
    fx, fy = film_force(solution)
    alpha = solution.position.angle
    f_r = fx * math.cos(alpha) + fy * math.sin(alpha)
    f_t = -fx * math.sin(alpha) + fy * math.cos(alpha)

    k_max = int(np.argmax(p))
    j_p, i_p = np.unravel_index(k_max, p.shape)
    k_min = int(np.argmin(h))
    j_h, i_h = np.unravel_index(k_min, h.shape)

    radius = bearing.rotor_radius
    mu = solution.fluid.viscosity
    surface_speed = solution.speed * radius
    dp_dtheta = (np.roll(p, -1, axis=0) - np.roll(p, 1, axis=0)) / (2.0 * grid.dtheta)
    shear = mu * surface_speed / h + h / (2.0 * radius) * dp_dtheta
    torque = float(grid.integrate(shear) * radius**2)

    _, c2 = film_coefficients(
        solution.operator.stator_surface, solution.operator.rotor_surface, mu, solution.options.film
    )
    dz = grid.dz
    dpdz_0 = (-3.0 * p[:, 0] + 4.0 * p[:, 1] - p[:, 2]) / (2.0 * dz)
    dpdz_L = (3.0 * p[:, -1] - 4.0 * p[:, -2] + p[:, -3]) / (2.0 * dz)
    side_flow = float(np.sum(c2[:, -1] * dpdz_L - c2[:, 0] * dpdz_0) * grid.dtheta)

    return FilmLoads(
        force=(float(fx), float(fy)),
        force_radial=float(f_r),
        force_tangential=float(f_t),
        max_pressure=float(p.flat[k_max]),
        max_pressure_theta=float(grid.theta[j_p]),
        max_pressure_z=float(grid.z[i_p]),
        min_film=float(h.flat[k_min]),
        min_film_theta=float(grid.theta[j_h]),
        min_film_z=float(grid.z[i_h]),
        friction_torque=torque,
        power_loss=torque * solution.speed,
        side_flow=side_flow,
    )
