#!/usr/bin/env bash
# Boots the HIL virtual machine (Debian's kernel under qemu TCG, busybox initramfs) with a test
# script and the host programs it needs, and returns the test's exit status.
#
# Usage: tools/hil/run-vm.sh --assets DIR --work DIR --test SCRIPT [--bin PROGRAM]...
#          [--file SOURCE=DEST]... [--env NAME=VALUE]... [--timeout SECONDS] [--vivid-args ARGS] [--gpio-lines NAMES]
#   --bin      a host executable, copied to /hil/bin with the shared libraries ldd names
#   --file     a file or folder copied to DEST inside the machine
#   --env      NAME=VALUE set in the test script's environment
#   --timeout  seconds the test may run inside the machine (default 120); the whole boot is
#              bounded by that plus a margin, after which qemu is killed
# Exit status: the test's status; 77 when the machine cannot start here (no qemu, no assets,
# the kernel never reached /init), with the reason printed; 1 when the machine hung or its
# set-up failed after boot.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
assets="" work="" test_script="" timeout_s=120 vivid_args="" gpio_lines=""
bins=() files=() envs=()
while [ $# -gt 0 ]; do
  case "$1" in
    --assets) assets="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --test) test_script="$2"; shift 2 ;;
    --bin) bins+=("$2"); shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --env) envs+=("$2"); shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --vivid-args) vivid_args="$2"; shift 2 ;;
    --gpio-lines) gpio_lines="$2"; shift 2 ;;
    *) echo "run-vm: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -n "${assets}" ] && [ -n "${work}" ] && [ -n "${test_script}" ] ||
  { echo "run-vm: --assets, --work and --test are required" >&2; exit 2; }

skip() { echo "run-vm: SKIP: $*" >&2; exit 77; }
fail() { echo "run-vm: FAIL: $*" >&2; exit 1; }

qemu="$(command -v qemu-system-x86_64 || true)"
[ -n "${qemu}" ] || skip "qemu-system-x86_64 is not installed (package qemu-system-x86)"
[ -f "${assets}/ready" ] || skip "the VM assets in ${assets} are not prepared (tools/hil/prepare-assets.sh)"
[ -f "${test_script}" ] || fail "no test script ${test_script}"

# --- The test's archive: /init, the test, its programs with their libraries, its files. ---
rm -rf "${work}"
mkdir -p "${work}/root/hil/bin"
root="${work}/root"
install -m 0755 "${here}/init.sh" "${root}/init"
install -m 0755 "${test_script}" "${root}/hil/test.sh"
echo "${timeout_s}" >"${root}/hil/timeout"
[ -n "${vivid_args}" ] && echo "${vivid_args}" >"${root}/hil/vivid.args"
[ -n "${gpio_lines}" ] && echo "${gpio_lines}" >"${root}/hil/gpio-lines"
: >"${root}/hil/test.env"
for e in "${envs[@]}"; do
  printf '%s=%q\n' "${e%%=*}" "${e#*=}" >>"${root}/hil/test.env"
done
copy_with_parents() {
  local src="$1"
  mkdir -p "${root}$(dirname "${src}")"
  cp -L "${src}" "${root}${src}"
}
for b in "${bins[@]}"; do
  [ -x "${b}" ] || fail "no executable ${b}"
  cp -L "${b}" "${root}/hil/bin/"
  # Each shared library by the path ldd resolved, and the dynamic loader.
  while read -r lib; do
    [ -n "${lib}" ] && [ ! -e "${root}${lib}" ] && copy_with_parents "${lib}"
  done < <(ldd "${b}" 2>/dev/null | awk '/=> \// {print $3} /^\t\/[^ ]+ \(/ {print $1}')
done
for f in "${files[@]}"; do
  src="${f%%=*}"
  dest="${f#*=}"
  [ -e "${src}" ] || fail "no file ${src}"
  mkdir -p "${root}$(dirname "${dest}")"
  cp -rL "${src}" "${root}${dest}"
done
if compgen -G "${root}/lib/x86_64-linux-gnu/*" >/dev/null; then
  mkdir -p "${root}/lib64"
  [ -e "${root}/lib64/ld-linux-x86-64.so.2" ] ||
    cp -L /lib64/ld-linux-x86-64.so.2 "${root}/lib64/"
fi
(cd "${root}" && find . -print0 | LC_ALL=C sort -z | cpio --null -o -H newc --quiet) |
  gzip -1 >"${work}/test.cpio.gz"
# The kernel unpacks concatenated archives in order; later files replace earlier ones.
cat "${assets}/base.cpio.gz" "${work}/test.cpio.gz" >"${work}/initrd.img"

# --- Boot. TCG only: KVM is not used on these machines. ---
log="${work}/console.log"
limit=$((timeout_s + 90))
echo "run-vm: booting $(cut -d' ' -f1 "${assets}/ready") (limit ${limit} s), console in ${log}"
set +e
timeout --kill-after=10 "${limit}" "${qemu}" -accel tcg -cpu max -m 768 -smp 1 \
  -nodefaults -no-reboot -display none -serial stdio -monitor none -nic none \
  -kernel "${assets}/vmlinuz" -initrd "${work}/initrd.img" \
  -append "console=ttyS0 panic=-1 loglevel=4 quiet no_timer_check" </dev/null 2>&1 |
  tee "${log}" | sed -u 's/\r$//'
qemu_status="${PIPESTATUS[0]}"
set -e

result="$(sed -n 's/\r$//; s/^HIL-RESULT status=\([0-9]*\)$/\1/p' "${log}" | tail -1)"
if [ -n "${result}" ]; then
  case "${result}" in
    90 | 91 | 92) fail "the machine's set-up failed (status ${result}; see the console above)" ;;
  esac
  exit "${result}"
fi
if ! grep -q '^hil-vm: init start' "${log}"; then
  if [ "${qemu_status}" -eq 124 ] || [ "${qemu_status}" -eq 137 ]; then
    skip "the kernel did not reach /init within ${limit} s (qemu killed)"
  fi
  skip "the machine did not start (qemu exit ${qemu_status}; console in ${log})"
fi
if [ "${qemu_status}" -eq 124 ] || [ "${qemu_status}" -eq 137 ]; then
  fail "the machine hung: no result within ${limit} s (qemu killed)"
fi
fail "the machine stopped without a result (qemu exit ${qemu_status})"
