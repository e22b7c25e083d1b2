# A sweep against a Ray cluster and an MLflow tracking server, all from the vip image.
#   export RAY_AUTH_TOKEN=$(openssl rand -hex 32)     # Ray 2.61 clusters use token auth
#   docker compose -f docker/compose.yaml up --build --scale ray-worker=2 sweep
#   open http://localhost:5000 (MLflow UI) and http://localhost:8265 (Ray dashboard)
# Another config: SWEEP_CONFIG=configs/sweep_cannon_smoke.yaml docker compose ... up sweep
name: vip

x-vip: &vip
  image: vip:latest
  build: {context: .., dockerfile: docker/Dockerfile}
  shm_size: 2gb
  environment: &env
    RAY_AUTH_MODE: token
    RAY_AUTH_TOKEN: ${RAY_AUTH_TOKEN:?export RAY_AUTH_TOKEN first (any long random string)}
    RAY_USAGE_STATS_ENABLED: "0"

services:
  mlflow:
    <<: *vip
    entrypoint: ["mlflow", "server"]
    command:
      - --backend-store-uri=sqlite:////results/mlflow/mlflow.db
      - --artifacts-destination=/results/mlflow/artifacts
      - --host=0.0.0.0
      - --port=5000
      - --allowed-hosts=mlflow,mlflow:5000,localhost,localhost:5000,127.0.0.1,127.0.0.1:5000
    user: root            # the named volume is root-owned when first created
    volumes: ["mlflow-data:/results/mlflow"]
    ports: ["5000:5000"]
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request; urllib.request.urlopen('http://localhost:5000/health')"]
      interval: 5s
      retries: 30

  ray-head:
    <<: *vip
    entrypoint: ["ray", "start"]
    command: ["--head", "--block", "--port=6379", "--dashboard-host=0.0.0.0",
              "--num-cpus=${HEAD_CPUS:-1}"]
    ports: ["8265:8265"]
    healthcheck:
      test: ["CMD", "ray", "health-check", "--address=localhost:6379"]
      interval: 5s
      retries: 30

  ray-worker:
    <<: *vip
    entrypoint: ["ray", "start"]
    command: ["--block", "--address=ray-head:6379", "--num-cpus=${WORKER_CPUS:-2}"]
    depends_on: {ray-head: {condition: service_healthy}}
    deploy: {replicas: 2}

  sweep:
    <<: *vip
    # A Ray driver must run on a Ray node: join as a node with no CPUs, then launch.
    entrypoint: ["sh", "-c"]
    command:
      - >-
        ray start --address=ray-head:6379 --num-cpus=0 &&
        exec vip-sweep run ${SWEEP_CONFIG:-configs/cannon_fig3_smoke.yaml}
        --ray-address=ray-head:6379 --tracking-uri=http://mlflow:5000
    environment:
      <<: *env
      VIP_STORE: /results     # outputs/ (PNG, CSV) go to the bind mount below
    volumes: ["../results:/results"]
    depends_on:
      mlflow: {condition: service_healthy}
      ray-head: {condition: service_healthy}
      ray-worker: {condition: service_started}

volumes:
  mlflow-data:
