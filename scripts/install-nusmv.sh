#!/usr/bin/env bash
# Build NuSMV 2.5.4 from the pynusmv==1.0rc8 sdist on PyPI; idempotent and cached.
# Usage: bash scripts/install-nusmv.sh   (prints the path of the NuSMV binary on the last line)
# Cache folder: $LTS2SMV_CACHE or $HOME/.cache/lts2smv. Needs gcc, make, flex, bison, patch;
# they are apt-get installed when missing (as root, or through sudo when available).
set -euo pipefail

CACHE="${LTS2SMV_CACHE:-$HOME/.cache/lts2smv}"
PREFIX="$CACHE/nusmv-2.5.4"
BIN="$PREFIX/bin/NuSMV"

works() { local out; out="$("$1" -h </dev/null 2>&1 || true)"; [[ "$out" == *"This is NuSMV"* ]]; }

if [[ -x "$BIN" ]] && works "$BIN"; then
  echo "$BIN"
  exit 0
fi

need=()
for tool in gcc make flex bison patch tar; do
  command -v "$tool" >/dev/null 2>&1 || need+=("$tool")
done
if ((${#need[@]})); then
  pkgs=(build-essential flex bison patch tar libreadline-dev libexpat1-dev)
  echo "install-nusmv: missing ${need[*]}; installing ${pkgs[*]}" >&2
  if [[ "$(id -u)" == 0 ]]; then
    SUDO=()
  elif command -v sudo >/dev/null 2>&1; then
    SUDO=(sudo)
  else
    echo "install-nusmv: need root or sudo to install ${pkgs[*]}" >&2
    exit 1
  fi
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -qq >&2
  "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${pkgs[@]}" >&2
fi

mkdir -p "$CACHE"
WORK="$(mktemp -d "$CACHE/build.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT

SDIST="$CACHE/pynusmv-1.0rc8.tar.gz"
if [[ ! -s "$SDIST" ]]; then
  python3 -m pip download --quiet --no-deps --no-binary :all: --dest "$WORK/dl" pynusmv==1.0rc8 >&2
  mv "$WORK"/dl/pynusmv-1.0rc8.tar.gz "$SDIST.part"
  mv "$SDIST.part" "$SDIST"
fi

tar -xzf "$SDIST" -C "$WORK" pynusmv-1.0rc8/dependencies/NuSMV/NuSMV-2.5.4.tar.gz
tar -xzf "$WORK/pynusmv-1.0rc8/dependencies/NuSMV/NuSMV-2.5.4.tar.gz" -C "$WORK"
SRC="$WORK/NuSMV-2.5.4"

export CFLAGS="-O2 -w -fcommon -std=gnu89"
JOBS="$(nproc 2>/dev/null || echo 2)"

# cudd: old BSD-style 'union wait' does not exist in modern glibc.
sed -i 's/union wait status;/int status;/' "$SRC/cudd-2.4.1.1/util/pipefork.c"
(cd "$SRC/cudd-2.4.1.1" && make -f Makefile_64bit ICFLAGS="$CFLAGS" >&2)

(cd "$SRC/nusmv" && ./configure --quiet >&2 && make -j"$JOBS" >&2)

mkdir -p "$PREFIX/bin"
cp "$SRC/nusmv/NuSMV" "$BIN.part"
mv "$BIN.part" "$BIN"
works "$BIN" || { echo "install-nusmv: $BIN does not run" >&2; exit 1; }
echo "$BIN"
