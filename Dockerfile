# syntax=docker/dockerfile:1
# corrugation job server: multi-stage build, small non-root runtime image.
#   docker build -t corrugation .
#   docker run -p 8080:8080 -v corrugation-data:/data -e CORRUGATION_TOKENS=... corrugation
# The container binds 0.0.0.0, so bearer tokens are required (the server refuses to start
# without CORRUGATION_TOKENS off loopback); see deploy/docker-compose.yml for making one.

FROM rust:1.95-slim-bookworm AS build
WORKDIR /src
# Dependencies first, in their own layer (rebuilt only when Cargo.toml/Cargo.lock change).
COPY Cargo.toml Cargo.lock ./
RUN mkdir src && echo 'fn main() {}' > src/main.rs && touch src/lib.rs \
    && cargo build --release --locked \
    && rm -rf src
COPY src ./src
COPY migrations ./migrations
# SQLite is compiled in (libsqlite3-sys bundled): the binary needs only glibc and libgcc.
RUN touch src/main.rs src/lib.rs && cargo build --release --locked \
    && cp target/release/corrugation /corrugation \
    && mkdir /data

FROM gcr.io/distroless/cc-debian12:nonroot
COPY --from=build /corrugation /usr/local/bin/corrugation
# The runtime image has no shell, so /data comes from the build stage, owned by nonroot
# (65532) before VOLUME: a fresh named volume copies this directory's owner and mode, so
# the server can create its database without a root-owned mount or an fsGroup workaround.
COPY --from=build --chown=65532:65532 /data /data
ENV CORRUGATION_BIND=0.0.0.0:8080 \
    CORRUGATION_DATABASE=/data/corrugation.db \
    CORRUGATION_LOG_JSON=true
VOLUME ["/data"]
EXPOSE 8080
USER nonroot
# GET /readyz over loopback on the port of CORRUGATION_BIND; exit 0 healthy, 1 not.
HEALTHCHECK --interval=15s --timeout=5s --start-period=10s --retries=3 \
    CMD ["/usr/local/bin/corrugation", "healthcheck"]
# No subcommand = `serve`. SIGTERM drains: running iterations finish (up to
# CORRUGATION_SHUTDOWN_GRACE_SECS), unfinished runs go back to the queue and resume on restart.
ENTRYPOINT ["/usr/local/bin/corrugation"]
