#!/usr/bin/env bash
# Cross-client ROS checks with Python `rosbags` (PyPI), in a throw-away venv:
# 1. `make_fixtures.py make` regenerates the committed fixtures' expected.json from the
#    generator (rosbags, numpy, scipy) and it must be identical;
# 2. Foresight writes bags (every fixture re-encoded, an execution log as `collect --bag`
#    writes it, a plan) and `make_fixtures.py check` reads them back with rosbags and checks
#    every message and the execution logs' layout.
set -euo pipefail
cd "$(dirname "$0")/.."
export PYTHONDONTWRITEBYTECODE=1
work="$(mktemp -d /tmp/ros-clients.XXXXXX)"
trap 'rm -rf "$work"' EXIT
python3 -m venv "$work/venv"
"$work/venv/bin/pip" install --quiet rosbags==0.11.9 numpy==2.4.6 scipy==1.17.1
fixtures=tests/fixtures/ros
"$work/venv/bin/python" "$fixtures/make_fixtures.py" make "$work/fixtures"
cmp "$work/fixtures/expected.json" "$fixtures/expected.json"
cargo run --release --quiet -p record --example ros_write_check -- "$work/bags"
"$work/venv/bin/python" "$fixtures/make_fixtures.py" check "$work/bags"
