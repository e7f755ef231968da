#!/usr/bin/env bash
# Runs the README's tour as written: the ```sh blocks between the lines <!-- tour:begin --> and
# <!-- tour:end --> of REPO_ROOT/README.md (or of another page of the guide), in order, as one
# bash script from REPO_ROOT with `set -euo pipefail` (so variables set in one block hold in the
# next, as in a reader's shell), printing each command before it runs and failing on the first
# command that fails. It needs nothing beside the repository: the real frames it uses are in
# REPO_ROOT/data.
#
#   tests/readme/run_tour.sh REPO_ROOT [PAGE]  run the tour of PAGE (a markdown file relative to
#                                            REPO_ROOT; default README.md)
#   tests/readme/run_tour.sh --self-test     the extractor finds exactly the commands planted in
#                                            a small markdown, in order, and a failing planted
#                                            command fails the run
#   tests/readme/run_tour.sh --check-links REPO_ROOT
#                                            every relative link of README.md and docs/*.md
#                                            points at an existing file
set -euo pipefail

readonly BEGIN_MARKER='<!-- tour:begin -->'
readonly END_MARKER='<!-- tour:end -->'
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# Prints the lines of the ```sh blocks between the markers of markdown file $1, a blank line
# after each block. Fails, saying why, when the markers are missing or out of order, a block is
# not closed, or there is no block.
extract_tour() {
  awk -v begin="$BEGIN_MARKER" -v end="$END_MARKER" -v file="$1" '
    function fail(why) { print file ": " why > "/dev/stderr"; failed = 1; exit 1 }
    $0 == begin { if (state != "") fail("a second " begin " at line " NR); state = "tour"; next }
    $0 == end   { if (state != "tour") fail(end " at line " NR " outside the tour or inside a block"); state = "done"; next }
    state == "tour" && /^```sh[ \t]*$/ { state = "block"; blocks++; next }
    state == "block" && /^```[ \t]*$/  { state = "tour"; print ""; next }
    state == "block" { print; next }
    END {
      if (failed) exit 1
      if (state == "") fail("no " begin " line")
      if (state == "block") fail("a ```sh block of the tour is not closed")
      if (state == "tour") fail("no " end " line after " begin)
      if (blocks == 0) fail("no ```sh block between " begin " and " end)
    }' "$1"
}

# Runs the tour of markdown file $1 with the working directory $2.
run_tour() {
  local script
  script="$(mktemp "$work/tour.XXXXXX.sh")"
  {
    echo 'set -euo pipefail'
    echo 'set -v'  # each line as written, before it runs
    extract_tour "$1"
  } > "$script"
  (cd "$2" && bash "$script")
}

self_test() {
  local tmp="$work/self-test" status=0
  mkdir -p "$tmp"
  cat > "$tmp/README.md" <<'MD'
# Planted

```sh
echo not-in-the-tour-before
```

<!-- tour:begin -->
Prose, then a block.

```sh
first=1
echo "one $first"
```

```python
print("not a shell block")
```

```sh
echo two
```
<!-- tour:end -->

```sh
echo not-in-the-tour-after
```
MD
  local expected
  expected="$(printf 'first=1\necho "one $first"\n\necho two\n')"
  if [ "$(extract_tour "$tmp/README.md")" != "$expected" ]; then
    echo "self-test: FAILED: extracted"; extract_tour "$tmp/README.md" | sed 's/^/  | /'
    echo "  expected"; printf '%s\n' "$expected" | sed 's/^/  | /'
    status=1
  fi
  if [ "$(run_tour "$tmp/README.md" "$tmp" 2>/dev/null)" != "$(printf 'one 1\ntwo')" ]; then
    echo "self-test: FAILED: the planted tour did not print 'one 1' and 'two'"; status=1
  fi

  # A failing command fails the run, and nothing after it runs.
  sed -i 's/^echo two$/false\ntouch ran-after-failure/' "$tmp/README.md"
  if run_tour "$tmp/README.md" "$tmp" > /dev/null 2>&1; then
    echo "self-test: FAILED: a tour with a failing command succeeded"; status=1
  fi
  if [ -e "$tmp/ran-after-failure" ]; then
    echo "self-test: FAILED: a command after the failing one ran"; status=1
  fi

  # Missing markers and unclosed blocks are errors, not empty tours.
  printf '# No tour\n```sh\necho x\n```\n' > "$tmp/none.md"
  printf '%s\n```sh\necho x\n%s\n' "$BEGIN_MARKER" "$END_MARKER" > "$tmp/open.md"
  for f in none open; do
    if extract_tour "$tmp/$f.md" > /dev/null 2>&1; then
      echo "self-test: FAILED: $f.md gave a tour"; status=1
    fi
  done
  [ "$status" -eq 0 ] && echo "self-test: the extractor found the planted commands in order, and a failing one failed the run"
  return "$status"
}

# Relative links [text](target) of README.md and docs/*.md: the file part must exist.
check_links() {
  local root="$1" status=0 checked=0 file target path
  for file in "$root/README.md" "$root"/docs/*.md; do
    while IFS= read -r target; do
      case "$target" in http://* | https://* | mailto:* | '#'*) continue ;; esac
      path="${target%%#*}"
      checked=$((checked + 1))
      if [ ! -e "$(dirname "$file")/$path" ]; then
        echo "${file#"$root"/}: link to $target: no such file"; status=1
      fi
    done < <(grep -o '\]([^)]*)' "$file" | sed 's/^](//; s/)$//')
  done
  [ "$status" -eq 0 ] && echo "links ok: $checked relative links in README.md and docs/*.md"
  return "$status"
}

case "${1:-}" in
  --self-test) self_test ;;
  --check-links) check_links "$(cd "${2:?usage: run_tour.sh --check-links REPO_ROOT}" && pwd)" ;;
  "" | -*) echo "usage: run_tour.sh REPO_ROOT [PAGE] | --self-test | --check-links REPO_ROOT" >&2; exit 2 ;;
  *)
    root="$(cd "$1" && pwd)"
    page="${2:-README.md}"
    if [ ! -f "$root/$page" ]; then
      echo "run_tour.sh: $root/$page: no such page" >&2
      exit 2
    fi
    start=$(date +%s)
    run_tour "$root/$page" "$root"
    echo "the tour of $page ran as written in $(($(date +%s) - start)) s"
    ;;
esac
