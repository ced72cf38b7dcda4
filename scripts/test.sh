#!/usr/bin/env bash
# Builds everything and runs every test (unit, property, integration, the
# network-fault laboratory when run as root). Usage: ./scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
cargo build --release --workspace --all-features --bins
cargo test --release --workspace --all-features --no-fail-fast
