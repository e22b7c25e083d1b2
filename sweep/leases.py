"""Claims the MLflow store holds, so that concurrent drivers run each trial once (issue 10,
item 3).

A claim is a run itself, in MLflow's own run model: a claimant creates its run in state
RUNNING with the tags ``vip.lease=claiming``, ``vip.lease_owner`` and ``vip.heartbeat``,
then searches the runs of the same key again (check after create). It wins only if it sees
no *live* rival, sets ``vip.lease=held`` and keeps the heartbeat fresh while it works; if it
sees one, it deletes its run (withdraws) and either leaves the key to a rival that holds it
or finished it, or backs off for a random moment and tries again (rivals that were still
claiming).

Why "no live rival" and not "the earliest start time wins": the store (one SQLite file, or
one server over it) is linearizable, so of two claimants that each write and then read, at
least one reads the other's run; the one that reads none is therefore alone, whatever the
clocks say. With "earliest wins", a claimant whose clock ran behind and whose write landed
after the other's read would win as well. The price is that two claimants that see each
other both withdraw; the random back-off makes that rare.

A run is live while it is FINISHED, or RUNNING with a lease whose heartbeat is younger than
:func:`lease_seconds` and whose owner is not known to be dead: an owner on this host whose
process is gone (a killed driver) is dead at once, one on another host when its heartbeat
expires. A dead claimant's run is then taken over (deleted, or adopted when it holds a
checkpoint). A driver that finds its own lease taken over (it was stopped longer than the
lease) drops its result instead of writing a second one.
"""

from __future__ import annotations

import logging
import os
import random
import socket
import threading
import time
import uuid
from dataclasses import dataclass

from mlflow.exceptions import MlflowException

log = logging.getLogger(__name__)

LEASE = "vip.lease"  # claiming | held
OWNER = "vip.lease_owner"  # host/pid/process start/token
HEARTBEAT = "vip.heartbeat"  # epoch seconds of the holder's last sign of life


def lease_seconds() -> float:
    """How long a lease lives without a heartbeat (``$VIP_LEASE_S``, default 120 s)."""
    return float(os.environ.get("VIP_LEASE_S", "120"))


def _process_start(pid: int) -> str | None:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[19]  # field 22: start time in ticks
    except (OSError, IndexError):
        return None


def new_owner() -> str:
    """This driver's identity in its leases: host, pid and the process's start time (a
    reused pid is another process), plus a token."""
    pid = os.getpid()
    return f"{socket.gethostname()}/{pid}/{_process_start(pid)}/{uuid.uuid4().hex[:8]}"


def owner_dead(owner: str) -> bool:
    """True if ``owner`` ran on this host and its process is gone (False when unknown)."""
    try:
        host, pid, start, _ = owner.split("/")
    except ValueError:
        return False
    if host != socket.gethostname() or not pid.isdigit():
        return False
    return _process_start(int(pid)) != start


def is_live(run, now: float | None = None, expires: bool = True) -> bool:
    """FINISHED, or RUNNING under a lease that still holds (see the module docstring).
    ``expires=False``: a held lease never expires (sweep points' parent runs, which are
    shared, not worked on)."""
    if run.info.lifecycle_stage == "deleted":
        return False
    if run.info.status == "FINISHED":
        return True
    tags = run.data.tags
    lease = tags.get(LEASE)
    if lease is None:
        return not expires  # a parent from before leases; a trial so is half-written
    if lease == "held" and not expires:
        return True
    if run.info.status != "RUNNING" or lease not in ("claiming", "held"):
        return False
    if owner_dead(tags.get(OWNER, "")):
        return False
    try:
        beat = float(tags.get(HEARTBEAT, "0"))
    except ValueError:
        return False
    return (now if now is not None else time.time()) - beat < lease_seconds()


def taken(run) -> bool:
    """Live and not merely claiming: the key is someone's (or done)."""
    return run.info.status == "FINISHED" or run.data.tags.get(LEASE) != "claiming"


@dataclass
class Claim:
    run_id: str | None  # ours, if we won
    holder: object | None  # else the rival's run that holds the key (or finished it)
    stale: list  # runs of the key that are not live (dead claimants, half-written runs)


def claim(client, search, create, owner: str, *, expires: bool = True, timeout=None) -> Claim:
    """Claim the key whose runs ``search()`` returns; ``create(tags)`` makes our run with
    the lease tags given. See the module docstring for the protocol. Rivals that are still
    claiming are waited for up to ``timeout`` (default: longer than a lease, so that a
    claimant that died before it settled has expired by then)."""
    timeout = timeout if timeout is not None else 1.5 * lease_seconds() + 30
    deadline = time.monotonic() + timeout
    attempt = 0
    while True:
        runs = search()
        now = time.time()
        live = [r for r in runs if is_live(r, now, expires)]
        holders = sorted((r for r in live if taken(r)), key=_order)
        if holders:
            return Claim(None, holders[0], [r for r in runs if r not in live])
        if not live:
            tags = {LEASE: "claiming", OWNER: owner, HEARTBEAT: repr(time.time())}
            run_id = create(tags)
            after = search()
            now = time.time()
            rivals = [r for r in after if r.info.run_id != run_id and is_live(r, now, expires)]
            if not rivals:
                client.set_tag(run_id, LEASE, "held")
                stale = [r for r in after if r.info.run_id != run_id]
                return Claim(run_id, None, stale)
            client.delete_run(run_id)  # withdraw
            holders = sorted((r for r in rivals if taken(r)), key=_order)
            if holders:
                return Claim(None, holders[0], [])
        if time.monotonic() > deadline:
            raise RuntimeError(f"no claim settled in {timeout:.0f} s (rivals kept claiming)")
        # only rivals that are still claiming: let them settle, then look again
        attempt += 1
        time.sleep(random.uniform(0.05, 0.3) * min(attempt, 8))


def _order(run):
    return (run.info.status != "FINISHED", run.info.start_time, run.info.run_id)


def still_held(client, run_id: str, owner: str) -> bool:
    """Is ``run_id`` still ours (not deleted, not taken over)?"""
    try:
        run = client.get_run(run_id)
    except MlflowException:
        return False
    return run.info.lifecycle_stage != "deleted" and run.data.tags.get(OWNER) == owner


def adopt(client, run_id: str, owner: str) -> None:
    """Take over a dead claimant's run (to resume its checkpoint): ours from now on."""
    client.set_tag(run_id, OWNER, owner)
    client.set_tag(run_id, HEARTBEAT, repr(time.time()))
    client.set_tag(run_id, LEASE, "held")
    client.update_run(run_id, status="RUNNING")


def release(client, run_id: str) -> None:
    """Give a lease up at once (interrupted driver): its heartbeat is made old."""
    try:
        client.set_tag(run_id, HEARTBEAT, "0")
    except MlflowException as exc:
        log.warning("lease of run %s not released: %s", run_id, exc)


class Heartbeat:
    """A thread that refreshes ``vip.heartbeat`` of the runs this driver holds, every
    sixth of the lease (so that a few missed beats under load do not lose it)."""

    def __init__(self, tracking_uri: str):
        from mlflow.tracking import MlflowClient

        self.client = MlflowClient(tracking_uri)
        self.held: set[str] = set()
        self.lock = threading.Lock()
        self.stop_event = threading.Event()
        self.thread = threading.Thread(target=self._loop, name="vip-heartbeat", daemon=True)
        self.thread.start()

    def add(self, run_id: str) -> None:
        with self.lock:
            self.held.add(run_id)

    def drop(self, run_id: str) -> None:
        with self.lock:
            self.held.discard(run_id)

    def _loop(self) -> None:
        while not self.stop_event.wait(lease_seconds() / 6):
            with self.lock:
                held = list(self.held)
            for run_id in held:
                try:
                    self.client.set_tag(run_id, HEARTBEAT, repr(time.time()))
                except MlflowException as exc:  # deleted: taken over; the result is dropped
                    log.warning("heartbeat of run %s failed: %s", run_id, exc)

    def stop(self) -> None:
        self.stop_event.set()
        self.thread.join(timeout=10)
