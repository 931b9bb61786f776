"""Where the DEM stage's runs execute: a list of tasks (objects with ``run()``, picklable for Dask)
on the local thread pool, ``jobs`` at a time (the default), or on Dask — a ``LocalCluster``, a
running scheduler (``tcp://host:8786``) or a Slurm / PBS cluster of dask-jobqueue from a TOML file
(:data:`CLUSTER_KEYS`). Each task's outcome comes back in the tasks' order, its value or its error:
a failed task (an exception, a lost worker) does not lose the others. Dask is imported only here and
only when asked for. Use and config file: docs/cluster.md.
"""
from __future__ import annotations

import logging
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlsplit
from uuid import uuid4

from .. import schema

__all__ = ["Outcome", "Engine", "open_engine", "parse_target", "read_cluster_config", "check_target",
           "jobqueue_cluster", "CLUSTER_KEYS", "CONNECT_TIMEOUT_S", "SCHEMES"]

CONNECT_TIMEOUT_S = 10.0      # connecting to a scheduler gives up after this: an unreachable address must not hang
SCHEMES = ("tcp", "tls")      # scheduler addresses the CLI takes
DASK_PACKAGES = "dask, distributed and dask-jobqueue (pip install -r requirements.txt)"
# key -> (required, meaning): the [cluster] table of a dask-jobqueue config file (schema.ClusterTable)
CLUSTER_KEYS = {
    "kind": (True, '"slurm" or "pbs": the batch system'),
    "cores": (True, "cores of one batch job: it runs that many DEM runs at once (one rank each)"),
    "memory": (True, 'memory of one batch job, e.g. "16GB"'),
    "walltime": (True, 'time limit of one batch job, "HH:MM:SS"'),
    "jobs": (True, "batch jobs to scale to"),
    "processes": (False, "Dask worker processes per job, the job's cores shared among them (default 1)"),
    "queue": (False, "partition (Slurm) or queue (PBS)"),
    "account": (False, "account or project charged"),
    "job_extra_directives": (False, 'further #SBATCH / #PBS lines, e.g. ["--constraint=cpu"]'),
    "job_script_prologue": (False, 'shell lines before the worker starts, e.g. ["module load openmpi"]'),
    "interface": (False, 'network interface of the scheduler and workers, e.g. "ib0"'),
    "local_directory": (False, "workers' scratch folder"),
    "log_directory": (False, "folder of the batch jobs' output files"),
    "python": (False, "the workers' Python (default: this one); liggghts_sinter must be importable in it"),
}


@dataclass
class Outcome:
    task: object
    value: object = None
    error: str | None = None        # "ExceptionType: message" of a failed task

    @property
    def ok(self) -> bool:
        return self.error is None


def _error_text(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}".rstrip(": ")


def _run(task):
    return task.run()


class Engine:
    """The local thread pool (``client`` None: ``jobs`` tasks at a time) or a Dask client."""

    def __init__(self, jobs: int = 1, client=None, description: str | None = None):
        self.jobs, self.client = max(1, int(jobs)), client
        self.description = description or f"{self.jobs} at a time"

    def run(self, tasks: list, log=print) -> list[Outcome]:
        """Every task's outcome, in the tasks' order (earlier tasks are started first)."""
        tasks = list(tasks)
        if not tasks:
            return []
        if self.client is None:
            with ThreadPoolExecutor(max_workers=self.jobs) as pool:
                futures = [pool.submit(_run, t) for t in tasks]
                return [self._outcome(t, f, log) for t, f in zip(tasks, futures)]
        from distributed import as_completed
        # priority: the earlier task first; pure=False: a task run twice is two runs, not a cached result
        futures = [self.client.submit(_run, t, pure=False, priority=len(tasks) - i, key=f"{_key(t)}-{uuid4().hex[:8]}")
                   for i, t in enumerate(tasks)]
        index = {f.key: i for i, f in enumerate(futures)}
        outcomes = [None] * len(tasks)
        # each result fetched when its run is done: a worker lost later loses none
        for future in as_completed(futures, loop=self.client.loop):
            i = index[future.key]
            outcomes[i] = self._outcome(tasks[i], future, log)
            future.release()
        return outcomes

    @staticmethod
    def _outcome(task, future, log) -> Outcome:
        try:
            return Outcome(task, value=future.result())
        except Exception as exc:             # the task's own error, a lost worker (KilledWorker), a cancelled run
            out = Outcome(task, error=_error_text(exc))
            log(f"dem: {getattr(task, 'name', task)} failed: {out.error}")
            return out


def _key(task) -> str:
    name = str(getattr(task, "name", type(task).__name__))
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)[:80]


# --- the --dask target: "local", a scheduler address or a cluster config file ------------------------------

def parse_target(text: str):
    """``"local"``, a scheduler address (``tcp://host:port``) or the Path of a validated cluster
    config (``*.toml``); ValueError saying what is wrong. Imports no Dask."""
    text = str(text).strip()
    if text == "local":
        return "local"
    if "://" in text:
        parts = urlsplit(text)
        try:
            port = parts.port
        except ValueError:
            port = None
        if parts.scheme not in SCHEMES or not parts.hostname or port is None or not 0 < port < 65536 \
                or parts.path not in ("", "/") or parts.query:
            raise ValueError(f"{text!r} is not a scheduler address: expected {' or '.join(s + '://' for s in SCHEMES)}"
                             "HOST:PORT, e.g. tcp://head-node:8786")
        return text
    if text.endswith(".toml"):
        path = Path(text).expanduser().resolve()
        read_cluster_config(path)
        return path
    raise ValueError(f"{text!r}: expected local, a scheduler address (tcp://HOST:PORT) or a cluster config file (.toml)")


def read_cluster_config(path) -> dict:
    """The ``[cluster]`` table of a dask-jobqueue config file, checked (ValueError naming the
    file, the key, the value and what was expected)."""
    path = Path(path)
    if not path.is_file() and not path.is_dir():
        raise ValueError(f"{path}: no such file; expected the cluster config (.toml)")
    doc = schema.read_toml(path, "cluster config")
    extra = [k for k in doc if k != "cluster"]
    if extra or not isinstance(doc.get("cluster"), dict):
        raise ValueError(f"{path}: needs one [cluster] table" + (f"; unknown section(s) or key(s) {', '.join(extra)}"
                                                                 if extra else ""))
    meanings = {k: meaning for k, (_, meaning) in CLUSTER_KEYS.items()}
    cfg = schema.validate(path, "[cluster]", schema.ClusterTable, doc["cluster"], meanings)
    if cfg.get("processes", 1) > cfg["cores"]:
        raise ValueError(f"{path}: [cluster] processes = {cfg['processes']} exceeds cores = {cfg['cores']} "
                         "(each worker process needs at least one core)")
    return cfg


def _import_distributed():
    try:
        import distributed
    except ImportError:
        raise ValueError(f"--dask needs the packages {DASK_PACKAGES}") from None
    return distributed


@contextmanager
def _quiet():
    """Dask's own log lines off while connecting: a failure is one error, raised."""
    logger = logging.getLogger("distributed")
    level = logger.level
    logger.setLevel(logging.CRITICAL)
    try:
        yield
    finally:
        logger.setLevel(level)


def _probe(address: str) -> None:
    """Connect to ``address`` and shake hands as a Dask client would, then hang up; ValueError
    when that fails or takes longer than CONNECT_TIMEOUT_S (a refused port, a host that drops the
    packets, a server that is not a Dask scheduler)."""
    import asyncio
    _import_distributed()
    from distributed.comm import connect

    async def shake():
        comm = await connect(address, timeout=CONNECT_TIMEOUT_S)
        await comm.close()

    with _quiet():
        try:
            asyncio.run(asyncio.wait_for(shake(), CONNECT_TIMEOUT_S + 1.0))
        except Exception as exc:            # whatever the far end does wrong, one error
            raise ValueError(f"no Dask scheduler answered at {address} (connect timeout {CONNECT_TIMEOUT_S:g} s): "
                             f"{_error_text(exc)}") from None


def _connect(address: str):
    _probe(address)
    distributed = _import_distributed()
    with _quiet():
        return distributed.Client(address, timeout=CONNECT_TIMEOUT_S, set_as_default=False)


def check_target(target) -> None:
    """Before the loop's search: Dask is installed, a scheduler answers (then disconnected), a
    cluster config's batch system is known to dask-jobqueue. ValueError otherwise."""
    if target is None:
        return
    _import_distributed()
    if isinstance(target, Path):
        try:
            import dask_jobqueue  # noqa: F401
        except ImportError:
            raise ValueError(f"--dask {target} needs the packages {DASK_PACKAGES}") from None
    elif target != "local":
        _probe(target)


def jobqueue_cluster(config: dict):
    """A dask-jobqueue SLURMCluster / PBSCluster of a :func:`read_cluster_config` table (no job
    submitted until it is scaled)."""
    try:
        import dask_jobqueue
    except ImportError:
        raise ValueError(f"a cluster config needs the packages {DASK_PACKAGES}") from None
    kw = {k: v for k, v in config.items() if k not in ("kind", "jobs")}
    kw.setdefault("processes", 1)
    kw["shebang"] = "#!/usr/bin/env bash"
    kw["scheduler_options"] = {"dashboard_address": ":0"}
    cls = dask_jobqueue.SLURMCluster if config["kind"] == "slurm" else dask_jobqueue.PBSCluster
    return cls(**kw)


@contextmanager
def open_engine(target=None, jobs: int = 1):
    """The :class:`Engine` of a ``--dask`` target (None: the local pool, ``jobs`` at a time;
    ``"local"``: a LocalCluster of ``jobs`` single-threaded worker processes; an address; a
    cluster config's Path: its batch jobs, scaled to ``jobs`` of the file), closed on exit."""
    if target is None:
        yield Engine(jobs)
        return
    distributed = _import_distributed()
    cluster = None
    try:
        if target == "local":
            cluster = distributed.LocalCluster(n_workers=max(1, int(jobs)), threads_per_worker=1, processes=True,
                                               dashboard_address=":0")     # any free port: no clash with another
            client = distributed.Client(cluster, set_as_default=False)
            what = f"on a Dask LocalCluster of {max(1, int(jobs))} workers"
        elif isinstance(target, Path):
            config = read_cluster_config(target)
            cluster = jobqueue_cluster(config)
            cluster.scale(jobs=config["jobs"])
            client = distributed.Client(cluster, set_as_default=False)
            what = (f"on Dask, {config['jobs']} {config['kind'].upper()} job(s) of {config['cores']} cores "
                    f"({target.name})")
        else:
            client = _connect(target)
            what = f"on the Dask scheduler {target}"
        try:
            yield Engine(jobs, client, what)
        finally:
            client.close()
    finally:
        if cluster is not None:
            cluster.close()
