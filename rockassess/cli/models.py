"""Commands on the surrogates: train, predict."""

from __future__ import annotations

from typing import Annotated

import typer

from ..errors import RockassessError
from ..model.pulses import pulse as make_pulse
from .app import app, err, show
from .common import (
    AlphaC,
    AsJson,
    BHalf,
    Height,
    HHalf,
    PRad,
    ReadOptions,
    Restitution,
    Width,
    emit_json,
    make_block,
    user_errors,
)


@app.command()
def train(
    pulse: list[str] | None = typer.Option(None, "--pulse", help="Pulse type(s) to train rocknet for."),
    samples: Annotated[
        int, typer.Option("--samples", min=100, max=50_000_000, help="Exact-labelled training cases.")
    ] = 80000,
    seed: Annotated[int, typer.Option("--seed", min=0, help="Seed of data, split and initialisation.")] = 0,
    epochs: Annotated[
        int | None,
        typer.Option(
            "--epochs",
            min=1,
            max=100_000,
            help="Most epochs (early stopping may end sooner); default 300 (rocknet), 25 (--record).",
        ),
    ] = None,
    test_size: Annotated[
        int,
        typer.Option("--test-size", min=100, max=50_000_000, help="Fresh uniform test cases for the card."),
    ] = 20000,
    hidden: str = typer.Option("40,40,40", "--hidden", help="Hidden layer widths, comma separated."),
    out: str = typer.Option("models", "--out", help="Folder for rocknet-<pulse>.onnx and its card."),
    record: bool = typer.Option(
        False,
        "--record",
        help="Train the record surrogate recordnet instead: "
        "synthetic motions of published stochastic models, exact labels.",
    ),
    records: Annotated[
        int, typer.Option("--records", min=10, max=1_000_000, help="--record: synthetic training records.")
    ] = 3000,
    validate: list[str] | None = typer.Option(
        None,
        "--validate",
        help="--record: recorded motions (never trained on) whose maps the model card measures errors on.",
    ),
    as_json: AsJson = False,
):
    """Train rocknet (or, with --record, recordnet) on exact-solver data, export ONNX, write the
    model card (extra 'train')."""
    with user_errors():
        try:
            import torch  # noqa: F401
        except ImportError:
            raise RockassessError("training needs torch: pip install 'rockassess[train]'") from None
        from .common import announce_compiling

        announce_compiling("exact")  # the labels are the exact solver's
        if record:
            card = _train_recordnet(records, seed, epochs or 25, validate or [], out)
            if as_json:
                emit_json({"models": [card]})
            return
        if not pulse:
            raise RockassessError("give --pulse NAME (rocknet) or --record (recordnet)")
        from ..training.rocknet import train_rocknet, write_model

        cards = []
        for name in pulse:
            err.print(f"training rocknet for {name}: {samples} cases, seed {seed}")
            try:
                widths = tuple(int(x) for x in hidden.split(","))
            except ValueError:
                raise RockassessError(f"--hidden expects widths like 40,40,40, got {hidden!r}") from None
            result = train_rocknet(
                name,
                n_samples=samples,
                seed=seed,
                max_epochs=epochs or 300,
                hidden=widths,
                n_test=test_size,
                log=lambda m: err.print(m, highlight=False),
            )
            paths = write_model(result, out)
            cards.append(result["card"])
            m = result["card"]["metrics"]
            show.print(
                f"{name}: test accuracy {100 * m['uniform_test_accuracy']:.2f} % "
                f"(near edges {100 * (m['near_edge_accuracy'] or 0):.1f} %); wrote "
                + ", ".join(str(p) for p in paths),
                highlight=False,
            )
    if as_json:
        emit_json({"models": cards})


def _train_recordnet(n_records: int, seed: int, epochs: int, validate: list[str], out: str) -> dict:
    """``train --record``: reads the validation records, trains (``recordnet.build``), prints."""
    from ..training.recordnet import build

    validation_records = ReadOptions().read(validate) if validate else []
    err.print(f"training recordnet: {n_records} synthetic records, seed {seed}, {epochs} epochs")
    command = f"rockassess train --record --records {n_records} --seed {seed} --epochs {epochs}" + "".join(
        f" --validate {v}" for v in validate
    )
    card, paths = build(n_records, seed, epochs, validation_records, out, command, log=lambda m: err.print(m))
    m = card["metrics"]
    recorded = m["shared_records_median_cell_error"]
    show.print(
        f"recordnet: synthetic validation error {m['synthetic_validation_cell_error']:.1%}"
        + (f", recorded motions' median {recorded:.1%}" if recorded is not None else "")
        + "; wrote "
        + ", ".join(str(p) for p in paths)
    )
    return card


@app.command()
def predict(
    pulse: str = typer.Option(..., "--pulse", help="Pulse type."),
    amplitude: float = typer.Option(..., "--amplitude", help="Pulse amplitude A_PG in g."),
    frequency: float = typer.Option(..., "--frequency", help="Pulse frequency f in Hz."),
    b: BHalf = None,
    h: HHalf = None,
    width: Width = None,
    height: Height = None,
    alpha_c: AlphaC = None,
    p: PRad = None,
    r: Restitution = None,
    surrogate: str = typer.Option("rocknet", "--surrogate", help="Surrogate plugin name."),
    as_json: AsJson = False,
):
    """Surrogate probability that one block overturns under one idealised pulse."""
    from ..surrogate.contract import predict as run_predict

    with user_errors():
        block = make_block(b, h, alpha_c, p, r, width, height)
        exc = make_pulse(pulse, amplitude=amplitude, frequency=frequency)
        res = run_predict(block, exc, surrogate)
    out = {
        "block": block.as_dict(),
        "excitation": exc.describe(),
        "surrogate": res.surrogate,
        "probability": float(res.probability),
        "overturned": bool(res.overturned),
        "in_domain": bool(res.in_domain),
    }
    if as_json:
        emit_json(out)
        return
    flag = "" if res.in_domain else " (outside the model's input ranges: not trustworthy)"
    show.print(
        f"{res.surrogate}: P(overturn) = {res.probability:.4f} -> "
        f"{'OVERTURNS' if res.overturned else 'survives'}{flag}",
        highlight=False,
    )
