"""The case file: one TOML document, validated into frozen dataclasses in SI units.

Every key has exactly one default, declared here next to its unit kind, its allowed range
and a one-line description (``valvedep cases --keys`` prints the table). Strings with units
are accepted where a person would write them ("3 um", "120 C", "5 MPa"); bare numbers are SI.
An unknown section or key, a wrong type or an out-of-range value raises :class:`CaseError`
naming ``section.key``, the value and what is allowed.
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

from ..errors import CaseError, InputError, UnitError
from ..flow.fuel import T_MAX as FUEL_T_MAX, T_MIN as FUEL_T_MIN
from ..particles.adhesion.calibration import DEFAULT_CALIBRATION
from ..units import parse_quantity

AUTO = "auto"


def _f(default, kind=None, lo=None, hi=None, doc="", choices=None, lo_open=False, auto=False,
       optional=False):
    """A schema field: default, unit kind, range [lo, hi] (lo excluded if lo_open), choices."""
    return field(default=default, metadata=dict(kind=kind, lo=lo, hi=hi, doc=doc,
                                                choices=choices, lo_open=lo_open, auto=auto,
                                                optional=optional))


@dataclass(frozen=True)
class GeometryCase:
    scene: str = _f("plain_land", doc="scene builder, or mesh: your own Gmsh file", choices=("plain_land", "grooved_land", "metering_edge", "mesh"))
    file: str | None = _f(None, "str", doc="Gmsh .msh or .geo file of scene = mesh, relative to the case file", optional=True)
    unit: str | None = _f(None, "str", doc="length unit of the mesh file (scene = mesh)", choices=("um", "mm", "m"), optional=True)
    gap: float = _f(3e-6, "length", 0.1e-6, 1e-3, "radial clearance h", lo_open=True)
    land_length: float = _f(1e-3, "length", 1e-6, 0.1, "axial land length L")
    chamber_length: float = _f(0.3e-3, "length", 1e-6, 0.1, "axial length of each chamber")
    chamber_depth: float = _f(0.1e-3, "length", 1e-6, 0.1, "radial depth of the chambers")
    axisymmetric: bool = _f(False, "bool", doc="r-z formulation instead of a planar section")
    spool_radius: float = _f(2.5e-3, "length", 0.1e-3, 0.1, "land radius (planar depth = 2 pi R)")
    groove_count: int = _f(3, "int", 1, 50, "balancing grooves (grooved_land)")
    groove_width: float = _f(0.1e-3, "length", 1e-6, 0.1, "groove width (grooved_land)")
    groove_depth: float = _f(0.05e-3, "length", 1e-6, 0.1, "groove depth (grooved_land)")
    groove_pitch: float = _f(0.3e-3, "length", 1e-6, 0.1, "groove pitch (grooved_land)")
    opening: float = _f(50e-6, "length", 0.0, 0.1, "metering opening x_v (metering_edge)")
    port_width: float = _f(0.4e-3, "length", 1e-6, 0.1, "sleeve port width (metering_edge)")
    port_depth: float = _f(0.2e-3, "length", 1e-6, 0.1, "sleeve port depth (metering_edge)")
    taper: float = _f(0.0, "length", -1e-3, 1e-3, "clearance at the high-pressure end of the land "
                      "minus that at the low-pressure end, machined on the spool (> 0 converging in "
                      "the flow direction; geometry.gap is the narrower end; plain_land; a mesh "
                      "scene's taper comes from its file)")
    eccentricity: float = _f(0.0, None, 0.0, 0.95, "spool offset e over the narrowest concentric "
                             "clearance (epsilon; the lubrication film and the sections around the spool)")
    eccentricity_angle: float = _f(0.0, "angle", -360.0, 360.0, "direction theta_e the spool's axis is "
                                   "displaced to: where the clearance is narrowest (degrees)")


@dataclass(frozen=True)
class DriveCase:
    pressure_drop: float = _f(5e6, "pressure", 0.0, 1e9, "supply-to-return pressure difference")
    flow_rate: float | None = _f(None, "flow_rate", -1.0, 1.0, "drive by flow rate instead (m3/s)", optional=True)
    spool_velocity: float = _f(0.0, "velocity", -100.0, 100.0, "axial spool velocity (dither)")


@dataclass(frozen=True)
class FuelCase:
    name: str = _f("RP-3", doc="fuel (RP-3 / Jet A correlation)", choices=("RP-3", "Jet A", "Jet A-1"))
    temperature: float = _f(393.15, "temperature", FUEL_T_MIN, FUEL_T_MAX, "fuel temperature (-40 to 200 C)")


@dataclass(frozen=True)
class ColloidCase:
    concentration: float | str = _f(AUTO, "concentration", 0.0, 100.0,
                                    "colloid mass concentration; auto = the oxidation model "
                                    "C(T, heating_time, oxygen)", auto=True)
    heating_time: float = _f(8 * 3600.0, "time", 0.0, 1e9, "fuel heating time for C(T, t)")
    oxygen: str = _f("open", doc="O2 during heating: open (replenished, in air) or closed "
                     "(depleting)", choices=("open", "closed"))
    material: str = _f("colloid", doc="particle material")
    De: float = _f(20.05e-6, "length", 1e-8, 1e-2, "Rosin-Rammler size (volume-based)", lo_open=True)
    n: float = _f(0.921, None, 0.1, 10.0, "Rosin-Rammler spread")
    d_min: float = _f(0.5e-6, "length", 1e-8, 1e-3, "smallest simulated colloid", lo_open=True)
    d_max: float = _f(60e-6, "length", 1e-8, 1e-2, "largest simulated colloid", lo_open=True)


@dataclass(frozen=True)
class DebrisCase:
    material: str = _f("iron", doc="debris material", choices=("iron", "copper", "steel440c"))
    iso4406: str | None = _f(None, "str", doc="ISO 4406 code, e.g. '18/16/13' (off if unset)", optional=True)
    as4059: int | None = _f(None, "int", -2, 12, "AS4059 cumulative class (00 as -1, 000 as -2)", optional=True)
    nas1638: int | None = _f(None, "int", -1, 12, "NAS 1638 class (00 as -1)", optional=True)
    mass_concentration: float | None = _f(None, "concentration", 0.0, 100.0,
                                          "gravimetric particulate, e.g. '1.0 mg/L' (AS4059 class "
                                          "shape, 0.8 um membrane to mass_d_top)", lo_open=True, optional=True)
    mass_d_top: float = _f(100e-6, "length", 1e-6, 1e-2, "largest particle of mass_concentration (as4059 shape)")
    mass_shape: str = _f("as4059", doc="size distribution of mass_concentration: the AS4059 class "
                         "shape, or a volume Rosin-Rammler (mass_De, mass_n)",
                         choices=("as4059", "rosin-rammler"))
    mass_De: float | None = _f(None, "length", 1e-8, 1e-2, "Rosin-Rammler size of mass_concentration",
                               lo_open=True, optional=True)
    mass_n: float | None = _f(None, None, 0.1, 10.0, "Rosin-Rammler spread of mass_concentration",
                              optional=True)
    below_4um: str = _f("central", doc="counts below the smallest coded size: the smallest "
                        "interval's power law (central) or the AS4059 table's shallowest / "
                        "steepest exponent", choices=("central", "shallow", "steep"))
    d_min: float = _f(1e-6, "length", 1e-7, 1e-3, "smallest debris", lo_open=True)
    d_max: float = _f(40e-6, "length", 1e-7, 1e-2, "largest debris", lo_open=True)
    parcels: int = _f(200, "int", 1, 10_000_000, "debris parcels when debris is on")


@dataclass(frozen=True)
class FilterCase:
    sizes: tuple[float, ...] | None = _f(None, "length_list", 1e-8, 1e-2, "upstream filter: sizes x of "
                                         "its ratios beta_x(c) (ISO 16889), e.g. ['5 um', '10 um']",
                                         lo_open=True, optional=True)
    beta: tuple[float, ...] | None = _f(None, "number_list", 1.0, 1e12, "filtration ratios beta_x at "
                                        "those sizes (>= 1, non-decreasing)", optional=True)
    applies_to: str = _f("debris", doc="what the filter removes: the debris only, or the colloid "
                         "too (both)", choices=("debris", "both"))


@dataclass(frozen=True)
class PhysicsCase:
    auto: bool = _f(True, "bool", doc="leave out what the dimensionless numbers show negligible")
    navier_stokes: bool | str = _f(AUTO, "bool", doc="Navier-Stokes (true), Stokes (false) or auto", auto=True)
    unsteady_flow: str = _f("auto", doc="when the steady Navier-Stokes solve fails (a fold of its "
                            "branch): integrate the flow in time and track the particles through it "
                            "(auto), or stop with the solver's error (off)", choices=("auto", "off"))
    particle_contacts: bool | str = _f(AUTO, "bool", doc="particle-particle contacts", auto=True)
    lift: bool | str = _f(AUTO, "bool", doc="shear / inertial lift (model: lift_model)", auto=True)
    lift_model: str = _f("wall-bounded", doc="lift model when lift is on: wall-bounded (inertial "
                         "channel lift between two walls, Saffman-Mei elsewhere) or saffman-mei "
                         "(everywhere)", choices=("wall-bounded", "saffman-mei"))
    added_mass: bool | str = _f(AUTO, "bool", doc="added mass and pressure-gradient force", auto=True)
    gravity: bool = _f(True, "bool", doc="gravity and buoyancy")
    wall_corrections: bool = _f(True, "bool", doc="Brenner / Goldman-Cox-Brenner near-wall drag")
    wet_collisions: bool = _f(True, "bool", doc="lubrication correction of restitution in the fuel")
    two_way: bool | str = _f(AUTO, "bool", doc="particle drag reaction on the flow", auto=True)
    calibration: str = _f(DEFAULT_CALIBRATION, doc="adhesion calibration name or file")
    wall_material: str = _f("steel440c", doc="spool and sleeve material")
    friction: float = _f(0.3, None, 0.0, 10.0, "Coulomb friction of sliding rebounds and deposits")
    gum_dispersive_energy: float = _f(0.040, "surface energy", 0.0, 0.077,
                                      "dispersive part of the gum's 77 mJ/m^2 (unpublished: bracket 0.030-0.050 J/m^2)")
    tack_scaling: str = _f("yield-capacity", doc="calibrated tack psi below the drop-test sizes: "
                           "scaled with R* (yield-capacity) or unchanged (constant)",
                           choices=("yield-capacity", "constant"))
    removal: bool = _f(True, "bool", doc="check every landing against the local wall shear (rolling, sliding, lift-off)")
    removal_contact_radius: str = _f("jkr", doc="contact radius of the rolling balance: zero-load JKR a_0 "
                                     "(jkr) or the plastic contact left by the impact (impact)",
                                     choices=("jkr", "impact"))
    circumferential_sections: int = _f(1, "int", 1, 36, "2-D section runs around the spool at "
                                       "theta_k = theta_e + 360 k/N deg, each at its local clearance "
                                       "(1: one section at the concentric clearance)")


@dataclass(frozen=True)
class NumericsCase:
    cells_across_gap: int = _f(8, "int", 8, 256, "P2 elements across the clearance")
    mesh_growth: float = _f(1.25, None, 1.0, 2.0, "parametric scenes: grading rate of the mesh away "
                            "from the clearance (neighbouring cells differ by at most e^(g-1)); "
                            "lower resolves the exit jet in the chambers", lo_open=True)
    particles: int = _f(2000, "int", 1, 100_000_000, "colloid parcels")
    seed: int = _f(1, "int", 0, 2**63 - 1, "random seed")
    dt: float | str = _f(AUTO, "time", 0.0, 1.0, "tracking step; auto = a fraction of the transit time", lo_open=True, auto=True)
    transits: float = _f(3.0, None, 0.1, 1000.0, "simulated time in land transit times")
    checkpoint_interval: float = _f(60.0, "time", 0.0, 1e6, "wall seconds between checkpoints (0: every window)")
    batch_size: int = _f(20_000, "int", 1, 100_000_000, "parcels tracked at a time when they do not interact (memory goes with it)")
    max_memory: float | str = _f(AUTO, None, 1e6, 1e15, "bytes a run may use; auto = the memory available when it starts", auto=True)
    unsteady_courant: float = _f(2.0, None, 0.1, 100.0, "time-integrated flow: step = this x the "
                                 "element size across the gap / the Stokes flow's largest speed")
    unsteady_spinup: float = _f(5.0, None, 0.1, 1000.0, "time-integrated flow: spin-up from the "
                                "Stokes flow, in land transit times")
    unsteady_epoch_spinup: float = _f(1.0, None, 0.1, 1000.0, "time-integrated flow of a later "
                                      "service epoch: spin-up from the previous epoch's last "
                                      "state, in land transit times")
    unsteady_window: float = _f(2.0, None, 0.1, 1000.0, "time-integrated flow: window of stored "
                                "snapshots after the spin-up (looped by the tracker), in land transit times")
    unsteady_snapshots: int = _f(40, "int", 2, 10_000, "time-integrated flow: snapshots over the window")
    unsteady_grad_div: float = _f(100.0, None, 0.0, 1e6, "time-integrated flow: grad-div "
                                  "penalty of the pointwise divergence, in viscosities (0: none)")
    unsteady_inlet_backflow: bool = _f(True, "bool", doc="time-integrated flow: the backflow "
                                       "term on the inlet too (a total-pressure inlet), not "
                                       "only on the outlet")
    unsteady_max_steps: int = _f(2000, "int", 1, 100_000_000, "time-integrated flow: the most "
                                 "steps a run takes; a longer integration stops before it starts, "
                                 "saying how many steps it needs")


@dataclass(frozen=True)
class OutputCase:
    dir: str = _f("valvedep-out", "str", doc="output folder (the case name is appended)")
    packing_fraction: float = _f(0.64, None, 0.01, 1.0, "deposit packing fraction")
    figures: bool = _f(True, "bool", doc="write PNG figures")


@dataclass(frozen=True)
class ServiceCase:
    enabled: bool = _f(True, "bool", doc="grow the deposit over service hours in epochs (false: one tracking window)")
    horizon: float = _f(1e4 * 3600.0, "time", 1.0, 1e13, "service horizon", lo_open=True)
    max_step_fraction: float = _f(0.05, None, 1e-4, 0.5, "largest change of any station's gap in one epoch step")
    leakage_loss_first: float = _f(0.1, None, 1e-3, 0.99, "leakage loss of the first reported time (fraction)")
    leakage_loss_stop: float = _f(0.5, None, 1e-3, 0.99, "leakage loss that ends the service integration (fraction)")
    stroke_period: float = _f(60.0, "time", 1e-3, 1e10, "time between spool strokes that clear trapped particles", lo_open=True)
    dwelling: bool = _f(False, "bool", doc="the spool never moves: trapped particles accumulate from t = 0")
    driving_force: float = _f(100.0, "force", 0.0, 1e6, "available spool driving force", lo_open=True)
    stations: int = _f(100, "int", 4, 2000, "axial stations of the deposit profile along the clearance")
    max_epochs: int = _f(40, "int", 1, 1000, "epochs (flow solve + tracking window) at most")
    bootstrap: int = _f(200, "int", 0, 100_000, "bootstrap replicates of the sampling interval (0: none)")
    spool_friction: float = _f(0.15, None, 0.0, 1.0, "boundary friction coefficient of the spool "
                               "pressed on the sleeve in kerosene (steel on steel; handbooks: 0.1-0.2)")
    entrance_cake: str = _f("kozeny-carman", doc="silt cake of the particles blocked in front of "
                            "the clearance, in series with it: kozeny-carman (a porous cake in the "
                            "corner before the mouth) or off", choices=("kozeny-carman", "off"))
    cake_porosity: float = _f(0.40, None, 0.2, 0.9, "porosity of the entrance cake (random packing "
                              "of spheres: 0.363 close, 0.445 loose)")
    cake_sector: float = _f(90.0, None, 10.0, 180.0, "angle (degrees) of the corner before the mouth "
                            "that the cake fills: 90 between the land's end face and the sleeve, "
                            "180 for a mouth in a flat face")
    cake_core: str = _f("half-gap", doc="inner radius of the cake's Darcy flow: half-gap (the mouth) "
                        "or particle (one Sauter diameter)", choices=("half-gap", "particle"))


#: Keys that moved to [service]: where a case file finds them now.
MOVED_KEYS = {"output.horizon_h": "service.horizon (with a unit, e.g. \"1000 h\")",
              "output.spool_force": "service.driving_force",
              "output.critical_fraction": "service.leakage_loss_stop (the sticking criterion is now the "
                                          "closure of the gap or the silt-lock force)",
              "physics.feedback_epochs": "[service] (the deposit now grows in epochs by default)",
              "physics.epoch_hours": "service.max_step_fraction (epochs are sized by the gap change)"}


@dataclass(frozen=True)
class Case:
    name: str = "case"
    geometry: GeometryCase = field(default_factory=GeometryCase)
    drive: DriveCase = field(default_factory=DriveCase)
    fuel: FuelCase = field(default_factory=FuelCase)
    colloid: ColloidCase = field(default_factory=ColloidCase)
    debris: DebrisCase = field(default_factory=DebrisCase)
    filter: FilterCase = field(default_factory=FilterCase)
    physics: PhysicsCase = field(default_factory=PhysicsCase)
    numerics: NumericsCase = field(default_factory=NumericsCase)
    output: OutputCase = field(default_factory=OutputCase)
    service: ServiceCase = field(default_factory=ServiceCase)
    source: str = field(default="", compare=False, repr=False)
    #: folder of the case file: relative paths in the case (geometry.file) start here
    base_dir: str = field(default="", compare=False, repr=False)

    @property
    def debris_on(self) -> bool:
        return any(getattr(self.debris, k) is not None for k in DEBRIS_SPECS)

    @property
    def filter_on(self) -> bool:
        return self.filter.sizes is not None


#: the keys of [debris] that state the contamination (at most one may be given)
DEBRIS_SPECS = ("iso4406", "as4059", "nas1638", "mass_concentration")

_SECTION_TYPES = {"geometry": GeometryCase, "drive": DriveCase, "fuel": FuelCase,
                  "colloid": ColloidCase, "debris": DebrisCase, "filter": FilterCase,
                  "physics": PhysicsCase,
                  "numerics": NumericsCase, "output": OutputCase, "service": ServiceCase}


def _convert(section: str, f, value: Any):
    """Validate and convert one value to SI per its field metadata."""
    md, where = f.metadata, f"{section}.{f.name}"
    kind = md["kind"]
    if md["auto"] and isinstance(value, str) and value.strip().lower() == AUTO:
        return AUTO
    if kind in ("length_list", "number_list"):
        return _convert_list(where, md, kind, value)
    if kind == "bool":
        if not isinstance(value, bool):
            raise CaseError(f"{where} = {value!r} must be true or false"
                            + (" or \"auto\"" if md["auto"] else ""))
        return value
    if kind == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            raise CaseError(f"{where} = {value!r} must be an integer")
        out = value
    elif kind == "str" or (kind is None and isinstance(f.default, str)):
        if not isinstance(value, str):
            raise CaseError(f"{where} = {value!r} must be a string")
        if md["choices"] and value not in md["choices"]:
            raise CaseError(f"{where} = {value!r} is not one of {', '.join(md['choices'])}")
        if not value.strip() or not value.isprintable():
            raise CaseError(f"{where} = {value!r} must be a non-empty printable string")
        return value
    else:
        if isinstance(value, bool) or not isinstance(value, (int, float, str)):
            raise CaseError(f"{where} = {value!r} must be a number"
                            + (f" or a {kind} with a unit" if kind else ""))
        if isinstance(value, str) and kind is None:
            raise CaseError(f"{where} = {value!r} must be a plain number")
        try:
            out = parse_quantity(value, kind) if kind else float(value)
        except UnitError as exc:
            raise CaseError(f"{where}: {exc}") from None
        if not math.isfinite(out):
            raise CaseError(f"{where} = {value!r} must be finite")
    lo, hi = md["lo"], md["hi"]
    if lo is not None and (out < lo or (md["lo_open"] and out == lo)) or hi is not None and out > hi:
        bounds = f"{'(' if md['lo_open'] else '['}{lo:g}, {hi:g}]"
        raise CaseError(f"{where} = {value!r} is out of range: allowed {bounds}"
                        + (f" (SI: {_si_unit(kind)})" if kind else ""))
    return out


def _convert_list(where: str, md: dict, kind: str, value: Any) -> tuple[float, ...]:
    """A list of lengths (with units) or of plain numbers, each in [lo, hi], as a tuple."""
    if not isinstance(value, list) or not value:
        raise CaseError(f"{where} = {value!r} must be a non-empty list")
    out = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, (int, float, str)) \
                or (kind == "number_list" and isinstance(item, str)):
            raise CaseError(f"{where}: {item!r} must be a "
                            + ("length like '10 um'" if kind == "length_list" else "plain number"))
        try:
            x = parse_quantity(item, "length") if kind == "length_list" else float(item)
        except UnitError as exc:
            raise CaseError(f"{where}: {exc}") from None
        lo, hi = md["lo"], md["hi"]
        if not math.isfinite(x) or x < lo or (md["lo_open"] and x == lo) or x > hi:
            raise CaseError(f"{where}: {item!r} is out of range: allowed "
                            f"{'(' if md['lo_open'] else '['}{lo:g}, {hi:g}]")
        out.append(x)
    return tuple(out)


def _si_unit(kind: str) -> str:
    return {"length": "m", "velocity": "m/s", "pressure": "Pa", "temperature": "K", "time": "s",
            "concentration": "kg/m3", "force": "N", "length_list": "m", "flow_rate": "m3/s", "mass": "kg",
            "angle": "deg"}.get(kind, "")


def _converted(name: str, table) -> dict:
    """The keys of section ``name`` in ``table``, validated and converted to SI."""
    if not isinstance(table, dict):
        raise CaseError(f"[{name}] must be a table of keys, got {table!r}")
    known = {f.name: f for f in fields(_SECTION_TYPES[name])}
    values = {}
    for key, value in table.items():
        if f"{name}.{key}" in MOVED_KEYS:
            raise CaseError(f"{name}.{key} has moved: use {MOVED_KEYS[f'{name}.{key}']}")
        if key not in known:
            raise CaseError(f"unknown key {name}.{key}; allowed in [{name}]: {', '.join(known)}")
        values[key] = _convert(name, known[key], value)
    return values


def case_from_dict(doc: dict, name: str = "case", source: str = "", base_dir: str = "") -> Case:
    """A validated :class:`Case` from a parsed TOML document (relative paths in it start at
    ``base_dir``, the folder of the case file; default: the working directory)."""
    if not isinstance(doc, dict):
        raise CaseError("a case must be a TOML table")
    unknown = [k for k in doc if k not in _SECTION_TYPES and k != "name"]
    if unknown:
        raise CaseError(f"unknown section [{unknown[0]}]; allowed: {', '.join(_SECTION_TYPES)}")
    case_name = doc.get("name", name)
    if not isinstance(case_name, str) or not case_name.strip() or not case_name.replace("-", "").replace("_", "").isalnum():
        raise CaseError(f"name = {case_name!r} must be letters, digits, '-' or '_'")
    sections = {k: cls(**_converted(k, doc.get(k, {}))) for k, cls in _SECTION_TYPES.items()}
    case = Case(name=case_name, source=source, base_dir=str(base_dir), **sections)
    _cross_checks(case)
    return case


def _cross_checks(case: Case) -> None:
    g, c, d = case.geometry, case.colloid, case.debris
    if c.d_min >= c.d_max:
        raise CaseError(f"colloid.d_min = {c.d_min:g} m must be below colloid.d_max = {c.d_max:g} m")
    if d.d_min >= d.d_max:
        raise CaseError(f"debris.d_min = {d.d_min:g} m must be below debris.d_max = {d.d_max:g} m")
    given = [f"debris.{k}" for k in DEBRIS_SPECS if getattr(d, k) is not None]
    if len(given) > 1:
        raise CaseError(f"{' and '.join(given)} are alternatives: give one of "
                        f"{', '.join('debris.' + k for k in DEBRIS_SPECS)}")
    rr = (d.mass_De is not None, d.mass_n is not None)
    if d.mass_shape == "rosin-rammler" and not all(rr):
        raise CaseError("debris.mass_shape = 'rosin-rammler' needs debris.mass_De and debris.mass_n")
    if d.mass_shape != "rosin-rammler" and any(rr):
        raise CaseError("debris.mass_De and debris.mass_n go with debris.mass_shape = 'rosin-rammler'")
    if d.iso4406 is not None:
        from ..particles.sources.debris import iso4406
        try:
            iso4406(d.iso4406)
        except InputError as exc:
            raise CaseError(f"debris.iso4406: {exc}") from None
    _check_filter(case)

    sv = case.service
    if sv.leakage_loss_first > sv.leakage_loss_stop:
        raise CaseError(f"service.leakage_loss_first = {sv.leakage_loss_first:g} must not exceed "
                        f"service.leakage_loss_stop = {sv.leakage_loss_stop:g}")
    if g.scene == "mesh":
        _check_materials(case)
        if case.physics.circumferential_sections > 1:
            raise CaseError(f"physics.circumferential_sections = {case.physics.circumferential_sections}"
                            f": sections at other clearances need a parametric scene (a mesh scene "
                            f"cannot change its gap)")
        from .scene import check_mesh_case
        check_mesh_case(case)  # a bad mesh fails here, before any work
        return
    if c.d_min >= g.chamber_depth:
        raise CaseError(f"colloid.d_min = {c.d_min:g} m: every colloid would be larger than the "
                        f"chamber (geometry.chamber_depth = {g.chamber_depth:g} m)")
    if g.gap >= g.chamber_depth:
        raise CaseError(f"geometry.gap = {g.gap:g} m must be smaller than geometry.chamber_depth "
                        f"= {g.chamber_depth:g} m")
    _check_materials(case)
    from .scene import scene_params
    scene_params(case)    # impossible dimensions fail here, before any work
    _check_film(case)


def _check_film(case: Case) -> None:
    """geometry.taper (plain_land only) and the widest clearance round an eccentric spool."""
    g, n = case.geometry, case.physics.circumferential_sections
    if g.taper != 0.0 and g.scene != "plain_land":
        raise CaseError(f"geometry.taper = {g.taper:g} m applies to scene = \"plain_land\" "
                        f"(draw a tapered {g.scene} as scene = \"mesh\")")
    if g.taper != 0.0 or (n > 1 and g.eccentricity > 0.0):
        from .scene import scene_params
        widest = g.gap * (1.0 + (g.eccentricity if n > 1 else 0.0)) + abs(g.taper)
        scene_params(case, widest)    # the widest section's dimensions must be possible too


def _check_filter(case: Case) -> None:
    """[filter]: sizes and beta together, as many of each, a valid β curve."""
    f = case.filter
    if (f.sizes is None) != (f.beta is None):
        raise CaseError("filter.sizes and filter.beta go together: give both or neither")
    if f.sizes is not None:
        from ..particles.sources.filters import BetaFilter
        try:
            BetaFilter(f.sizes, f.beta)
        except InputError as exc:
            raise CaseError(f"[filter]: {exc}") from None


def _check_materials(case: Case) -> None:
    """Materials and the calibration pairs the run will need, before any work is done."""
    from ..errors import ValvedepError
    from ..particles.adhesion.calibration import load_calibration, pair_key
    from ..particles.adhesion.materials import get_material
    where = {"colloid.material": case.colloid.material, "physics.wall_material": case.physics.wall_material,
             "debris.material": case.debris.material}
    mats = {}
    for key, name in where.items():
        try:
            mats[key] = get_material(name)
        except ValvedepError as exc:
            raise CaseError(f"{key}: {exc}") from None
    if mats["colloid.material"].surface_energy is None:
        raise CaseError(f"colloid.material = {case.colloid.material!r} is not an adhesive (gum) "
                        f"material: it has no surface energy")
    try:
        cal = load_calibration(case.physics.calibration)
        gum, wall = mats["colloid.material"].name, mats["physics.wall_material"].name
        cal.psi(pair_key(gum, wall, True))
        cal.psi(pair_key(gum, gum, False))
        if case.debris_on:
            cal.psi(pair_key(gum, mats["debris.material"].name, False))
    except ValvedepError as exc:
        raise CaseError(f"physics.calibration: {exc}") from None


def load_case(path) -> Case:
    """Read and validate a case file (TOML)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CaseError(f"case file {path} does not exist") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CaseError(f"cannot read case file {path}: {exc}") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise CaseError(f"case file {path} is not valid TOML: {exc}") from None
    return case_from_dict(doc, name=path.stem, source=text, base_dir=str(path.resolve().parent))


def with_overrides(case: Case, **sections) -> Case:
    """A copy of ``case`` with some keys replaced: ``with_overrides(c, numerics={'seed': 2})``."""
    unknown = [k for k in sections if k not in _SECTION_TYPES]
    if unknown:
        raise CaseError(f"unknown section [{unknown[0]}]; allowed: {', '.join(_SECTION_TYPES)}")
    out = replace(case, **{name: replace(getattr(case, name), **_converted(name, values))
                           for name, values in sections.items()})
    _cross_checks(out)
    return out


def key_table() -> list[tuple[str, str, str, str]]:
    """(section.key, default, unit/range, description) for every key, for docs and the CLI."""
    rows = []
    for sname, cls in _SECTION_TYPES.items():
        for f in fields(cls):
            md = f.metadata
            unit = _si_unit(md["kind"]) if md["kind"] else ""
            rng = ""
            if md["choices"]:
                rng = " | ".join(md["choices"])
            elif md["lo"] is not None:
                rng = f"{'(' if md['lo_open'] else '['}{md['lo']:g}, {md['hi']:g}] {unit}".strip()
            rows.append((f"{sname}.{f.name}", repr(f.default), rng, md["doc"]))
    return rows
