#!/usr/bin/env bash
# Installs every Debian package armtrack needs to build, run and test. Idempotent: packages already
# present are skipped, so this is cheap to call before every build. Needs root (or sudo) and Debian 12.
set -euo pipefail

# package                 what it is for
PACKAGES=(
  build-essential        # C and C++ compilers (idlc generates C, the project is C++20)
  cmake                  # build system (>= 3.25)
  pkg-config             # locating libraries
  cyclonedds-dev         # DDS middleware (C API), CMake package CycloneDDS
  cyclonedds-tools       # idlc (IDL -> C code generator) and ddsperf (latency reference)
  libeigen3-dev          # linear algebra in the estimator
  libceres-dev           # Levenberg-Marquardt refinement (paper eq. 24-27)
  libopencv-dev          # CAMSHIFT tracking, calibration, PnP, video I/O
  libyaml-dev            # camera.yaml / subject.yaml reader (libyaml: OpenCV 4.6's YAML parser hangs on some texts)
  libopencv-contrib-dev  # ArUco markers for the extrinsic calibration patch
  opencv-doc             # OpenCV's sample chessboard images (calibration benchmark/test)
  libfastrtps-dev        # Fast DDS 2.9: the vendor-interoperability test (a second DDS implementation)
  fastddsgen             # Fast DDS's IDL code generator, run on idl/armtrack.idl by that test
  libsqlite3-dev         # the session store
  googletest             # unit and integration tests
  libgtest-dev           # GoogleTest headers/libraries
  libbenchmark-dev       # micro benchmarks
  can-utils              # candump/cansend for working with real CAN buses
  clang-format           # code style (.clang-format)
  qemu-system-x86        # the SocketCAN test boots a Debian kernel with vcan under qemu
  busybox-static         # userland of that test VM
  cpio                   # packs the VM's initramfs
  xz-utils               # unpacks kernel modules
  zstd                   # unpacks kernel modules
  iproute2               # network namespaces in tests
  procps                 # pgrep/kill in tests
  libboost1.81-dev       # Boost.Beast + Asio (HTTP/WebSocket: the portal, the Foxglove bridge)
  libssl-dev             # TLS for the portal (OpenSSL 3); certificates for DDS Security
  openssl                # the PKI commands sign DDS Security documents (S/MIME)
  libargon2-dev          # password hashing (Argon2id) in the portal
  nlohmann-json3-dev     # JSON (reports, monitor --json, summaries, the bridge)
  libcli11-dev           # command-line parsing
  libpq-dev              # PostgreSQL client (the portal's index on a database server)
  libpqxx-dev            # C++ API over libpq
  postgresql             # a real server for the portal's PostgreSQL tests (started by the tests)
  libzstd-dev            # MCAP chunk compression
  liblz4-dev             # MCAP chunk compression (the other codec viewers read)
  zlib1g-dev             # CRC32 of MCAP records
  sqlite3                # the npm reference checks read the store's rows with the sqlite3 shell
  clang-14               # libFuzzer targets (-fsanitize=fuzzer)
  libclang-rt-14-dev     # clang's sanitizer and fuzzer runtimes
  libfuzzer-14-dev       # libFuzzer
  chromium               # the portal's browser tests (driven by playwright-core from npm)
  nftables               # NAT router namespaces in the home-to-hospital test
  tcpdump                # checks that nothing crosses the emulated WAN in clear
  strace                 # fault tests: EROFS injected into the recorder's writes
  faketime               # fault tests: the wall clock stepped back for the live processes (libfaketime)
  ccache                 # optional compiler cache (used by tools/build.sh when present)
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "armtrack: installing ${missing[*]} needs root; run as root or install sudo" >&2; exit 1; }
  SUDO=sudo
fi
echo "armtrack: installing missing packages: ${missing[*]}" >&2
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "armtrack: packages installed" >&2
