#!/usr/bin/env bash
# Style and static checks: every C++ file formatted as .clang-format says (clang-format 14), no line over 120
# columns, and .clang-tidy's checks clean on src/ and apps/ (needs build/compile_commands.json: scripts/setup.sh).
#   scripts/lint.sh            all three
#   scripts/lint.sh --format   formatting and line length only (seconds)
#   scripts/lint.sh --fix      rewrite the files with clang-format first
set -uo pipefail
cd "$(dirname "$0")/.."
MODE=all
case "${1:-}" in
  "") ;;
  --format) MODE=format ;;
  --fix) MODE=fix ;;
  *) echo "error: unknown argument '$1' (expected --format or --fix)" >&2; exit 1 ;;
esac
FORMAT=$(command -v clang-format-14 || command -v clang-format) || { echo "error: clang-format not found" >&2; exit 1; }
mapfile -t FILES < <(git ls-files '*.cpp' '*.hpp')
failed=0
[ $MODE = fix ] && "$FORMAT" -i "${FILES[@]}"
bad=$("$FORMAT" --dry-run "${FILES[@]}" 2>&1 | grep -o '^[^:]*:' | sort -u)
if [ -n "$bad" ]; then echo "not formatted (scripts/lint.sh --fix):"; echo "$bad" | sed 's/:$//; s/^/  /'; failed=1; fi
long=$(grep -n '.\{121,\}' "${FILES[@]}" | cut -c1-100)
if [ -n "$long" ]; then echo "lines over 120 columns:"; echo "$long" | sed 's/^/  /'; failed=1; fi
if [ $MODE != format ]; then
  TIDY=$(command -v clang-tidy-14 || command -v clang-tidy) || { echo "error: clang-tidy not found" >&2; exit 1; }
  [ -f build/compile_commands.json ] || { echo "error: build/compile_commands.json missing (run scripts/setup.sh)" >&2; exit 1; }
  mapfile -t SOURCES < <(git ls-files 'src/*.cpp' 'apps/*.cpp')
  # A finding is printed as FILE:LINE:COL: warning|error: ...; none: clean.
  if printf '%s\n' "${SOURCES[@]}" | xargs -P "${ILSLAM_JOBS:-2}" -n 4 "$TIDY" -p build --quiet 2>/dev/null |
      grep -E '(warning|error):'; then
    failed=1
  fi
fi
[ $failed = 0 ] && echo "lint: clean (${#FILES[@]} files)"
exit $failed
