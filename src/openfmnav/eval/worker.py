"""One worker's job: build the environment and agent a :class:`RunSpec` names, and run episodes.

The runner knows no simulator and no agent: a :class:`RunSpec` names a *builder*
(``"module:function"``, default :func:`openfmnav.factory.build_env_and_agent`) that every worker
calls once to make its environment and agent, so workers can be processes (multiprocessing
``spawn``), Ray tasks or the calling process, and tests can run the same code on a toy world.
Both executors (:mod:`openfmnav.eval.runner`, :mod:`openfmnav.eval.ray_executor`) import from
here, and this module imports neither.

Per episode the runner draws a seed from the run seed and the episode id (same seed whatever the
worker or the order), resets the environment with the episode, resets the agent with the
instruction (and the target categories, which only baselines read), and steps until the
environment ends the episode. Ground-truth facts the agent never sees (distance to goal, whether
a target is in view) are logged beside its actions for the failure analysis.
"""

from __future__ import annotations

import importlib
import logging
import os
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

# The episode's own code lives in episode_run; its names stay importable from here.
from openfmnav.eval.episode_run import (  # noqa: F401 - re-exported for the executors
    DETECTABLE_RANGE_M,
    VISIBLE_SHARE,
    StepCallback,
    episode_hashes,
    episode_id,
    episode_meta,
    episode_seed,
    error_record,
    run_episode,
)

log = logging.getLogger(__name__)

DEFAULT_BUILDER = "openfmnav.factory:build_env_and_agent"


@dataclass(frozen=True)
class RunSpec:
    """What a worker needs to build its environment and agent (picklable, JSON-able).

    Attributes
    ----------
    agent : str
        Agent name (``openfmnav``, ``fbe``, ``random``).
    ablations : tuple of str
        Ablations of the OpenFMNav agent.
    config : dict
        The full config as a plain dict (:func:`openfmnav.config.config_to_dict`).
    builder : str
        ``"module:function"``; ``function(spec) -> (env, agent)``.
    seed : int
        Run seed; each episode's seed derives from it and the episode id.
    options : dict
        Extra builder options (JSON-able).
    """

    agent: str
    ablations: tuple[str, ...] = ()
    config: Mapping[str, Any] = field(default_factory=dict)
    builder: str = DEFAULT_BUILDER
    seed: int = 0
    options: Mapping[str, Any] = field(default_factory=dict)

    def identity(
        self, episodes: str, episode_sha256: Mapping[str, str] | None = None
    ) -> dict[str, Any]:
        """The ``run.json`` identity checked by ``--resume``.

        ``episode_sha256`` maps each episode id to a hash of its content
        (:func:`episode_hashes`), so an episode file edited under the same path is noticed.
        """
        return {
            "agent": self.agent,
            "ablations": sorted(self.ablations),
            "config": dict(self.config),
            "episodes": episodes,
            "episode_sha256": dict(episode_sha256 or {}),
            "seed": self.seed,
            "builder": self.builder,
            "options": dict(self.options),
        }


def load_builder(path: str) -> Callable[[RunSpec], tuple[Any, Any]]:
    """Import ``"module:function"``.

    Raises
    ------
    ValueError
        If ``path`` is not of that form or does not name a callable.
    """
    mod_name, sep, fn_name = path.partition(":")
    if not sep or not mod_name or not fn_name:
        raise ValueError(f"builder must be 'module:function', got {path!r}")
    module = importlib.import_module(mod_name)
    fn = getattr(module, fn_name, None)
    if not callable(fn):
        raise ValueError(f"builder {path!r} names no function")
    return fn


_WORKER: dict[str, Any] = {}

# Linux prctl option: the signal this process receives when the thread that made it ends.
_PR_SET_PDEATHSIG = 1
# Exit status of a worker that found its parent gone (nobody reads it; it says why in `ps`).
ORPHAN_EXIT = 70


def _die_with_parent(parent_pid: int) -> None:
    """Make this worker process end when the runner's process ``parent_pid`` ends.

    Two mechanisms, because either alone leaves a gap: on Linux the kernel sends SIGTERM when the
    parent dies (``prctl(PR_SET_PDEATHSIG)``, which covers SIGKILL of the parent and a worker
    blocked inside a step); everywhere, :func:`parent_gone` is checked before each episode and
    after each step. SIGINT is ignored: Ctrl-C reaches the whole process group, and the parent
    decides (it stops the pool and keeps the finished records).
    """
    import signal
    import sys

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            import ctypes

            libc = ctypes.CDLL(None, use_errno=True)
            if libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0) != 0:
                log.warning("prctl(PR_SET_PDEATHSIG) failed: errno %d", ctypes.get_errno())
        except (OSError, AttributeError) as exc:  # no libc symbol: the polling check remains
            log.warning("prctl(PR_SET_PDEATHSIG) unavailable: %s", exc)
    _WORKER["parent_pid"] = parent_pid
    if parent_gone():  # the parent died before the prctl above took effect
        os._exit(ORPHAN_EXIT)


def parent_gone() -> bool:
    """Whether this worker's runner process has ended (the worker was re-parented)."""
    parent = _WORKER.get("parent_pid")
    return parent is not None and os.getppid() != parent


def _exit_if_orphaned(*_args: Any) -> None:
    if parent_gone():
        os._exit(ORPHAN_EXIT)  # nobody is left to write the record: stop now, quietly


def worker_init(spec: RunSpec, parent_pid: int | None = None) -> None:
    """Build the environment and agent of ``spec`` for this worker.

    Parameters
    ----------
    spec : RunSpec
    parent_pid : int, optional
        PID of the runner's process when this is a pool worker: the worker then ends when that
        process ends (see :func:`_die_with_parent`). None in the runner's own process and in
        Ray workers (Ray ends its workers itself).
    """
    _WORKER.clear()
    if parent_pid is not None:
        _die_with_parent(int(parent_pid))
    _redact_worker_logs()
    _WORKER["spec"] = spec
    env, agent = load_builder(spec.builder)(spec)
    _WORKER["env"] = env
    _WORKER["agent"] = agent


def _redact_worker_logs() -> None:
    """Mask secrets in what this worker logs: a spawned worker does not inherit the CLI's
    redacting handlers, so its own (or Python's last-resort stderr handler) get the filter."""
    from openfmnav.redact import RedactingFilter

    handlers = [*logging.getLogger().handlers]
    if logging.lastResort is not None:
        handlers.append(logging.lastResort)
    for handler in handlers:
        if not any(isinstance(f, RedactingFilter) for f in handler.filters):
            handler.addFilter(RedactingFilter())


def worker_run(episode: Any) -> dict[str, Any] | list[dict[str, Any]]:
    """Run one unit of work: an episode (its record) or a goal sequence (one record per goal,
    :func:`openfmnav.eval.sequence_run.run_sequence`)."""
    from openfmnav.eval.sequence_run import MEMORY_ABLATION, is_sequence, run_sequence

    spec: RunSpec = _WORKER["spec"]
    seed = episode_seed(spec.seed, episode_id(episode))
    watch = "parent_pid" in _WORKER
    if watch:
        _exit_if_orphaned()
    if is_sequence(episode):  # catches each goal's errors itself
        return run_sequence(
            _WORKER["env"],
            _WORKER["agent"],
            episode,
            run_seed=spec.seed,
            memory=MEMORY_ABLATION not in spec.ablations,
            on_step=_exit_if_orphaned if watch else None,
        )
    try:
        return run_episode(
            _WORKER["env"],
            _WORKER["agent"],
            episode,
            seed=seed,
            on_step=_exit_if_orphaned if watch else None,
        )
    except Exception as exc:  # noqa: BLE001 - recorded as the episode's error, run continues
        log.warning("episode %s failed: %s", episode_id(episode), exc)
        return error_record(episode, seed, exc, traceback.format_exc())


def run_one(spec: RunSpec, episode: Any) -> dict[str, Any] | list[dict[str, Any]]:
    """Run one episode (or sequence) in this process, building (and caching) the env and agent
    for ``spec``."""
    if _WORKER.get("spec") != spec:
        worker_init(spec)
    return worker_run(episode)
