"""Dask distributed: checking a scheduler before a campaign, and running tasks on it."""

from __future__ import annotations

import socket
import time
from collections.abc import Callable, Sequence
from typing import Any

from .rows import lost_row, run_task
from .tasks import Task

#: Seconds within which a Dask scheduler must answer (:func:`check_scheduler`, the client).
SCHEDULER_TIMEOUT_S = 10.0
#: Seconds :func:`check_scheduler` waits for a first worker to connect to the scheduler.
SCHEDULER_WORKERS_WAIT_S = 10.0


def check_scheduler(address: str, timeout: float | None = None,
                    workers_timeout: float | None = None) -> None:
    """Check that a Dask scheduler answers at ``address`` and has at least one worker.

    A plain TCP connection is not enough (an HTTP server accepts one, and a
    client then waits forever): the check speaks Dask's protocol, asks the
    scheduler for its identity within ``timeout`` seconds, then waits up to
    ``workers_timeout`` seconds for a worker to connect. No
    :class:`distributed.Client` is made, so a failed check leaves no client
    behind to wait in its finaliser.

    Parameters
    ----------
    address
        ``tcp://HOST:PORT`` (or ``tls://``, ``inproc://``...; a bare
        ``HOST:PORT`` is TCP).
    timeout
        Seconds for the scheduler to answer [default: :data:`SCHEDULER_TIMEOUT_S`].
    workers_timeout
        Seconds to wait for a first worker [default: :data:`SCHEDULER_WORKERS_WAIT_S`].

    Raises
    ------
    ValueError
        Malformed address, nothing answers there, what answers is not a Dask
        scheduler, or it has no worker in time (one line naming the address).
    """
    import asyncio

    timeout = SCHEDULER_TIMEOUT_S if timeout is None else float(timeout)
    wait = SCHEDULER_WORKERS_WAIT_S if workers_timeout is None else float(workers_timeout)
    scheme, sep, rest = address.partition("://")
    if not sep:
        scheme, rest = "tcp", address
    if scheme in ("tcp", "tls"):
        host, colon, port_text = rest.rstrip("/").rpartition(":")
        host = host.strip("[]")
        try:
            port = int(port_text)
            if not (colon and host and 0 < port < 65536):
                raise ValueError
        except ValueError:
            raise ValueError(f"scheduler address {address!r}: expected tcp://HOST:PORT") from None
        try:  # a refused connection is told at once, not after Dask's retries
            with socket.create_connection((host, port), timeout=timeout):
                pass
        except OSError as exc:
            why = (f"within {timeout:g} s" if isinstance(exc, TimeoutError)
                   else f"({exc.strerror or exc})")
            raise ValueError(f"scheduler {address}: cannot connect {why}") from None
    try:
        from distributed.comm import connect
    except ImportError:
        raise ValueError(f"scheduler {address}: --scheduler needs the 'distributed' package "
                         "(pip install distributed)") from None

    async def identity(comm: Any) -> dict[str, Any]:
        await asyncio.wait_for(comm.write({"op": "identity", "reply": True}), timeout)
        reply = await asyncio.wait_for(comm.read(), timeout)
        if not isinstance(reply, dict) or reply.get("type") != "Scheduler":
            raise TypeError("not a scheduler")
        return reply

    async def probe() -> str | None:
        try:
            comm = await asyncio.wait_for(connect(scheme + "://" + rest, timeout=timeout), timeout)
        except (OSError, asyncio.TimeoutError, ValueError, TypeError):
            return (f"scheduler {address}: no Dask scheduler answers within {timeout:g} s "
                    "(is something else listening on that port?)")
        try:
            try:
                reply = await identity(comm)
            except (OSError, asyncio.TimeoutError, ValueError, TypeError, KeyError):
                return (f"scheduler {address}: what answers there is not a Dask scheduler "
                        f"(no reply to its protocol within {timeout:g} s)")
            deadline = time.monotonic() + wait
            while not reply.get("workers") and not reply.get("n_workers"):
                if time.monotonic() >= deadline:
                    return (f"scheduler {address}: no workers connected within {wait:g} s "
                            "(start some with `dask worker " + address + "`)")
                await asyncio.sleep(0.2)
                reply = await identity(comm)
            return None
        finally:
            comm.abort()

    try:
        problem = asyncio.run(probe())
    except (OSError, asyncio.TimeoutError, ValueError, TypeError, KeyError) as exc:
        problem = f"scheduler {address}: the check failed ({type(exc).__name__}: {exc})"
    if problem is not None:
        raise ValueError(problem)


def run_dask(todo: Sequence[Task], scheduler: Any, sink: Callable[[dict[str, Any]], None]) -> None:
    """Run ``todo`` on a Dask scheduler (address or ``distributed.Client``), each row to ``sink``."""
    from distributed import Client, as_completed

    own = not isinstance(scheduler, Client)
    client = Client(scheduler, set_as_default=False, timeout=SCHEDULER_TIMEOUT_S) if own else scheduler
    try:
        futs = [client.submit(run_task, t, key=f"creds-run-{t.key}", pure=False) for t in todo]
        by_key = {f.key: t for f, t in zip(futs, todo, strict=True)}
        try:
            for fut in as_completed(futs, loop=client.loop):
                try:
                    row = fut.result()
                except Exception as exc:  # noqa: BLE001 - worker lost beyond retries
                    row = lost_row(by_key[fut.key], exc)
                sink(row)
        except BaseException:
            client.cancel(futs)
            raise
    finally:
        if own:
            client.close()
