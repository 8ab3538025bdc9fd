#!/bin/bash
# Whether two atlases hold the same datasets and attributes, bit for bit, where h5py is not
# installed (a GPU machine): h5diff of the whole files, with the file's `created` attribute
# and `history` (when and by which command each was made) and the dimension-scale references (file addresses) left out, as
# tests/deploy/atlas_same.py does.
# usage: tests/lib/atlas_same.sh A.h5 B.h5 -- exit 0 and "same" when they are, 1 and the
# differing objects when not, 2 when h5diff cannot compare them.
set -u
[ $# -eq 2 ] || { echo "usage: atlas_same.sh A.h5 B.h5" >&2; exit 2; }
report=$(h5diff -r "$1" "$2" 2>&1)
case $report in *"not comparable"* | *"h5diff error"* | *"unable to open"*)
  echo "$report" | grep -iE "not comparable|error|unable" | head -5 >&2; exit 2 ;; esac
echo "$report" | awk -v a="$1" -v b="$2" '
  /^(attribute|dataset|group): / { what = $0; next }
  /differences? found/ { if ($1 > 0 && what !~ /^attribute: <((created|history) of <\/>|(DIMENSION|REFERENCE)_LIST of )/) { bad++; print "differs: " what " (" $1 ")" }; what = "" }
  /^-+$/ || /^position/ { next }
  END { if (bad) exit 1; print "same: " a " and " b }'
