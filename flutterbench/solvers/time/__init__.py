"""The time-domain solver: integration of the full-order equations and growth-rate measurement."""
