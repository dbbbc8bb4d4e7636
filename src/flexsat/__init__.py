"""flexsat: dynamics of flexible spacecraft and multibody systems of geometrically exact rods."""

from .errors import ModelError, SolverError
from .model import Model, load_model, loads_model
from .results import Results
from .simulation import Simulation, simulate
from .sweeps import sweep

__all__ = ["Model", "ModelError", "Results", "Simulation", "SolverError", "load_model",
           "loads_model", "simulate", "sweep"]
