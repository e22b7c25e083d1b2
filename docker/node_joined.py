"""Docker healthcheck of a Ray worker container: healthy once its node has *joined* the cluster.

``ray start --block`` is up before the head lists the node, and a sweep started in between sees
fewer CPUs than it was given. So: find this container's raylet (its ``--node_id=`` flag; every
container has its own process namespace) and ask the GCS whether that node is ALIVE.
Ray's public state API needs the dashboard, which the image does not have (``ray[tune]``
without ``ray[default]``), so this asks the GCS directly, as ``ray health-check`` does
(``GcsClient``, private in the pinned Ray 2.61). The answer is kept in a file: after the node
has joined, a check is a scan of /proc (Docker runs one every few seconds, and importing Ray
costs a CPU-second); ``ray start --block`` ends the container if the raylet dies.
Environment: ``VIP_RAY_HEAD`` (the head's GCS, host:port), ``RAY_AUTH_TOKEN`` with token auth.
Exit 0 = joined, 1 = not (yet), with the reason on stderr (``docker inspect`` shows it).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

JOINED = Path("/tmp/vip-node-joined")


def local_node_id() -> str | None:
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            args = cmdline.read_bytes().split(b"\0")
        except OSError:  # the process ended while we looked
            continue
        for arg in args:
            if arg.startswith(b"--node_id="):
                return arg.split(b"=", 1)[1].decode()
    return None


def node_alive(address: str, node_id: str) -> bool:
    from ray._private.authentication.authentication_token_setup import (
        ensure_token_if_auth_enabled,
    )
    from ray._raylet import GcsClient, NodeID
    from ray.core.generated.gcs_pb2 import GcsNodeInfo

    ensure_token_if_auth_enabled(None, create_token_if_missing=False)  # else GcsClient crashes
    nodes = GcsClient(address=address).get_all_node_info(timeout=5)
    info = nodes.get(NodeID.from_hex(node_id))
    return info is not None and info.state == GcsNodeInfo.GcsNodeState.ALIVE


def main() -> int:
    node_id = local_node_id()
    if node_id is None:
        print("no raylet in this container yet", file=sys.stderr)
        return 1
    if JOINED.is_file() and JOINED.read_text() == node_id:
        return 0
    address = os.environ.get("VIP_RAY_HEAD", "ray-head:6379")
    try:
        alive = node_alive(address, node_id)
    except Exception as exc:  # noqa: BLE001 - any failure means "not joined yet"
        print(f"GCS at {address}: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    if not alive:
        print(f"node {node_id} is not ALIVE in the cluster at {address} yet", file=sys.stderr)
        return 1
    JOINED.write_text(node_id)
    print(f"node {node_id} joined {address}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
