#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Counts the instructions a program executes, on x86-64 and on ARM: the proxy for speed on
# the board (a qemu-user run says nothing about ARM wall-clock time; the count does).
#
# Usage: scripts/count-insns.sh [--arch aarch64|armhf] [--per N] [--host-build DIR]
#                               [--arm-build DIR] PROGRAM [ARGS...]
#   PROGRAM   cuboid, fp_probe, or a path inside the build trees (tests/core/core_tests)
#   --per N   also print count / N (e.g. N = frames processed, for instructions per frame)
#   build dirs default to build/host-release and build/<arch>-release (scripts/test-arm.sh
#   makes both; this script builds PROGRAM's target in them if the dirs exist).
# Example: scripts/count-insns.sh --per 10 cuboid bench fixtures/sample --iterations 10
#
# Counters (docs/ARM.md has the numbers and their caveats):
#   x86-64   valgrind --tool=callgrind: "Collected" = instructions executed (Ir).
#   x86-64   the same qemu plugin as below, under qemu-x86_64: cross-checks the plugin
#            against callgrind on the same binary.
#   ARM      a TCG plugin that adds each translated block's instruction count every time
#            the block executes (inline add, no callback per instruction). Debian's
#            qemu-user 7.2 is built with plugin support but ships no plugins (no
#            libinsn.so), so this script compiles its own from the source below against
#            plugin API version 1 (QEMU 4.2 to 8.1; include/qemu/qemu-plugin.h).
# Both count the whole process, including ld.so and libc start-up (~100k-200k
# instructions): use --per over many frames, or subtract a run with fewer frames.
set -euo pipefail
cd "$(dirname "$0")/.."

arch=aarch64
per=""
host_dir=build/host-release
arm_dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --arch) arch=${2:?}; shift ;;
    --per) per=${2:?}; shift ;;
    --host-build) host_dir=${2:?}; shift ;;
    --arm-build) arm_dir=${2:?}; shift ;;
    -h|--help) sed -n '3,24p' "$0"; exit 0 ;;
    --) shift; break ;;
    -*) echo "count-insns: unknown option '$1'" >&2; exit 2 ;;
    *) break ;;
  esac
  shift
done
[ $# -ge 1 ] || { sed -n '6,9p' "$0" >&2; exit 2; }
case "$arch" in
  aarch64) triple=aarch64-linux-gnu; qemu="qemu-aarch64" ;;
  armhf) triple=arm-linux-gnueabihf; qemu="qemu-arm" ;;
  *) echo "count-insns: --arch must be aarch64 or armhf" >&2; exit 2 ;;
esac
[ -n "$arm_dir" ] || arm_dir=build/$arch-release
prog=$1
shift
case "$prog" in
  cuboid) rel=src/app/cuboid; target=cuboid ;;
  fp_probe) rel=tests/arm/fp_probe; target=fp_probe ;;
  *) rel=$prog; target=$(basename "$prog") ;;
esac
bash scripts/setup-deps.sh insns

# 1. The plugin: built once into build/count-insns/ with the host C compiler.
work=build/count-insns
mkdir -p "$work"
plugin=$work/libcuboid_insn.so
if [ ! -f "$plugin" ] || [ "$0" -nt "$plugin" ]; then
  cat >"$work/cuboid_insn.c" <<'PLUGIN'
/* SPDX-License-Identifier: MIT */
/* Executed-instruction counter for qemu-user (TCG plugin API version 1). Declarations are
 * written from the documented API (include/qemu/qemu-plugin.h, QEMU 4.2-8.1) so no QEMU
 * headers are needed. Single-threaded guests only: the inline add is not atomic. */
#include <inttypes.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

typedef uint64_t qemu_plugin_id_t;
struct qemu_plugin_tb;
enum qemu_plugin_op { QEMU_PLUGIN_INLINE_ADD_U64 };
typedef void (*tb_trans_cb)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);
typedef void (*udata_cb)(qemu_plugin_id_t id, void *userdata);
void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, tb_trans_cb cb);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
void qemu_plugin_register_vcpu_tb_exec_inline(struct qemu_plugin_tb *tb, enum qemu_plugin_op op,
                                              void *ptr, uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, udata_cb cb, void *userdata);
void qemu_plugin_outs(const char *string);

__attribute__((visibility("default"))) int qemu_plugin_version = 1;
static uint64_t executed;

/* 1. At translation: every execution of this block adds its instruction count. */
static void onTranslate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &executed,
                                           (uint64_t)qemu_plugin_tb_n_insns(tb));
}

/* 2. At exit: one parseable line on qemu's log (stderr). */
static void onExit(qemu_plugin_id_t id, void *userdata) {
  char line[64];
  (void)id;
  (void)userdata;
  snprintf(line, sizeof line, "cuboid-insn: %" PRIu64 "\n", executed);
  qemu_plugin_outs(line);
}

__attribute__((visibility("default"))) int qemu_plugin_install(qemu_plugin_id_t id, const void *info,
                                                               int argc, char **argv) {
  (void)info;
  (void)argc;
  (void)argv;
  qemu_plugin_register_vcpu_tb_trans_cb(id, onTranslate);
  qemu_plugin_register_atexit_cb(id, onExit, NULL);
  return 0;
}
PLUGIN
  cc -shared -fPIC -O2 -Wall -Wextra -Werror -o "$plugin" "$work/cuboid_insn.c"
fi

# 2. Make sure the program is built in both trees (when they exist).
for d in "$host_dir" "$arm_dir"; do
  [ -f "$d/CMakeCache.txt" ] || { echo "count-insns: no build in $d (run scripts/test-arm.sh first)" >&2; exit 1; }
  cmake --build "$d" -j2 --target "$target" >/dev/null
done

count_callgrind() {  # binary args... -> instructions
  valgrind --tool=callgrind --callgrind-out-file=/dev/null "$@" 2>"$work/callgrind.log" >/dev/null || true
  sed -nE 's/^==[0-9]+== Collected : ([0-9]+)$/\1/p' "$work/callgrind.log"
}
count_qemu() {  # qemu-binary sysroot binary args... -> instructions
  local q=$1 root=$2
  shift 2
  "$q" -L "$root" -plugin "$plugin" -d plugin -D "$work/qemu.log" "$@" >/dev/null 2>&1 || true
  sed -nE 's/^cuboid-insn: ([0-9]+)$/\1/p' "$work/qemu.log"
}
report() {  # label count
  local c=${2:-}
  [ -n "$c" ] || { echo "count-insns: $1: no count (see $work/*.log)" >&2; exit 1; }
  if [ -n "$per" ]; then
    printf '%-34s %14s instructions  %12s per unit (/%s)\n' "$1" "$c" "$((c / per))" "$per"
  else
    printf '%-34s %14s instructions\n' "$1" "$c"
  fi
}

# 3. Count. stdout of the program is discarded; its exit status is not checked here.
echo "count-insns: $prog $*"
x86=$(count_callgrind "$host_dir/$rel" "$@")
report "x86-64 (callgrind)" "$x86"
x86q=$(count_qemu qemu-x86_64 / "$host_dir/$rel" "$@")
report "x86-64 (qemu plugin, cross-check)" "$x86q"
armc=$(count_qemu "$qemu" "/usr/$triple" "$arm_dir/$rel" "$@")
report "$arch (qemu plugin)" "$armc"
awk -v a="$armc" -v x="$x86" 'BEGIN { printf "ratio %s/x86-64: %.3f\n", "'"$arch"'", a / x }'
