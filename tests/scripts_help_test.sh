#!/usr/bin/env bash
# Every script in scripts/ answers --help with its usage and exit code 0, and does nothing else.
# usage: scripts_help_test.sh SOURCE_DIR
set -euo pipefail
cd "$1/scripts"
failed=0
for script in *.sh *.py; do
  case "$script" in
    *.sh) runner=(bash) ;;
    *.py) runner=(/usr/bin/python3) ;;
  esac
  status=0
  help=$("${runner[@]}" "$script" --help 2>&1) || status=$?
  if [ "$status" -ne 0 ] || ! grep -qi "usage" <<< "$help"; then
    echo "FAILED: $script --help (exit $status): $help"
    failed=1
  fi
done
exit "$failed"
