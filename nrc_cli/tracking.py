"""nrc's runs in MLflow, the results browser researchers already use (``nrc export RUNS --to
mlflow``, ``nrc run/sweep --track mlflow``; the ``mlflow`` extra, which installs mlflow-skinny).

Each nrc run folder becomes one MLflow run, read back from what the folder holds:

- params: the resolved spec flattened to dotted keys (``plant.sensor.noise_px``), with its name
  and seed;
- metrics: ``metrics.json`` (a metric not measured is left out), and each learning curve of
  ``history.csv`` as a stepped metric ``curve.<column>`` (the step: the curve's first column,
  the trial or epoch it was recorded at);
- tags: ``nrc.digest`` (the set-up), ``nrc.name``, ``nrc.seed``, ``nrc.status``, the
  provenance (``nrc.commit``, ``nrc.dirty``, ``nrc.host``, ``nrc.command``), and a tag per
  claim, ``claim.<metric>.<op>`` with its status (a metric can carry two bounds), judged as
  ``nrc report`` judges the folder;
- artifacts: the folder's spec, result, metrics, provenance and figures.

A run is found again by its tag ``nrc.run`` (its experiment's name and its folder's name, which
holds its time, set-up digest and seed): exporting it again logs nothing twice. A sweep is a
parent run, with a child run per grid point (its settings as params, each metric's mean over
the seeds) and each seed's run a child of its point.

MLflow reports usage by default since 3.0: nrc sets ``MLFLOW_DISABLE_TELEMETRY=true`` before
importing it, unless it is set. A file store (a path, or ``file:`` URI; the default
``./mlruns``) needs ``MLFLOW_ALLOW_FILE_STORE=true`` since MLflow 3.13, which nrc sets for one.
"""

from __future__ import annotations

import csv
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from nrc_cli import artifacts, pipeline
from nrc_cli.errors import UsageError
from nrc_cli.results import Experiment, RunResult
from nrc_cli.spec import flatten

#: Where runs go when no tracking URI is given (nor MLFLOW_TRACKING_URI): a file store here.
DEFAULT_URI = "./mlruns"
#: The MLflow experiment runs go to when none is named.
DEFAULT_EXPERIMENT = "nrc"
#: MLflow's longest parameter value; a longer one is cut, with "..." at its end.
MAX_PARAM = 6000
#: The files of a run folder logged as artifacts (its figures too: every .png and .gif).
ARTIFACTS = ("spec.yaml", "result.json", "metrics.json", "provenance.json", "command.txt")


@dataclass
class Exported:
    """One nrc run (or sweep, or sweep point) and its MLflow run: ``new`` False when it was
    there already (exporting again logs nothing twice)."""

    what: str
    run_id: str
    new: bool


def client(tracking_uri: str | None):
    """An MlflowClient on ``tracking_uri`` (else MLFLOW_TRACKING_URI, else ./mlruns); a
    UsageError saying how to install MLflow when it is not."""
    os.environ.setdefault("MLFLOW_DISABLE_TELEMETRY", "true")
    uri = tracking_uri or os.environ.get("MLFLOW_TRACKING_URI") or DEFAULT_URI
    if "://" not in uri or uri.startswith("file:"):
        os.environ.setdefault("MLFLOW_ALLOW_FILE_STORE", "true")
        if "://" not in uri:
            uri = Path(uri).resolve().as_uri()
    try:
        from mlflow.tracking import MlflowClient
    except ImportError:
        raise UsageError("MLflow is not installed: pip install 'nrc[mlflow]' (or pip install mlflow)") from None
    return MlflowClient(tracking_uri=uri)


def experiment_id(mlflow, name: str) -> str:
    found = mlflow.get_experiment_by_name(name)
    return found.experiment_id if found is not None else mlflow.create_experiment(name)


def export(
    paths: list[Path], tracking_uri: str | None = None, experiment: str | None = None, notes: list[str] | None = None
) -> list[Exported]:
    """Every run and sweep under ``paths`` (run folders, suite outputs, sweep folders) logged to
    MLflow, each once; what was logged or found there already, in order."""
    mlflow = client(tracking_uri)
    eid = experiment_id(mlflow, experiment or DEFAULT_EXPERIMENT)
    out: list[Exported] = []
    runs = [p for p in paths if not (p / "sweep.json").is_file()]
    for path in paths:
        if (path / "sweep.json").is_file():
            out += _sweep(mlflow, eid, path)
    if runs:
        for _, item, folders in pipeline.judge_folders(runs, notes):
            outcomes = item.runs if isinstance(item, Experiment) else [item]
            for result, folder in zip(outcomes, folders, strict=True):
                out.append(_run(mlflow, eid, result, folder, item))
    return out


def _key(folder: Path) -> str:
    """What finds an nrc run's MLflow run again: its experiment's folder and its own folder's
    names (time, set-up digest, seed)."""
    return f"{folder.parent.name}/{folder.name}"


def _existing(mlflow, eid: str, tag: str, value: str) -> str | None:
    found = mlflow.search_runs([eid], filter_string=f"tags.`{tag}` = '{value}'", max_results=1)
    return found[0].info.run_id if found else None


def _run(
    mlflow, eid: str, result: RunResult, folder: Path, judged: RunResult | Experiment, parent: str | None = None
) -> Exported:
    from mlflow.entities import Metric, Param

    key = _key(folder)
    if (found := _existing(mlflow, eid, "nrc.run", key)) is not None:
        return Exported(key, found, False)
    tags = {"nrc.run": key, "mlflow.runName": f"{result.spec.name} s{result.spec.seed}", **_tags(result, judged)}
    if parent is not None:
        tags["mlflow.parentRunId"] = parent
    made = result.provenance
    run = mlflow.create_run(eid, start_time=_ms(made.get("started")), tags=tags)
    rid = run.info.run_id
    params = {
        **flatten(result.spec.model_dump(mode="json", exclude={"expect", "description"})),
        "digest": result.digest,
    }
    metrics = [Metric(k, float(v), 0, 0) for k, v in result.metrics.items() if v is not None and math.isfinite(v)]
    metrics += _curves(folder / "history.csv")
    _log(mlflow, rid, [Param(k, _param(v)) for k, v in params.items()], metrics, [])
    for name in ARTIFACTS:
        if (folder / name).is_file():
            mlflow.log_artifact(rid, str(folder / name))
    for figure in sorted([*folder.glob("*.png"), *folder.glob("*.gif")]):
        mlflow.log_artifact(rid, str(figure), "figures")
    mlflow.set_terminated(rid, "FINISHED" if result.status == "ok" else "FAILED", end_time=_ms(made.get("ended")))
    return Exported(key, rid, True)


def _ms(iso: Any) -> int | None:
    """An ISO 8601 time (provenance.json's) in milliseconds since the epoch, as MLflow keeps
    times; None (MLflow's now) for a folder saved before provenance.json was written."""
    import datetime

    try:
        return int(datetime.datetime.fromisoformat(str(iso)).timestamp() * 1000) if iso else None
    except ValueError:
        return None


def _tags(result: RunResult, judged: RunResult | Experiment) -> dict[str, str]:
    made = result.provenance
    tags = {
        "nrc.digest": result.digest,
        "nrc.name": str(result.spec.name),
        "nrc.seed": str(result.spec.seed),
        "nrc.status": result.status,
        "nrc.quick": str(result.quick).lower(),
    }
    for k in ("commit", "dirty", "host", "command", "nrc"):
        if made.get(k) is not None:
            tags[f"nrc.{k}" if k != "nrc" else "nrc.version"] = str(made[k])[:5000]
    for c in judged.claims:  # over the seeds where the experiment ran several
        tags[f"claim.{c.metric}.{c.op}"] = c.status
    return tags


def _curves(history: Path) -> list[Any]:
    """history.csv's columns as stepped metrics ``curve.<column>``, the first column the step."""
    from mlflow.entities import Metric

    with history.open(newline="") as fh:
        rows = list(csv.reader(fh))
    if len(rows) < 2:
        return []
    head, body = rows[0], rows[1:]
    out = []
    for i, row in enumerate(body):
        try:
            step = int(float(row[0]))
        except (ValueError, IndexError):
            step = i
        for col, text in zip(head[1:], row[1:], strict=False):
            try:
                value = float(text)
            except ValueError:
                continue
            if math.isfinite(value):
                out.append(Metric(f"curve.{col}", value, 0, step))
    return out


def _log(mlflow, rid: str, params: list, metrics: list, tags: list) -> None:
    """log_batch within MLflow's limits (100 params, 1,000 values a call)."""
    for i in range(0, len(params), 100):
        mlflow.log_batch(rid, params=params[i : i + 100])
    for i in range(0, len(metrics), 1000):
        mlflow.log_batch(rid, metrics=metrics[i : i + 1000])
    if tags:
        mlflow.log_batch(rid, tags=tags)


def _sweep(mlflow, eid: str, folder: Path) -> list[Exported]:
    """A sweep: a parent run, a child per grid point (its settings, each metric's mean over the
    seeds that finished ok), each seed's run a child of its point."""
    from mlflow.entities import Metric, Param

    from nrc_cli import sweeps as sw

    ident = sw.read_sweep(folder).model_dump()
    records = sw.read_records(folder / "sweep.jsonl")
    key = f"sweep:{folder.resolve().name}:{ident['spec'].get('name', '')}"
    out = []
    parent = _existing(mlflow, eid, "nrc.sweep", key)
    if parent is None:
        run = mlflow.create_run(eid, tags={"nrc.sweep": key, "mlflow.runName": f"sweep {ident['spec'].get('name')}"})
        parent = run.info.run_id
        grid = {f"grid.{a['key']}": _param(a["values"]) for a in ident["grid"]}
        _log(mlflow, parent, [Param(k, v) for k, v in {**grid, "seeds": _param(ident["seeds"])}.items()], [], [])
        for png in sorted(folder.glob("*.png")):
            mlflow.log_artifact(parent, str(png), "figures")
        mlflow.set_terminated(parent)
        out.append(Exported(key, parent, True))
    else:
        out.append(Exported(key, parent, False))
    by_point: dict[int, list[dict]] = {}
    for rec in records.values():
        by_point.setdefault(int(rec["point"]), []).append(rec)
    for point, recs in sorted(by_point.items()):
        pkey = f"{key}:p{point:03d}"
        child = _existing(mlflow, eid, "nrc.point", pkey)
        if child is None:
            tags = {"nrc.point": pkey, "mlflow.parentRunId": parent, "mlflow.runName": f"point {point}"}
            child = mlflow.create_run(eid, tags=tags).info.run_id
            ok = [r for r in recs if r["status"] == "ok"]
            means = {}
            for m in dict.fromkeys(m for r in ok for m in r["metrics"]):
                values = [r["metrics"][m] for r in ok if r["metrics"].get(m) is not None]
                if values and all(math.isfinite(v) for v in values):
                    means[m] = sum(values) / len(values)
            params = [Param(k, _param(v)) for k, v in recs[0]["params"].items()]
            _log(mlflow, child, params, [Metric(k, v, 0, 0) for k, v in means.items()], [])
            mlflow.set_terminated(child)
            out.append(Exported(pkey, child, True))
        else:
            out.append(Exported(pkey, child, False))
        for rec in recs:
            run_dir = Path(rec["run_dir"]) if rec.get("run_dir") else None
            if run_dir is not None and not run_dir.is_absolute() and not run_dir.exists():
                run_dir = folder / "runs" / run_dir.parent.name / run_dir.name
            if run_dir is not None and artifacts.is_run(run_dir):
                result = artifacts.read_run(run_dir)
                out.append(_run(mlflow, eid, result, run_dir, result, parent=child))
    return out


def _param(value: Any) -> str:
    text = "null" if value is None else str(value).lower() if isinstance(value, bool) else str(value)
    return text if len(text) <= MAX_PARAM else text[: MAX_PARAM - 3] + "..."
