"""Mesh stiffness of a spur pair: gear geometry, the tooth-root crack, the potential-energy
mesh stiffness, the ISO 6336-1 estimate, and manufacturing errors with the ISO 1328-1
tolerances (Rust kernels in ``src/stiffness``)."""

from __future__ import annotations

from .crack import Crack, CrackGeometry
from .faults import BrokenTooth, ChippedTooth, Spall
from .geometry import Gear, GearPair
from .iso6336 import Iso6336Stiffness, iso6336_stiffness
from .modification import ToothModification
from .mesh import COMPONENTS, MeshStiffness, PairStiffness, mesh_stiffness, pair_stiffness
from .relief_design import design_tip_relief
from .tooth_errors import ErrorTable, Iso1328Tolerances, ToothErrors, iso1328_tolerances
from .transmission_error import HarrisMap, TransmissionError, harris_map, static_transmission_error

__all__ = ["Gear", "GearPair", "Crack", "CrackGeometry", "Spall", "ChippedTooth", "BrokenTooth", "COMPONENTS", "MeshStiffness", "PairStiffness", "mesh_stiffness",
           "pair_stiffness", "Iso6336Stiffness", "iso6336_stiffness", "ToothModification", "ToothErrors", "ErrorTable",
           "Iso1328Tolerances", "iso1328_tolerances", "TransmissionError", "HarrisMap", "static_transmission_error",
           "design_tip_relief", "harris_map"]
