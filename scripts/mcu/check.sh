#!/usr/bin/env bash
# The MCU check (issue 17): the controller on the Crazyflie's processor, an STM32F405
# (Cortex-M4F), emulated by QEMU's netduinoplus2. Builds the mcu/ workspace for
# thumbv7em-none-eabihf (core from source, Debian's toolchain), runs the check image on the
# recorded test vectors (the rule's controller with its differentiators, and with the estimator;
# each in f32 and f64), compares every step's output with the host build of the same code, runs
# it on a deliberately corrupted vector (which must be caught), measures the footprint images,
# builds the C ABI for the target and compiles the Crazyflie out-of-tree controller against it.
# Exits non-zero on any mismatch or failure; its last line is the figures.
#
#   scripts/mcu/check.sh                       the check
#   scripts/mcu/check.sh --update-benchmarks   the check, then its figures into BENCHMARKS.md
#
# Needs (Debian 12; .ci/run installs them): rustc-web cargo-web rust-web-src rust-web-clippy (the
# toolchain, the library source -Zbuild-std builds core from, its clippy), gcc-arm-none-eabi
# binutils-arm-none-eabi libnewlib-arm-none-eabi (linker, size, the Crazyflie example's compiler
# and C library headers), qemu-system-arm.
# Environment: MCU_CARGO, MCU_RUSTC (default /usr/bin/cargo, /usr/bin/rustc), MCU_TARGET_DIR
# (default ${CARGO_TARGET_DIR:-target}/mcu).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
update_benchmarks=
case "${1:-}" in
  "") ;;
  --update-benchmarks) update_benchmarks=1 ;;
  *) echo "usage: scripts/mcu/check.sh [--update-benchmarks]" >&2; exit 2 ;;
esac

cargo_bin=${MCU_CARGO:-/usr/bin/cargo}
export RUSTC=${MCU_RUSTC:-/usr/bin/rustc}
export RUSTDOC=${MCU_RUSTDOC:-$(dirname "$RUSTC")/rustdoc}
export CARGO_TARGET_DIR=${MCU_TARGET_DIR:-${CARGO_TARGET_DIR:-$root/target}/mcu}
# -Zbuild-std on the stable toolchain; nothing else unstable is used.
export RUSTC_BOOTSTRAP=1
unset RUSTFLAGS CARGO_BUILD_TARGET
target=thumbv7em-none-eabihf
build_std=(-Zbuild-std=core,compiler_builtins -Zbuild-std-features=compiler-builtins-mem)
clippy=${MCU_CARGO_CLIPPY:-$(dirname "$cargo_bin")/cargo-clippy}
for tool in "$cargo_bin" "$RUSTC" "$clippy" arm-none-eabi-ld arm-none-eabi-size arm-none-eabi-nm arm-none-eabi-gcc qemu-system-arm; do
  command -v "$tool" >/dev/null || { echo "check.sh: $tool not found (see the header for the packages)" >&2; exit 1; }
done
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
vectors=mcu/vectors/closed_loop.bin
images=$CARGO_TARGET_DIR/$target/release
host=$CARGO_TARGET_DIR/release/quadflat-mcu-host
corrupt_step=250

echo "== toolchain: $("$RUSTC" --version); $(qemu-system-arm --version | head -1)"
echo "== clippy (the MCU workspace: the images for $target, the host tool)"
# Debian's clippy with Debian's cargo (CARGO), whatever cargo-clippy comes first on PATH.
(cd mcu && CARGO=$cargo_bin "$clippy" clippy --locked --release --target $target "${build_std[@]}" \
  -p quadflat-mcu-firmware -p quadflat-mcu-replay --lib --bins -- -D warnings)
(cd mcu && CARGO=$cargo_bin "$clippy" clippy --locked --release -p quadflat-mcu-host -p quadflat-mcu-replay \
  --all-targets -- -D warnings)

echo "== the replay's tests (vector format, lines) on the host"
(cd mcu && "$cargo_bin" test --locked -q -p quadflat-mcu-replay --lib)

echo "== building the firmware images ($target) and the host tool"
(cd mcu && "$cargo_bin" build --locked --release --target $target "${build_std[@]}" -p quadflat-mcu-firmware --bins)
(cd mcu && "$cargo_bin" build --locked --release -p quadflat-mcu-host)

echo "== the committed test vectors are what the written command records"
"$host" record "$work/recorded.bin"
if ! cmp -s "$work/recorded.bin" "$vectors"; then
  cp "$work/recorded.bin" "$vectors"
  echo "check.sh: $vectors was not up-to-date (re-recorded now by \`quadflat-mcu-host record\`: review and commit it)" >&2
  exit 1
fi

# One QEMU run of the check image on a vector file: its semihosting output to $2. -icount
# shift=7: every instruction advances the virtual clock by 128 ns (SysTick counts it; see
# mcu/firmware/src/measure.rs). The timeout only guards against a hang.
run_qemu() {
  timeout 300 qemu-system-arm -machine netduinoplus2 -nographic -monitor none -serial none \
    -semihosting-config enable=on,target=native -icount shift=7 \
    -kernel "$images/mcu-check" -device "loader,file=$1,addr=0x08080000,force-raw=on" > "$2"
}

echo "== the controller on the emulated STM32F405, against the host build"
run_qemu "$vectors" "$work/mcu.txt" || { cat "$work/mcu.txt"; echo "check.sh: the MCU run failed" >&2; exit 1; }
grep -Ev '^f(32|64)(-estimator)? [0-9]' "$work/mcu.txt"
"$host" compare "$vectors" "$work/mcu.txt" | tee "$work/compare.txt"

echo "== a corrupted vector (x of sample $corrupt_step off by 1 cm) must be caught"
"$host" corrupt "$vectors" "$work/corrupt.bin" $corrupt_step
run_qemu "$work/corrupt.bin" "$work/corrupt.txt" || { echo "check.sh: the MCU run on the corrupted vector failed" >&2; exit 1; }
status=0
"$host" compare "$vectors" "$work/corrupt.txt" > "$work/corrupt-compare.txt" || status=$?
cat "$work/corrupt-compare.txt"
first=$(sed -n 's/^f32 step \([0-9]*\) differs:$/\1/p' "$work/corrupt-compare.txt" | head -1)
if [ "$status" != 1 ] || [ -z "$first" ] || [ "$first" -lt $corrupt_step ]; then
  echo "check.sh: the comparison did not catch the corrupted sample $corrupt_step (status $status, first difference '${first:-none}')" >&2
  exit 1
fi
echo "caught: the f32 outputs differ from step $first on (the corrupted sample is $corrupt_step)"

echo "== footprint (arm-none-eabi-size, Berkeley: text = code + constants, data, bss)"
arm-none-eabi-size "$images/footprint-empty" "$images/footprint-f32" "$images/footprint-f64"
# flash = text + data (initial values live in flash), RAM = data + bss, of one image.
size_of() { arm-none-eabi-size "$images/$1" | awk -v what="$2" 'NR == 2 { print (what == "flash") ? $1 + $2 : $2 + $3 }'; }
figure() { sed -n "s/^$1 .*$2=\([0-9]*\).*/\1/p" "$work/mcu.txt"; }
declare -A flash ram cost_median cost_max stack_start stack_step
base_flash=$(size_of footprint-empty flash)
base_ram=$(size_of footprint-empty ram)
# The check image's runs: each setup (mcu/replay/src/config.rs) in f32 and f64; the footprint
# images hold both setups' code, so flash and static RAM are the scalar's.
runs=(f32 f64 f32-estimator f64-estimator)
for s in "${runs[@]}"; do
  flash[$s]=$(( $(size_of footprint-${s%%-*} flash) - base_flash ))
  ram[$s]=$(( $(size_of footprint-${s%%-*} ram) - base_ram ))
  cost_median[$s]=$(figure "cost $s" median)
  cost_max[$s]=$(figure "cost $s" max)
  stack_start[$s]=$(figure "stack $s" start)
  stack_step[$s]=$(figure "stack $s" step)
done

echo "== the C ABI for $target and the Crazyflie out-of-tree controller against it"
# In the MCU workspace (its lock; the images' quadflat and quad-controller), as a firmware links it.
(cd mcu && "$cargo_bin" rustc --locked --release --target $target "${build_std[@]}" -p quadflat-ffi \
  --crate-type staticlib -- -D warnings)
arm-none-eabi-size -t "$images/libquadflat_ffi.a" | tail -1
# The firmware's flags (its Makefile: PROCESSOR, -Os, the C library newlib-nano), CONFIG_CONTROLLER_OOT
# as its Kconfig sets it; then linked as the firmware links it (--gc-sections, -lm), from the three
# entry points, to show that every symbol resolves and what the controller adds to a firmware.
cf_flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -std=c11 -Wall -Wextra -Werror -Os)
arm-none-eabi-gcc "${cf_flags[@]}" -DCONFIG_CONTROLLER_OOT -Iexamples/crazyflie/include -Iffi/include \
  -c examples/crazyflie/controller_quadflat.c -o "$work/controller_quadflat.o"
arm-none-eabi-gcc "${cf_flags[@]}" --specs=nosys.specs --specs=nano.specs -nostartfiles -Wl,--gc-sections \
  -Wl,-z,noexecstack -Wl,-e,controllerOutOfTreeInit -Wl,--undefined=controllerOutOfTree \
  -Wl,--undefined=controllerOutOfTreeTest "$work/controller_quadflat.o" "$images/libquadflat_ffi.a" -lm \
  -o "$work/controller_quadflat.elf"
arm-none-eabi-size "$work/controller_quadflat.o" "$work/controller_quadflat.elf"
crazyflie_flash=$(arm-none-eabi-size "$work/controller_quadflat.elf" | awk 'NR == 2 { print $1 + $2 }')

# The budget: one step in the 2 ms loop at 168 MHz, at one instruction per cycle (a lower bound
# of the time: loads, branches, divisions and flash wait states take more).
percent() { awk -v n="$1" 'BEGIN { printf "%.2f", 100 * n / (168e6 * 2e-3) }'; }
kib() { awk -v n="$1" 'BEGIN { printf "%.1f", n / 1024 }'; }
goal() { [ "$1" -le "$2" ] && echo "met" || echo "missed"; }
echo "== figures (goals: flash <= 32 KiB, RAM <= 4 KiB with the stack, f32 step <= 6000 instructions)"
for s in "${runs[@]}"; do
  peak_ram=$(( ram[$s] + (stack_start[$s] > stack_step[$s] ? stack_start[$s] : stack_step[$s]) ))
  echo "$s: flash ${flash[$s]} B ($(kib "${flash[$s]}") KiB, $(goal "${flash[$s]}" 32768)), RAM ${ram[$s]} B static" \
    "+ stack ${stack_start[$s]} B (try_from + reset) / ${stack_step[$s]} B (step) = peak $peak_ram B ($(goal $peak_ram 4096))," \
    "step ${cost_median[$s]} instructions median, ${cost_max[$s]} max ($(percent "${cost_max[$s]}") % of 2 ms at 168 MHz$([ "${s%%-*}" = f32 ] && echo ", $(goal "${cost_max[$s]}" 6000)"))"
done

if [ -n "$update_benchmarks" ]; then
  python3 scripts/mcu/benchmarks.py --mcu-output "$work/mcu.txt" --compare "$work/compare.txt" \
    --images "$images" --crazyflie "$work/controller_quadflat.elf" --toolchain "$("$RUSTC" --version), $(qemu-system-arm --version | head -1)" BENCHMARKS.md
  echo "BENCHMARKS.md: the MCU section rewritten"
fi
echo "mcu check passed: ${runs[*]} bit-equal to the host on $(grep -c '^f32 ' "$work/mcu.txt") steps each, corruption caught;" \
  "Crazyflie controller linked: $crazyflie_flash B flash;" \
  "f32 flash ${flash[f32]} B, RAM ${ram[f32]} B + stack ${stack_start[f32]}/${stack_step[f32]} B, step ${cost_max[f32]} instructions max;" \
  "f64 flash ${flash[f64]} B, RAM ${ram[f64]} B + stack ${stack_start[f64]}/${stack_step[f64]} B, step ${cost_max[f64]} instructions max;" \
  "with the estimator: f32 stack ${stack_start[f32-estimator]}/${stack_step[f32-estimator]} B, step ${cost_max[f32-estimator]} instructions max;" \
  "f64 stack ${stack_start[f64-estimator]}/${stack_step[f64-estimator]} B, step ${cost_max[f64-estimator]} instructions max"
