"""Mesoscale stage: DEM spheres with JKR/DMT/Hertz contacts in LAMMPS GRANULAR (DEM reduced units, see
:class:`multiscale.units.DEMUnits`: d = 1, m = 1, time sqrt(d/g)): materials, contact laws, aggregates, fragments,
wall impacts and campaigns."""
from .aggregate import AggregationError, generate, write_aggregate
from .campaign import CampaignResult, CampaignSettings, run_campaign
from ..laws import ContactModel, Damping, DampingTable, FlatWall, Normal, Rolling, Tangential, Twisting
from .contact_law import bond_overlap, contact_from, from_handoff
from .dem import read_spheres, start_dem
from .ensemble import fit_alpha, statistics
from .fragments import Fragments, find_fragments, link_pairs, size_distribution
from .impact import ImpactResult, throw
from .impact_settings import ImpactSettings
from .material import REPORT_REGIME, Material, from_si, soften, soften_at_fixed_speed
from ..statistics import PowerLawFit, fit_power_law
from .settle import SettleRule
from .timestep import TimeStep, choose_timestep
from .trajectory import to_universe
from .validation import Check, validate_contact

__all__ = ["AggregationError", "generate", "write_aggregate", "CampaignResult", "CampaignSettings", "run_campaign",
           "ImpactSettings", "ContactModel",
           "Damping", "DampingTable", "FlatWall", "Normal", "Rolling", "Tangential", "Twisting", "bond_overlap",
           "contact_from", "from_handoff", "read_spheres", "start_dem", "fit_alpha", "statistics", "Fragments",
           "find_fragments", "link_pairs", "size_distribution", "ImpactResult", "throw", "REPORT_REGIME", "Material",
           "from_si", "soften", "soften_at_fixed_speed", "PowerLawFit", "fit_power_law", "SettleRule", "TimeStep",
           "choose_timestep", "Check", "validate_contact", "to_universe"]
