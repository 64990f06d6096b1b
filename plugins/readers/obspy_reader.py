"""Every waveform format obspy reads (miniSEED, SAC, K-NET/KiK-net ASCII, GSE2, ...).

Units, in the order they are looked for (counts are never taken for acceleration):
1. K-NET/KiK-net: the header scale factor (``stats.calib``, m/s^2 per count), mean removed,
   checked against the header's maximum acceleration;
2. a StationXML (``inventory``, or a sibling file with the record's stem and ``.xml``):
   a flat acceleration response is divided out by its sensitivity, any other response is
   removed with obspy's ``remove_response(output="ACC")``;
3. ``sensitivity`` (counts per m/s^2);
4. ``units`` for data already in physical units.

Completeness (each shortfall goes into the Records' ``missing``, naming both counts):
the miniSEED record headers against the samples decoded (a file that ends inside a record);
the K-NET header's duration times its sampling rate against NPTS; channels the StationXML
lists for the same instrument (network, station, location, band and instrument code) that
the data lack; channels of one instrument that end early against the others; and a sibling
``<stem>.json`` whose ``components.<channel>.npts`` gives the samples the file should hold.
obspy's own warnings while reading (e.g. an incomplete last record) count as shortfalls too.
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import tempfile
import warnings
from pathlib import Path

import numpy as np

from rockassess.plugin import (
    G,
    Motion,
    Note,
    Reader,
    Record,
    RecordError,
    RockassessError,
    azimuth_from_name,
    group_motions,
    not_applicable,
    read_bytes,
    read_text,
    unit_factor,
)

_HELP = (
    "give --inventory FILE.xml (or put a StationXML with the same stem beside it), "
    "--sensitivity COUNTS_PER_M_S2, or --units m/s2|cm/s2|gal|g if the samples are "
    "already acceleration"
)


@contextlib.contextmanager
def _obspy_notes(path: Path):
    """obspy's warnings (while reading a StationXML or removing a response) as the tool's own
    one-line notes naming the file, never raw."""
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        yield
    for said in dict.fromkeys(" ".join(str(w.message).split()) for w in seen):
        warnings.warn(f"{path}: obspy: {said}", Note, stacklevel=3)


def _obspy_read(path: Path, headonly: bool = False, caught: list | None = None):
    """obspy.read, its warnings collected into ``caught`` (or silenced)."""
    import obspy

    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always")
        st = obspy.read(str(path), headonly=headonly)
    if caught is not None:
        caught.extend(str(w.message).strip() for w in seen)
    return st


#: Files up to this size are recognised by obspy itself; a larger one from its first SNIFF_BYTES
#: only, by obspy's format detectors: obspy's guessers read a whole file, and a gigabyte that is
#: no waveform must be refused in a second, not after minutes and gigabytes of memory.
SNIFF_WHOLE_BYTES = 8 << 20
SNIFF_BYTES = 1 << 20


def _formats_in_head(path: Path) -> list[str]:
    """The obspy waveform formats whose detector (``isFormat``) accepts the file's first
    SNIFF_BYTES, written to a temporary file (some detectors take only file names)."""
    from importlib.metadata import entry_points

    with open(path, "rb") as fh:
        head = fh.read(SNIFF_BYTES)
    fd, name = tempfile.mkstemp(prefix="rockassess-sniff-")
    found = []
    try:
        with os.fdopen(fd, "wb") as out:
            out.write(head)
        for fmt in entry_points(group="obspy.plugin.waveform"):
            detectors = [
                e for e in entry_points(group=f"obspy.plugin.waveform.{fmt.name}") if e.name == "isFormat"
            ]
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    if detectors and detectors[0].load()(name):
                        found.append(fmt.name)
            except Exception:  # noqa: BLE001, S112 - a detector that fails says "not mine"
                continue
    finally:
        os.unlink(name)
    return found


class ObspyReader(Reader):
    """Waveform formats read by obspy, with StationXML, sensitivity or explicit units."""

    name = "obspy"
    priority = 30

    def sniff(self, path: Path, head: bytes) -> bool:
        try:
            if path.stat().st_size > SNIFF_WHOLE_BYTES:
                return bool(_formats_in_head(path)) or _looks_like_mseed(head)
            return len(_obspy_read(path, headonly=True)) > 0
        except Exception:  # noqa: BLE001 - obspy raises many kinds for "not my format"
            # claim a damaged miniSEED or K-NET file, so that read() says what is wrong with it
            return _looks_like_mseed(head) or _looks_like_knet(head)

    def read(self, path: Path, units=None, inventory=None, sensitivity=None, dt=None, **_) -> list[Motion]:
        not_applicable(path, "obspy-read (the sampling is in the file)", dt=dt)
        caught: list[str] = []
        if _looks_like_knet(_head(path)):
            problem = _knet_header_problem(_head(path))
            if problem:
                raise RecordError(path, problem)
        try:
            st = _obspy_read(path, caught=caught)
        except Exception as exc:  # noqa: BLE001
            raise RecordError(path, f"obspy cannot read it ({type(exc).__name__}: {exc})") from None
        if len(st) == 0 or all(tr.stats.npts == 0 for tr in st):
            raise RecordError(path, "holds no samples")
        _check_continuous(path, st)
        st.merge()
        fmt = st[0].stats._format
        with _obspy_notes(inventory or path):
            inv, inv_source = _inventory(path, inventory)
        missing = _shortfalls(path, st, fmt, inv, inv_source, caught)
        given = [
            name
            for name, v in (("--inventory", inventory), ("--sensitivity", sensitivity), ("--units", units))
            if v is not None
        ]
        if len(given) > 1:
            raise RecordError(path, f"give only one of {', '.join(given)}")
        records = []
        for tr in st:
            if fmt == "KNET":
                if sensitivity is not None or units is not None:
                    raise RecordError(
                        path, "K-NET/KiK-net files carry their own scale factor; drop --units/--sensitivity"
                    )
                acc_g, how = _knet_acc(path, tr)
            elif inv is not None and sensitivity is None and units is None:
                with _obspy_notes(path):
                    acc_g, how = _response_acc(path, tr, inv, inv_source)
            elif sensitivity is not None:
                _check_stated_quantity(path, tr, f"--sensitivity {sensitivity:g}")
                acc_g = tr.data.astype(np.float64) / float(sensitivity) / G
                how = f"{fmt} counts divided by the given sensitivity {sensitivity:g} counts/(m/s^2)"
            elif units is not None:
                _check_stated_quantity(path, tr, f"--units {units}")
                acc_g = tr.data.astype(np.float64) * unit_factor(units, path)
                how = f"{fmt} samples taken as {units} (--units)"
            else:
                kind = (
                    "integer counts"
                    if np.issubdtype(tr.data.dtype, np.integer)
                    else "samples of unknown units"
                )
                raise RecordError(path, f"{fmt} {tr.id} holds {kind}, not acceleration; {_HELP}")
            chan = tr.stats.channel
            comp = chan[-1] if len(chan) == 3 and fmt != "KNET" else chan
            records.append(
                Record(
                    acc_g=acc_g,
                    dt=float(tr.stats.delta),
                    component=comp,
                    station=tr.stats.station,
                    network=tr.stats.network,
                    channel=chan,
                    start_time=str(tr.stats.starttime),
                    source=str(path),
                    format=fmt,
                    provenance=(how,),
                    missing=tuple(missing),
                    azimuth_deg=_azimuth(tr, inv),
                )
            )
        return group_motions(records)  # one Motion per instrument: horizontals and vertical


#: SAC's dependent-variable codes (header ``idep``) that are not acceleration.
SAC_NOT_ACCELERATION = {6: "displacement (IDISP)", 7: "velocity (IVEL)", 50: "volts (IVOLTS)"}


def _check_stated_quantity(path: Path, tr, option: str) -> None:
    """A --units or --sensitivity that contradicts what the file says its samples are is an
    error: either would take velocity, displacement or volts for acceleration."""
    idep = tr.stats.get("sac", {}).get("idep")
    if idep in SAC_NOT_ACCELERATION:
        raise RecordError(
            path,
            f"the SAC header says {tr.id} holds {SAC_NOT_ACCELERATION[idep]}; "
            f"{option} would take it for acceleration",
        )


def _shortfalls(path: Path, st, fmt: str, inv, inv_source, caught: list[str]) -> list[str]:
    """What the file and its metadata promise that the data lack, one line each."""
    out = [f"obspy warned: {w}" for w in caught if "record" in w.lower() or "truncat" in w.lower()]
    if fmt == "MSEED":
        out += _mseed_cut(path, st)
    if fmt == "KNET":
        for tr in st:
            duration = float(tr.stats.get("knet", {}).get("duration", np.nan))
            want = int(round(duration * tr.stats.sampling_rate)) if np.isfinite(duration) else 0
            if tr.stats.npts < want - 1:
                out.append(
                    f"{tr.stats.channel}: the header says Duration Time {duration:g} s "
                    f"({want} samples at {tr.stats.sampling_rate:g} Hz) but the file holds "
                    f"{tr.stats.npts}"
                )
    by_instrument: dict[tuple, list] = {}
    for tr in st:
        s_ = tr.stats
        by_instrument.setdefault((s_.network, s_.station, s_.location, s_.channel[:2]), []).append(tr)
    for (net, sta, loc, band), traces in by_instrument.items():
        have = {tr.stats.channel for tr in traces}
        if inv is not None:
            listed = {
                ch.code
                for n in inv.select(
                    network=net, station=sta, location=loc, channel=band + "?", time=traces[0].stats.starttime
                )
                for s_ in n
                for ch in s_
            }
            for chan in sorted(listed - have):
                out.append(
                    f"StationXML {inv_source} lists channel {chan} of "
                    f"{'.'.join(x for x in (net, sta, loc) if x)}, "
                    f"which the data lack"
                )
        end = max(tr.stats.endtime for tr in traces)
        longest = max(traces, key=lambda tr: tr.stats.npts)
        span = end - min(tr.stats.starttime for tr in traces)
        for tr in traces:
            if end - tr.stats.endtime > max(0.5, 0.01 * span):
                out.append(
                    f"{tr.stats.channel} ends {end - tr.stats.endtime:.2f} s before "
                    f"{longest.stats.channel} ({tr.stats.npts} samples against "
                    f"{longest.stats.npts})"
                )
    sidecar = Path(path).with_suffix(".json")
    if sidecar.exists() and sidecar != Path(path):
        text = read_text(sidecar, "sidecar")  # a FIFO or a device is refused, never read
        try:
            promised = json.loads(text).get("components", {})
        except RecursionError:
            raise RecordError(sidecar, "nests too deeply to be a sidecar (JSON)") from None
        except (ValueError, AttributeError):
            promised = {}
        for tr in st:
            want = (promised.get(tr.stats.channel) or {}).get("npts") if isinstance(promised, dict) else None
            if isinstance(want, int) and tr.stats.npts < want:
                out.append(
                    f"{tr.stats.channel}: the sidecar {sidecar.name} says {want} samples, "
                    f"the file holds {tr.stats.npts}"
                )
        if isinstance(promised, dict):
            for chan in sorted(set(promised) - {tr.stats.channel for tr in st}):
                out.append(f"the sidecar {sidecar.name} lists channel {chan}, which the data lack")
    return list(dict.fromkeys(out))


def _mseed_cut(path: Path, st) -> list[str]:
    """A miniSEED file that ends inside a record: the cut record's header still says how many
    samples it should hold."""
    from obspy.io.mseed.util import get_record_information

    try:
        rec = get_record_information(str(path))
    except Exception:  # noqa: BLE001 - a header obspy cannot parse; the data were read anyway
        return []
    excess = int(rec.get("excess_bytes") or 0)
    if not excess:
        return []
    reclen = int(rec["record_length"])
    whole = int(rec["number_of_records"])
    with open(path, "rb") as fh:
        fh.seek(whole * reclen)
        head = fh.read(48)
    where = (
        f"the file ends {excess} bytes into a {reclen}-byte record "
        f"({Path(path).stat().st_size} bytes, {whole} whole records)"
    )
    if len(head) < 48:
        return [where]
    chan = head[15:18].decode("ascii", "replace").strip()
    lost = int.from_bytes(head[30:32], "big" if rec.get("byteorder", ">") == ">" else "little")
    read = sum(tr.stats.npts for tr in st if tr.stats.channel == chan)
    return [f"{chan}: {read} samples read, {read + lost} promised by its record headers; {where}"]


def _azimuth(tr, inv) -> float | None:
    """The channel's azimuth (degrees clockwise from north): the inventory's, else the name's."""
    if inv is not None:
        try:
            return float(inv.get_orientation(tr.id, tr.stats.starttime)["azimuth"]) % 360.0
        except Exception:  # noqa: BLE001 - no orientation listed: fall back to the name
            pass
    return azimuth_from_name(tr.stats.channel)


def _looks_like_mseed(head: bytes) -> bool:
    """The fixed header of a miniSEED record: 6 ASCII digits, a quality code, a space or NUL."""
    return (
        len(head) >= 48
        and head[:6].replace(b" ", b"0").isdigit()
        and head[6:7] in (b"D", b"R", b"Q", b"M")
        and head[7:8] in (b" ", b"\0")
    )


def _head(path: Path, size: int = 4096) -> bytes:
    with open(path, "rb") as fh:
        return fh.read(size)


def _looks_like_knet(head: bytes) -> bool:
    """The K-NET/KiK-net ASCII header: it opens with 'Origin Time' and names a 'Station Code'."""
    return head.startswith(b"Origin Time") and b"Station Code" in head


#: The K-NET header lines the units hang on, and what each must hold.
_KNET_FIELDS = {
    "Scale Factor": (
        rb"^Scale Factor\s+(\d+(\.\d*)?)\(gal\)/(\d+(\.\d*)?)\s*$",
        "'<gal>(gal)/<counts>', e.g. 3920(gal)/6182761",
    ),
    "Max. Acc. (gal)": (rb"^Max\. Acc\. \(gal\)\s+(\d+(\.\d*)?([eE][-+]?\d+)?)\s*$", "a number of gal"),
    "Sampling Freq(Hz)": (rb"^Sampling Freq\(Hz\)\s+(\d+(\.\d*)?)Hz\s*$", "e.g. 100Hz"),
}


def _knet_header_problem(head: bytes) -> str | None:
    """What is wrong with a K-NET header's scale factor, maximum or sampling (one phrase), or None."""
    import re

    lines = head.splitlines()
    for name, (pattern, want) in _KNET_FIELDS.items():
        line = next((ln for ln in lines if ln.startswith(name.encode())), None)
        if line is None:
            return f"K-NET header has no {name!r} line, so its counts cannot become acceleration"
        found = re.match(pattern, line.rstrip())
        if not found:
            return (
                f"K-NET header's {name!r} reads {line[len(name) :].strip().decode(errors='replace')!r}, "
                f"not {want}"
            )
        if name == "Scale Factor" and not (float(found.group(1)) > 0 and float(found.group(3)) > 0):
            return f"K-NET scale factor {line[len(name) :].strip().decode()!r} is not positive"
    return None


def _check_continuous(path: Path, st) -> None:
    if any(not (tr.stats.delta > 0) for tr in st):
        raise RecordError(path, "a trace has a non-positive sampling interval")
    rates: dict[str, set] = {}
    for tr in st:
        rates.setdefault(tr.id, set()).add(round(tr.stats.sampling_rate, 9))
    for seed_id, found in rates.items():
        if len(found) > 1:
            raise RecordError(
                path,
                f"{seed_id} changes its sampling rate within the file "
                f"({', '.join(f'{r:g}' for r in sorted(found))} Hz); split it or resample it",
            )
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
        try:  # from its bytes: obspy (lxml) cannot encode a file name that is not UTF-8
            data = read_bytes(inventory, "StationXML")  # no FIFO, no device, a bounded size
            return obspy.read_inventory(io.BytesIO(data)), str(inventory)
        except RockassessError:
            raise
        except Exception as exc:  # noqa: BLE001
            raise RecordError(
                inventory, f"is not a readable StationXML ({type(exc).__name__}: {exc})"
            ) from None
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
        raise RecordError(
            path,
            f"K-NET header says Max. Acc. = {stated_gal:g} gal but the scaled "
            f"data peak at {found_gal:.4g} gal",
        )
    return acc / G, f"K-NET scale factor {calib:.6g} (m/s^2)/count from the header, mean removed"


#: StationXML input units (upper case, no spaces) of the ground motions the response turns into
#: acceleration: an accelerometer's, used as it is, and a seismometer's, differentiated.
ACCELERATION_UNITS = ("M/S**2", "M/S2", "M/S/S", "M/S^2", "M/SEC**2", "M/SEC/SEC")
VELOCITY_UNITS = ("M/S", "M/SEC")


def _epochs_covering(inv, tr) -> list[tuple]:
    """The (start, end) epochs of the StationXML's channels named like ``tr`` that overlap it."""
    t0, t1 = tr.stats.starttime, tr.stats.endtime
    net, sta, loc, cha = tr.id.split(".")
    found = []
    for n in inv.networks:
        for s in n.stations:
            for c in s.channels:
                if (n.code, s.code, c.location_code, c.code) != (net, sta, loc, cha):
                    continue
                if (c.start_date is None or c.start_date <= t1) and (c.end_date is None or c.end_date >= t0):
                    found.append((c.start_date, c.end_date))
    return found


#: A stated instrument sensitivity further than this from the product of the stage gains is a
#: StationXML that disagrees with itself.
SENSITIVITY_TOLERANCE = 0.05


def _check_sensitivity(path: Path, tr, resp, sens, inv_source) -> None:
    """Refuse a response whose stated sensitivity and stage gains disagree by over 5 %: the
    answer would depend on which one a step happened to use."""
    gains = [getattr(s, "stage_gain", None) for s in resp.response_stages]
    if not gains or any(g is None or not np.isfinite(g) or g == 0 for g in gains):
        return
    product = float(np.prod(np.abs(gains)))
    if abs(product - abs(sens.value)) > SENSITIVITY_TOLERANCE * abs(sens.value):
        raise RecordError(
            path,
            f"StationXML {inv_source} states an instrument sensitivity of {sens.value:.6g} for {tr.id}, "
            f"but its {len(gains)} stage gains multiply to {product:.6g} "
            f"({abs(product / sens.value - 1):.0%} apart); settle it: give --sensitivity "
            "COUNTS_PER_M_S2 with the right value, or fix the StationXML",
        )


def _response_acc(path: Path, tr, inv, inv_source):
    epochs = _epochs_covering(inv, tr)
    if len(epochs) > 1:
        said = " and ".join(f"{a or 'open'} to {b or 'open'}" for a, b in epochs)
        raise RecordError(
            path,
            f"StationXML {inv_source} has {len(epochs)} epochs of {tr.id} that cover the record ({said}); "
            "keep the one that applies, or give --sensitivity",
        )
    try:
        resp = inv.get_response(tr.id, tr.stats.starttime)
    except Exception:  # noqa: BLE001
        raise RecordError(
            path, f"StationXML {inv_source} has no response for {tr.id} at {tr.stats.starttime}"
        ) from None
    sens = resp.instrument_sensitivity
    if sens is None:
        raise RecordError(path, f"StationXML {inv_source} gives {tr.id} no instrument sensitivity")
    in_units = (sens.input_units or "").upper().replace(" ", "")
    if in_units not in ACCELERATION_UNITS + VELOCITY_UNITS:
        raise RecordError(
            path,
            f"StationXML {inv_source} gives {tr.id} input units {sens.input_units or 'none'!r}, not a "
            "ground motion (M/S**2 for an accelerometer, M/S for a seismometer); fix the StationXML "
            "or give --sensitivity/--units",
        )
    if not (np.isfinite(sens.value) and sens.value > 0):
        raise RecordError(
            path,
            f"StationXML {inv_source} gives {tr.id} a sensitivity of {sens.value!r}; it must be positive",
        )
    _check_sensitivity(path, tr, resp, sens, inv_source)
    flat = all(
        not getattr(s, "poles", None)
        and not getattr(s, "zeros", None)
        and type(s).__name__ in ("PolesZerosResponseStage", "ResponseStage")
        for s in resp.response_stages
    )
    if flat and in_units in ("M/S**2", "M/S2", "M/S/S"):
        return (
            tr.data.astype(np.float64) / sens.value / G,
            f"counts divided by the flat acceleration sensitivity {sens.value:g} counts/(m/s^2) "
            f"of StationXML {inv_source}",
        )
    tr = tr.copy()
    tr.data = tr.data.astype(np.float64)
    try:
        tr.remove_response(inventory=inv, output="ACC")
    except Exception as exc:  # noqa: BLE001
        raise RecordError(
            path, f"obspy could not remove the response of {tr.id} ({type(exc).__name__}: {exc})"
        ) from None
    kind = "velocity, differentiated to acceleration" if in_units in VELOCITY_UNITS else "acceleration"
    return (
        tr.data / G,
        f"instrument response removed with obspy remove_response(output='ACC') "
        f"using StationXML {inv_source} (input units {sens.input_units}: {kind})",
    )
