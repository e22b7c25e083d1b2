# A sweep against a Ray cluster and an MLflow tracking server, all from the vip image.
# From the repository root (the README's Docker section has the same commands, and timings):
#   docker/build-image                                   # or: docker compose -f docker/compose.yaml build
#   export RAY_AUTH_TOKEN=$(openssl rand -hex 32)        # Ray 2.61 clusters use token auth
#   mkdir -p results && export VIP_UID=$(id -u) VIP_GID=$(id -g)   # the sweep writes results/ as you
#   docker compose -f docker/compose.yaml up -d          # server, head, RAY_WORKERS workers, then the sweep
#   docker compose -f docker/compose.yaml logs -f sweep  # until it prints the table; exit code:
#   docker compose -f docker/compose.yaml wait sweep
#   open http://localhost:5000 (MLflow UI; the image has no Ray dashboard: ray[tune], not ray[default])
#   docker compose -f docker/compose.yaml down -v        # -v also deletes the MLflow volume
# One host without a bridge network: add `-f docker/compose.host.yaml` after this file.
# Variables: RAY_WORKERS (worker containers, default 2; the only knob for the count), WORKER_CPUS
# (per worker, 2), HEAD_CPUS (trials on the head, 0), SWEEP_CONFIG, VIP_RESULTS (host folder for
# outputs/, default results/), MLFLOW_ALLOWED_HOSTS, VIP_IMAGE, VIP_GIT_COMMIT (build).
name: vip

x-vip: &vip
  image: ${VIP_IMAGE:-vip:latest}
  build:
    context: ..
    dockerfile: docker/Dockerfile
    args: {VIP_GIT_COMMIT: "${VIP_GIT_COMMIT:-unknown}"}
  shm_size: 2gb
  environment: &env
    RAY_AUTH_MODE: token
    RAY_AUTH_TOKEN: ${RAY_AUTH_TOKEN:?export RAY_AUTH_TOKEN first (any long random string)}
    RAY_USAGE_STATS_ENABLED: "0"

services:
  mlflow:
    <<: *vip
    entrypoint: ["mlflow", "server"]
    # --serve-artifacts: runs get mlflow-artifacts:/ URIs and every client (the workers, the
    # host's browser or MlflowClient) up- and downloads artifacts through this server, so no
    # path inside a container ever ends up in the store.
    command:
      - --backend-store-uri=sqlite:////mlflow/mlflow.db
      - --serve-artifacts
      - --artifacts-destination=/mlflow/artifacts
      - --host=0.0.0.0
      - --port=5000
      # the Host headers the server answers; a browser at another name adds it (H,H:5000)
      - --allowed-hosts=mlflow,mlflow:5000,localhost,localhost:5000,127.0.0.1,127.0.0.1:5000${MLFLOW_ALLOWED_HOSTS:+,$MLFLOW_ALLOWED_HOSTS}
    # A named volume is created root-owned, empty, at first use: Docker copies the image's
    # /mlflow (owned by vip, made in the Dockerfile) into it, so the server needs no root.
    volumes: ["mlflow-data:/mlflow"]
    ports: ["5000:5000"]
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://localhost:5000/health')"]
      interval: 5s
      retries: 30

  ray-head:
    <<: *vip
    entrypoint: ["ray", "start"]
    # HEAD_CPUS=0: the head schedules and keeps the cluster state; trials run on the workers.
    command: ["--head", "--block", "--port=6379", "--num-cpus=${HEAD_CPUS:-0}"]
    healthcheck:
      test: ["CMD", "ray", "health-check", "--address=localhost:6379"]
      interval: 5s
      retries: 30

  ray-worker:
    <<: *vip
    entrypoint: ["ray", "start"]
    command: ["--block", "--address=ray-head:6379", "--num-cpus=${WORKER_CPUS:-2}"]
    # Healthy once this container's raylet is ALIVE in the cluster (joined), not merely started.
    healthcheck:
      test: ["CMD", "python", "/app/docker/node_joined.py"]
      interval: 5s
      retries: 30
    depends_on: {ray-head: {condition: service_healthy}}
    deploy: {replicas: "${RAY_WORKERS:-2}"}

  sweep:
    <<: *vip
    # A Ray driver must run on a Ray node: join as a node with no CPUs, then launch.
    entrypoint: ["sh", "-c"]
    command:
      - >-
        ray start --address=ray-head:6379 --num-cpus=0 &&
        exec vip-sweep run ${SWEEP_CONFIG:-configs/cannon_fig3_smoke.yaml}
        --ray-address=ray-head:6379 --tracking-uri=http://mlflow:5000
    # outputs/ (PNG, CSV) go to the bind mount below, written as the host user: make the folder
    # first (`mkdir -p results`); Docker would otherwise create it owned by root.
    user: "${VIP_UID:-1000}:${VIP_GID:-1000}"
    environment:
      <<: *env
      VIP_STORE: /results
    volumes:
      - {type: bind, source: "${VIP_RESULTS:-../results}", target: /results, bind: {create_host_path: false}}
    depends_on:
      mlflow: {condition: service_healthy}
      ray-head: {condition: service_healthy}
      ray-worker: {condition: service_healthy}

volumes:
  mlflow-data:
