"""Parametric spool-valve clearance scenes, meshed for scikit-fem, with tagged walls."""
