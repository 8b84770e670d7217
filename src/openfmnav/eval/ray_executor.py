"""Run evaluation episodes as Ray tasks (optional extra ``openfmnav[ray]``).

Each episode is one task. A Ray worker process builds its environment and agent the first time
it sees a :class:`~openfmnav.eval.worker.RunSpec` and reuses them (see
:func:`openfmnav.eval.worker.run_one`), so a house is not rebuilt per task needlessly. Results
stream back in completion order and are written by the driver exactly as with local workers.

Ray ends its own worker processes: a local cluster started here is shut down when the run ends
or is interrupted, Ray's processes share the fate of the driver that started them, and an
interrupted run cancels its tasks in flight. So Ray workers get no parent-death check of their
own (:func:`openfmnav.eval.worker.worker_init` is called without ``parent_pid``).
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence
from typing import Any

from openfmnav.eval.sequence_run import unit_error
from openfmnav.eval.worker import RunSpec, episode_id, run_one

log = logging.getLogger(__name__)


def import_ray() -> Any:
    """Import ``ray`` or raise an ImportError naming the extra to install."""
    try:
        import ray
    except ImportError as exc:
        raise ImportError('the ray executor needs Ray: pip install "openfmnav[ray]"') from exc
    return ray


def _task(spec: RunSpec, episode: Any) -> dict[str, Any] | list[dict[str, Any]]:
    return run_one(spec, episode)


def run_ray(
    spec: RunSpec,
    todo: Sequence[Any],
    finish: Callable[[Any], None],
    *,
    workers: int = 1,
    address: str | None = None,
) -> None:
    """Run ``todo`` as Ray tasks, at most ``workers`` in flight, calling ``finish`` per result
    (a record, or a sequence's list of records).

    Parameters
    ----------
    address : str, optional
        An existing cluster (``"ray://host:10001"`` or ``"auto"``). ``None`` joins the cluster
        this process is already connected to, else starts a local one with ``workers`` CPUs.

    A task that fails (the worker died, or Ray raised) is recorded as that episode's error.
    """
    ray = import_ray()
    started_here = False
    if not ray.is_initialized():
        if address:
            ray.init(address=address, log_to_driver=False)
        else:
            ray.init(num_cpus=max(1, workers), log_to_driver=False, include_dashboard=False)
        started_here = True
    remote = ray.remote(num_cpus=1, max_retries=0)(_task)
    queue = list(todo)
    in_flight: dict[Any, Any] = {}
    try:
        while queue or in_flight:
            while queue and len(in_flight) < workers:
                ep = queue.pop(0)
                in_flight[remote.remote(spec, ep)] = ep
            ready, _ = ray.wait(list(in_flight), num_returns=1)
            for ref in ready:
                ep = in_flight.pop(ref)
                try:
                    finish(ray.get(ref))
                except Exception as exc:  # noqa: BLE001 - recorded, the run continues
                    log.warning("ray task for %s failed: %s", episode_id(ep), exc)
                    text = f"ray task failed: {type(exc).__name__}: {exc}"
                    finish(unit_error(spec.seed, ep, text))
    except BaseException:
        # Interrupted (SIGINT/SIGTERM/SIGHUP raise in the driver, see runner.stop_on_signals):
        # cancel the tasks in flight so a shared cluster does not run them for no one.
        for ref in in_flight:
            try:
                ray.cancel(ref, force=True)
            except Exception as exc:  # noqa: BLE001 - best effort while stopping
                log.debug("cannot cancel a ray task: %s", exc)
        raise
    finally:
        if started_here and not address:
            ray.shutdown()
