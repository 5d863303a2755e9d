# edgefly's one image: every edgefly executable plus `fastdds discovery`, for docker compose
# (containers/compose.yaml) and the Helm chart (helm/edgefly). Built by containers/build-images:
#   deps     Debian 12 -dev packages (scripts/setup, the same list the host build uses)
#   builder  configure + build + the unit tests (ctest -L unit): an image is never made from a
#            tree whose unit tests fail; install into /opt/edgefly (stripped)
#   runtime  BASE_IMAGE + runtime libraries only + /opt/edgefly; non-root (uid 10001)
# Reproducible inputs are all build args (docs/deploy-docker.md): BASE_IMAGE (pin it by ID),
# EDGEFLY_VERSION (must equal CMakeLists' project VERSION; checked), CMAKE_BUILD_TYPE, JOBS,
# EDGEFLY_REVISION (label only). apt resolves against the base image's mirror at build time.
ARG BASE_IMAGE=debian:bookworm-slim

# ---- deps: build and unit-test dependencies --------------------------------------------------
FROM ${BASE_IMAGE} AS deps
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ARG DEBIAN_FRONTEND=noninteractive
COPY scripts/setup /tmp/edgefly-setup
RUN /tmp/edgefly-setup && rm -rf /var/lib/apt/lists/* /tmp/edgefly-setup

# ---- builder: build, run the unit tests, install ---------------------------------------------
FROM deps AS builder
ARG EDGEFLY_VERSION
ARG CMAKE_BUILD_TYPE=RelWithDebInfo
# 2 = the cores of the machines this is built on; raise on a bigger builder.
ARG JOBS=2
WORKDIR /src
# Only what the build and its unit tests read (scripts/: make-pki and check-pki for
# unit.common.check_pki): edits to docs, helm or containers/ keep this layer cached.
COPY CMakeLists.txt ./
COPY scripts ./scripts
COPY idl ./idl
COPY components ./components
COPY test ./test
COPY bringup ./bringup
# UNIT_TESTS=OFF builds only what is installed and skips the unit-test run: for a CI that has just
# built and run the same unit tests on the same Debian release (scripts/run-tests). Default ON.
ARG UNIT_TESTS=ON
RUN test -n "${EDGEFLY_VERSION}" || { echo "EDGEFLY_VERSION build arg missing (containers/build-images passes it)" >&2; exit 2; } \
 && BUILD_DIR=/src/build JOBS="${JOBS}" scripts/build -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE}" -DEDGEFLY_BUILD_BENCHMARKS=OFF \
      -DEDGEFLY_BUILD_TESTS="${UNIT_TESTS}" \
 && project_version=$(sed -n 's/^CMAKE_PROJECT_VERSION:[A-Z]*=//p' build/CMakeCache.txt) \
 && { [ "${project_version}" = "${EDGEFLY_VERSION}" ] || { \
      echo "EDGEFLY_VERSION=${EDGEFLY_VERSION} but CMakeLists.txt says project VERSION ${project_version}" >&2; exit 2; }; }
# Escape hatch, empty by default: a ctest -E regex of unit tests to skip (shown in the log and the
# image label edgefly.unit-tests-excluded). Every other unit test still has to pass.
ARG UNIT_TESTS_EXCLUDE=
RUN if [ "${UNIT_TESTS}" = OFF ]; then echo "NOTE: unit tests not built in the image (UNIT_TESTS=OFF: they ran on the host build)"; exit 0; fi \
 && if [ -n "${UNIT_TESTS_EXCLUDE}" ]; then echo "WARNING: skipping unit tests matching '${UNIT_TESTS_EXCLUDE}'"; fi \
 && ctest --test-dir build -L unit --output-on-failure --timeout 300 -j "${JOBS}" ${UNIT_TESTS_EXCLUDE:+-E "${UNIT_TESTS_EXCLUDE}"}
RUN cmake --install build --prefix /opt/edgefly --strip > /dev/null \
 && rm -rf /opt/edgefly/include && find /opt/edgefly -name '*.a' -delete \
 && mkdir -p /opt/edgefly/share/edgefly \
 && if [ ! -d /opt/edgefly/share/edgefly/bringup ]; then cp -r bringup /opt/edgefly/share/edgefly/bringup; fi

# ---- runtime ---------------------------------------------------------------------------------
FROM ${BASE_IMAGE} AS runtime
SHELL ["/bin/bash", "-o", "pipefail", "-c"]
ARG DEBIAN_FRONTEND=noninteractive
ARG EDGEFLY_VERSION
ARG EDGEFLY_REVISION=unknown
ARG UNIT_TESTS_EXCLUDE=
ARG UNIT_TESTS=ON
LABEL org.opencontainers.image.title="edgefly" \
      org.opencontainers.image.description="edgefly NMPC on an edge computer over Fast DDS: all components + fastdds discovery" \
      org.opencontainers.image.version="${EDGEFLY_VERSION}" \
      org.opencontainers.image.revision="${EDGEFLY_REVISION}" \
      edgefly.unit-tests="${UNIT_TESTS}" \
      edgefly.unit-tests-excluded="${UNIT_TESTS_EXCLUDE}"
# Runtime libraries only (the -dev packages' runtime halves); fastdds-tools = `fastdds discovery`.
RUN apt-get update -qq \
 && apt-get install -y -qq --no-install-recommends \
      libfastrtps2.9 libfastcdr1 libceres3 liburdfdom-model3.0 libtinyxml2.6.2v5 libyaml-cpp0.7 libspdlog1.10 libfmt9 \
      libtinyxml2-9 libcpp-httplib0.11 libssl3 libbrotli1 zlib1g libzstd1 fastdds-tools > /dev/null \
 && rm -rf /var/lib/apt/lists/* /var/cache/apt/*.bin /usr/share/doc/* /usr/share/man/*
RUN groupadd --gid 10001 edgefly \
 && useradd --uid 10001 --gid 10001 --home-dir /var/lib/edgefly --create-home --shell /usr/sbin/nologin edgefly
COPY --from=builder /opt/edgefly /opt/edgefly
COPY containers/edgefly-healthz /opt/edgefly/bin/edgefly-healthz
# The shared message library lives in /opt/edgefly/lib; fail the build here, not at run time,
# if any executable misses a library.
RUN echo /opt/edgefly/lib > /etc/ld.so.conf.d/edgefly.conf && ldconfig \
 && missing=$(for b in /opt/edgefly/bin/*; do ldd "$b" 2>/dev/null | { grep 'not found' || true; } | sed "s|^|$(basename "$b"): |"; done) \
 && { [ -z "$missing" ] || { echo "runtime image misses libraries:"; echo "$missing"; exit 1; } >&2; } \
 && command -v fastdds fast-discovery-server > /dev/null
ENV PATH=/opt/edgefly/bin:${PATH} \
    EDGEFLY_METRICS_PORT=9103
USER 10001:10001
WORKDIR /var/lib/edgefly
# Default: the edge MPC on the shipped config; compose and the chart give each container its own
# command and health port (EDGEFLY_METRICS_PORT, or the port as argument of edgefly-healthz).
HEALTHCHECK --interval=5s --timeout=3s --start-period=20s --retries=3 CMD ["edgefly-healthz"]
CMD ["edgefly-mpc", "--config", "/opt/edgefly/share/edgefly/bringup/uav1/mpc.yaml", "--set", "metrics.bind=127.0.0.1"]
