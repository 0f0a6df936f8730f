#!/usr/bin/env bash
# scripts/setup --print-packages prints package names only and touches
# nothing; scripts/check-deps fails, naming libnlopt-cxx-dev and nlopt.hpp,
# on the package list without libnlopt-cxx-dev (the list before the
# fresh-machine fix), and passes on today's list.
set -euo pipefail
build=$1 src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "check_deps_test: $*" >&2; exit 1; }

# --print-packages: one Debian package name per line, nothing else, no build.
(cd "$work" && "$src/scripts/setup" --print-packages) > "$work/list" 2> "$work/err"
[[ -s $work/list && ! -s $work/err ]] || fail "--print-packages printed nothing or wrote to stderr"
if grep -vqE '^[a-z0-9][a-z0-9+.-]+$' "$work/list"; then
  fail "--print-packages printed a line that is not a package name: $(grep -vE '^[a-z0-9][a-z0-9+.-]+$' "$work/list" | head -1)"
fi
[[ $(sort "$work/list" | uniq -d | wc -l) -eq 0 ]] || fail "--print-packages repeats a package"
grep -qx libnlopt-cxx-dev "$work/list" || fail "libnlopt-cxx-dev is not in the list"
[[ -z $(ls -A "$work" | grep -v -e '^list$' -e '^err$') ]] || fail "--print-packages wrote files"

# The old list: the same without libnlopt-cxx-dev. The build compiled
# against /usr/include/nlopt.hpp, so the check must fail and name both.
grep -vx libnlopt-cxx-dev "$work/list" > "$work/old"
rc=0
"$src/scripts/check-deps" --build "$build" --no-python --packages-file "$work/old" \
  > "$work/old.out" 2> "$work/old.err" || rc=$?
[[ $rc -eq 1 ]] || fail "check-deps on the old list exited $rc, not 1"
grep -q 'package libnlopt-cxx-dev is used but not installed by scripts/setup: /usr/include/nlopt.hpp' \
  "$work/old.err" || fail "check-deps did not name libnlopt-cxx-dev and nlopt.hpp: $(cat "$work/old.err")"

# Today's list passes.
"$src/scripts/check-deps" --build "$build" --no-python --packages-file "$work/list" \
  > "$work/new.out" 2> "$work/new.err" || fail "check-deps fails on today's list: $(grep error "$work/new.err")"
echo "check_deps_test: $(cat "$work/new.out")"
