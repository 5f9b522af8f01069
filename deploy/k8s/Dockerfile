# The image deploy/k8s's Jobs run: the quadcog binary and the shipped
# fixtures (scenarios name their vehicles by relative path).
#   docker build -f deploy/k8s/Dockerfile -t quadcog:0.1.0 .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p quadcog

FROM debian:bookworm-slim
COPY --from=build /src/target/release/quadcog /usr/local/bin/quadcog
COPY --from=build /src/fixtures /opt/quadcog/fixtures
WORKDIR /opt/quadcog
ENTRYPOINT ["quadcog"]
