"""Fast overturning surrogates: the plugin contract and its two entries, ``predict`` (under an
idealised pulse) and ``predict_record`` (under a recorded motion).

A surrogate answers "does this block overturn?" without integrating. It declares which
excitations it answers (``excitations``: "pulse", "record" or both) and the core dispatches on
that declaration. It returns the probability of overturning and whether each case lies inside
the domain it was trained on (cases outside are flagged, never silently extrapolated).
"""

from __future__ import annotations

from typing import ClassVar, Protocol, cast

import numpy as np

from .. import registry
from ..constants import API_VERSION
from ..errors import PluginOutputError, RockassessError
from ..model.block import Block, Blocks
from ..model.pulses import Pulse
from ..model.results import Result, squeeze


class Surrogate:
    """Base class of surrogate plugins.

    The contract: class attributes ``name``, ``api_version``, ``excitations`` (what it
    answers: "pulse", "record") and ``pulses`` (the pulse names it answers, for "pulse").
    A pulse surrogate has ``predict_arrays(pulse, amplitude_g, omega_rad_s, theta_c, p, r)``,
    taking equal-length float arrays (A_PG in g, pulse w in rad/s, theta_c in rad, p in rad/s,
    r). A record surrogate has ``encode(acc_g, dt)`` (the record's encoding, computed once,
    independent of its amplitude), ``predict_encoded(encoding, pga_g, theta_c, p, r)`` and
    ``record_domain(acc_g, dt)`` (why a record lies outside its training domain, a list of
    phrases). Both return a dict with ``probability`` (of overturning, in [0, 1]) and
    ``in_domain`` (bool); optional extra outputs (e.g. ``theta_max_ratio``) have the same
    length. ``card()`` returns the model card as a dict.
    """

    name: ClassVar[str] = ""
    api_version: ClassVar[int] = API_VERSION
    excitations: ClassVar[tuple[str, ...]] = ("pulse",)
    pulses: ClassVar[tuple[str, ...]] = ()

    def predict_arrays(self, pulse: str, amplitude_g, omega_rad_s, theta_c, p, r) -> dict:
        """The probability (0-1) that each block overturns under the pulse (amplitude in g,
        omega in rad/s; theta_c in rad, p in rad/s, r), and whether each lies in its ranges:
        {"probability": ..., "in_domain": ...}. ``predict`` calls it; a plugin implements it."""
        raise NotImplementedError  # pragma: no cover - abstract

    def card(self) -> dict:
        """The model card: what it was trained on and its measured errors (empty by default)."""
        return {}


def checked_probability(out, surrogate_name: str, n: int) -> np.ndarray:
    """A surrogate's answer held to its contract: ``probability`` and ``in_domain`` for each of
    the ``n`` blocks, every probability finite and in [0, 1]; a violation is a PluginOutputError
    naming the surrogate (exit 3), never a verdict."""

    def bad(why: str):
        return PluginOutputError(f"surrogate plugin {surrogate_name!r} broke its contract: {why}")

    if not isinstance(out, dict) or "probability" not in out or "in_domain" not in out:
        raise bad("its answer is not a dict with probability and in_domain")
    try:
        prob = np.asarray(out["probability"], dtype=float)
    except (TypeError, ValueError):
        raise bad("its probabilities are not numbers") from None
    if prob.shape != (n,) or np.shape(out["in_domain"]) != (n,):
        raise bad(f"it answered shape {prob.shape} for {n} block(s)")
    if not np.all(np.isfinite(prob)) or prob.min(initial=0.0) < 0 or prob.max(initial=0.0) > 1:
        raise bad("a probability is NaN, infinite or outside [0, 1]")
    return prob


class RecordAnswers(Protocol):
    """What a record surrogate has besides the Surrogate base (see its contract): for typing
    the calls; plugins need not inherit it."""

    name: str

    def encode(self, acc_g, dt: float): ...

    def predict_encoded(self, encoding, pga_g, theta_c, p, r) -> dict: ...

    def record_domain(self, acc_g, dt: float) -> list[str]: ...


def get_surrogate(surrogate, excitation: str | None = None) -> Surrogate:
    """A surrogate instance from a registered name, a class or an instance; with ``excitation``
    ("pulse" or "record"), one that declares it answers that kind."""
    surrogate = registry.instance("surrogate", surrogate)
    kinds = tuple(getattr(surrogate, "excitations", ("pulse",)))
    needed = {"pulse": "predict_arrays", "record": "predict_encoded"}
    if not any(callable(getattr(surrogate, needed[k], None)) for k in kinds if k in needed):
        raise RockassessError(f"{surrogate!r} is not a surrogate (no predict_arrays or predict_encoded)")
    if excitation is not None and excitation not in kinds:
        raise RockassessError(
            f"surrogate {surrogate.name!r} answers {' and '.join(kinds)}s, not {excitation}s"
        )
    return surrogate


def predict(
    block, excitation: Pulse, surrogate="rocknet", *, amplitude_scale=1.0, threshold: float = 0.5
) -> Result:
    """Surrogate verdicts for one block or a batch of blocks under one idealised pulse.

    Parameters
    ----------
    block : Block, sequence of Block, or Blocks
        The block or the batch.
    excitation : Pulse
        An idealised pulse (``rockassess.pulse``); a record is answered by ``predict_record``.
    surrogate : str or Surrogate
        A registered pulse surrogate ("rocknet", "paper-mlp") or an instance.
    amplitude_scale : float or array
        Factor(s) on the pulse amplitude, one or one per block.
    threshold : float
        The probability above which a block is said to overturn.

    Returns
    -------
    Result
        ``probability`` (of overturning, 0-1), ``overturned`` (probability > threshold) and
        ``in_domain`` (inside the surrogate's training ranges): scalars for a single Block,
        arrays for a batch.
    """
    if not isinstance(excitation, Pulse):
        raise RockassessError(
            "surrogates answer idealised pulses; fit a pulse to a record first "
            "(rockassess.fit_pulse) or use simulate() on the record"
        )
    model = get_surrogate(surrogate, "pulse")
    if excitation.name not in model.pulses:
        raise RockassessError(
            f"surrogate {model.name!r} has no model for pulse {excitation.name!r}; "
            f"it answers {', '.join(model.pulses)}"
        )
    blocks = Blocks.of(block)
    n = len(blocks)
    scale = np.broadcast_to(np.asarray(amplitude_scale, dtype=float), (n,))
    amp = np.abs(scale) * excitation.amplitude_g
    out = model.predict_arrays(
        excitation.name, amp, np.full(n, excitation.omega), blocks.theta_c, blocks.p, blocks.r
    )
    prob = checked_probability(out, model.name, n)
    res = Result(
        probability=prob,
        overturned=prob > threshold,
        in_domain=np.asarray(out["in_domain"], dtype=bool),
        surrogate=model.name,
    )
    for key, value in out.items():
        res.setdefault(key, np.asarray(value))
    return squeeze(res) if isinstance(block, Block) else res


def predict_record(
    block, record, surrogate="recordnet", *, amplitude_scale=1.0, threshold: float = 0.5, encoding=None
) -> Result:
    """Surrogate verdicts for one block or a batch under a recorded horizontal motion, without
    simulating it.

    Parameters
    ----------
    block : Block, sequence of Block, or Blocks
        The block or the batch.
    record : Record
        One horizontal component, in g.
    surrogate : str or Surrogate
        A registered record surrogate ("recordnet") or an instance.
    amplitude_scale : float or array
        Factor(s) on the record, one or one per block (fragility levels, margins): no new
        encoding is needed, the amplitude enters the head alone.
    threshold : float
        The probability above which a block is said to overturn.
    encoding : optional
        A record encoding to reuse (``Surrogate.encode``).

    Returns
    -------
    Result
        ``probability``, ``overturned``, ``in_domain`` (per block) and ``record_outside`` (why
        the record lies outside the training domain; empty inside it).
    """
    model = cast(RecordAnswers, get_surrogate(surrogate, "record"))
    blocks = Blocks.of(block)
    n = len(blocks)
    scale = np.broadcast_to(np.abs(np.asarray(amplitude_scale, float)), (n,))
    enc = model.encode(record.acc_g, record.dt) if encoding is None else encoding
    out = model.predict_encoded(
        enc,
        scale * record.pga_g,
        blocks.theta_c,
        blocks.p,
        np.broadcast_to(np.asarray(blocks.r, float), (n,)),
    )
    prob = checked_probability(out, model.name, n)
    res = Result(
        probability=prob,
        overturned=prob > threshold,
        in_domain=np.asarray(out["in_domain"], bool),
        surrogate=model.name,
        record_outside=list(model.record_domain(record.acc_g, record.dt)),
    )
    for key, value in out.items():
        res.setdefault(key, np.asarray(value))
    return squeeze(res) if isinstance(block, Block) else res


__all__ = ["Surrogate", "get_surrogate", "predict", "predict_record"]
