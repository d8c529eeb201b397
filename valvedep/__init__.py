"""valvedep — fuel-gum (colloid) deposition in fuel servo-valve spool clearances.

Rooms (subpackages): ``geometry`` (scenes and meshes), ``flow`` (fuel properties and the
Stokes / Navier–Stokes solve), ``particles`` (materials, contact mechanics and the adhesion
criterion, the Lagrangian tracker), ``coupling`` (the time loop, deposition and sticking
risk) and ``cases`` (case files, runner, sweeps, verifications). All quantities are SI.
"""

from .errors import (CalibrationError, CaseError, CheckpointError, FuelModelError, GeometryError,
                     InputError, MaterialError, SolverError, UnitError, ValvedepError)

__version__ = "0.1.0"

__all__ = ["ValvedepError", "InputError", "UnitError", "MaterialError", "CalibrationError",
           "GeometryError", "SolverError", "FuelModelError", "CaseError", "CheckpointError",
           "__version__"]
