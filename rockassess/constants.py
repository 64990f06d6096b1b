"""Physical constants shared by every module."""

G = 9.81
"""Acceleration of gravity in m/s^2 (the value the verification literature uses)."""

API_VERSION = 1
"""Plugin API version this core speaks; a plugin declares the version it was written for."""
