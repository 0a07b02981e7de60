"""The rotor spacecraft of Levinson (1977): the Appendix A program, derived
with formac, and its numerical simulation.

>>> from rotor_example import load_model, PAPER_PARAMS
>>> model = load_model()                       # doctest: +SKIP
>>> res = model.simulate(PAPER_PARAMS)         # doctest: +SKIP
"""

from rotor_example.model import RotorModel, SimulationResult, load_model
from rotor_example.params import PAPER_PARAMS, validate_params

__all__ = ["PAPER_PARAMS", "RotorModel", "SimulationResult", "load_model", "validate_params"]
