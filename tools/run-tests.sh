#!/usr/bin/env bash
# The README's test command: install what is missing, build, run every test (CTest, each with a
# timeout; DDS on the loopback-only config). Exit status 0 only when every test passed.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/build.sh -DARMTRACK_WERROR=ON
export CYCLONEDDS_URI="file://$PWD/config/cyclonedds-loopback.xml"
ctest --test-dir build --output-on-failure -j2 --timeout 900
# The tests written in JavaScript (tests/node/*.test.mjs): the browser tests of the portal (Debian's
# chromium driven by playwright-core) and the checks of our outputs by their reference
# implementations from npm. Each starts the armtrack processes it needs from build/bin.
shopt -s nullglob
node_tests=(tests/node/*.test.mjs)
if [ ${#node_tests[@]} -gt 0 ]; then
  ARMTRACK_BIN_DIR="$PWD/build/bin" ARMTRACK_SOURCE_DIR="$PWD" node --test --test-concurrency=1 "${node_tests[@]}"
fi
