# quadtune service: API + dashboard on 8000, viser 3-D viewer on 8080, data on /data (a volume).
FROM python:3.11-slim
ENV PYTHONUNBUFFERED=1 PIP_NO_CACHE_DIR=1 NUMBA_CACHE_DIR=/tmp/numba-cache \
    QUADTUNE_FRONTEND_DIR=/app/frontend
WORKDIR /app
COPY pyproject.toml README.md ./
COPY backend ./backend
COPY frontend ./frontend
# the rotorpy extra answers POST /api/jobs/{id}/crosscheck (without it: 409); postgres lets
# QUADTUNE_DATABASE_URL name a PostgreSQL server (docs/service.md)
RUN pip install '.[rotorpy,postgres]'
VOLUME ["/data"]
EXPOSE 8000 8080
# 0.0.0.0 inside the container only; docker-compose publishes the ports on the host's loopback.
CMD ["quadtune", "serve", "--host", "0.0.0.0", "--port", "8000", "--viser-port", "8080", "--data-dir", "/data"]
