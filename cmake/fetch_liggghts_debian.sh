#!/usr/bin/env bash
# Downloads the LIGGGHTS-PUBLIC 3.8.0 original tarball from Debian's `liggghts` source package
# into the folder $1 and prints the tarball's path. Needs root (it adds a deb-src entry).
# apt-get exits non-zero here because Debian's debian.tar.xz is missing (404): we do not trust
# its exit status, we check that the orig tarball arrived; the checksum is verified by CMake.
set -u
dest=${1:?usage: fetch_liggghts_debian.sh DEST_DIR}
tarball=liggghts_3.8.0+repack1.orig.tar.xz
mkdir -p "$dest" && cd "$dest" || exit 1
if [ -s "$tarball" ]; then echo "$dest/$tarball"; exit 0; fi
if ! command -v apt-get >/dev/null; then
  echo "ERROR: apt-get not found: give the LIGGGHTS 3.8.0 source with -DLIGGGHTS_SOURCE=<tarball or folder>" >&2; exit 1
fi
src_list=/etc/apt/sources.list.d/liggghts-sinter-src.sources
if ! grep -rqs '^Types:.*deb-src' /etc/apt/sources.list.d/ /etc/apt/sources.list 2>/dev/null; then
  if [ ! -f /etc/apt/sources.list.d/debian.sources ]; then
    echo "ERROR: no /etc/apt/sources.list.d/debian.sources to derive a deb-src entry from; use -DLIGGGHTS_SOURCE" >&2; exit 1
  fi
  # first stanza of the machine's own Debian entry, as deb-src
  sed -e '/^$/q' /etc/apt/sources.list.d/debian.sources | sed 's/^Types:.*/Types: deb-src/' > "$src_list"
  apt-get update -qq >&2 || true
fi
apt-get source --download-only liggghts >&2 || true
if [ ! -s "$tarball" ]; then
  apt-get update -qq >&2 || true
  apt-get source --download-only liggghts >&2 || true
fi
if [ ! -s "$tarball" ]; then
  echo "ERROR: could not download $tarball from Debian's liggghts source package; use -DLIGGGHTS_SOURCE=<tarball or folder>" >&2; exit 1
fi
echo "$dest/$tarball"
