#!/usr/bin/env bash
# Run a command inside the project's environment: the venv and the built workspace
# (the equivalent of `source /opt/ros/jazzy/setup.bash && source install/setup.bash`).
# colcon's own setup scripts break on paths with spaces, so this reads the packages'
# `share/<pkg>/package.dsv` environment hooks (the files those scripts read) itself.
# Usage: tools/with-env.sh COMMAND [ARGS...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${AUV_SIL_VENV:-$root/.venv}"
install="$root/ros2_ws/install"
if [ ! -f "$install/.auv-sil-build-stamp" ] || [ ! -x "$venv/bin/python" ]; then
  echo "with-env: error: the workspace is not built; run 'make setup' (or 'make test') first" >&2
  exit 2
fi

prepend() { # VAR PATH: prepend unless already present
  local var="$1" value="$2" current="${!1:-}"
  case ":$current:" in *":$value:"*) ;; *) export "$var=$value${current:+:$current}" ;; esac
}

apply_dsv() { # PREFIX DSV_FILE
  local prefix="$1" file="$2" kind var val target
  while IFS=';' read -r kind var val || [ -n "$kind" ]; do
    case "$kind" in
      source)
        # A hook given as .sh has a .dsv twin with the same content, the form read here.
        target="${var%.sh}"; target="${target%.dsv}.dsv"
        [ "${target#/}" = "$target" ] && target="$prefix/$target"
        if [ -f "$target" ]; then apply_dsv "$prefix" "$target"; fi ;;
      prepend-non-duplicate|prepend-non-duplicate-if-exists)
        if [ -z "$val" ]; then target="$prefix"
        elif [ "${val#/}" != "$val" ]; then target="$val"
        else target="$prefix/$val"; fi
        if [ -e "$target" ]; then prepend "$var" "$target"; fi ;;
    esac
  done < "$file"
}

export VIRTUAL_ENV="$venv"
# One BLAS thread per process: OpenBLAS would split the wave map's matrix-vector product over
# two threads whose spin-waits take the other core (docs/explanation/performance.md). Kept if already set.
export OPENBLAS_NUM_THREADS="${OPENBLAS_NUM_THREADS:-1}"
prepend PATH "$venv/bin"
prepend AMENT_PREFIX_PATH "$venv"
for dsv in "$install"/*/share/*/package.dsv; do
  pkgdir="${dsv%/share/*/package.dsv}"
  apply_dsv "$pkgdir" "$dsv"
done
exec "$@"
