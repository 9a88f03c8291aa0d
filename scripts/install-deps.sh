#!/usr/bin/env bash
# Installs the Debian 12 packages footfall needs to build, test, run the demo and benchmark.
# Idempotent: runs apt-get (and apt-get update) only when something is missing.
#
#   scripts/install-deps.sh               install what is missing
#   scripts/install-deps.sh --check       list what is missing; exit 1 if anything is
#   scripts/install-deps.sh --with-peers  also the peers used only by benchmarks (Open3D, PCL)
set -euo pipefail

# Toolchain and test tools.
packages=(g++ cmake ninja-build ccache pkg-config make libgtest-dev libgmock-dev libbenchmark-dev)
# core
packages+=(libeigen3-dev libopencv-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libfmt-dev libspdlog-dev)
# planning (oracle backends: Bonmin with Ipopt, CBC)
packages+=(coinor-libbonmin-dev coinor-libcbc-dev)
# Packages needed by later modules are appended here, one line per module, with a comment.

# report: cairo (figures), chromium (report.html test), node + npm (viewer bundle; Debian's unless already on PATH)
packages+=(libcairo2-dev chromium); command -v node >/dev/null || packages+=(nodejs); command -v npm >/dev/null || packages+=(npm)
# sim
packages+=(libembree-dev)

peer_packages=(libopen3d-dev libpcl-dev libopencv-contrib-dev)

check_only=0
with_peers=0
for arg in "$@"; do
  case "$arg" in
    --check) check_only=1 ;;
    --with-peers) with_peers=1 ;;
    -h|--help) sed -n '2,8p' "$0"; exit 0 ;;
    *) echo "install-deps.sh: unknown option '$arg' (see --help)" >&2; exit 2 ;;
  esac
done
((with_peers)) && packages+=("${peer_packages[@]}")

missing=()
for pkg in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done

if ((check_only)); then
  if ((${#missing[@]})); then
    echo "missing packages: ${missing[*]}"
    exit 1
  fi
  echo "all ${#packages[@]} packages are installed"
  exit 0
fi

if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
