#!/usr/bin/env bash
# clang-tidy (the checks in .clang-tidy) over every production source file (core/,
# core/multibody/, cli/, store/, server/, studies/; their headers through HeaderFilterRegex),
# in parallel, using the compile database of a configured and built build directory (its
# generated headers must exist): scripts/lint.sh [build dir, default build/release].
# Exits non-zero on any finding and on any file clang-tidy fails to run on or to parse.
# BIKESTAB_JOBS sets the parallelism (default: the number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build="${1:-build/release}"
jobs="${BIKESTAB_JOBS:-$(nproc)}"
db="$build/compile_commands.json"
if [[ ! -f "$db" ]]; then
  echo "lint: no $db (configure and build $build first)" >&2
  exit 2
fi
command -v clang-tidy >/dev/null || { echo "lint: clang-tidy not found" >&2; exit 2; }

dirs=(core core/multibody core/turns cli store server studies)
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  patterns=()
  for d in "${dirs[@]}"; do patterns+=(":(glob)$d/*.cpp"); done
  mapfile -t files < <(git ls-files -- "${patterns[@]}")
else
  mapfile -t files < <(for d in "${dirs[@]}"; do find "$d" -maxdepth 1 -name '*.cpp'; done | sort)
fi
if [[ ${#files[@]} -eq 0 ]]; then
  echo "lint: no source files found" >&2
  exit 2
fi

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# A file missing from the compile database would be parsed with guessed flags: an error.
missing=0
for f in "${files[@]}"; do
  if ! grep -qF "\"file\": \"$root/$f\"" "$db"; then
    echo "lint: $f is not in $db" >&2
    missing=$((missing + 1))
  fi
done

# One clang-tidy per file; its output (stdout and stderr) and exit status kept per file.
export build tmp
# shellcheck disable=SC2016  # the worker's script expands in its own shell
printf '%s\n' "${files[@]}" | xargs -d '\n' -P "$jobs" -n 1 bash -c '
  f=$1; out="$tmp/$(tr / _ <<<"$f")"
  rc=0; clang-tidy --quiet -p "$build" "$f" >"$out.log" 2>&1 || rc=$?
  echo "$rc" >"$out.rc"' _

# A diagnostic line: "path:line:col: warning|error: message [check]".
diag='^.+:[0-9]+:[0-9]+: (warning|error): .*\[[^]]+\]$'
noise='^([0-9]+ (warning|error)s?( and [0-9]+ (warning|error)s?)? generated\.|Suppressed [0-9]+ warnings.*|Use -header-filter=.*)$'
failed=0
: >"$tmp/findings"
for f in "${files[@]}"; do
  out="$tmp/$(tr / _ <<<"$f")"
  rc=$(cat "$out.rc" 2>/dev/null || echo 127)
  grep -vE "$noise" "$out.log" >"$out.txt" || true
  grep -E "$diag" "$out.txt" | grep -v '\[clang-diagnostic-error\]$' >>"$tmp/findings" || true
  # Does not compile, or clang-tidy failed without saying why in a diagnostic.
  if grep -qE '\[clang-diagnostic-error\]$' "$out.txt" || { [[ $rc -ne 0 ]] && ! grep -qE "$diag" "$out.txt"; }; then
    echo "lint: clang-tidy failed on $f (exit status $rc)" >&2
    failed=$((failed + 1))
  fi
  if [[ $rc -ne 0 || -s "$out.txt" ]]; then
    echo "== $f"
    cat "$out.txt"
  fi
done

# A finding in a header is reported once per file including it: count it once.
findings=$(sort -u "$tmp/findings" | wc -l)
summary="lint: ${#files[@]} files, $findings findings"
[[ $failed -eq 0 ]] || summary+=", $failed files clang-tidy failed on"
[[ $missing -eq 0 ]] || summary+=", $missing files not in the compile database"
echo "$summary"
[[ $findings -eq 0 && $failed -eq 0 && $missing -eq 0 ]]
