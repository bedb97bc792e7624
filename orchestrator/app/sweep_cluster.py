"""The dask cluster a sweep runs its cases on, with workers warmed once.

:class:`SweepCluster` is a client on a new local cluster of process workers
(one thread each: the FMUs of one process share one interpreter) or on an
existing cluster at a scheduler address.  Either way its workers are warmed
once, when they join (:class:`WarmWorkers`): they import what a case runs
(the master, the slaves, the track and contact models, netCDF), so that no
case pays the imports.  A cluster can be kept open over several sweeps
(``run_sweep(..., cluster=...)``): its workers then stay warm, and their
processes, imports and caches are paid once.

A local cluster's nannies set ``OMP_NUM_THREADS=1`` and the like in this
process's environment before each worker starts
(``distributed.nanny.pre-spawn-environ``); the environment is given back as
it was when the cluster closes, so that processes started afterwards (a run,
an FMU build) see the user's settings, not the workers'.
"""

from __future__ import annotations

import importlib
import logging
import os
import time

from distributed import WorkerPlugin

from railrough.errors import RailroughError

__all__ = ["SweepCluster", "WarmWorkers", "SweepClusterError", "WARM_MODULES", "CONNECT_TIMEOUT_S",
           "WORKER_TIMEOUT_S", "QUIET_WARNINGS"]

#: Seconds to wait for a connection to a scheduler, and for its first worker.
CONNECT_TIMEOUT_S = 20.0
WORKER_TIMEOUT_S = 60.0
#: Warnings the processes of a local cluster do not print (PYTHONWARNINGS): the semaphores that workers stopped
#: by Ctrl-C leave to multiprocessing's resource tracker.
QUIET_WARNINGS = "ignore::UserWarning:multiprocessing.resource_tracker"
#: What a case imports (:func:`railrough.orchestrator.app.sweep.run_case`): a worker imports it when it joins.
WARM_MODULES = ("railrough.orchestrator.app.sweep", "railrough.orchestrator.app.runner",
                "railrough.orchestrator.app.slaves", "railrough.orchestrator.app.results",
                "railrough.fmus.registry", "railrough.fmus.inprocess", "railrough.fmus.track_dynamics",
                "railrough.fmus.contact_wear", "railrough.fmus.roughness_store", "railrough.fmus.vehicle_creepage",
                "railrough.components.track.interaction", "railrough.components.contact", "netCDF4", "tqdm")


class SweepClusterError(RailroughError):
    """A scheduler that cannot be reached, or a cluster without workers; ``problems`` and ``source`` as the
    sweep's errors have them."""

    def __init__(self, problems: list[str], source: str | None = None):
        super().__init__("; ".join(problems))
        self.problems, self.source = problems, source


class WarmWorkers(WorkerPlugin):
    """A dask worker plugin that imports ``modules`` on each worker as it joins (the seconds it took in the
    worker's ``railrough_warm_s``)."""

    name = "railrough-warm"

    def __init__(self, modules=WARM_MODULES):
        self.modules = tuple(modules)

    def setup(self, worker) -> None:
        t0 = time.perf_counter()
        for module in self.modules:
            importlib.import_module(module)
        worker.railrough_warm_s = time.perf_counter() - t0


class SweepCluster:
    """A dask client on a new local cluster of ``workers`` process workers, or on the cluster at ``scheduler``;
    every worker warmed by :class:`WarmWorkers`.  A context manager (``with SweepCluster(2) as cluster``);
    ``client``, ``workers`` (the number joined) and ``start_s`` (seconds to start or connect and warm)."""

    def __init__(self, workers: int = 0, scheduler: str | None = None):
        self.requested, self.scheduler = workers or os.cpu_count() or 1, scheduler
        self.cluster = self.client = None
        self.start_s = 0.0
        self._environ: dict[str, str] | None = None

    @property
    def workers(self) -> int:
        if self.client is None:
            return 0
        try:
            info = self.client.scheduler_info(n_workers=-1)  # every worker (newer dask lists a few by default)
        except TypeError:  # dask before the argument: every worker anyway
            info = self.client.scheduler_info()
        return len(info["workers"])

    def __enter__(self) -> "SweepCluster":
        t0 = time.perf_counter()
        if self.scheduler:
            self._connect()
        else:
            self._start()
        try:
            self.client.register_plugin(WarmWorkers())
        except BaseException:
            self.close()
            raise
        self.start_s = time.perf_counter() - t0
        return self

    def _connect(self) -> None:
        # dask.distributed, loaded when a sweep runs on workers
        from distributed import Client

        try:
            self.client = Client(self.scheduler, timeout=CONNECT_TIMEOUT_S, set_as_default=False)
        except (OSError, TimeoutError) as exc:
            raise SweepClusterError([f"cannot reach the scheduler: {' '.join(str(exc).split())}"],
                                    self.scheduler) from None
        try:
            self.client.wait_for_workers(1, timeout=WORKER_TIMEOUT_S)
        except TimeoutError:
            self.client.close()
            raise SweepClusterError([f"the cluster has no worker (waited {WORKER_TIMEOUT_S:g} s)"],
                                    self.scheduler) from None

    def _start(self) -> None:
        # dask.distributed, loaded when a sweep runs on workers
        from distributed import Client, LocalCluster

        self._environ = dict(os.environ)
        # The processes the cluster starts (its workers, multiprocessing's resource tracker) keep their
        # warnings of a stop by Ctrl-C to themselves: the sweep says what happened.
        os.environ["PYTHONWARNINGS"] = ",".join(filter(None, [os.environ.get("PYTHONWARNINGS"), QUIET_WARNINGS]))
        try:
            # No dashboard; the scheduler's own HTTP server (health, metrics) on any free port, so that a
            # port taken by another cluster (8787) is no warning of dask's to the user.
            self.cluster = LocalCluster(n_workers=self.requested, threads_per_worker=1, processes=True,
                                        dashboard_address=None, silence_logs=logging.ERROR,
                                        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
            self.client = Client(self.cluster, set_as_default=False)
        except BaseException:
            self.close()
            raise

    def warm_times(self) -> dict[str, float]:
        """Worker address -> the seconds its warming took."""
        return self.client.run(lambda dask_worker: getattr(dask_worker, "railrough_warm_s", float("nan")))

    def close(self) -> None:
        try:
            if self.client is not None:
                self.client.close()
            if self.cluster is not None:
                self.cluster.close()
        finally:
            self.client = self.cluster = None
            self._restore_environ()

    def __exit__(self, *exc) -> None:
        self.close()

    def _restore_environ(self) -> None:
        if self._environ is None:
            return
        for key in set(os.environ) - set(self._environ):
            del os.environ[key]
        os.environ.update(self._environ)
        self._environ = None
