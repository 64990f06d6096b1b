"""Physical constants shared by every module."""

G = 9.81
"""Acceleration of gravity in m/s^2 (the value the verification literature uses)."""

API_VERSION = 1
"""Plugin API version this core speaks; a plugin declares the version it was written for."""

SCHEMA_VERSION = 1
"""Version of every JSON output's layout (report, campaign, fragility, --json): keys may be
added within it; a key removed or changed in meaning raises it (README lists the changes)."""
