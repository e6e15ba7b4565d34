# docker compose up --build  →  dashboard http://127.0.0.1:8000, 3-D viewer http://127.0.0.1:8080
services:
  quadtune:
    build: .
    ports:
      - "127.0.0.1:8000:8000"
      - "127.0.0.1:8080:8080"
    volumes:
      - quadtune-data:/data
    environment:
      QUADTUNE_API_TOKEN: ${QUADTUNE_API_TOKEN:-}
    stop_signal: SIGTERM
    stop_grace_period: 30s  # running jobs checkpoint and return to the queue on SIGTERM
    restart: unless-stopped
volumes:
  quadtune-data:
