"""nnvsic model generator: dual-arm two-level adaptive impedance control, from URDF to C."""

__version__ = "0.1.0"
