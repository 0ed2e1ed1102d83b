"""Evaluation actors: Ray actors on a cluster, or threads of this process, that
play chunks of jobs for :class:`matpg.evaluate.pool.SharedPool`.
"""

from __future__ import annotations

import os
import queue
import sys
import threading
from collections import OrderedDict
from concurrent.futures import FIRST_COMPLETED, Future
from concurrent.futures import wait as wait_futures

from matpg.core.policy import Policy
from matpg.envs.batch import make_batch_env
from matpg.evaluate.jobs import Jobs, Results
from matpg.evaluate.processes import (
    default_workers,
    hang_if_asked,
)
from matpg.evaluate.rollout import play


class ActorLost(Exception):
    """An actor died, was killed, or was on a node that is gone."""


# ------------------------------------------------------------------------------ actors
class PoolActor:
    """One evaluation actor: plays chunks of jobs for any run of the pool."""

    max_envs = 8
    """Batched environments kept (one per environment, simulations and backend)."""
    max_policies = 4
    """Policies kept (one per request; evaluation and validation of a generation share one)."""

    def __init__(self):
        os.environ.setdefault("OMP_NUM_THREADS", "1")
        self.envs: OrderedDict = OrderedDict()
        self.policies: OrderedDict = OrderedDict()

    def where(self) -> tuple[int, str]:
        """``(process id, Ray node id)``; the node is "" outside Ray."""
        node = ""
        if "ray" in sys.modules:
            import ray

            if ray.is_initialized():
                node = ray.get_runtime_context().get_node_id()
        return os.getpid(), node

    def play(self, env_key: bytes, env_args: tuple, policy_key: int, policy_box: list,
             jobs: Jobs, options) -> Results:
        """Play ``jobs`` on the environment ``make_batch_env(*env_args)`` with the policy
        in ``policy_box`` (``[policy]``, or ``[ObjectRef]``: a list, so that Ray passes the
        reference as it is and the policy is fetched only when it is not kept already)."""
        env = self._kept(self.envs, env_key, self.max_envs, lambda: make_batch_env(*env_args))
        policy = self._kept(self.policies, policy_key, self.max_policies,
                            lambda: _fetch(policy_box[0]))
        hang_if_asked()
        return play(env, policy, jobs, options)

    @staticmethod
    def _kept(cache: OrderedDict, key, size: int, make):
        if key in cache:
            cache.move_to_end(key)
            return cache[key]
        cache[key] = value = make()
        while len(cache) > size:
            cache.popitem(last=False)
        return value


def _fetch(obj):
    """``obj``, or what it refers to when it is a Ray ``ObjectRef``."""
    if type(obj).__name__ == "ObjectRef":
        import ray

        return ray.get(obj)
    return obj


def _import_ray():
    try:
        import ray
    except ImportError as e:  # pragma: no cover - depends on the extra
        raise ImportError("the Ray executor needs Ray: pip install 'matpg[ray]'") from e
    return ray


class RayActors:
    """Ray actors of one CPU each, placed by Ray anywhere on the cluster.

    Uses the running Ray instance, or connects to ``address`` (None: ``RAY_ADDRESS`` when
    set, else a new local instance of ``workers`` CPUs, all cores for 0).
    """

    def __init__(self, address: str | None = None, workers: int = 0):
        ray = _import_ray()
        if not ray.is_initialized():
            kwargs = {"num_cpus": workers} if workers and address is None else {}
            ray.init(address=address, include_dashboard=False, log_to_driver=False,
                     **kwargs)
        self.ray = ray
        self._cls = ray.remote(num_cpus=1, max_restarts=0)(PoolActor)

    def cpus(self) -> int:
        """CPUs of the cluster."""
        return max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def start(self):
        """A new actor (Ray places it when a CPU is free)."""
        return self._cls.remote()

    def ready(self, actor):
        """A future of ``actor.where()``: it resolves once the actor is up."""
        return actor.where.remote()

    def play(self, actor, *args):
        """A future of ``actor.play(*args)``."""
        return actor.play.remote(*args)

    def put(self, policy: Policy) -> list:
        """The policy as the actors receive it: in the object store, put once."""
        return [self.ray.put(policy)]

    def wait(self, futures: list, timeout: float) -> list:
        """The futures that are ready, waiting up to ``timeout`` seconds for one."""
        ray = self.ray
        ready, rest = ray.wait(futures, num_returns=1, timeout=timeout)
        if ready and rest:
            more, _ = ray.wait(rest, num_returns=len(rest), timeout=0)
            ready += more
        return ready

    def get(self, future):
        """The result of a ready future.

        Raises:
            ActorLost: the actor died, was killed, or its node is gone.
            Exception: what the actor's code raised (``ray.exceptions.RayTaskError``).
        """
        ray = self.ray
        try:
            return ray.get(future)
        except ray.exceptions.RayTaskError:
            raise
        except ray.exceptions.RayError as e:
            raise ActorLost(f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}"
                            ) from None

    def kill(self, actor) -> None:
        """Kill ``actor`` (nothing if it is gone already)."""
        try:
            self.ray.kill(actor, no_restart=True)
        except Exception:  # noqa: BLE001 - an actor on a lost node cannot be reached
            pass


class _Thread:
    """A :class:`PoolActor` on a daemon thread of this process, with a call queue."""

    def __init__(self):
        self.inbox: queue.SimpleQueue = queue.SimpleQueue()
        self.killed = False
        self.current: Future | None = None
        self.actor: PoolActor | None = None
        threading.Thread(target=self._main, daemon=True, name="matpg-actor").start()

    def call(self, method: str, *args) -> Future:
        future: Future = Future()
        if self.killed:
            future.set_exception(ActorLost("killed"))
        else:
            self.inbox.put((future, method, args))
        return future

    def _main(self) -> None:
        self.actor = PoolActor()
        while True:
            future, method, args = self.inbox.get()
            if future is None:
                return
            self.current = future
            try:
                if self.killed:
                    raise ActorLost("killed")
                result = getattr(self.actor, method)(*args)
            except BaseException as e:  # noqa: BLE001 - handed to the caller
                _settle(future, exception=ActorLost("killed") if self.killed else e)
            else:
                _settle(future, exception=ActorLost("killed") if self.killed else None,
                        result=result)

    def kill(self) -> None:
        self.killed = True
        self.inbox.put((None, None, None))
        if self.current is not None:  # the call under way is lost (a hung one never ends)
            _settle(self.current, exception=ActorLost("killed"))


def _settle(future: Future, exception: BaseException | None = None, result=None) -> None:
    """Resolve ``future`` unless it is resolved already (a killed actor's call)."""
    try:
        if exception is not None:
            future.set_exception(exception)
        else:
            future.set_result(result)
    except Exception:  # noqa: BLE001 - InvalidStateError: resolved meanwhile
        pass


class LocalActors:
    """Actors as threads of this process: the pool without Ray (tests, one machine).

    The physics and the kernels release the GIL, so threads play in parallel. A killed
    actor's call under way raises :class:`ActorLost`; a hung one is abandoned.
    """

    def cpus(self) -> int:
        """Cores of this machine."""
        return default_workers()

    def start(self) -> _Thread:
        """A new actor (its thread)."""
        return _Thread()

    def ready(self, actor: _Thread) -> Future:
        """A future of ``actor.where()``."""
        return actor.call("where")

    def play(self, actor: _Thread, *args) -> Future:
        """A future of ``actor.play(*args)``."""
        return actor.call("play", *args)

    def put(self, policy: Policy) -> list:
        """The policy as the actors receive it."""
        return [policy]

    def wait(self, futures: list, timeout: float) -> list:
        """The futures that are ready, waiting up to ``timeout`` seconds for one."""
        done, _ = wait_futures(futures, timeout=timeout, return_when=FIRST_COMPLETED)
        return list(done)

    def get(self, future: Future):
        """The result of a ready future (raises what the call raised)."""
        return future.result()

    def kill(self, actor: _Thread) -> None:
        """Kill ``actor``."""
        actor.kill()


__all__ = [
    "ActorLost",
    "LocalActors",
    "PoolActor",
    "RayActors",
]
