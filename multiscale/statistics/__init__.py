"""Statistics that no stage owns: discrete power-law fits of sizes (Clauset, Shalizi & Newman 2009) with their
bootstrap and likelihood-ratio tests (:mod:`.powerlaw`), and the report's Figure 8 slope (:mod:`.figure8`). Inputs are
dimensionless counts; nothing here knows about spheres, walls or LAMMPS."""
from .figure8 import report_estimator
from .alternatives import LikelihoodRatio
from .powerlaw import ClausetFit, PowerLawFit, fit_power_law, fit_power_law_clauset

__all__ = ["report_estimator", "ClausetFit", "LikelihoodRatio", "PowerLawFit", "fit_power_law", "fit_power_law_clauset"]
