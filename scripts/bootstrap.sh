#!/usr/bin/env bash
# Idempotent installer for nexting's build/test dependencies (Debian/Ubuntu).
# Installs only what is missing; prints nothing when everything is already present.
# Debian packages come from apt; the Python packages go into a virtual environment of the build
# ($NEXTING_VENV, default build/venv; the Makefile passes its own), at the versions pinned in
# python/constraints.txt, so that nothing is pip-installed into the system's Python.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
VENV=${NEXTING_VENV:-build/venv}
CONSTRAINTS=python/constraints.txt

# CLI11 and nlohmann-json: the main job's command line and JSON files; cpp-httplib and Chart.js: its
# live view (--serve); Open MPI: the Horde sharded over processes (distributed/, its tests under mpirun);
# ninja: the sanitizer build (make sanitize).
APT_PACKAGES=(cmake ninja-build g++ make libeigen3-dev catch2 libbenchmark-dev python3 python3-venv libcli11-dev
              nlohmann-json3-dev libcpp-httplib-dev libjs-chart.js libopenmpi-dev openmpi-bin)
# numpy and matplotlib: the evaluation and its plots; pybind11, scikit-build-core: building the Python
# package (pip install .); pytest and pytest-xdist: its tests, two at a time; pandas and xarray: the tests of its optional labelled
# results; tqdm: python -m nexting's progress bar; mpi4py: nexting.mpi (over the apt's Open MPI); mypy:
# the type check of the examples and tests; build, auditwheel and patchelf: the binary wheel (make
# wheel). Their versions: python/constraints.txt.
PIP_PACKAGES=(numpy matplotlib pybind11 scikit-build-core pytest pytest-xdist pandas xarray tqdm mpi4py mypy build
              auditwheel patchelf)

log() { echo "[bootstrap] $*" >&2; }

# Run a command as root: directly when we are root, via sudo otherwise.
as_root() {
  if [[ ${EUID:-$(id -u)} -eq 0 ]]; then
    "$@"
  elif command -v sudo >/dev/null 2>&1; then
    sudo "$@"
  else
    log "need root privileges (or sudo) to run: $*"
    return 1
  fi
}

apt_is_installed() {
  dpkg -s "$1" 2>/dev/null | grep -q '^Status: install ok installed$'
}

APT_UPDATED=0
ensure_apt_packages() {
  local missing=() pkg
  for pkg in "$@"; do
    apt_is_installed "$pkg" || missing+=("$pkg")
  done
  [[ ${#missing[@]} -eq 0 ]] && return 0

  if ! command -v apt-get >/dev/null 2>&1; then
    log "missing packages (${missing[*]}) and apt-get is not available; install them manually"
    return 1
  fi
  log "installing: ${missing[*]}"
  if [[ $APT_UPDATED -eq 0 ]]; then
    as_root apt-get update
    APT_UPDATED=1
  fi
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
}

pip_is_installed() {
  "$VENV/bin/python" -m pip show --quiet "$1" >/dev/null 2>&1
}

# ensure_pip_packages NAME... : pip-install the given Python packages that are not installed yet into the
# virtual environment $VENV (made first if it is not there), pinned by $CONSTRAINTS.
ensure_pip_packages() {
  [[ $# -eq 0 ]] && return 0
  local missing=() pkg
  if [[ ! -x "$VENV/bin/python" ]]; then
    log "creating the virtual environment $VENV"
    python3 -m venv "$VENV"
  fi
  for pkg in "$@"; do
    pip_is_installed "$pkg" || missing+=("$pkg")
  done
  [[ ${#missing[@]} -eq 0 ]] && return 0
  log "pip installing into $VENV: ${missing[*]}"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -c "$CONSTRAINTS" "${missing[@]}"
}

main() {
  if ! command -v dpkg >/dev/null 2>&1; then
    log "dpkg not found (not a Debian-based system?); skipping apt checks"
  else
    ensure_apt_packages "${APT_PACKAGES[@]}" "$@"  # extra packages a target needs (make fuzz: clang)
  fi
  ensure_pip_packages ${PIP_PACKAGES[@]+"${PIP_PACKAGES[@]}"}
}

main "$@"
