"""Structural layer: elements, model dataclasses, assembly, natural modes."""
from .model import (
    Beam, Truss, PointMass, Spring, RigidLink, Section, Structure, COMPONENTS,
)
from .assembly import assemble, AssembledSystem
from .imported import MatrixSystem, ModalSystem
from .modes import natural_modes, Modes
from .damping import (RayleighDamping, rayleigh_coefficients, rayleigh_from_modes,
                      rayleigh_least_squares, rayleigh_matrix, system_damping)

__all__ = [
    "Beam", "Truss", "PointMass", "Spring", "RigidLink", "Section", "Structure",
    "COMPONENTS", "assemble", "AssembledSystem", "MatrixSystem", "ModalSystem",
    "natural_modes", "Modes",
    "RayleighDamping", "rayleigh_coefficients", "rayleigh_from_modes",
    "rayleigh_least_squares", "rayleigh_matrix", "system_damping",
]
