# Single-host override: every service on the host's network, no bridge network.
#   docker compose -f docker/compose.yaml -f docker/compose.host.yaml up -d
# For one workstation, or an engine without a bridge network (dockerd --bridge=none, as the
# project's test runs it). The services reach each other at 127.0.0.1: the names mlflow and
# ray-head map there, so compose.yaml's addresses stay as they are. Ports are the host's own:
# 5000 (MLflow), 6379 and 8265 (Ray GCS, dashboard) and 10001 (Ray client) must be free, and
# every Ray node of the host picks its other ports at random. Published ports mean nothing here.
services:
  mlflow:
    network_mode: host
    extra_hosts: ["mlflow:127.0.0.1", "ray-head:127.0.0.1"]
    ports: !reset []
  ray-head:
    network_mode: host
    extra_hosts: ["mlflow:127.0.0.1", "ray-head:127.0.0.1"]
    ports: !reset []
  ray-worker:
    network_mode: host
    extra_hosts: ["mlflow:127.0.0.1", "ray-head:127.0.0.1"]
  sweep:
    network_mode: host
    extra_hosts: ["mlflow:127.0.0.1", "ray-head:127.0.0.1"]
