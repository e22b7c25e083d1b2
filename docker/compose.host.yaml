# Host-network override: every service on its machine's network, no bridge network.
#   one machine:  docker compose -f docker/compose.yaml -f docker/compose.host.yaml up -d
# For one workstation, an engine without a bridge network (dockerd --bridge=none, as the project's
# test runs it), and every machine of a multi-host cluster (Ray nodes must reach each other at
# their machines' addresses; the README's Docker section has the commands). The names mlflow and
# ray-head map to MLFLOW_IP and RAY_HEAD_IP (default 127.0.0.1, this machine), so compose.yaml's
# addresses stay as they are. Ports are the machine's own: 5000 (MLflow), 6379 (Ray GCS) and
# 10001 (Ray client) must be free on the head's machine; every other Ray port is picked at random.
x-hosts: &hosts
  - "mlflow:${MLFLOW_IP:-127.0.0.1}"
  - "ray-head:${RAY_HEAD_IP:-127.0.0.1}"

services:
  mlflow:
    network_mode: host
    extra_hosts: *hosts
    ports: !reset []
  ray-head:
    network_mode: host
    extra_hosts: *hosts
  ray-worker:
    network_mode: host
    extra_hosts: *hosts
  sweep:
    network_mode: host
    extra_hosts: *hosts
