# A single-host swarm run in containers: one router, the world, the coordinator and
# N agent replicas. Agents start without --robot-id and take IDs from the world's
# register queryable, so `--scale agent=N` must match robots.count in scenario.toml.
#
#   docker compose -p swarm -f docker/compose.yaml up --build --abort-on-container-exit --exit-code-from world
#
# The world writes runs/compose/result.json into the `runs` volume.


x-swarm: &swarm
  image: swarm-emulator:latest
  build:
    context: ..
    dockerfile: docker/Dockerfile
  environment:
    ZENOH_RUNTIME: "(app: (worker_threads: 1, max_blocking_threads: 1), acc: (worker_threads: 1, max_blocking_threads: 1), tx: (worker_threads: 1, max_blocking_threads: 1), rx: (worker_threads: 1, max_blocking_threads: 1), net: (worker_threads: 1, max_blocking_threads: 1))"
  volumes:
    - runs:/runs
    - ./scenario.toml:/etc/swarm/scenario.toml:ro
  stop_signal: SIGTERM
  stop_grace_period: 10s

services:
  router:
    <<: *swarm
    command: ["router", "--listen", "tcp/0.0.0.0:7447", "--zenoh-config", "/etc/swarm/zenoh/router.json"]
    expose: ["7447"]

  world:
    <<: *swarm
    command: ["world", "--run", "compose", "--scenario", "/etc/swarm/scenario.toml", "--out", "/runs/compose",
              "--connect", "tcp/router:7447", "--zenoh-config", "/etc/swarm/zenoh/client.json"]
    depends_on: [router]

  coordinator:
    <<: *swarm
    command: ["coordinator", "--run", "compose", "--scenario", "/etc/swarm/scenario.toml",
              "--connect", "tcp/router:7447", "--zenoh-config", "/etc/swarm/zenoh/client.json"]
    depends_on: [router]

  agent:
    <<: *swarm
    command: ["agent", "--run", "compose", "--connect", "tcp/router:7447",
              "--zenoh-config", "/etc/swarm/zenoh/client.json", "--log-level", "WARNING"]
    depends_on: [router]
    deploy:
      replicas: 20

volumes:
  runs: {}
