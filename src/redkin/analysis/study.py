"""A design study: the statistics of many candidate arms over a task region, on Dask or in this process.

The work is cut into tasks of one candidate x one chunk of ``chunk_size`` targets. A task
builds its targets from the region (a box ships only its corners), evaluates
:func:`redkin.analysis.statistics.chunk_statistics` and returns a few numbers
(:class:`~redkin.analysis.statistics.ChunkStats`); the raw redundancy maps never leave
the worker. The chunks' statistics are merged exactly as they arrive, so the result does
not depend on the engine, the number of workers, the chunk size or the order in which
tasks finish.

Engines (``DesignStudy.run(client=...)``):

* ``None`` (default): a :class:`dask.distributed.LocalCluster` on this machine (one
  single-threaded worker process per core) when Dask is installed, else this process;
* a :class:`dask.distributed.Client`: any cluster (``Client("tcp://host:8786")``); its
  workers need redkin installed. A worker that dies takes its tasks with it; the
  scheduler reruns them elsewhere (and ``retries`` reruns a task that raised);
* ``"process"``: this process, no Dask (the kernels still use Numba's threads).

At most ``4 x`` the cluster's threads tasks are in flight at once, so a study of millions
of tasks does not flood the scheduler; the tasks are made as they are submitted, so their
number costs no memory.

**Work bound.** :meth:`DesignStudy.estimate` counts targets x candidates and their cost in
core-hours from the measured per-target costs (:data:`SECONDS_PER_TARGET`, by link count and
phi grid); :meth:`DesignStudy.run` refuses, before any work, a study over ``max_core_hours``
(:data:`MAX_CORE_HOURS` by default; raise it for a cluster run, docs/study.md) with the counts.

**Ctrl-C.** The default LocalCluster's worker processes are started with SIGINT ignored, so a
Ctrl-C in a terminal (sent to the whole process group) reaches only this process, which stops
them; Dask's own logging is silenced below errors.
"""
from __future__ import annotations

import contextlib
import math
import os
from dataclasses import dataclass, field
from functools import partial
from typing import Callable

from .._numeric import as_float, as_int, check_fields, optional
from ..models.arm import ArmModel
from .candidates import arm_spec
from .regions import Box, Cells, Points, Workspace, check_region
from .result import StudyResult
from .statistics import (COLUMNS, DEAD_BELOW, EPS_SAMPLES, MAX_CHUNK, ChunkStats, chunk_statistics, finish,
                         phi_samples_for)
from .store import STATS_VERSION, ResultStore, study_key

__all__ = ["DesignStudy", "evaluate_chunk", "DEFAULT_CHUNK", "dask_available", "MAX_CORE_HOURS", "SECONDS_PER_TARGET",
           "max_workers"]

#: Targets per task. Chosen from ``benchmarks/bench_study.py``: at 16384 targets a task runs about 0.13 s
#: on one core, the per-task overhead of Dask (4-6 ms of worker time measured) is 3-4 %, and a task's memory is a
#: few tens of MB; smaller chunks pay more overhead, larger ones balance the load worse (docs/study.md).
DEFAULT_CHUNK = 16384
#: The default bound of :meth:`DesignStudy.run` on the estimated work (core-hours): 1.
MAX_CORE_HOURS = 1.0
#: Measured cost of one target on one core (s, ``benchmarks/bench_study.py``, docs/study.md): 8 us for three
#: links (exact eps sets + 16 eps samples); for n != 3 links 8 us + 0.31 us per phi point (n = 4 at 24^2 points:
#: 166-170 us measured, 187 estimated; n = 5 at 12^3: 530 measured, 544 estimated).
SECONDS_PER_TARGET = {"base": 8e-6, "phi_point": 0.31e-6}


def max_workers() -> int:
    """The most workers of a LocalCluster on this machine: 4 per core."""
    return 4 * (os.cpu_count() or 1)


def dask_available() -> bool:
    """True if ``dask.distributed`` can be imported."""
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        return False
    return True


def evaluate_chunk(arm: ArmModel, region: Box | Points | Cells | Workspace, resolution: float | None, start: int,
                   stop: int, dead_below: float, eps_samples: int, phi_samples: int | None = None) -> ChunkStats:
    """One task: the :class:`ChunkStats` of targets ``start``..``stop - 1`` of ``region`` for ``arm``."""
    return chunk_statistics(arm, region.targets(resolution, start, stop),  # type: ignore[arg-type]  # a Box: given
                            dead_below, eps_samples, phi_samples)


@contextlib.contextmanager
def _local_cluster(n_workers):
    """A LocalCluster whose worker processes ignore SIGINT (this process stops them) and whose logs are quiet.

    The workers are spawned with SIGINT ignored (the disposition survives the exec of a spawned
    Python, which then keeps it), so a terminal's Ctrl-C, sent to the whole process group, reaches
    only this process; closing the cluster stops them.
    """
    import logging
    import signal
    import threading

    from dask.distributed import LocalCluster
    main = threading.current_thread() is threading.main_thread()
    log = logging.getLogger("distributed")
    level = log.level
    log.setLevel(logging.CRITICAL)                      # its warnings on cancelled tasks and closing workers
    try:
        old = signal.signal(signal.SIGINT, signal.SIG_IGN) if main else None
        try:
            cluster = LocalCluster(n_workers=n_workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                                   env={"NUMBA_NUM_THREADS": "1"}, silence_logs=logging.CRITICAL)
        finally:
            if main:
                signal.signal(signal.SIGINT, old)
        with cluster:
            yield cluster
    finally:
        log.setLevel(level)



#: The checks of DesignStudy's number fields (redkin._numeric.checks), in one table.
_FIELDS = {"chunk_size": partial(as_int, lo=1, hi=MAX_CHUNK), "eps_samples": partial(as_int, lo=1, hi=4096),
           "phi_samples": optional(as_int, lo=1, hi=4096), "retries": partial(as_int, lo=0),
           "dead_below": partial(as_float, unit="rad", lo=0.0)}


@dataclass(frozen=True, eq=False)
class DesignStudy:
    """The statistics of every candidate arm over a task region.

    Parameters
    ----------
    region : Box, Points or another region (:mod:`redkin.analysis.regions`)
    candidates : sequence of ArmModel
        The candidate arms (:func:`redkin.analysis.grid`), any numbers of links, mixed.
    resolution : float, optional
        Target spacing (m) of a :class:`Box` (required there, ignored by points).
    chunk_size : int
        Targets per task (:data:`DEFAULT_CHUNK`). Does not change the numbers.
    dead_below : float
        Dead-spot threshold (rad) on the feasible-eps measure (default 10 deg).
    eps_samples : int
        eps samples of the manipulability of 3-link candidates (default 16).
    phi_samples : int, optional
        Samples per redundant angle of the phi grid of candidates with n != 3 links (their
        measure and manipulability); default by n, :data:`redkin.analysis.statistics.PHI_SAMPLES`.

    Examples
    --------
    >>> from redkin.analysis import Box, grid
    >>> study = DesignStudy(Box((0.3, -0.1, 0.2), (0.5, 0.1, 0.4)), grid([0.3], [(0.3, 0.3, 0.2)]), 0.1)
    >>> row = study.run(client="process").table()[0]
    >>> row["targets"], row["reachable"]
    (8, 1.0)
    """

    region: Box | Points | Cells | Workspace
    candidates: tuple
    resolution: float | None = None
    chunk_size: int = DEFAULT_CHUNK
    dead_below: float = DEAD_BELOW
    eps_samples: int = EPS_SAMPLES
    retries: int = field(default=3)
    phi_samples: int | None = None

    def __post_init__(self):
        check_region(self.region)
        cands = tuple(self.candidates)
        if not cands:
            raise ValueError("candidates is empty: give at least one arm (redkin.analysis.grid)")
        for k, a in enumerate(cands):
            if not all(hasattr(a, n) for n in ("base_height", "links", "limits", "packed")):
                raise TypeError(f"candidates[{k}] must be an arm model (ArmModel), got {type(a).__name__}")
        object.__setattr__(self, "candidates", cands)
        check_fields(self, _FIELDS)
        for k, a in enumerate(cands):
            n = len(a.links)
            if n > 3 and phi_samples_for(n, self.phi_samples) ** (n - 2) > 1 << 20:
                raise ValueError(f"candidates[{k}] ({n} links): phi_samples {phi_samples_for(n, self.phi_samples)} "
                                 f"per angle gives more than 2^20 grid points per target; give fewer")
        self.region.count(self.resolution)                      # checks the resolution (a Box needs one)
        if isinstance(self.region, Box):
            object.__setattr__(self, "resolution", float(self.resolution))

    # -- the work -------------------------------------------------------------------------------
    @property
    def targets(self) -> int:
        """Targets per candidate."""
        return self.region.count(self.resolution)  # type: ignore[arg-type]  # a Box has one (__post_init__)

    def chunks(self) -> list:
        """The ``(start, stop)`` target ranges of one candidate's tasks."""
        return list(self._chunks())

    def _chunks(self):
        n, c = self.targets, self.chunk_size
        return ((a, min(a + c, n)) for a in range(0, n, c))

    def estimate(self) -> dict:
        """The work: ``targets`` per candidate, ``candidates``, ``pairs`` (targets x candidates), ``tasks`` and
        ``core_hours`` (from :data:`SECONDS_PER_TARGET`).

        Examples
        --------
        >>> from redkin.analysis import Box, grid
        >>> e = DesignStudy(Box((0, 0, 0), (1, 1, 1)), grid([0.3], [(0.3, 0.3, 0.2)]), 0.01).estimate()
        >>> e["pairs"], round(e["core_hours"], 4)
        (1000000, 0.0022)
        """
        t = self.targets
        per = sum(SECONDS_PER_TARGET["base"] + (0.0 if len(a.links) == 3 else SECONDS_PER_TARGET["phi_point"]
                                                 * phi_samples_for(len(a.links), self.phi_samples) ** (len(a.links) - 2))
                  for a in self.candidates)
        k = len(self.candidates)
        return {"targets": t, "candidates": k, "pairs": t * k, "tasks": k * -(-t // self.chunk_size),
                "core_hours": t * per / 3600.0}

    def check_work(self, max_core_hours: float = MAX_CORE_HOURS) -> dict:
        """:meth:`estimate`, or ValueError (with the counts and what to change) if it exceeds ``max_core_hours``."""
        bound = float(max_core_hours)
        if not bound > 0:
            raise ValueError(f"max_core_hours must be > 0, got {max_core_hours!r}")
        e = self.estimate()
        if e["core_hours"] > bound:
            raise ValueError(f"the study is {e['targets']:,} targets x {e['candidates']:,} candidates = "
                             f"{e['pairs']:.3g} evaluations, about {e['core_hours']:.3g} core-hours; the bound is "
                             f"{bound:g} core-hours: choose a coarser resolution or fewer candidates, or raise the "
                             f"bound (max_core_hours, --max-core-hours) for a cluster")
        return e

    def spec(self, arm: ArmModel) -> dict:
        """Everything one candidate's numbers depend on (keys the store)."""
        n = len(arm.links)
        return {"stats": STATS_VERSION, "region": self.region.spec(),
                "resolution": self.resolution if isinstance(self.region, Box) else None,
                "dead_below": self.dead_below, "eps_samples": self.eps_samples if n == 3 else None,
                "phi_samples": phi_samples_for(n, self.phi_samples) if n != 3 else None,
                "links": n, "arm": arm_spec(arm)}

    def key(self, arm: ArmModel) -> str:
        return study_key(self.spec(arm))

    @property
    def max_links(self) -> int:
        """The largest link count of the candidates: the rows have link columns l2 .. l{max_links + 1}."""
        return max(len(a.links) for a in self.candidates)

    def _row(self, arm, stats):
        n = len(arm.links)
        row = {"name": arm.name, "n_links": n, "base_height": float(arm.base_height)}
        row.update({f"l{j + 2}": (float(arm.links[j]) if j < n else math.nan) for j in range(self.max_links)})
        row.update(finish(stats, self.region.cell_volume(self.resolution), n - 2))
        return row

    def _row_from_store(self, arm, hit):
        """A stored row in this study's columns (its name; link columns padded to :attr:`max_links`)."""
        n = len(arm.links)
        row = {"name": arm.name, "n_links": n, "base_height": float(hit["base_height"])}
        row.update({f"l{j + 2}": (hit[f"l{j + 2}"] if j < n else math.nan) for j in range(self.max_links)})
        row.update({k: v for k, v in hit.items() if k not in row and not (k[:1] == "l" and k[1:].isdigit())})
        return row

    # -- running --------------------------------------------------------------------------------
    def _stored_columns(self, arm):
        """The number columns a stored row of ``arm`` must have (else it is recomputed)."""
        return ("base_height", *(f"l{j + 2}" for j in range(len(arm.links))), *COLUMNS)

    def run(self, client: object = None, *, store: str | os.PathLike | ResultStore | None = None,
            progress: Callable[[int, int, bool], object] | None = None, n_workers: int | None = None,
            max_core_hours: float = MAX_CORE_HOURS) \
            -> StudyResult:
        """Evaluate every candidate (skipping those already in ``store``); returns the :class:`StudyResult`.

        Parameters
        ----------
        client : None, dask.distributed.Client or "process"
            The engine (module docstring).
        store : str, os.PathLike or ResultStore, optional
            A folder where each finished candidate is written as it finishes; a rerun skips them.
        progress : callable, optional
            ``progress(candidate_index, targets_done, finished)``, called after every chunk
            (and once with all targets for a candidate read from the store).
        n_workers : int, optional
            Workers of the default LocalCluster (default: the machine's cores; at most :func:`max_workers`).
        max_core_hours : float
            Refuse (ValueError, before any work) a study whose :meth:`estimate` is larger; ``math.inf``: no bound.
        """
        self.check_work(max_core_hours)
        if n_workers is not None and (isinstance(n_workers, bool) or not isinstance(n_workers, int)
                                      or not 1 <= n_workers <= max_workers()):
            raise ValueError(f"n_workers must be an integer in [1, {max_workers()}] (4 per core), got {n_workers!r}")
        if store is not None and not isinstance(store, ResultStore):
            store = ResultStore(store)
        rows, todo = {}, []
        for i, arm in enumerate(self.candidates):
            hit = store.get(self.key(arm), self._stored_columns(arm)) if store is not None else None
            if hit is not None:
                hit = self._row_from_store(arm, hit)
                rows[i] = hit
                if progress is not None:
                    progress(i, self.targets, True)
            else:
                todo.append(i)

        def done(i, stats):
            row = self._row(self.candidates[i], stats)
            if store is not None:
                store.put(self.key(self.candidates[i]), row)
            rows[i] = row

        if todo:
            if isinstance(client, str):
                if client != "process":
                    raise ValueError(f"client must be None, a dask.distributed.Client or 'process', got {client!r}")
                self._run_process(todo, done, progress)
            elif client is None and not dask_available():
                self._run_process(todo, done, progress)
            elif client is None:
                from dask.distributed import Client
                with _local_cluster(n_workers or os.cpu_count() or 1) as cluster, Client(cluster) as c:
                    self._run_dask(c, todo, done, progress)
            else:
                self._run_dask(client, todo, done, progress)
        return StudyResult([rows[i] for i in range(len(self.candidates))])

    def _run_process(self, todo, done, progress):
        for i in todo:
            arm, acc = self.candidates[i], ChunkStats()
            for a, b in self._chunks():
                acc = acc + evaluate_chunk(arm, self.region, self.resolution, a, b, self.dead_below,
                                           self.eps_samples, self.phi_samples)
                last = b == self.targets
                if last:
                    done(i, acc)                                     # written before it is reported
                if progress is not None:
                    progress(i, b - a, last)

    def _run_dask(self, client, todo, done, progress):
        from dask.distributed import as_completed
        work = ((i, a, b) for i in todo for a, b in self._chunks())
        acc = {i: ChunkStats() for i in todo}
        left = {i: -(-self.targets // self.chunk_size) for i in todo}
        meta = {}
        ac = as_completed()
        threads = sum(client.nthreads().values()) or 1
        window = max(8, 4 * threads)

        def submit():
            item = next(work, None)
            if item is None:
                return
            i, a, b = item
            part, s, e = self.region.part(a, b)
            f = client.submit(evaluate_chunk, self.candidates[i], part, self.resolution, s, e, self.dead_below,
                              self.eps_samples, self.phi_samples, pure=False, retries=self.retries)
            meta[f] = (i, b - a)
            ac.add(f)

        for _ in range(window):
            submit()
        try:
            for f in ac:
                i, n = meta.pop(f)
                stats = f.result()
                f.release()
                acc[i] = acc[i] + stats
                left[i] -= 1
                if left[i] == 0:
                    done(i, acc.pop(i))                              # written before it is reported
                if progress is not None:
                    progress(i, n, left[i] == 0)
                submit()
        finally:
            if meta:
                client.cancel(list(meta))
