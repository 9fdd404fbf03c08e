"""Result Datasets: schema, validation, netCDF i/o."""
from .io import decode, encode, load_result, save_result
from .options import solver_options, work_count
from .schema import ENERGY_COMPONENTS, make_result, summary, validate

__all__ = ["ENERGY_COMPONENTS", "decode", "encode", "load_result", "make_result",
           "save_result", "solver_options", "work_count", "summary", "validate"]
