#!/usr/bin/env bash
# Checks that docs/building.md lists exactly the Debian packages scripts/install-deps.sh installs:
# the package names in backticks in the first column of the table between the lines
# <!-- packages:begin --> and <!-- packages:end --> of building.md, against the words of the
# `packages=( ... )` array of install-deps.sh (comments dropped). Prints what is missing on
# either side and fails, so that neither can change without the other.
#
#   tests/readme/check-packages.sh REPO_ROOT
set -euo pipefail
root="${1:?usage: check-packages.sh REPO_ROOT}"
script="$root/scripts/install-deps.sh"
page="$root/docs/building.md"

installed="$(awk '/^packages=\(/ { inside = 1; next } inside && /^\)/ { exit } inside { sub(/#.*/, ""); print }' "$script" |
  tr -s ' \t' '\n' | sed '/^$/d' | sort -u)"
listed="$(awk '/<!-- packages:begin -->/ { inside = 1; next } /<!-- packages:end -->/ { inside = 0 } inside && /^\|/ { print }' "$page" |
  awk -F'|' 'NR > 2 { print $2 }' | grep -o '`[^`]*`' | tr -d '`' | sort -u)"

if [ -z "$installed" ]; then echo "$script: no packages=( ... ) array found"; exit 1; fi
if [ -z "$listed" ]; then echo "$page: no package table between <!-- packages:begin --> and <!-- packages:end -->"; exit 1; fi
missing="$(comm -23 <(echo "$installed") <(echo "$listed"))"
extra="$(comm -13 <(echo "$installed") <(echo "$listed"))"
status=0
if [ -n "$missing" ]; then echo "installed by scripts/install-deps.sh but not listed in docs/building.md:" $missing; status=1; fi
if [ -n "$extra" ]; then echo "listed in docs/building.md but not installed by scripts/install-deps.sh:" $extra; status=1; fi
[ "$status" -eq 0 ] && echo "docs/building.md lists the $(echo "$installed" | wc -l) packages scripts/install-deps.sh installs"
exit "$status"
