# The harness the compare scripts share (sourced, not run): their
# arguments, the command runner `c` and the byte-for-byte comparison.
#
#   . "$(dirname "$0")/compare-lib.sh"
#   compare_args DEFAULT_DIR "$@"    # sets OLD, NEW, DIR, R (the root), E (examples)
#   run() { start_run "$1" "$2"; c ...; ...; cd "$R"; }
#   run "$OLD" "$DIR/old"; run "$NEW" "$DIR/new"
#   compare_dirs                     # exits 0 when identical, 1 otherwise
set -u
compare_args() {
    local default=$1; shift
    [ $# -ge 2 ] || { echo "usage: $0 OLD_BIN NEW_BIN [DIR]" >&2; exit 2; }
    OLD=$(realpath "$1"); NEW=$(realpath "$2"); DIR=$(realpath -m "${3:-$default}")
    R=$PWD; E=$R/examples
}
# A fresh output folder O for the program B, entered; the commands are
# numbered from 1.
start_run() {
    B=$1; O=$2
    rm -rf "$O"; mkdir -p "$O"; cd "$O"
    n=0
}
# One command of the program: its stdout, stderr and exit status in
# NN.out, NN.err and NN.rc, the command line in cmds.txt.
c() { n=$((n+1)); local k=$(printf %02d $n); "$B" "$@" > $k.out 2> $k.err; echo $? > $k.rc; echo "$k: $*" >> cmds.txt; }
# Every file of $DIR/old against $DIR/new with cmp, and the files only one
# of them has; exits 0 when all are identical, 1 otherwise.
compare_dirs() {
    local bad=0 f
    while read -r f; do cmp -s "$DIR/old/$f" "$DIR/new/$f" || { echo "differs: $f"; bad=1; }; done < <(cd "$DIR/old" && find . -type f | sort)
    [ -z "$(diff -rq "$DIR/old" "$DIR/new" | grep "^Only")" ] || { diff -rq "$DIR/old" "$DIR/new" | grep "^Only"; bad=1; }
    echo "$(cd "$DIR/old" && find . -type f | wc -l) files compared; $( [ $bad = 0 ] && echo identical || echo DIFFERENT )"
    exit $bad
}
