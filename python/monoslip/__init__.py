"""monoslip: a straddle-type monorail train over a steel-concrete composite track beam with
the longitudinal slip between slab and girder resolved by the model.

All quantities are SI: N, m, kg, s, rad; connection stiffness is per unit length of beam,
N/m^2.
"""

from . import fatigue, indices
from ._blas import one_thread as one_blas_thread
from ._core import EigenproblemError, RunawayError, SingularMatrixError
from ._version import __version__ as __version__
from .beam import BeamResponse, Connection, Modes, Studs, TrackBeam
from .fatigue import FatigueCheck, SNCurve
from .irregularity import Irregularity, ProfileGrid
from .regions import SlipRegions, slip_regions
from .search import slip_search
from .section import CompositeSection, LayerProperties, Material, StudLine
from .simulate import Result, Scenario, simulate
from .speed_profile import SpeedProfile
from .substructure import Bearing, Pier, PierSection, Viaduct
from .sweep import ScenarioSpec, SweepResult, slip_study, sweep
from .vehicle import AirSpring, Body, Car, Coupler, Train, Tyre, TyreTable
from .verification import verify

__all__ = [
    "CompositeSection",
    "LayerProperties",
    "Material",
    "StudLine",
    "Connection",
    "Studs",
    "TrackBeam",
    "Viaduct",
    "Pier",
    "PierSection",
    "Bearing",
    "BeamResponse",
    "Modes",
    "AirSpring",
    "Body",
    "Car",
    "Coupler",
    "Train",
    "Tyre",
    "TyreTable",
    "Irregularity",
    "ProfileGrid",
    "Result",
    "Scenario",
    "SpeedProfile",
    "simulate",
    "ScenarioSpec",
    "SweepResult",
    "slip_study",
    "sweep",
    "SlipRegions",
    "slip_regions",
    "slip_search",
    "indices",
    "fatigue",
    "FatigueCheck",
    "SNCurve",
    "one_blas_thread",
    "verify",
    "SingularMatrixError",
    "EigenproblemError",
    "RunawayError",
]
