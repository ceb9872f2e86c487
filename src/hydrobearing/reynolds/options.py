"""Model options: film model, cavitation model, boundary pressures, tolerances (the case file's ``[model]``)."""

from __future__ import annotations

from dataclasses import dataclass

from .._checks import check_choice, check_finite, check_int, check_range
from .cavitation import CAVITATION_MODELS, DEFAULT_CAVITATION, CavitationModel
from .film import FILM_MODELS

COEFFICIENT_METHODS = ("perturbation", "least-squares")


@dataclass(frozen=True)
class ModelOptions:
    """How the film is modelled and solved.

    film : ``"curved"`` (cylindrical coordinates, curvature kept — the default) or ``"classical"`` (thin film)
    cavitation : a name in :data:`~hydrobearing.reynolds.cavitation.CAVITATION_MODELS`: ``"gumbel"``
        (half-Sommerfeld: solve, then clip p at p_cav when integrating) or ``"reynolds"`` (Swift–Stieber:
        p ≥ p_cav with ∂p/∂n = 0 at rupture, a complementarity problem); :attr:`cavitation_model` is its strategy
    p_in, p_out : pressure at z = 0 and z = L, Pa (gauge)
    p_cav : cavitation pressure, Pa (gauge)
    tolerance : relative complementarity tolerance of the Reynolds cavitation solve
    max_iterations : active-set iterations allowed for the Reynolds cavitation solve
    coefficients : method of the dynamic coefficients, ``"perturbation"`` or ``"least-squares"``
    """

    film: str = "curved"
    cavitation: str = DEFAULT_CAVITATION
    p_in: float = 0.0
    p_out: float = 0.0
    p_cav: float = 0.0
    tolerance: float = 1e-10
    max_iterations: int = 100
    coefficients: str = "perturbation"

    def __post_init__(self) -> None:
        check_choice("film", self.film, FILM_MODELS)
        check_choice("cavitation", self.cavitation, CAVITATION_MODELS)
        check_choice("coefficients", self.coefficients, COEFFICIENT_METHODS)
        for name in ("p_in", "p_out", "p_cav"):
            object.__setattr__(self, name, check_finite(name, getattr(self, name)))
        object.__setattr__(self, "tolerance", check_range("tolerance", self.tolerance, 0.0, 1e-2, closed="right"))
        object.__setattr__(self, "max_iterations", check_int("max_iterations", self.max_iterations, 1))

    @property
    def cavitation_model(self) -> CavitationModel:
        """The strategy of :attr:`cavitation` (:mod:`hydrobearing.reynolds.cavitation`)."""
        return CAVITATION_MODELS[self.cavitation]
