"""Docker healthcheck of a Ray worker container: healthy once its node has *joined* the cluster.

``ray start --block`` is up long before the head lists the node, and a sweep started in between
sees fewer CPUs than it was given. So: find this container's raylet (its ``--node_id=`` flag;
every container has its own process namespace) and ask the head's state API whether that node
is ALIVE. Standard library only, because Docker runs it every few seconds.
Environment: ``RAY_DASHBOARD`` (head's dashboard, host:port), ``RAY_AUTH_TOKEN`` if token auth.
Exit 0 = joined, 1 = not (yet), with the reason on stderr (``docker inspect`` shows it).
"""

from __future__ import annotations

import json
import os
import sys
import urllib.parse
import urllib.request
from pathlib import Path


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


def node_state(dashboard: str, node_id: str) -> str:
    query = urllib.parse.urlencode(
        {"filter_keys": "node_id", "filter_predicates": "=", "filter_values": node_id}
    )
    request = urllib.request.Request(f"http://{dashboard}/api/v0/nodes?{query}")
    token = os.environ.get("RAY_AUTH_TOKEN")
    if token:
        request.add_header("Authorization", f"Bearer {token}")
    with urllib.request.urlopen(request, timeout=5) as response:
        nodes = json.load(response)["data"]["result"]["result"]
    return nodes[0]["state"] if nodes else "not listed"


def main() -> int:
    node_id = local_node_id()
    if node_id is None:
        print("no raylet in this container yet", file=sys.stderr)
        return 1
    dashboard = os.environ.get("RAY_DASHBOARD", "ray-head:8265")
    try:
        state = node_state(dashboard, node_id)
    except (OSError, ValueError, KeyError, IndexError) as exc:
        print(f"state API at {dashboard}: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    print(f"node {node_id}: {state}")
    return 0 if state == "ALIVE" else 1


if __name__ == "__main__":
    sys.exit(main())
