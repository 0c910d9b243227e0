# The `grasp` binary in a small image, for the Kubernetes Indexed Job (and for Apptainer on
# Slurm: `apptainer build grasp.sif docker-daemon://floatgrasp:latest`).
#
#   docker build -f deploy/Dockerfile -t floatgrasp:latest .
#
# Build context: the repository root.
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p grasp-cli \
 && install -Dm755 target/release/grasp /out/grasp

FROM debian:bookworm-slim
COPY --from=build /out/grasp /usr/local/bin/grasp
# The bundled DEXMART-like hand is compiled in; meshes and results live on the mounted volume.
WORKDIR /data
ENTRYPOINT ["grasp"]
