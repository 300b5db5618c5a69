#!/usr/bin/env bash
# Build monoslip._core with AddressSanitizer and UndefinedBehaviorSanitizer into a temporary
# copy of the checkout and run a subset of the tests against it.
#
# Usage: scripts/asan.sh [pytest arguments]   (default: the fuzz tests and the C-core tests)
#        ASAN_FUZZ_INPUTS=3000 scripts/asan.sh  also runs scripts/fuzz_campaign.py on that
#        many inputs against the instrumented build.
# Any sanitizer report aborts the Python process (the report goes to the real stderr:
# --capture=sys), so a green run means none was raised.
# Leak detection is off (CPython keeps its interned objects until exit); leaks are covered by
# tests/test_memory_growth.py, which is not run here: ASan's quarantine holds freed memory,
# so RSS grows by design.
set -euo pipefail
cd "$(dirname "$0")/.."
libasan=$(gcc -print-file-name=libasan.so)
[ -e "$libasan" ] || { echo "asan.sh: gcc's libasan.so not found" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# the tracked files of the working tree (uncommitted edits included), no build products
git ls-files -z --cached --others --exclude-standard | xargs -0 cp --parents -t "$tmp"
cd "$tmp"
echo "== building _core with -fsanitize=address,undefined in $tmp"
CFLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -g" \
    LDFLAGS="-fsanitize=address,undefined" \
    python3 setup.py -q build_ext --inplace >build.log 2>&1 || { cat build.log; exit 1; }
syms=$(nm -D python/monoslip/_core*.so)
[[ $syms == *__asan_init* ]] || { echo "not instrumented" >&2; exit 1; }
if [ $# -eq 0 ]; then
    set -- tests/fuzz tests/test_element.py tests/test_contact.py tests/test_vehicle.py \
        tests/test_irregularity.py tests/test_beam_static.py tests/test_stepper_options.py \
        tests/test_named_errors.py tests/test_run_guard.py tests/test_core_boundary.py
fi
echo "== pytest $* under ASan/UBSan"
export ASAN_OPTIONS=detect_leaks=0:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
where=$(LD_PRELOAD="$libasan" PYTHONPATH="$tmp/python" python3 -c \
    'import monoslip._core as c; print(c.__file__)')
[[ $where == "$tmp"/* ]] || { echo "asan.sh: imported $where, not the instrumented build" >&2; exit 1; }
LD_PRELOAD="$libasan" PYTHONPATH="$tmp/python" python3 -m pytest -q -p no:cacheprovider --capture=sys \
    -p no:warnings "$@"
if [ "${ASAN_FUZZ_INPUTS:-0}" -gt 0 ]; then
    echo "== fuzz campaign ($ASAN_FUZZ_INPUTS inputs) under ASan/UBSan"
    LD_PRELOAD="$libasan" PYTHONPATH="$tmp/python" python3 scripts/fuzz_campaign.py \
        --inputs "$ASAN_FUZZ_INPUTS" --seed 1
fi
