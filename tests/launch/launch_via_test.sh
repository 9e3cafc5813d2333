#!/usr/bin/env bash
# `vsr launch ARGS...` for builds whose `vsr` has no `launch` subcommand yet: runs
# `vsr_nodes::launch::run_launch` through the `launch_cli_entry` entry of nodes/tests/launch.rs
# (VSR_LAUNCH_TEST_EXE: that test executable; VSR_LAUNCH_VSR: the vsr binary the children run).
set -euo pipefail
export VSR_LAUNCH_AS_CLI=1
VSR_LAUNCH_ARGS="$(printf '%s\037' "$@")"
export VSR_LAUNCH_ARGS
exec "$VSR_LAUNCH_TEST_EXE" --exact launch_cli_entry --ignored --nocapture --test-threads 1
