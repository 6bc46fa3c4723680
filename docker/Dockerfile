# rostest in docker: a thin shell over the same scripts CI runs (scripts/install_deps.sh, make test).
#   docker build -f docker/Dockerfile -t uav_indoor_nav .
#   docker run --rm uav_indoor_nav            # make test
#   docker run --rm uav_indoor_nav make demo
FROM debian:bookworm
ENV DEBIAN_FRONTEND=noninteractive
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends make ca-certificates && rm -rf /var/lib/apt/lists/*
COPY scripts/install_deps.sh /tmp/install_deps.sh
RUN bash /tmp/install_deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /uav_indoor_nav
WORKDIR /uav_indoor_nav
RUN make build
CMD ["make", "test"]
