#!/usr/bin/env bash
# Formats the C++ sources with the root .clang-format (clang-format from Debian 12).
#   tools/format.sh          format every tracked .cpp/.hpp in place
#   tools/format.sh --check  list the files that differ and exit 1 (a CTest runs this where
#                            clang-format is installed)
set -euo pipefail
cd "$(dirname "$0")/.."
CLANG_FORMAT=${CLANG_FORMAT:-clang-format}
mapfile -t files < <(git ls-files '*.cpp' '*.hpp' 2>/dev/null || find core plugins bindings tests benchmarks examples -name '*.[ch]pp')
if [[ "${1:-}" == "--check" ]]; then
  # The style is clang-format 14's (Debian 12); another version formats some lines otherwise,
  # so the check is skipped there (exit 77: CTest reports it as skipped, not passed).
  if ! "$CLANG_FORMAT" --version | grep -q 'version 14\.'; then
    echo "skipped: $("$CLANG_FORMAT" --version) is not clang-format 14"
    exit 77
  fi
  bad=0
  for f in "${files[@]}"; do
    if ! "$CLANG_FORMAT" --dry-run --Werror "$f" >/dev/null 2>&1; then
      echo "not formatted: $f"
      bad=1
    fi
  done
  exit $bad
fi
"$CLANG_FORMAT" -i "${files[@]}"
