# vip-sweep in a container: Debian 12's Python 3.11, the lock file's runtime packages, a non-root user.
#   build:  docker build -f docker/Dockerfile -t vip --build-arg VIP_GIT_COMMIT=$(git rev-parse HEAD) .
#           (from the repository root; here, without an engine: docker/build-image, which does the same)
#   run:    mkdir -p results && docker run --rm --shm-size=2g --user $(id -u):$(id -g) \
#             -v "$PWD/results:/results" vip run configs/cannon_fig3_smoke.yaml
# The MLflow store (mlflow.db + mlruns/) and outputs/ go to /results (VIP_STORE), so mount a volume there;
# on the host, `vip-sweep relocate --store results` then points the store's artifact URIs at results/mlruns.
# Lean: no git, no apt or pip cache, no test/lint tools (pytest, hypothesis, ruff), no packages' tests/.
FROM docker.io/library/debian:bookworm-slim

# procps: `ps` to look into a running node; no git (the commit comes in as a build argument).
RUN apt-get update \
 && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
      python3 python3-venv ca-certificates procps \
 && apt-get clean && rm -rf /var/lib/apt/lists/* /var/cache/apt/* /var/log/apt /var/log/dpkg.log

# The slow layer first, so that source changes rebuild in seconds. The lock's dev tools stay
# out (`pip check` proves nothing at runtime needs them); packages' own test suites are deleted
# in the same step, so that they never reach a layer.
RUN python3 -m venv /opt/venv
ENV PATH=/opt/venv/bin:$PATH \
    PYTHONDONTWRITEBYTECODE=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PIP_NO_CACHE_DIR=1
COPY requirements.lock /tmp/requirements.lock
RUN grep -viE '^(pytest|pytest-timeout|hypothesis|ruff|iniconfig|pluggy|sortedcontainers|pygments)==' \
      /tmp/requirements.lock > /tmp/runtime.lock \
 && pip install --upgrade pip \
 && pip install -r /tmp/runtime.lock \
 && pip check \
 && find /opt/venv/lib/python3.11/site-packages -depth -type d -name tests -exec rm -rf {} + \
 && rm -rf /tmp/*.lock /root/.cache

WORKDIR /app
COPY pyproject.toml README.md ./
COPY vip vip
COPY plants plants
COPY sweep sweep
COPY configs configs
COPY docker/node_joined.py docker/node_joined.py
RUN pip install --no-deps . \
 && rm -rf /app/build /app/*.egg-info /root/.cache \
 && find /app -name __pycache__ -prune -exec rm -rf {} +

# HOME and MPLCONFIGDIR writable for any uid: compose runs the sweep as the host user (VIP_UID).
# /mlflow: a fresh named volume mounted there takes this folder's owner (the server runs as vip).
RUN useradd --create-home --uid 1000 vip && chmod 1777 /home/vip \
 && mkdir -p /results /mlflow && chown vip:vip /results /mlflow
USER vip
ENV VIP_STORE=/results \
    RAY_USAGE_STATS_ENABLED=0 \
    MPLBACKEND=Agg \
    MPLCONFIGDIR=/tmp/matplotlib

# Last, so that a new commit rebuilds nothing: runs are tagged vip.git_commit from it.
ARG VIP_GIT_COMMIT=unknown
ARG VIP_GIT_DIRTY=unknown
LABEL org.opencontainers.image.revision=$VIP_GIT_COMMIT
ENV VIP_GIT_COMMIT=$VIP_GIT_COMMIT \
    VIP_GIT_DIRTY=$VIP_GIT_DIRTY
ENTRYPOINT ["vip-sweep"]
CMD ["--help"]
