#!/usr/bin/env bash
# LAMMPS for the granular cross-check (sim/lammps/): Debian's lammps + liblammps-dev, plus the
# fmt 7 headers that liblammps-dev's headers include but do not ship (DESIGN pitfall: LAMMPS was
# built with its bundled fmt, namespace fmt::v7_lmp). Those headers are taken from Debian's own
# lammps source package of the installed version (src/fmt/) into a cache outside the repo; no
# LAMMPS code is committed.
#   ci/setup.d/lammps.sh          install what is missing (root or sudo; apt only)
#   ci/setup.d/lammps.sh --check  exit 0 if complete, 1 otherwise (installs nothing)
# Idempotent and non-interactive. If the install fails (e.g. no network) it warns and exits 0:
# the build then leaves the LAMMPS method out (GRANVAL_LAMMPS=AUTO) and the rest of CI runs.
# Cache location: $GRANVAL_LAMMPS_FMT_DIR (default /opt/granval-lammps-src); CMake looks there.
set -euo pipefail
cache=${GRANVAL_LAMMPS_FMT_DIR:-/opt/granval-lammps-src}
pkgs=(lammps liblammps-dev)

installed_version() { dpkg-query -W -f='${Version}' liblammps-dev 2>/dev/null || true; }

complete() {
  local p
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || return 1
  done
  [[ -f "$cache/include/fmt/format.h" && -f "$cache/VERSION" ]] || return 1
  [[ "$(cat "$cache/VERSION")" == "$(installed_version)" ]] || return 1
}

if [[ "${1:-}" == "--check" ]]; then
  complete && exit 0
  echo "ci/setup.d/lammps.sh: LAMMPS packages or its fmt headers ($cache) missing" >&2
  exit 1
fi
complete && { echo "ci/setup.d/lammps.sh: LAMMPS present ($(installed_version))" >&2; exit 0; }

sudo=""
[[ $(id -u) -eq 0 ]] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive

install() {
  local missing=() p
  for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
  done
  if ((${#missing[@]} > 0)); then
    echo "ci/setup.d/lammps.sh: installing ${missing[*]}" >&2
    $sudo apt-get update -q || return 1
    $sudo apt-get install -y -q --no-install-recommends "${missing[@]}" || return 1
  fi

  # The fmt headers: the source package of exactly the installed version, through a temporary
  # deb-src list that touches none of the machine's apt configuration.
  local ver tmp uri suite
  ver=$(installed_version)
  ver=${ver%%+b*}  # binNMU suffix: the source version has none
  tmp=$(mktemp -d)
  trap 'rm -rf "$tmp"' RETURN
  chmod 755 "$tmp"  # apt downloads as user _apt
  # The mirror the machine already uses (deb822 "URIs:" or one-line "deb" entries).
  uri=$(cat /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources \
          2>/dev/null | sed -nE 's/^(URIs:|deb)[[:space:]]+(\[[^]]*\][[:space:]]+)?([^ ]+).*/\3/p' \
          | grep -v security | head -n1 || true)
  uri=${uri:-http://deb.debian.org/debian}
  suite=$(. /etc/os-release && echo "${VERSION_CODENAME:-bookworm}")
  mkdir -p "$tmp/lists/partial" "$tmp/parts"
  echo "deb-src [signed-by=/usr/share/keyrings/debian-archive-keyring.gpg] $uri $suite main" \
    >"$tmp/src.list"
  local opts=(-o "Dir::Etc::SourceList=$tmp/src.list" -o "Dir::Etc::SourceParts=$tmp/parts"
              -o "Dir::State::Lists=$tmp/lists" -o "APT::Get::List-Cleanup=0"
              -o "APT::Sandbox::User=root")
  $sudo apt-get "${opts[@]}" update -q || return 1
  (cd "$tmp" && $sudo apt-get "${opts[@]}" source --download-only -q "lammps=$ver") || return 1
  local tarball
  tarball=$(ls "$tmp"/lammps_*.orig.tar.* | head -n1)
  tar -C "$tmp" -xf "$tarball" --wildcards '*/src/fmt/*' || return 1
  local fmtdir
  fmtdir=$(find "$tmp" -type d -path '*/src/fmt' | head -n1)
  [[ -n "$fmtdir" && -f "$fmtdir/format.h" ]] || return 1
  $sudo rm -rf "$cache"
  $sudo mkdir -p "$cache/include/fmt"
  $sudo cp "$fmtdir"/*.h "$cache/include/fmt/"
  installed_version | $sudo tee "$cache/VERSION" >/dev/null
  echo "ci/setup.d/lammps.sh: fmt headers of lammps $ver in $cache/include" >&2
}

if ! install; then
  echo "ci/setup.d/lammps.sh: WARNING: LAMMPS could not be installed; the lammps method will" \
       "not be built (GRANVAL_LAMMPS=AUTO)" >&2
fi
exit 0
