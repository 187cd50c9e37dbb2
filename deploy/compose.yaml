# A pool of three metachrond daemons sharing one PostgreSQL job store (docs/service.md, "A pool
# of daemons"). Any daemon accepts submissions and answers for any job; idle daemons claim
# queued jobs; a daemon that dies loses its jobs to the others after its lease (10 s).
#
#   export METACHRON_PG_PASSWORD=$(openssl rand -hex 16)
#   docker compose -f deploy/compose.yaml up -d --build
#   metachron submit examples/first_cycle.json --server 127.0.0.1:50051,127.0.0.1:50052,127.0.0.1:50053
#   metachron list --server 127.0.0.1:50051          # every job of the pool, and which daemon runs it
#
# The daemons listen on all interfaces inside their containers and are published on the
# loopback only; give them --token-file (and TLS) before publishing them further.
name: metachron-pool

x-daemon: &daemon
  build: ..
  image: metachron
  depends_on:
    postgres:
      condition: service_healthy
  environment:
    PGPASSWORD: ${METACHRON_PG_PASSWORD:?set METACHRON_PG_PASSWORD}  # libpq reads it: not on the command line
  restart: unless-stopped
  stop_grace_period: 30s  # SIGTERM drains: running jobs are released to the other daemons

services:
  postgres:
    image: postgres:15-bookworm
    environment:
      POSTGRES_USER: metachron
      POSTGRES_DB: metachron
      POSTGRES_PASSWORD: ${METACHRON_PG_PASSWORD:?set METACHRON_PG_PASSWORD}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD", "pg_isready", "-U", "metachron", "-d", "metachron"]
      interval: 2s
      timeout: 5s
      retries: 30
    restart: unless-stopped

  metachrond-1:
    <<: *daemon
    command: ["--listen", "0.0.0.0:50051", "--store", "postgresql://metachron@postgres:5432/metachron",
              "--daemon-name", "metachrond-1"]
    ports: ["127.0.0.1:50051:50051"]

  metachrond-2:
    <<: *daemon
    command: ["--listen", "0.0.0.0:50051", "--store", "postgresql://metachron@postgres:5432/metachron",
              "--daemon-name", "metachrond-2"]
    ports: ["127.0.0.1:50052:50051"]

  metachrond-3:
    <<: *daemon
    command: ["--listen", "0.0.0.0:50051", "--store", "postgresql://metachron@postgres:5432/metachron",
              "--daemon-name", "metachrond-3"]
    ports: ["127.0.0.1:50053:50051"]

volumes:
  pgdata:
