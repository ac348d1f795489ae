# Inside the HIL VM: the firmware (HIL_FIRMWARE, default marvel; the bench uses marvel-guarded,
# the firmware with the allocation guard over its acquisition loop) runs `--acquire` on board
# HIL_BOARD while marvel-hil-bench plays the world (the recorded sequence in /hil/sequence)
# with fault HIL_FAULT, then checks the acquisition.
# HIL_EXPECT, HIL_GUARD: texts the firmware's output must contain (alternatives separated by
# '|'); HIL_FW_TIMEOUT: seconds before the firmware is killed.
board="/hil/boards/${HIL_BOARD:?}"
fw="${HIL_FIRMWARE:-marvel}"
if ! "$fw" --help 2>&1 | grep -q -- --acquire; then
  echo "acquire: SKIP: this $fw has no --acquire command"
  exit 77
fi
out=/run/acquisition
rm -rf "$out"
set -- --board "$board" --sequence /hil/sequence --out "$out" --fault "${HIL_FAULT:-none}" \
  --timeout "${HIL_FW_TIMEOUT:-150}"
[ -n "${HIL_EXPECT:-}" ] && set -- "$@" --expect "$HIL_EXPECT"
[ -n "${HIL_GUARD:-}" ] && set -- "$@" --expect "$HIL_GUARD"
marvel-hil-bench acquire "$@" -- "$fw" --board "$board" --acquire "$out"
