"""The bridge between scales: dissipation fits of the atomistic e(v), the scale mapping measured from the atoms,
calibration of the mesoscale contact in LAMMPS, and the chain sweep -> fit -> scale -> calibration -> hand-off file,
every step a record (:mod:`multiscale.provenance`); :func:`load_handoff` reads and verifies a hand-off file. It
reads atomistic records and builds mesoscale contacts; neither stage imports it."""
from .calibration import Calibration, CalibrationError, calibrate, simulated_restitution
from .chain import CONTACT_LAW, fit_dissipation
from .lineage import prov_json, provenance
from .dissipation import DissipationFit, FitError, fit_restitution, plateau_power, thornton
from ..provenance.handoff import load as load_handoff
from .scale import ScaleMap, measure_scale

__all__ = ["Calibration", "CalibrationError", "calibrate", "simulated_restitution", "CONTACT_LAW", "ScaleMap",
           "measure_scale", "load_handoff", "fit_dissipation", "prov_json", "provenance", "DissipationFit", "FitError",
           "fit_restitution", "plateau_power", "thornton"]
