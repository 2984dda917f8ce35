#!/usr/bin/env bash
# Run a command inside the project's environment: the venv and the built workspace
# (the equivalent of `source /opt/ros/jazzy/setup.bash && source install/setup.bash`).
# Usage: tools/with-env.sh COMMAND [ARGS...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${AUV_SIL_VENV:-$root/.venv}"
setup="$root/ros2_ws/install/setup.bash"
if [ ! -f "$setup" ] || [ ! -x "$venv/bin/python" ]; then
  echo "with-env: error: the workspace is not built; run 'make setup' (or 'make test') first" >&2
  exit 2
fi
export VIRTUAL_ENV="$venv"
export PATH="$venv/bin:$PATH"
export AMENT_PREFIX_PATH="$venv${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
set +u
# shellcheck disable=SC1090
source "$setup"
set -u
exec "$@"
