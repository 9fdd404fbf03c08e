"""Frequency-domain solvers: full-order, multimode and two-mode, and their numerics."""
