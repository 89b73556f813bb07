# One image for every role of a swarm run: `swarm router | world | coordinator | agent ...`.
# Build from the repository root:  docker build -f docker/Dockerfile -t swarm-emulator .
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1

WORKDIR /opt/swarm
# dependencies first (a layer that survives code edits), then the code
COPY pyproject.toml README.md ./
RUN python -c "import subprocess, sys, tomllib; \
deps = tomllib.load(open('pyproject.toml', 'rb'))['project']['dependencies']; \
subprocess.check_call([sys.executable, '-m', 'pip', 'install', *deps])"
COPY swarm_msgs ./swarm_msgs
COPY swarm_maps ./swarm_maps
COPY swarm_runtime ./swarm_runtime
COPY world_server ./world_server
COPY swarm_agents ./swarm_agents
COPY coordinator ./coordinator
RUN pip install --no-deps . && swarm scenarios >/dev/null
COPY docker/zenoh /etc/swarm/zenoh

# processes of a run are unprivileged
RUN useradd --create-home --uid 1000 swarm && mkdir -p /runs && chown swarm /runs
USER swarm
VOLUME ["/runs"]
EXPOSE 7447
ENTRYPOINT ["swarm"]
CMD ["--help"]
