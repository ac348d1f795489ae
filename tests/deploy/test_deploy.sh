#!/usr/bin/env bash
# The install rules, the systemd unit and the Debian packages of tools/deploy, checked from a
# built tree: install into a scratch root as the package does (prefix /usr under DESTDIR), run
# the installed firmware, verify the unit, build the .debs with CPack and read them back.
# Usage: test_deploy.sh BUILD_DIR CMAKE CPACK. Exit 0 when every part that can run here passed
# (a part that cannot run says SKIPPED and why), 1 at the first failure.
set -euo pipefail

build="$1"
cmake="$2"
cpack="$3"

fail() {
  echo "FAIL: $*" >&2
  exit 1
}
skip() { echo "SKIPPED: $*"; }

tmp="$(mktemp -d "${TMPDIR:-/tmp}/marvel-deploy.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

version="$(sed -n 's/^CMAKE_PROJECT_VERSION:[A-Z]*=//p' "$build/CMakeCache.txt")"
[ -n "$version" ] || fail "no CMAKE_PROJECT_VERSION in $build/CMakeCache.txt"

# The files the firmware package must hold, relative to the root, and what the tools add.
firmware_files=(
  usr/bin/marvel
  usr/bin/marvel-console
  usr/share/marvel/boards/host-sim/board.toml
  usr/share/marvel/boards/can-robot/board.toml
  usr/share/marvel/boards/can-robot-turning/board.toml
  usr/share/marvel/boards/gpio-robot/board.toml
  usr/share/doc/marvel/deploy.md
  usr/share/doc/marvel/console.md
  usr/share/doc/marvel/boards.md
  usr/lib/systemd/system/marvel.service
  usr/lib/udev/rules.d/60-marvel-gpio.rules
)
tools_files=(
  usr/bin/marvel-stereo
  usr/bin/marvel-render
  usr/bin/marvel-eval
  usr/share/marvel/scenes/room914.toml
)
robot_boards=(can-robot can-robot-turning gpio-robot)

echo "== install: DESTDIR=<tmp>/root cmake --install --prefix /usr"
root="$tmp/root"
if ! DESTDIR="$root" "$cmake" --install "$build" --prefix /usr >"$tmp/install.log" 2>&1; then
  cat "$tmp/install.log" >&2
  fail "cmake --install failed"
fi
for f in "${firmware_files[@]}" "${tools_files[@]}"; do
  [ -f "$root/$f" ] || fail "not installed: /$f"
done
for f in usr/bin/marvel usr/bin/marvel-console usr/bin/marvel-stereo usr/bin/marvel-render \
  usr/bin/marvel-eval; do
  [ -x "$root/$f" ] || fail "not executable: /$f"
done
# Nothing of the tests, the benchmarks or the HIL bench, and nothing outside /usr.
find "$root" -type f -printf '%P\n' | sort >"$tmp/installed.txt"
if grep -E '(^|/)(test_|bench_)|marvel-guarded|isotp-client|sim-can-nodes|hil-bench|world_demo' \
  "$tmp/installed.txt"; then
  fail "installed, but tests, benchmarks and HIL bench programs and boards must not be"
fi
if grep -v '^usr/' "$tmp/installed.txt"; then
  fail "installed outside /usr"
fi
echo "   $(wc -l <"$tmp/installed.txt") files installed"

echo "== the installed programs run"
marvel="$root/usr/bin/marvel"
got="$("$marvel" --version)" || fail "installed marvel --version exited $?"
[ "$got" = "marvel $version" ] || fail "marvel --version said '$got', expected 'marvel $version'"
for p in marvel marvel-console marvel-stereo marvel-render marvel-eval; do
  if ldd "$root/usr/bin/$p" | grep -q 'not found'; then
    fail "$p: a library is missing: $(ldd "$root/usr/bin/$p" | grep 'not found')"
  fi
  "$root/usr/bin/$p" --help >/dev/null || fail "installed $p --help exited $?"
done
host_sim="$root/usr/share/marvel/boards/host-sim"
"$marvel" --board "$host_sim" --report >"$tmp/report.txt" 2>&1 ||
  fail "marvel --board <installed host-sim> --report exited $?: $(cat "$tmp/report.txt")"
grep -q "^board file  *$host_sim/board.toml$" "$tmp/report.txt" ||
  fail "host-sim report does not name the installed board file"
# Every installed robot board loads, and keeps its models in the unit's StateDirectory.
for b in "${robot_boards[@]}"; do
  "$marvel" --board "$root/usr/share/marvel/boards/$b" --report >"$tmp/report-$b.txt" 2>&1 ||
    fail "installed board $b: marvel --report exited $?: $(cat "$tmp/report-$b.txt")"
  grep -q '^  storage  *file: directory /var/lib/marvel$' "$tmp/report-$b.txt" ||
    fail "installed board $b does not keep its models in /var/lib/marvel (StateDirectory=marvel):
$(grep storage "$tmp/report-$b.txt")"
done
echo "   marvel $version, host-sim and ${robot_boards[*]} boot reports"

echo "== the systemd unit"
unit="$root/usr/lib/systemd/system/marvel.service"
for line in \
  '[Unit]' '[Service]' '[Install]' \
  'After=network.target' \
  'Type=notify' 'NotifyAccess=main' 'WatchdogSec=10s' 'Restart=on-failure' 'RestartSec=2s' \
  'ExecStart=/usr/bin/marvel --board /etc/marvel/board --console' \
  'User=marvel' 'StateDirectory=marvel' 'ProtectSystem=strict' 'ProtectHome=yes' \
  'NoNewPrivileges=yes' 'WantedBy=multi-user.target'; do
  grep -qxF "$line" "$unit" || fail "marvel.service lacks the line '$line'"
done
groups="$(sed -n 's/^SupplementaryGroups=//p' "$unit")"
for g in video dialout gpio; do
  [[ " $groups " == *" $g "* ]] || fail "marvel.service: SupplementaryGroups lacks $g"
done
# Settings that would cut the firmware off its cameras, ttys, GPIO chips or CAN bus.
if grep -nE '^(PrivateDevices=(yes|true)|DeviceAllow=|DevicePolicy=|ProtectClock=(yes|true)|PrivateNetwork=(yes|true)|PrivateUsers=(yes|true))' "$unit"; then
  fail "marvel.service restricts device or network access"
fi
exec_program="$(sed -n 's/^ExecStart=\([^ ]*\).*/\1/p' "$unit")"
[ -x "$root$exec_program" ] || fail "ExecStart names $exec_program, which the install does not hold"
# udev rule: GPIO chips to the group the unit names.
grep -q 'KERNEL=="gpiochip\[0-9\]\*", GROUP="gpio", MODE="0660"' \
  "$root/usr/lib/udev/rules.d/60-marvel-gpio.rules" || fail "the udev rule does not give gpiochips to gpio"

# systemd-analyze verify prints a line for every key it cannot parse and exits 0, so a unit is
# good when it prints nothing. It needs the program ExecStart names: the copy checked names the
# installed one. A trivial unit first shows whether it can run on this machine at all.
if command -v systemd-analyze >/dev/null 2>&1; then
  mkdir -p "$tmp/verify" "$tmp/probe"
  printf '[Unit]\nDescription=probe\n[Service]\nExecStart=/bin/true\n' >"$tmp/probe/marvel-probe.service"
  if probe="$(systemd-analyze verify "$tmp/probe/marvel-probe.service" 2>&1)" && [ -z "$probe" ]; then
    sed "s|^ExecStart=$exec_program |ExecStart=$root$exec_program |" "$unit" >"$tmp/verify/marvel.service"
    out="$(systemd-analyze verify "$tmp/verify/marvel.service" 2>&1)" ||
      fail "systemd-analyze verify failed: $out"
    [ -z "$out" ] || fail "systemd-analyze verify: $out"
    # The same check on a unit with a misspelt key must complain, or it proves nothing.
    sed 's/^WatchdogSec=/WatchdogSecs=/' "$tmp/verify/marvel.service" >"$tmp/probe/marvel.service"
    out="$(systemd-analyze verify "$tmp/probe/marvel.service" 2>&1 || true)"
    [ -n "$out" ] || fail "systemd-analyze verify did not notice a misspelt key"
    echo "   systemd-analyze verify: clean"
  else
    skip "systemd-analyze verify (it cannot run here: ${probe:-exit status})"
  fi
else
  skip "systemd-analyze verify (systemd-analyze not installed); the key lines were checked"
fi

echo "== the Debian packages: cpack -G DEB"
if ! command -v dpkg-deb >/dev/null 2>&1 || ! command -v dpkg >/dev/null 2>&1; then
  skip "the Debian packages (dpkg-deb not installed: tools/setup/install-deps.sh installs it)"
  exit 0
fi
arch="$(dpkg --print-architecture)"
if ! "$cpack" --config "$build/CPackConfig.cmake" -G DEB -B "$tmp/pkg" >"$tmp/cpack.log" 2>&1; then
  cat "$tmp/cpack.log" >&2
  fail "cpack -G DEB failed"
fi
deb="$tmp/pkg/marvel_${version}_${arch}.deb"
tools_deb="$tmp/pkg/marvel-tools_${version}_${arch}.deb"
[ -f "$deb" ] || fail "no $(basename "$deb"); cpack made: $(ls "$tmp/pkg")"
[ -f "$tools_deb" ] || fail "no $(basename "$tools_deb"); cpack made: $(ls "$tmp/pkg")"

dpkg-deb -I "$deb" >"$tmp/info.txt" || fail "dpkg-deb -I $(basename "$deb") failed"
dpkg-deb -f "$deb" >"$tmp/control.txt"
field() { sed -n "s/^$1: //p" "$tmp/control.txt"; }
[ "$(field Package)" = marvel ] || fail "Package: $(field Package)"
[ "$(field Version)" = "$version" ] || fail "Version: $(field Version)"
[ "$(field Architecture)" = "$arch" ] || fail "Architecture: $(field Architecture)"
[ "$(field Maintainer)" = "MARVEL firmware team" ] || fail "Maintainer: $(field Maintainer)"
[ -n "$(field Section)" ] || fail "no Section"
grep -q '^Description: .' "$tmp/control.txt" || fail "no Description"
depends="$(field Depends)"
[[ "$depends" == *adduser* ]] || fail "Depends lacks adduser (the postinst creates the user): $depends"
# Every library the firmware links comes from a package the deb depends on.
dep_names=" $(echo "$depends" | tr ',|' '\n' | sed 's/^ *//; s/[ (].*//' | tr '\n' ' ') "
for lib in $(readelf -d "$root/usr/bin/marvel" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p'); do
  owners="$(dpkg -S "*/$lib" 2>/dev/null | sed 's/: \/.*//; s/, /\n/g' | sed 's/:.*//' | sort -u)" ||
    fail "marvel links $lib, which no Debian package holds"
  found=0
  for p in $owners; do
    if [[ "$dep_names" == *" $p "* ]]; then found=1; fi
  done
  [ "$found" = 1 ] || fail "marvel links $lib (from ${owners//$'\n'/ }), not in Depends: $depends"
done
for script in postinst prerm postrm; do
  grep -qE "^ +[0-9]+ bytes, +[0-9]+ lines +\* +$script " "$tmp/info.txt" ||
    fail "$(basename "$deb") has no executable $script: $(cat "$tmp/info.txt")"
done
dpkg-deb -e "$deb" "$tmp/control"
for script in postinst prerm postrm; do
  sh -n "$tmp/control/$script" || fail "$script is not valid sh"
done
grep -q '/run/systemd/system' "$tmp/control/postinst" ||
  fail "postinst does not ask whether systemd runs before daemon-reload"

# The packaged maintainer scripts run against stand-ins of the commands they call, which log
# their arguments (getent knows the users and groups in $STUB_KNOWN), so nothing on this machine
# changes. PATH keeps /usr/bin for sh's own tools but not sbin, so only stand-ins create users.
stubs="$tmp/stubs"
mkdir -p "$stubs"
for c in adduser addgroup useradd groupadd usermod install systemctl udevadm rmdir; do
  # shellcheck disable=SC2016 # the stand-ins expand their own arguments
  printf '#!/bin/sh\necho "%s $*" >>"$STUB_LOG"\n' "$c" >"$stubs/$c"
done
# shellcheck disable=SC2016
printf '#!/bin/sh\necho "getent $*" >>"$STUB_LOG"\ncase " $STUB_KNOWN " in *" $2 "*) exit 0 ;; esac\nexit 2\n' \
  >"$stubs/getent"
chmod +x "$stubs"/*
run_script() { # run_script LOG KNOWN SCRIPT ARGS...
  local log="$1" known="$2" script="$3"
  shift 3
  : >"$log"
  STUB_LOG="$log" STUB_KNOWN="$known" PATH="$stubs:/usr/bin:/bin" \
    sh "$tmp/control/$script" "$@" || fail "$script $* exited $?: $(cat "$log")"
}
expect() { grep -qE "$2" "$1" || fail "$3; the commands run were: $(tr '\n' ';' <"$1")"; }
refuse() { if grep -qE "$2" "$1"; then fail "$3; the commands run were: $(tr '\n' ';' <"$1")"; fi; }
run_script "$tmp/first.log" "video dialout" postinst configure
expect "$tmp/first.log" '^adduser .*--system .*marvel$' "a first install does not create the user"
expect "$tmp/first.log" '^addgroup .*--system gpio$' "a first install does not create group gpio"
expect "$tmp/first.log" '^usermod --append --groups video marvel$' "the user is not put in video"
expect "$tmp/first.log" '^install -d -m 0755 /etc/marvel$' "postinst does not make /etc/marvel"
refuse "$tmp/first.log" '^systemctl (enable|start)' "a first install enables or starts the service"
run_script "$tmp/again.log" "marvel gpio video dialout" postinst configure 0.0.9
refuse "$tmp/again.log" '^(adduser|addgroup|useradd|groupadd) ' "postinst creates what exists"
rm "$stubs/adduser" "$stubs/addgroup"
run_script "$tmp/shadow.log" "video dialout" postinst configure
expect "$tmp/shadow.log" '^useradd --system .*marvel$' "without adduser, useradd is not used"
expect "$tmp/shadow.log" '^groupadd --system gpio$' "without addgroup, groupadd is not used"
run_script "$tmp/prerm.log" "" prerm remove
expect "$tmp/prerm.log" '^systemctl .*disable marvel.service$' "prerm remove does not disable"
run_script "$tmp/prerm-upgrade.log" "" prerm upgrade 0.1.1
refuse "$tmp/prerm-upgrade.log" '^systemctl ' "prerm upgrade touches the service"
run_script "$tmp/postrm.log" "" postrm purge
refuse "$tmp/postrm.log" 'userdel|deluser|/var/lib/marvel' "a purge deletes the robot's models or user"
run_script "$tmp/postrm-again.log" "" postrm purge
echo "   maintainer scripts: first install, again, without adduser, prerm, postrm purge twice"

dpkg-deb -c "$deb" >"$tmp/contents.txt"
for f in "${firmware_files[@]}"; do
  grep -qE " \./$f\$" "$tmp/contents.txt" || fail "$(basename "$deb") lacks /$f"
done
for f in "${tools_files[@]}"; do
  if grep -qE " \./$f\$" "$tmp/contents.txt"; then
    fail "$(basename "$deb") holds /$f (marvel-tools' file)"
  fi
done
grep -qE '^-rwxr-xr-x root/root .* \./usr/bin/marvel$' "$tmp/contents.txt" ||
  fail "/usr/bin/marvel is not root-owned 0755 in the package"
dpkg-deb --fsys-tarfile "$deb" | tar -xO ./usr/lib/systemd/system/marvel.service >"$tmp/deb.service"
grep -qxF 'ExecStart=/usr/bin/marvel --board /etc/marvel/board --console' "$tmp/deb.service" ||
  fail "the packaged unit's ExecStart: $(grep ExecStart= "$tmp/deb.service")"

dpkg-deb -c "$tools_deb" >"$tmp/tools-contents.txt"
for f in "${tools_files[@]}"; do
  grep -qE " \./$f\$" "$tmp/tools-contents.txt" || fail "$(basename "$tools_deb") lacks /$f"
done
if grep -qE ' \./usr/bin/marvel$' "$tmp/tools-contents.txt"; then
  fail "$(basename "$tools_deb") holds /usr/bin/marvel"
fi

for d in "$deb" "$tools_deb"; do
  echo "   $(basename "$d"): $(stat -c %s "$d") bytes, Installed-Size $(dpkg-deb -f "$d" Installed-Size) KiB"
  echo "     Depends: $(dpkg-deb -f "$d" Depends)"
done
echo "deploy: all checks passed"
