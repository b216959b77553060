"""Symbolic (CasADi SX) side: kinematics, grasp split, impedance laws, WNN, control cycle."""
