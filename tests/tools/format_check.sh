#!/bin/bash
# Every C++ file in the repository is formatted by .clang-format: clang-format --dry-run -Werror
# over the tracked files (or every file, outside a git checkout). Exit 1 names the files.
set -euo pipefail
source_dir=$1
cd "$source_dir"
if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  mapfile -t files < <(git ls-files '*.h' '*.hpp' '*.cpp' '*.cc' '*.c')
else
  mapfile -t files < <(find planner cell drivers sim firmware_protocols tests bench tools \
    -name '*.h' -o -name '*.hpp' -o -name '*.cpp' -o -name '*.cc' -o -name '*.c')
fi
# One clang-format run over all files; each warning starts with the file's name.
mapfile -t unformatted < <(clang-format --dry-run "${files[@]}" 2>&1 | grep -o '^[^: ]*:[0-9]*:[0-9]*: warning' |
  cut -d: -f1 | sort -u)
if ((${#unformatted[@]} > 0)); then
  echo "not formatted (run clang-format -i on them):" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  exit 1
fi
echo "${#files[@]} C++ files formatted"
