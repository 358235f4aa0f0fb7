"""Kulla's exact impedance model (frequency domain, no modal truncation)."""
