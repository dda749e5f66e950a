#!/usr/bin/env bash
# End-to-end test of `mrlc serve` in a real browser: Debian's chromium,
# driven by playwright-core from npm (installed from the lockfile; it never
# downloads a browser). Starts the server on a free port, runs
# crates/mrlc-serve/web/e2e/, stops the server.
#
#   bash scripts/browser-e2e.sh
#
# Installs chromium with apt-get when missing (needs root then). The redraw
# times the test measures go to $MRLC_TIMINGS (default: a temporary file,
# printed); MRLC_SCREENSHOTS=DIR also saves the page's screenshots there
# (docs/serve/ holds the committed ones).
set -euo pipefail

repo=$(cd "$(dirname "$0")/.." && pwd)
web="$repo/crates/mrlc-serve/web"
log() { printf 'browser-e2e: %s\n' "$*" >&2; }

chromium_bin=$(command -v chromium || true)
if [[ -z $chromium_bin ]]; then
    log "installing Debian's chromium"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends chromium > /dev/null
    chromium_bin=$(command -v chromium)
fi

log "npm ci (playwright-core, uPlot) from the lockfile"
(cd "$web" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)

target=${CARGO_TARGET_DIR:-$repo/target}
(cd "$repo" && cargo build --release -q -p mrlc)

tmp=$(mktemp -d)
server_pid=
cleanup() {
    if [[ -n $server_pid ]]; then
        kill "$server_pid" 2> /dev/null || true
        wait "$server_pid" 2> /dev/null || true
    fi
    rm -rf "$tmp"
}
trap cleanup EXIT

"$target/release/mrlc" serve --port 0 > "$tmp/server.out" 2> "$tmp/server.err" &
server_pid=$!
url=
for _ in $(seq 100); do
    url=$(grep -o 'http://127\.0\.0\.1:[0-9]*' "$tmp/server.out" || true)
    [[ -n $url ]] && break
    kill -0 "$server_pid" 2> /dev/null || { cat "$tmp/server.err" >&2; log "FAILED: the server did not start"; exit 1; }
    sleep 0.1
done
[[ -n $url ]] || { log "FAILED: the server printed no address"; exit 1; }
log "server at $url (pid $server_pid)"

timings=${MRLC_TIMINGS:-$tmp/timings.json}
MRLC_URL=$url CHROMIUM=$chromium_bin MRLC_TIMINGS=$timings \
    node --test "$web/e2e/"
log "slider move -> redraw, ms: $(tr -d '\n ' < "$timings")"
