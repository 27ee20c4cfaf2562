# SPDX-License-Identifier: BSD-3-Clause
# Helpers of the browser tests, sourced after they set $browser (Chromium) and $work.

# run_chromium LOG ARGS... URL: headless, offline, fresh profile.
run_chromium() {
  local log="$1"
  shift
  timeout 120 "$browser" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --disable-extensions --host-resolver-rules="MAP * ~NOTFOUND" \
    --user-data-dir="$(mktemp -d "$work/profile.XXXX")" \
    --enable-logging=stderr --v=0 --virtual-time-budget=8000 "$@" 2>"$log"
}
# console_lines LOG PAGE: the console messages of PAGE in Chromium's log.
console_lines() { grep -h -E ':CONSOLE[:(]' "$1" | grep -F "$2" || true; }
# inject PAGE OUT FILE: a copy of PAGE with FILE's script run after the page's own.
inject() {
  perl -0777 -pe 'BEGIN { local $/; open(F, "<", "'"$3"'") or die; $s = <F>; }
                  s{</body>}{<script>\n$s\n</script>\n</body>}' "$1" >"$2"
}
