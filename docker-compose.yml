# docker compose up --build                     → dashboard http://127.0.0.1:8000, 3-D viewer http://127.0.0.1:8080,
#                                                 jobs on a Dask cluster of one worker (dashboard http://127.0.0.1:8787)
# docker compose up --build --scale worker=4    → four Dask workers (one job each)
# QUADTUNE_DASK_SCHEDULER= docker compose up quadtune   → the service alone, with its local worker pool
# docs/service.md "Scaling out on a Dask cluster" draws the pieces.
x-image: &image
  build: .
  image: quadtune:local
services:
  quadtune:
    <<: *image
    ports:
      - "127.0.0.1:8000:8000"
      - "127.0.0.1:8080:8080"
    volumes:
      - quadtune-data:/data
    environment:
      QUADTUNE_API_TOKEN: ${QUADTUNE_API_TOKEN:-}
      QUADTUNE_DASK_SCHEDULER: ${QUADTUNE_DASK_SCHEDULER-tcp://scheduler:8786}
    depends_on:
      - scheduler
    stop_signal: SIGTERM
    stop_grace_period: 30s  # running jobs checkpoint and return to the queue on SIGTERM
    restart: unless-stopped
  scheduler:
    <<: *image
    command: ["dask", "scheduler", "--host", "0.0.0.0", "--port", "8786", "--dashboard-address", ":8787"]
    ports:
      - "127.0.0.1:8787:8787"  # Dask's own dashboard, loopback only; 8786 stays inside the compose network
    restart: unless-stopped
  worker:
    <<: *image
    # a plain Dask worker (with its nanny) from the project's image: quadtune is installed, the
    # database is not reachable (the service is the only writer); scale with --scale worker=N
    command: ["dask", "worker", "tcp://scheduler:8786", "--nthreads", "1", "--death-timeout", "600"]
    depends_on:
      - scheduler
    restart: unless-stopped  # workers exit when their scheduler goes; this brings them back
volumes:
  quadtune-data:
