"""The bridge between scales: dissipation fits of the atomistic e(v), calibration of the mesoscale contact in
LAMMPS, and the chain sweep -> fit -> calibration -> hand-off file, every step a record (:mod:`multiscale.provenance`).
It reads atomistic records and builds mesoscale contacts; neither stage imports it."""
from .calibration import Calibration, CalibrationError, calibrate, simulated_restitution
from .chain import BRIDGE_ASSUMPTION, fit_dissipation, prov_json, provenance
from .dissipation import DissipationFit, FitError, fit_restitution, plateau_power, thornton

__all__ = ["Calibration", "CalibrationError", "calibrate", "simulated_restitution", "BRIDGE_ASSUMPTION",
           "fit_dissipation", "prov_json", "provenance", "DissipationFit", "FitError", "fit_restitution",
           "plateau_power", "thornton"]
