"""Fuel properties and the Taylor–Hood Stokes / Navier–Stokes solve of the clearance."""
