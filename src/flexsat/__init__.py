"""flexsat: dynamics of flexible spacecraft and multibody systems of geometrically exact rods."""

from .model import Model, ModelError, load_model, loads_model
from .results import Results
from .simulate import SolverError, simulate

__all__ = ["Model", "ModelError", "Results", "SolverError", "load_model", "loads_model",
           "simulate"]
