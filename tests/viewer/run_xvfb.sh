#!/bin/sh
# Runs a viewer window test under a private X server (Xvfb + Mesa).
# Exits 77 (SKIP) when there is no xvfb-run on this machine.
command -v xvfb-run >/dev/null 2>&1 || { echo "SKIP: no xvfb-run" >&2; exit 77; }
command -v Xvfb >/dev/null 2>&1 || { echo "SKIP: no Xvfb" >&2; exit 77; }
exec xvfb-run -a -s "-screen 0 1280x1024x24" "$@"
