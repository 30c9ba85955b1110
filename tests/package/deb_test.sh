#!/usr/bin/env bash
# The Debian package of this build (docs/install.md), made and inspected without installing it:
# `cpack -G DEB` into SCRATCH, then dpkg-deb's fields and file list against what a user of the
# program, of the CMake package and of pkg-config needs. Installing it (root, changes the
# machine) is tests/package/deb_install_check.sh, run by hand.
# Usage: deb_test.sh BUILD_DIR SCRATCH VERSION. Exits 77 (skipped) without dpkg-deb or
# dpkg-shlibdeps (CPACK_DEBIAN_PACKAGE_SHLIBDEPS needs it; Debian: dpkg-dev).
set -euo pipefail
build=$1 scratch=$2 version=$3
# lib, or lib/x86_64-linux-gnu where the build was configured with the prefix /usr
libdir=usr/$(sed -n 's/^CMAKE_INSTALL_LIBDIR:[A-Z]*=//p' "$build/CMakeCache.txt")
for tool in dpkg-deb dpkg-shlibdeps; do
  command -v "$tool" >/dev/null || { echo "skipped: $tool not found"; exit 77; }
done
rm -rf "$scratch"
mkdir -p "$scratch"
# -B: CPack's staging folder and the package go to the scratch folder, not the build folder.
(cd "$build" && cpack -G DEB -B "$scratch" >"$scratch/cpack.log" 2>&1) || {
  cat "$scratch/cpack.log"
  exit 1
}
arch=$(dpkg --print-architecture)
deb=$scratch/synmov_${version}_${arch}.deb
[[ -f $deb ]] || { echo "FAIL: $deb not made"; ls "$scratch"; exit 1; }

fail=0
field() { dpkg-deb -f "$deb" "$1"; }
expect_field() {  # NAME VALUE
  local got
  got=$(field "$1")
  [[ $got == "$2" ]] || { echo "FAIL: $1 is '$got', expected '$2'"; fail=1; }
}
expect_field Package synmov
expect_field Version "$version"
expect_field Architecture "$arch"
[[ -n $(field Maintainer) ]] || { echo "FAIL: no Maintainer"; fail=1; }
[[ -n $(field Description) ]] || { echo "FAIL: no Description"; fail=1; }

# Depends: what dpkg-shlibdeps found in the program (libc6, libstdc++6, OpenImageIO's, ...)
# and the -dev packages a consumer of the static archives needs (cmake/SynmovInstall.cmake).
depends=$(field Depends)
echo "Depends: $depends"
want=(libc6 libstdc++6 libssl3 libopenimageio2.4 libglm-dev nlohmann-json3-dev
  libopenimageio-dev libssl-dev pkg-config)
files=$(dpkg-deb -c "$deb" | awk '{print $6}')
if grep -qxF "./$libdir/libsynmov_rays.a" <<<"$files"; then
  want+=(libembree3-3 libembree-dev)
fi
if grep -qxF "./$libdir/libsynmov_gl_backend.a" <<<"$files"; then
  want+=(libosmesa6 libosmesa6-dev)
fi
if grep -qxF "./$libdir/libsynmov_serve.a" <<<"$files"; then
  want+=(libgrpc++-dev libprotobuf-dev)
fi
# a Depends entry is "name", "name (>= v)" or alternatives "a | b": the names, one a line
names=$(tr ',|' '\n' <<<"$depends" | awk '{print $1}')
for p in "${want[@]}"; do
  grep -qxF "$p" <<<"$names" || { echo "FAIL: Depends lacks $p"; fail=1; }
done

for f in ./usr/bin/synmov ./usr/include/synmov/lib.h ./usr/include/synmov/world.h \
  ./usr/include/synmov/base/error.h ./usr/include/synmov/render/image_io.h \
  ./$libdir/libsynmov_base.a ./$libdir/libsynmov_world.a ./$libdir/libsynmov_raster.a \
  ./$libdir/cmake/synmov/synmovConfig.cmake ./$libdir/cmake/synmov/synmovConfigVersion.cmake \
  ./$libdir/cmake/synmov/synmovTargets.cmake ./$libdir/pkgconfig/synmov.pc \
  ./usr/share/doc/synmov/install.md; do
  grep -qxF "$f" <<<"$files" || { echo "FAIL: the package lacks $f"; fail=1; }
done
# Nothing outside /usr, and no file of the build or source tree named inside the package files.
if grep -vE '^\./(usr/.*)?$' <<<"$files"; then
  echo "FAIL: files outside /usr"
  fail=1
fi
mkdir -p "$scratch/x"
dpkg-deb -x "$deb" "$scratch/x"
if grep -rlF -e "$build" -e "$scratch" "$scratch/x/$libdir/cmake" "$scratch/x/$libdir/pkgconfig"; then
  echo "FAIL: the package files name the build folder"
  fail=1
fi
[[ $fail == 0 ]] || exit 1
echo "== $deb: $(du -h "$deb" | cut -f1), $(wc -l <<<"$files") entries, fields and files as expected"
