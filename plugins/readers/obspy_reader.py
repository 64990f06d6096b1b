"""Every waveform format obspy reads (miniSEED, SAC, K-NET/KiK-net ASCII, GSE2, ...).

Units, in the order they are looked for (counts are never taken for acceleration):
1. K-NET/KiK-net: the header scale factor (``stats.calib``, m/s^2 per count), mean removed,
   checked against the header's maximum acceleration;
2. a StationXML (``inventory``, or a sibling file with the record's stem and ``.xml``):
   a flat acceleration response is divided out by its sensitivity, any other response is
   removed with obspy's ``remove_response(output="ACC")``;
3. ``sensitivity`` (counts per m/s^2);
4. ``units`` for data already in physical units.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from rockassess.constants import G
from rockassess.records import Reader, Record, RecordError, unit_factor

_HELP = ("give --inventory FILE.xml (or put a StationXML with the same stem beside it), "
         "--sensitivity COUNTS_PER_M_S2, or --units m/s2|cm/s2|gal|g if the samples are "
         "already acceleration")


def _obspy_read(path: Path, headonly: bool = False):
    import obspy

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return obspy.read(str(path), headonly=headonly)


class ObspyReader(Reader):
    """Waveform formats read by obspy, with StationXML, sensitivity or explicit units."""

    name = "obspy"
    priority = 30

    def sniff(self, path: Path, head: bytes) -> bool:
        try:
            return len(_obspy_read(path, headonly=True)) > 0
        except Exception:  # noqa: BLE001 - obspy raises many kinds for "not my format"
            return _looks_like_mseed(head)  # claim a damaged miniSEED, so read() says what is wrong

    def read(self, path: Path, units=None, inventory=None, sensitivity=None, **_) -> list[Record]:
        try:
            st = _obspy_read(path)
        except Exception as exc:  # noqa: BLE001
            raise RecordError(path, f"obspy cannot read it ({type(exc).__name__}: {exc})") from None
        if len(st) == 0 or all(tr.stats.npts == 0 for tr in st):
            raise RecordError(path, "holds no samples")
        _check_continuous(path, st)
        st.merge()
        fmt = st[0].stats._format
        inv, inv_source = _inventory(path, inventory)
        given = [name for name, v in (("--inventory", inventory), ("--sensitivity", sensitivity),
                                      ("--units", units)) if v is not None]
        if len(given) > 1:
            raise RecordError(path, f"give only one of {', '.join(given)}")
        records = []
        for tr in st:
            if fmt == "KNET":
                if sensitivity is not None or units is not None:
                    raise RecordError(path, "K-NET/KiK-net files carry their own scale factor; "
                                      "drop --units/--sensitivity")
                acc_g, how = _knet_acc(path, tr)
            elif inv is not None and sensitivity is None and units is None:
                acc_g, how = _response_acc(path, tr, inv, inv_source)
            elif sensitivity is not None:
                acc_g = tr.data.astype(np.float64) / float(sensitivity) / G
                how = f"{fmt} counts divided by the given sensitivity {sensitivity:g} counts/(m/s^2)"
            elif units is not None:
                acc_g = tr.data.astype(np.float64) * unit_factor(units, path)
                how = f"{fmt} samples taken as {units} (--units)"
            else:
                kind = "integer counts" if np.issubdtype(tr.data.dtype, np.integer) else "samples of unknown units"
                raise RecordError(path, f"{fmt} {tr.id} holds {kind}, not acceleration; {_HELP}")
            chan = tr.stats.channel
            comp = chan[-1] if len(chan) == 3 and fmt != "KNET" else chan
            records.append(Record(acc_g=acc_g, dt=float(tr.stats.delta), component=comp,
                                  station=tr.stats.station, network=tr.stats.network, channel=chan,
                                  start_time=str(tr.stats.starttime), source=str(path),
                                  format=fmt, provenance=(how,)))
        return records


def _looks_like_mseed(head: bytes) -> bool:
    """The fixed header of a miniSEED record: 6 ASCII digits, a quality code, a space or NUL."""
    return (len(head) >= 48 and head[:6].replace(b" ", b"0").isdigit()
            and head[6:7] in (b"D", b"R", b"Q", b"M") and head[7:8] in (b" ", b"\0"))


def _check_continuous(path: Path, st) -> None:
    if any(not (tr.stats.delta > 0) for tr in st):
        raise RecordError(path, "a trace has a non-positive sampling interval")
    for gap in st.get_gaps():
        seed_id = ".".join(gap[:4])
        if gap[6] < 0:
            raise RecordError(path, f"overlap of {-gap[6]:g} s in {seed_id} at {gap[4]}")
        raise RecordError(path, f"gap of {gap[6]:g} s in {seed_id} at {gap[4]}")


def _inventory(path: Path, inventory):
    import obspy

    if inventory is None:
        sibling = Path(path).with_suffix(".xml")
        if not sibling.exists():
            return None, None
        inventory = sibling
    if isinstance(inventory, (str, Path)):
        try:
            return obspy.read_inventory(str(inventory)), str(inventory)
        except Exception as exc:  # noqa: BLE001
            raise RecordError(inventory, f"is not a readable StationXML ({type(exc).__name__}: {exc})") from None
    return inventory, "the given inventory"


def _knet_acc(path: Path, tr):
    calib = float(tr.stats.calib)
    if not (np.isfinite(calib) and calib > 0):
        raise RecordError(path, f"K-NET scale factor is not positive ({calib!r})")
    acc = tr.data.astype(np.float64) * calib
    acc -= acc.mean()
    stated_gal = float(tr.stats.get("knet", {}).get("accmax", np.nan))
    found_gal = 100.0 * float(np.max(np.abs(acc)))
    if np.isfinite(stated_gal) and abs(found_gal - stated_gal) > max(0.01 * stated_gal, 0.002):
        raise RecordError(path, f"K-NET header says Max. Acc. = {stated_gal:g} gal but the scaled "
                          f"data peak at {found_gal:.4g} gal")
    return acc / G, f"K-NET scale factor {calib:.6g} (m/s^2)/count from the header, mean removed"


def _response_acc(path: Path, tr, inv, inv_source):
    try:
        resp = inv.get_response(tr.id, tr.stats.starttime)
    except Exception:  # noqa: BLE001
        raise RecordError(path, f"StationXML {inv_source} has no response for {tr.id} at "
                          f"{tr.stats.starttime}") from None
    sens = resp.instrument_sensitivity
    in_units = (sens.input_units or "").upper().replace(" ", "")
    flat = all(not getattr(s, "poles", None) and not getattr(s, "zeros", None)
               and type(s).__name__ in ("PolesZerosResponseStage", "ResponseStage")
               for s in resp.response_stages)
    if flat and in_units in ("M/S**2", "M/S2", "M/S/S"):
        return (tr.data.astype(np.float64) / sens.value / G,
                f"counts divided by the flat acceleration sensitivity {sens.value:g} counts/(m/s^2) "
                f"of StationXML {inv_source}")
    tr = tr.copy()
    tr.data = tr.data.astype(np.float64)
    try:
        tr.remove_response(inventory=inv, output="ACC")
    except Exception as exc:  # noqa: BLE001
        raise RecordError(path, f"obspy could not remove the response of {tr.id} "
                          f"({type(exc).__name__}: {exc})") from None
    return (tr.data / G, f"instrument response removed with obspy remove_response(output='ACC') "
            f"using StationXML {inv_source} (input units {sens.input_units})")
