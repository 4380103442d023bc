# The graspcamp image of a lab: the head (Ray head + `graspcamp serve`) and the sim workers.
# Build and run with docker-compose.yml (README, "Running a lab").
FROM python:3.11-slim

ENV PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    GRASPCAMP_HOME=/var/lib/graspcamp

WORKDIR /opt/graspcamp

# Every dependency from the lock. torch's CPU build (2.13.0+cpu) comes from PyTorch's
# CPU index: the default Linux wheel drags in gigabytes of CUDA a sim worker never uses.
COPY requirements.lock ./
RUN pip install --extra-index-url https://download.pytorch.org/whl/cpu -r requirements.lock

COPY pyproject.toml README.md ./
COPY orchestrator orchestrator
COPY workers workers
COPY results results
COPY campaigns campaigns
RUN pip install --no-deps . \
    && useradd --create-home --uid 1000 graspcamp \
    && mkdir -p "$GRASPCAMP_HOME" \
    && chown graspcamp "$GRASPCAMP_HOME"

USER graspcamp
# 8470: the HTTP service; 6379: the Ray head's GCS, for worker nodes.
EXPOSE 8470 6379
CMD ["graspcamp", "--help"]
