"""What a component's name says: whether it is vertical, and its azimuth where the name gives one
(SEED, K-NET, KiK-net and PEER conventions)."""

from __future__ import annotations

_VERTICAL_NAMES = ("UD", "UP", "DWN", "DOWN", "VER", "VERT", "V")


def is_vertical(component: str) -> bool:
    """True for vertical channel names: SEED '..Z', K-NET 'UD', PEER 'UP'/'DWN'/'V'."""
    c = component.strip().upper()
    if not c:
        return False
    return c.endswith("Z") or c.rstrip("0123456789") in _VERTICAL_NAMES


def azimuth_from_name(name: str) -> float | None:
    """Azimuth (degrees clockwise from north) from a component name where it says one:
    'E'/'EW' 90, 'N'/'NS' 0 (KiK-net 'EW1'/'NS2' too), or a number of degrees as PEER names
    components ('180', 'H-E04140'); None where it does not ('1', '2', 'FN', 'UD').

    Parameters
    ----------
    name : str
        A component's name or channel code.

    Returns
    -------
    float or None
        The azimuth in degrees clockwise from north, or None.
    """
    c = name.strip().upper().replace("-", "")
    if c[:2] in ("EW", "NS") and c[2:] in ("", "1", "2"):  # K-NET, KiK-net borehole 1 / surface 2
        c = c[:2]
    if c in ("E", "EW", "EAST") or (len(c) == 3 and c.isalpha() and c.endswith("E")):
        return 90.0
    if c in ("N", "NS", "NORTH") or (len(c) == 3 and c.isalpha() and c.endswith("N")):
        return 0.0
    digits = "".join(ch for ch in c[-3:] if ch.isdigit())
    if len(digits) == 3 and int(digits) <= 360:
        return float(int(digits) % 360)
    return None
