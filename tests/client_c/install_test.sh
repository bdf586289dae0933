#!/bin/sh
# install_test.sh CMAKE PKG_CONFIG BUILD_DIR WORK_DIR CONSUMER_DIR CC
#
# Installs component smoke_client_c of BUILD_DIR into WORK_DIR/prefix (cmake --install), checks
# the files, then builds and runs CONSUMER_DIR/consumer.c against it twice: with
# `pkg-config --cflags --libs smoke_client`, and as a CMake project with
# find_package(smoke_client) and smoke_client::smoke_client.
set -eu
cmake=$1 pkg_config=$2 build=$3 work=$4 consumer=$5 cc=$6
prefix=$work/prefix

rm -rf "$work"
mkdir -p "$work"
"$cmake" --install "$build" --component smoke_client_c --prefix "$prefix" > "$work/install.log"

test -f "$prefix/include/smoke_client.h"
pc=$(find "$prefix" -name smoke_client.pc)
libdir=$(dirname "$(dirname "$pc")")
test -f "$libdir/cmake/smoke_client/smoke_client-config.cmake"
test -f "$libdir/cmake/smoke_client/smoke_client-config-version.cmake"
test -L "$libdir/libsmoke_client.so"
soname=$(ls "$libdir" | grep '^libsmoke_client\.so\.[0-9]*$')
echo "installed: $prefix/include/smoke_client.h, $libdir/$soname, $pc"

# pkg-config, from a prefix it was not configured for (the .pc finds its own prefix).
export PKG_CONFIG_PATH="$libdir/pkgconfig"
flags=$("$pkg_config" --cflags --libs smoke_client)
echo "pkg-config: $flags"
"$cc" -std=c99 -Wall -Wextra -Wpedantic -Werror "$consumer/consumer.c" $flags -o "$work/consumer-pc"
LD_LIBRARY_PATH="$libdir" "$work/consumer-pc" | tee "$work/consumer-pc.out"
grep -q '^consumer: smoke_client [0-9]*\.[0-9]*\.[0-9]*, errors work$' "$work/consumer-pc.out"

# find_package(smoke_client) in a CMake project of its own.
"$cmake" -S "$consumer" -B "$work/consumer-cmake" -DCMAKE_C_COMPILER="$cc" \
  -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer-cmake.log"
"$cmake" --build "$work/consumer-cmake" >> "$work/consumer-cmake.log"
"$work/consumer-cmake/consumer" | tee "$work/consumer-cmake.out"
grep -q '^consumer: smoke_client [0-9]*\.[0-9]*\.[0-9]*, errors work$' "$work/consumer-cmake.out"
echo "install test passed"
