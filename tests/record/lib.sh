# Shared by the recorder runners (sourced after tests/interop/common.sh, inside the netns).
REC="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export PYTHONUNBUFFERED=1
export RUST_LOG="${VSR_RECORD_RUST_LOG:-info,rustdds=error}"

# need_python MODULES... : fails (not skips) when the interpreter or a module is missing.
need_python() {
  local m
  for m in "$@"; do
    if ! "$VSR_PYTHON" -c "import $m" 2>/dev/null; then
      echo "FAIL python: $VSR_PYTHON cannot import $m (pip install -r tests/requirements.txt)"
      exit 1
    fi
  done
}

# summary_of LOG : the recorder's JSON summary line.
summary_of() { grep '^{' "$WORK/$1.out" | tail -n 1; }

# wait_file PATH SECS : waits until PATH exists.
wait_file() {
  local i
  for ((i = 0; i < $2 * 20; i++)); do [[ -e "$1" ]] && return 0; sleep 0.05; done
  echo "FAIL timeout waiting for $1"; return 1
}
