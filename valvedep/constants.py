"""Physical constants used across valvedep (SI units)."""

#: Standard acceleration of gravity, m/s² (CGPM 1901; used for the drop-test heights).
STANDARD_GRAVITY = 9.80665

#: Universal gas constant, J/(mol·K) (CODATA 2018, exact).
GAS_CONSTANT = 8.314462618

#: 0 °C in kelvin.
ZERO_CELSIUS = 273.15
