"""The bridge between scales: immutable records with content ids, dissipation fits, calibration, hand-off files."""
