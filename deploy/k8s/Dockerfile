# The image deploy/k8s's Jobs run: the quadcog binary, which carries the
# shipped scenarios, vehicles, goldens and engines' files, unpacked at build
# time into its data directory, /opt/quadcog (QUADCOG_DATA; docs/install.md).
#   docker build -f deploy/k8s/Dockerfile -t quadcog:0.1.0 .
FROM rust:1-bookworm AS build
WORKDIR /src
COPY . .
RUN cargo build --release --locked -p quadcog

FROM debian:bookworm-slim
COPY --from=build /src/target/release/quadcog /usr/local/bin/quadcog
ENV QUADCOG_DATA=/opt/quadcog
RUN quadcog data
WORKDIR /opt/quadcog
ENTRYPOINT ["quadcog"]
