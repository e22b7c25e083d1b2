# vip-sweep in a container: Debian 12's Python 3.11, the exact lock file, a non-root user.
#   build:  docker build -f docker/Dockerfile -t vip .            (from the repository root)
#   run:    docker run --rm --shm-size=2g -v "$PWD/results:/results" vip run configs/cannon_fig3_smoke.yaml
# The MLflow store (mlflow.db + mlruns/) and outputs/ go to /results (VIP_STORE), so mount a volume there.
FROM docker.io/library/debian:bookworm-slim

RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      python3 python3-venv ca-certificates git procps \
 && rm -rf /var/lib/apt/lists/*

# The slow layer first, so that source changes rebuild in seconds.
RUN python3 -m venv /opt/venv
ENV PATH=/opt/venv/bin:$PATH \
    PYTHONDONTWRITEBYTECODE=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1
COPY requirements.lock /tmp/requirements.lock
RUN pip install --no-cache-dir --upgrade pip \
 && pip install --no-cache-dir -r /tmp/requirements.lock

WORKDIR /app
COPY pyproject.toml README.md ./
COPY vip vip
COPY plants plants
COPY sweep sweep
COPY configs configs
RUN pip install --no-cache-dir --no-deps . \
 && find /app -name __pycache__ -prune -exec rm -rf {} +

RUN useradd --create-home --uid 1000 vip && mkdir -p /results && chown vip:vip /results
USER vip
ENV VIP_STORE=/results \
    RAY_USAGE_STATS_ENABLED=0 \
    MPLBACKEND=Agg
ENTRYPOINT ["vip-sweep"]
CMD ["--help"]
