"""synergy: learn how people coordinate their arm joints, and reproduce it.

The library of the `synergy` command-line tool (Aubry, Julliard & Gibet, *Modeling joint synergies
to synthesize realistic movements*), from Python:

- captures:  ``load(path, ...)`` returns :class:`Motion` objects whose ``positions`` and ``angles``
  are read-only numpy views of the C++ storage (no copy);
- synthesis: ``arm_chain(...)``, ``synthesize(...)``, ``distance(a, b)``;
- fitting:   ``fit(motions, model="SC", searcher="anneal_adaptive", ...)`` runs the same one-cell study as
  ``synergy fit`` (same seeds, same numbers) with the GIL released and every core working;
- studies:   ``run_study(path or dict, progress=...)``, ``Archive(path)`` with pandas tables;
- models:    ``register_model(name, parameters, gains, phi)`` adds a synergy model written in
  Python, usable in fits and studies.

Errors are :class:`InputError` (bad input, also a ``ValueError``), :class:`Failure` (the work
failed, also a ``RuntimeError``) and :class:`InternalError`, with the CLI's one-line messages.
Ctrl-C during a fit or study raises ``KeyboardInterrupt`` within a second. See docs/python.md.
"""
from __future__ import annotations

import os
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, Callable, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from . import _synergy
from ._synergy import (
    Chain,
    Error,
    Failure,
    InputError,
    InternalError,
    Motion,
    arm_chain,
    distance,
    formats,
    frame_distances,
    ik_names,
    load,
    model_names,
    model_parameters,
    parse_chain,
    register_model,
    searcher_names,
    synthesize,
    unregister_model,
)
from ._tables import study_toml

if TYPE_CHECKING:
    import pandas

__version__: str = _synergy.__version__

__all__ = [
    "Archive", "Chain", "Error", "Failure", "FitResult", "InputError", "InternalError", "Motion",
    "StudyResult", "arm_chain", "distance", "fit", "formats", "frame_distances", "ik_names", "load",
    "model_names", "model_parameters", "parse_chain", "register_model", "run_study", "searcher_names",
    "study_toml", "synthesize", "unregister_model",
]


def __dir__() -> list:
    """The public API alone (not numpy, os or typing names imported here)."""
    return sorted([*__all__, "__version__"])


PathLike = Union[str, "os.PathLike[str]"]
Progress = Callable[[dict], None]


def _pandas() -> Any:
    try:
        import pandas
    except ImportError as e:  # pragma: no cover - Debian's python3-pandas is a dependency
        raise ImportError("synergy's tables need pandas (Debian: python3-pandas)") from e
    return pandas


def _arg(name: str, value: Any) -> Any:
    """`value` checked against the description of `name` (docs/options.md: type, range, finite):
    InputError naming the argument otherwise."""
    return _synergy._check_argument(name, value)


def _override(name: str, value: Any) -> Any:
    """An optional override where 0 means "the study's own": 0 as is, anything else checked."""
    return value if type(value) is int and value == 0 else _arg(name, value)


#: fit's keywords of earlier releases, and the study file's names that replace them.
_FIT_RENAMED = {"subject": "subjects", "task": "tasks", "repetition": "repetitions", "motion_id": "motion_ids",
                "kind": "kinds", "to": "targets"}


def _deprecated(old: str, new: str, what: str = "") -> None:
    warnings.warn(f"fit({old}=...) {what + ' ' if what else ''}is deprecated: use {new}=..., the study file's name "
                  "(docs/python.md); the old keyword goes in the next release", DeprecationWarning, stacklevel=3)


def _are_positions(value: Any) -> bool:
    """Whether `targets` holds positions (rows of x, y, z numbers) rather than end-posture codes."""
    if isinstance(value, (str, int)):
        return False
    a = np.asarray(value, dtype=object)
    return a.ndim == 2 or (a.ndim == 1 and a.size > 0 and isinstance(a[0], (list, tuple, np.ndarray)))


def _integers(name: str, value: Any) -> list:
    """A selection of integers (one or a list), each checked: 4.5 or "4" is an InputError naming `name`."""
    out = []
    for x in _list(value):
        if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
            raise InputError(f"{name}: expected integers, got {x!r}")
        out.append(int(x))
    return out


def _list(value: Any) -> list:
    if value is None:
        return []
    if isinstance(value, (str, int)):
        return [value]
    return list(value)


@dataclass
class FitResult:
    """One fit: the best parameters, their distance and the search history.

    ``distance`` is the mean over the training motions (m), ``score`` their sum (what the searcher
    minimised); ``synthesized[i]`` is the best parameters' synthesis of ``captured[i]`` (the
    training motion retargeted onto ``chain``). ``run_id`` names the motions it was fitted on
    (``MOTION.SC.JT.anneal_adaptive.s1``, or ``fit-<n>motions-<digest>.…`` for several; docs/cli.md)."""

    run_id: str
    model: str
    ik: str
    searcher: str
    distance: float
    parameters: np.ndarray
    parameter_names: list
    evaluations: int
    generations: int
    seconds: float
    stop: str
    message: str
    seed: int
    threads: int
    chain: Chain
    motion_ids: list
    captured: list
    synthesized: list
    history_arrays: dict = field(repr=False)
    archive: str = ""
    pagmo_seed: int = -1
    #: how the search evaluated: "batched" (then ``simd_isa``, ``batch_lanes`` and the search's own
    #: best mean distance ``search_distance`` are set; ``distance`` is the scalar re-synthesis) or "scalar"
    evaluation: str = "scalar"
    simd_isa: str = ""
    batch_lanes: int = 0
    search_distance: float = float("nan")

    @property
    def score(self) -> float:
        return self.distance * len(self.captured)

    @property
    def params(self) -> dict:
        """Parameters by name."""
        return dict(zip(self.parameter_names, (float(x) for x in self.parameters)))

    @property
    def history(self) -> "pandas.DataFrame":
        """One row per generation: evaluations so far, best/mean/worst score (m), acceptance, step."""
        return _pandas().DataFrame(self.history_arrays)


def fit(
    motions: Union[PathLike, Motion, Iterable[Union[PathLike, Motion]]],
    *,
    model: str = "SC",
    ik: str = "JT",
    searcher: str = "anneal_adaptive",
    budget: int = 20000,
    seed: int = 1,
    threads: int = 0,
    population: int = 0,
    evaluation: str = "batched",
    searcher_options: Optional[Mapping[str, Any]] = None,
    ik_options: Optional[Mapping[str, Any]] = None,
    chain: Optional[Chain] = None,
    target_positions: Optional[Any] = None,
    theta0: Optional[Sequence[float]] = None,
    start_deg: Optional[Sequence[float]] = None,
    left: bool = False,
    subjects: Union[str, Sequence[str], None] = None,
    tasks: Union[int, Sequence[int], None] = None,
    repetitions: Union[int, Sequence[int], None] = None,
    motion_ids: Union[int, Sequence[int], None] = None,
    kinds: Union[str, Sequence[str], None] = None,
    targets: Union[str, int, Sequence[Union[str, int]], None] = None,
    limit: int = 0,
    archive: Optional[PathLike] = None,
    progress: Optional[Progress] = None,
    **deprecated: Any,
) -> FitResult:
    """Learn a synergy model's parameters from one or more motions, fitted together.

    The same one-cell study as ``synergy fit``: ``motions`` are files (any format ``synergy fit``
    reads, selected with a study source's keys, as :func:`load` selects: ``subjects``, ``tasks``,
    ``repetitions``, ``motion_ids``, ``kinds``, ``targets`` (end-posture codes), ``limit``) and/or
    loaded :class:`Motion` objects. ``target_positions`` (k × 3, m) replaces every motion's own
    targets (its task) with this sequence. ``budget`` is in evaluations per training motion;
    ``threads=0`` uses every core; ``archive`` also stores the run there. ``evaluation="batched"``
    scores several parameter vectors per SIMD batch where the model and optimiser allow (the same
    values up to rounding); ``"scalar"`` one at a time. ``progress`` is called about twice a second
    with a dict (done, total, seconds, …). The keywords of earlier releases (``subject``, ``task``,
    ``repetition``, ``motion_id``, ``kind``, ``to``, and ``targets`` given as positions) still work
    for this release, with a DeprecationWarning."""
    selection = {"subjects": subjects, "tasks": tasks, "repetitions": repetitions, "motion_ids": motion_ids,
                 "kinds": kinds, "targets": targets}
    if targets is not None and _are_positions(targets):
        if target_positions is not None:
            raise InputError("targets, target_positions: give the positions once, as target_positions")
        _deprecated("targets", "target_positions", "(k x 3 positions)")
        target_positions, selection["targets"] = targets, None
    for old, value in deprecated.items():
        new = _FIT_RENAMED.get(old)
        if new is None:
            raise TypeError(f"fit() got an unexpected keyword argument '{old}'")
        if selection[new] is not None:
            raise InputError(f"{old}, {new}: give one of them ({old} is the old name of {new})")
        _deprecated(old, new)
        selection[new] = value
    items = [motions] if isinstance(motions, (str, os.PathLike, Motion)) else list(motions)
    files = [os.fspath(m) for m in items if not isinstance(m, Motion)]
    loaded = [m for m in items if isinstance(m, Motion)]
    if theta0 is not None and start_deg is not None:
        raise InputError("theta0, start_deg: give one of them")
    if start_deg is not None:
        theta0 = list(np.radians(np.asarray(start_deg, dtype=float)))
    d = _synergy._fit(
        files, loaded, model, ik, None if ik_options is None else dict(ik_options), searcher,
        None if searcher_options is None else dict(searcher_options), _arg("seed", seed), _arg("budget", budget),
        _arg("population", population), str(evaluation), _arg("threads", threads), chain,
        None if target_positions is None else np.asarray(target_positions, dtype=float),
        None if theta0 is None else [float(x) for x in theta0], bool(left), _list(selection["subjects"]),
        _integers("tasks", selection["tasks"]), _integers("repetitions", selection["repetitions"]),
        _integers("motion_ids", selection["motion_ids"]), _list(selection["kinds"]),
        [str(x) for x in _list(selection["targets"])], _arg("limit", limit),
        "" if archive is None else os.fspath(archive), progress)
    history = d["history"]
    return FitResult(
        run_id=d["run_id"], model=d["model"], ik=d["ik"], searcher=d["searcher"], distance=d["distance"],
        parameters=d["parameters"], parameter_names=d["parameter_names"], evaluations=d["evaluations"],
        generations=max(len(history["generation"]) - 1, 0), seconds=d["seconds"], stop=d["stop_reason"],
        message=d["message"], seed=int(seed), threads=d["threads"], chain=d["chain"],
        motion_ids=d["motion_ids"], captured=d["captured"], synthesized=[s["motion"] for s in d["syntheses"]],
        history_arrays=history, archive=d["archive"], pagmo_seed=int(d["extra"].get("pagmo_seed", -1)),
        evaluation=d["evaluation"], simd_isa=d["simd_isa"], batch_lanes=int(d["batch_lanes"]),
        search_distance=float(d["search_distance"]))


@dataclass
class StudyResult:
    """What a study run did: runs done here, skipped (already committed), failed; its archive."""

    archive_path: str
    total: int
    done: int
    skipped: int
    failed: int
    seconds: float
    best_distance: float
    archive_seconds: float

    @property
    def archive(self) -> "Archive":
        return Archive(self.archive_path)


def run_study(
    study: Union[PathLike, Mapping[str, Any]],
    *,
    out: Optional[PathLike] = None,
    data_root: Optional[PathLike] = None,
    resume: bool = False,
    threads: int = 0,
    budget: int = 0,
    limit: int = 0,
    base_dir: Optional[PathLike] = None,
    progress: Optional[Progress] = None,
    progress_interval: float = 0.5,
) -> StudyResult:
    """Run a study: a study file (``synergy sweep STUDY``) or a study built in Python as a dict of
    its tables (see :func:`study_toml`; relative paths are taken from ``base_dir``, default the
    working folder). ``out`` overrides the archive path, ``budget`` the per-motion budget,
    ``limit`` every source's ``limit`` (the first N selected motions; ``synergy sweep --limit``),
    ``resume`` continues an interrupted study. ``progress`` gets a dict about every
    ``progress_interval`` seconds and once at the end."""
    threads = _arg("threads", threads)
    budget = _override("budget", budget)
    limit = _arg("limit", limit)
    progress_interval = _arg("progress_interval", progress_interval)
    root = "" if data_root is None else os.fspath(data_root)
    o = "" if out is None else os.fspath(out)
    if isinstance(study, Mapping):
        name = str(study.get("study", {}).get("name", "python_study"))
        d = _synergy._run_study_text(study_toml(study), name + ".toml", os.fspath(base_dir or os.getcwd()), o, root,
                                     bool(resume), threads, budget, limit, progress,
                                     progress_interval)
    else:
        d = _synergy._run_study_file(os.fspath(study), o, root, bool(resume), threads, budget, limit, progress,
                                     progress_interval)
    return StudyResult(archive_path=d["archive"], total=d["total"], done=d["done"], skipped=d["skipped"],
                       failed=d["failed"], seconds=d["seconds"], best_distance=d["best_distance"],
                       archive_seconds=d["archive_seconds"])


class Archive:
    """An archive (docs/archive.md) — the consolidated file and its ARCHIVE.runs/ folder — with its
    tables as pandas DataFrames. Distances in metres, times in seconds."""

    def __init__(self, path: PathLike) -> None:
        self._a = _synergy._Archive(os.fspath(path))

    @property
    def path(self) -> str:
        return self._a.path

    def __repr__(self) -> str:
        return f"<synergy.Archive {self.path!r}: {len(self.run_ids())} runs>"

    def run_ids(self) -> list:
        return self._a.run_ids()

    def motion_ids(self) -> list:
        return self._a.motion_ids()

    def provenance(self) -> dict:
        """The archive's root attributes (docs/archive.md): program_version, git_commit, host,
        start_time, end_time, master_seed, study_file, …, with ``ranks`` and ``hosts`` (an MPI
        sweep's rank count and every host it ran on; 0 and [] otherwise), ``data_root`` and
        ``data_root_origin`` (where the study's sources were read from), ``cpus`` (every CPU model
        its runs record) and ``captures`` (path, sha256, bytes of every capture file it read). The
        keys of ``synergy archive list --json``'s provenance have the same names and values."""
        return self._a.provenance()

    def runs(self) -> "pandas.DataFrame":
        """One row per run, with the names and values of ``synergy archive list --json`` (its
        ``cell`` flattened): run_id, model, ik, searcher, seed, training_set, status, message,
        stop_reason, best_distance_m, wall_time_s, evaluations, evaluation, source, and the cell's
        other coordinates as text (subject, target, group, …; None where a run has none); the sweep
        axes (speed_weight, …), role, warm_start, host, cpu, rank (0 in a local study); then
        ``params_<name>`` for each model parameter (NaN where a run's model lacks it), as
        Optuna's ``trials_dataframe()`` has ``params_*``. docs/python.md lists every column."""
        return _pandas().DataFrame(self._a.summaries())

    def run(self, run_id: str) -> dict:
        """Everything the archive stores about one run (parameters, history, syntheses)."""
        return self._a.run(run_id)

    def parameters(self, run_id: str) -> dict:
        r = self._a.run(run_id)
        return dict(zip(r["parameter_names"], (float(x) for x in r["parameters"])))

    def history(self, run_id: Optional[str] = None) -> "pandas.DataFrame":
        """Per-generation history of one run, or of every run (with a run_id column)."""
        pd = _pandas()
        ids = [run_id] if run_id is not None else self.run_ids()
        frames = []
        for i in ids:
            h = pd.DataFrame(self._a.run(i)["history"])
            h.insert(0, "run_id", i)
            frames.append(h)
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame()

    def synthesis(self, run_id: str, index: int = 0) -> Motion:
        """The stored synthesised motion of a run's training motion `index`."""
        return self._a.run(run_id)["syntheses"][index]["motion"]

    def captured(self, motion_id: str) -> Motion:
        """A captured motion as the archive stores it (in its chain's frame)."""
        return self._a.motion(motion_id)

    def positions(self, run_id: str, motion_id: Optional[str] = None) -> "pandas.DataFrame":
        """Synthesised positions of a run in long form: motion_id, frame, time_s, role, x, y, z (m)."""
        pd = _pandas()
        frames = []
        for s in self._a.run(run_id)["syntheses"]:
            if motion_id is not None and s["motion_id"] != motion_id:
                continue
            m: Motion = s["motion"]
            p = m.positions
            f, k = p.shape[0], p.shape[1]
            frames.append(pd.DataFrame({
                "motion_id": s["motion_id"],
                "frame": np.repeat(np.arange(f), k),
                "time_s": np.repeat(np.arange(f) / m.rate_hz, k),
                "role": np.tile(np.array(m.roles, dtype=object), f),
                "x": p[:, :, 0].ravel(), "y": p[:, :, 1].ravel(), "z": p[:, :, 2].ravel(),
            }))
        if not frames:
            raise InputError(f"run '{run_id}': no synthesis of motion '{motion_id}'")
        return pd.concat(frames, ignore_index=True)

    def speed_profiles(self, run_id: str) -> "pandas.DataFrame":
        """Hand speed over time of each synthesis of a run and of its captured motion (m/s)."""
        pd = _pandas()
        frames = []
        for s in self._a.run(run_id)["syntheses"]:
            syn: Motion = s["motion"]
            cap = self._a.motion(s["motion_id"])
            n = min(syn.frames, cap.frames)
            frames.append(pd.DataFrame({
                "motion_id": s["motion_id"], "frame": np.arange(n), "time_s": np.arange(n) / syn.rate_hz,
                "captured": cap.hand_speed()[:n], "synthesized": syn.hand_speed()[:n],
            }))
        return pd.concat(frames, ignore_index=True)

    def replay(self, run_id: str) -> dict:
        """Re-synthesises a run from the archive alone; bit_identical says whether every stored
        position and angle came out equal (docs/archive.md)."""
        return self._a.replay(run_id)

    def report(self, versus: str = "SC") -> dict:
        """The tables of ``synergy report --json`` as DataFrames, with its names and values
        (docs/python.md lists the columns): ``distance`` (its ``distances``), ``raw_vs_model``,
        ``model_sequence`` (paired statistics: change and its 95 % interval, Wilcoxon and Holm
        p-values), ``transfer`` (its ``transfers``), ``nesting``, ``spread`` (seed spread), and
        ``warnings``, one ``warning`` per row (model steps whose sign is not stable across seeds or
        searchers). A JSON null (a mean over no runs) is NaN; an interval ``[lo, hi]`` is two
        columns, ``NAME_lo_UNIT`` and ``NAME_hi_UNIT`` (``change_ci95_lo_percent``)."""
        import json

        return _report_tables(json.loads(self._a.report_json(versus)))


#: report --json's tables, each with its Python name (the package's names before it followed the
#: JSON); a table the JSON gains appears under its own name.
_REPORT_TABLES = {"distances": "distance", "raw_vs_model": "raw_vs_model", "model_sequence": "model_sequence",
                 "transfers": "transfer", "nesting": "nesting", "spread": "spread"}


def _interval_columns(name: str) -> tuple:
    """Columns of an interval field: change_ci95_percent -> change_ci95_lo_percent, change_ci95_hi_percent."""
    stem, _, unit = name.rpartition("_")
    return (f"{stem}_lo_{unit}", f"{stem}_hi_{unit}") if stem else (f"{name}_lo", f"{name}_hi")


def _flat_row(row: Mapping[str, Any], prefix: str = "") -> dict:
    """One JSON row as flat columns: an interval [lo, hi] as two columns (_interval_columns), a
    nested object (a transfer's vs_floor) as prefixed columns, null as NaN."""
    out: dict = {}
    for k, v in row.items():
        if isinstance(v, Mapping):
            out.update(_flat_row(v, f"{prefix}{k}_"))
        elif isinstance(v, list) and len(v) == 2 and all(x is None or isinstance(x, (int, float)) for x in v):
            for column, x in zip(_interval_columns(f"{prefix}{k}"), v):
                out[column] = np.nan if x is None else x
        else:
            out[f"{prefix}{k}"] = np.nan if v is None else v
    return out


def _ranking_rows(rankings: Sequence[Mapping[str, Any]]) -> tuple:
    """report --json's rankings as two flat tables, as report --csv has them: one row per ranked
    model (rank) and one per pair of models (rank_pair), each with its ranking's fields."""
    ranks, pairs = [], []
    for r in rankings:
        common = {k: v for k, v in r.items() if k not in ("models", "pairs", "df")}
        common["df1"], common["df2"] = r.get("df", [None, None])
        for m in r.get("models", []):
            ranks.append({**common, **m})
        for p in r.get("pairs", []):
            pairs.append({"ik": r["ik"], "searcher": r["searcher"], "blocks": r["blocks"], **p})
    return ranks, pairs


def _report_tables(j: Mapping[str, Any]) -> dict:
    pd = _pandas()
    out = {}
    tables = {_REPORT_TABLES.get(k, k): rows for k, rows in j.items()
              if k != "rankings" and (k in _REPORT_TABLES or (isinstance(rows, list) and rows
                                                                and all(isinstance(r, Mapping) for r in rows)))}
    for name in _REPORT_TABLES.values():
        tables.setdefault(name, [])
    tables["rank"], tables["rank_pair"] = _ranking_rows(j.get("rankings", []))
    for name, rows in tables.items():
        flat = [_flat_row(r) for r in rows]
        columns: dict = {}
        for row in flat:
            for k in row:
                columns.setdefault(k, [])
        for row in flat:
            for k in columns:
                columns[k].append(row.get(k, np.nan))
        out[name] = pd.DataFrame(columns)
    out["warnings"] = pd.DataFrame({"warning": pd.Series(list(j.get("warnings", [])), dtype=object)})
    return out
