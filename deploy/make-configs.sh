#!/usr/bin/env bash
# Writes every host's Zenoh configuration (mutual TLS + deny-by-default
# access control) for one crossing, with `crossing-deploy`, into
#   OUT/wheelchair/zenoh/  wheelchair, wheelchair-camera, rsu-driver
#   OUT/drone/zenoh/       drone, drone-camera
#   OUT/operator/zenoh/    router, operator
# naming the certificates where each host keeps them: /etc/crossing/certs/.
#
# Usage: deploy/make-configs.sh CERTS_DIR [OUT]   (OUT defaults to deploy/)
#   CERTS_DIR: the crossing's CA and certificates (made here with
#   `crossing-deploy certs` when ca.pem is missing; keep ca.key offline).
# Addresses: WHEELCHAIR_IP, DRONE_IP, OPERATOR_IP (defaults below), PREFIX.
# The binary: $CROSSING_DEPLOY or `crossing-deploy` on PATH.
#
# The files checked in under deploy/ are this script's output with the
# defaults (tests/tests/deploy.rs regenerates and compares them).
set -euo pipefail
certs="${1:?usage: make-configs.sh CERTS_DIR [OUT]}"
out="${2:-$(dirname "$0")}"
bin="${CROSSING_DEPLOY:-crossing-deploy}"
wheelchair_ip="${WHEELCHAIR_IP:-192.168.50.10}"
drone_ip="${DRONE_IP:-192.168.50.11}"
operator_ip="${OPERATOR_IP:-192.168.50.20}"
prefix="${PREFIX:-crossing}"
names=wheelchair,drone,rsu-driver,wheelchair-camera,drone-camera,router,operator
installed=/etc/crossing/certs

if [ ! -f "$certs/ca.pem" ]; then
    # 127.0.0.1: the camera nodes and the RSU driver connect to their own
    # robot's agent over loopback, and TLS checks the name they connect to.
    "$bin" certs --out "$certs" --names "$names" \
        --san "$wheelchair_ip" --san "$drone_ip" --san "$operator_ip" --san 127.0.0.1 >/dev/null
fi
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
# The robots are peers and connect to each other directly; the router (on
# the operator station) connects to both robots as one more peer, the
# camera nodes and the RSU driver connect to it too (Zenoh peers relay
# nothing for each other: the router hears only the sessions linked to it),
# and observers connect to the router as clients (`--mode client`).
"$bin" zenoh-config --certs "$certs" --out "$tmp" --prefix "$prefix" --names "$names" \
    --listen "wheelchair=tls/0.0.0.0:7447" \
    --listen "drone=tls/0.0.0.0:7447" \
    --connect "drone=tls/$wheelchair_ip:7447" \
    --connect "rsu-driver=tls/127.0.0.1:7447" \
    --connect "rsu-driver=tls/$operator_ip:7448" \
    --connect "wheelchair-camera=tls/127.0.0.1:7447" \
    --connect "wheelchair-camera=tls/$operator_ip:7448" \
    --connect "drone-camera=tls/127.0.0.1:7447" \
    --connect "drone-camera=tls/$operator_ip:7448" \
    --listen "router=tls/0.0.0.0:7448" \
    --connect "router=tls/$wheelchair_ip:7447" \
    --connect "router=tls/$drone_ip:7447" \
    --connect "operator=tls/127.0.0.1:7448" >/dev/null
real="$(cd "$certs" && pwd -P)"
place() { # host name...
    local host="$1"; shift
    mkdir -p "$out/$host/zenoh"
    for n in "$@"; do
        sed "s#$real/#$installed/#g" "$tmp/$n.json5" >"$out/$host/zenoh/$n.json5"
    done
}
place wheelchair wheelchair wheelchair-camera rsu-driver
place drone drone drone-camera
place operator router operator
