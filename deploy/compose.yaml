# A pool of three metachrond daemons sharing one PostgreSQL job store (docs/service.md, "A pool
# of daemons"). Any daemon accepts submissions and answers for any job; idle daemons claim
# queued jobs; a daemon that dies loses its jobs to the others after its lease (10 s).
#
#   export METACHRON_PG_PASSWORD=$(openssl rand -hex 16)
#   openssl rand -hex 32 > ~/.metachron-token && chmod 644 ~/.metachron-token   # the daemons' user reads it
#   export METACHRON_TOKEN_FILE=~/.metachron-token
#   docker compose -f deploy/compose.yaml up -d --build
#   metachron submit examples/first_cycle.json --server 127.0.0.1:50051,127.0.0.1:50052,127.0.0.1:50053 \
#     --token-file ~/.metachron-token
#   metachron list --server 127.0.0.1:50051 --token-file ~/.metachron-token   # every job of the pool
#
# Every daemon requires the pool's bearer token (a daemon started without it refuses to join).
# They listen on all interfaces inside their containers and are published on the loopback only,
# which is why they serve without TLS here: before publishing them beyond this host, give them
# --tls-cert/--tls-key (all at once, --adopt-pool-auth on the first). PostgreSQL publishes no
# port: the daemons reach it over the project's private network only (an external server: put
# ?sslmode=verify-full&sslrootcert=... in --store, as deploy/k8s does).
name: metachron-pool

x-daemon: &daemon
  build: ..
  image: metachron
  depends_on:
    postgres:
      condition: service_healthy
  environment:
    PGPASSWORD: ${METACHRON_PG_PASSWORD:?set METACHRON_PG_PASSWORD}  # libpq reads it: not on the command line
  secrets: [metachron-token]  # /run/secrets/metachron-token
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
              "--daemon-name", "metachrond-1", "--token-file", "/run/secrets/metachron-token"]
    ports: ["127.0.0.1:50051:50051"]

  metachrond-2:
    <<: *daemon
    command: ["--listen", "0.0.0.0:50051", "--store", "postgresql://metachron@postgres:5432/metachron",
              "--daemon-name", "metachrond-2", "--token-file", "/run/secrets/metachron-token"]
    ports: ["127.0.0.1:50052:50051"]

  metachrond-3:
    <<: *daemon
    command: ["--listen", "0.0.0.0:50051", "--store", "postgresql://metachron@postgres:5432/metachron",
              "--daemon-name", "metachrond-3", "--token-file", "/run/secrets/metachron-token"]
    ports: ["127.0.0.1:50053:50051"]

volumes:
  pgdata:

secrets:
  metachron-token:
    file: ${METACHRON_TOKEN_FILE:?set METACHRON_TOKEN_FILE to a file holding the pool's token}
